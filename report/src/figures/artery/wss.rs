//! Figs. 8 and 9: the axial WSS histories at the sinus sites over the last cycle, rigid beside
//! flexible; Fig. 9 is the centre of the sinus and section A's divider wall, with the cycle
//! means, beside what drives them: the inflow and the lumen's volume.

use crate::figures::select::{compared, period};
use crate::figures::{read_or_note, save};
use crate::plot::{LinePanel, Lines, Series};
use crate::study::{ordered_sites, site_title as title, Contents, Study, StudyCase};
use crate::table::ReportError;
use pipeline::case::GeometryKind;
use pipeline::tables::{log, wss_history};
use std::collections::BTreeMap;
use std::path::Path;

/// A run's axial WSS [Pa] over its last cycle at each site it sampled, in
/// [`ordered_sites`]' order: (x, τ) sorted by x, x the phase t/T (or t without a period).
struct History {
    simulation: String,
    /// The run's colour: its place among the compared runs, present or not.
    colour: usize,
    x_label: String,
    sites: Vec<(String, Vec<(f64, f64)>)>,
    /// The inflow [mL/s] and the lumen volume [mm³] over the last cycle, from the log.
    inflow: Vec<(f64, f64)>,
    volume: Vec<(f64, f64)>,
}

/// WSS histories at the sinus sites, rigid beside flexible (Figs. 8 and 9).
pub fn figure(
    study: &Study,
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    let mut histories = Vec::new();
    for (k, name) in compared(c).into_iter().enumerate() {
        histories.extend(load(study, c, name, k, out)?);
    }
    draw(histories, c, dir, out)
}

/// A run's `wss_history` table over its last cycle; None, noted, when it is missing.
fn load(
    study: &Study,
    c: &StudyCase,
    name: &str,
    colour: usize,
    out: &mut Contents,
) -> Result<Option<History>, ReportError> {
    let cols = [
        wss_history::SITE,
        wss_history::STEP,
        wss_history::TIME,
        wss_history::WSS_MAGNITUDE,
        wss_history::WSS_AXIAL,
    ];
    let Some(t) = read_or_note(study, c, name, wss_history::PATH, &cols, "Figs. 8–9", out)?
    else {
        return Ok(None);
    };
    let (site, time, wss) = (
        t.str(wss_history::SITE)?,
        t.f64(wss_history::TIME)?,
        t.f64(wss_history::WSS_AXIAL)?,
    );
    let (x, start, x_label) = cycle_axis(&time, period(c, name));
    let groups = group(&site);
    let mut sites = Vec::new();
    for s in ordered_sites(&site) {
        let Some(rows) = groups.get(&s) else { continue };
        let mut points: Vec<(f64, f64)> = rows
            .iter()
            .filter(|&&i| time[i] >= start - 1e-12)
            .map(|&i| (x[i], wss[i]))
            .collect();
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        sites.push((s, points));
    }
    let (mut inflow, mut volume) = (Vec::new(), Vec::new());
    let cols = [log::TIME, log::INFLOW, log::LUMEN_VOLUME];
    if let Some(t) = read_or_note(study, c, name, log::PATH, &cols, "Fig. 9", out)? {
        let (time, q, v) = (
            t.f64(log::TIME)?,
            t.f64(log::INFLOW)?,
            t.f64(log::LUMEN_VOLUME)?,
        );
        let (x, _, _) = cycle_axis(&time, period(c, name));
        for i in (0..time.len()).filter(|&i| time[i] >= start - 1e-12) {
            inflow.push((x[i], 1e6 * q[i]));
            volume.push((x[i], 1e9 * v[i]));
        }
        inflow.sort_by(|a, b| a.0.total_cmp(&b.0));
        volume.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    Ok(Some(History {
        simulation: name.to_string(),
        colour,
        x_label,
        sites,
        inflow,
        volume,
    }))
}

/// A panel per site, a curve per run (Fig. 8), and the sinus's panel alone with the runs'
/// cycle means (Fig. 9, drawn first); nothing without a site.
fn draw(
    histories: Vec<History>,
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    let drivers = driver_panels(&histories);
    let panels = site_panels(histories);
    if panels.is_empty() {
        return Ok(());
    }
    let caption = "Axial component of the wall shear stress (along the vessel, negative where the \
                   near-wall flow reverses) at the named sites over the last cycle.";
    let shown = [title("sinus_center"), title("ica_inner_A")];
    let mut fig9: Vec<LinePanel> = shown
        .iter()
        .filter_map(|t| panels.iter().find(|p| p.title == *t).cloned())
        .collect();
    if let Some(sinus) = fig9.first().filter(|p| p.title == shown[0]) {
        let means = cycle_means(&sinus.series);
        fig9.extend(drivers);
        save(
            &Lines {
                panels: fig9,
                columns: 2,
                panel_size: (640, 400),
            },
            dir,
            format!("fig9_{}_wss_sinus", c.case.name),
            format!(
                "Fig. 9 — {}: WSS at the centre of the sinus and at section A, with the inflow and the lumen volume",
                c.case.name
            ),
            format!(
                "{caption} Beside them, over the same cycle, the flow in through the inlet and the lumen's volume: \
                 a flexible wall fills and empties through the openings whose flow is not held.{means}"
            ),
            out,
        )?;
    }
    save(
        &Lines {
            panels,
            columns: 2,
            panel_size: (640, 400),
        },
        dir,
        format!("fig8_{}_wss_histories", c.case.name),
        match c.case.geometry_kind() {
            GeometryKind::Carotid(_) => {
                format!("Fig. 8 — {}: WSS histories at the sinus sites", c.case.name)
            }
            _ => format!("{}: WSS histories at the case's sites", c.case.name),
        },
        caption.into(),
        out,
    )
}

/// The inflow and the lumen volume of each run over its last cycle, a panel each.
fn driver_panels(histories: &[History]) -> Vec<LinePanel> {
    let panel = |title: &str, y_label: &str, pick: &dyn Fn(&History) -> &Vec<(f64, f64)>| {
        let series: Vec<Series> = histories
            .iter()
            .filter(|h| !pick(h).is_empty())
            .map(|h| Series {
                label: h.simulation.clone(),
                points: pick(h).clone(),
                colour: h.colour,
                markers: false,
            })
            .collect();
        (!series.is_empty()).then(|| LinePanel {
            title: title.into(),
            x_label: histories
                .last()
                .map_or("t [s]".into(), |h| h.x_label.clone()),
            y_label: y_label.into(),
            series,
        })
    };
    [
        panel("inflow (through the inlet)", "Q [mL/s]", &|h| &h.inflow),
        panel("lumen volume", "V [mm³]", &|h| &h.volume),
    ]
    .into_iter()
    .flatten()
    .collect()
}

/// The panel of each site some run sampled, in [`ordered_sites`]' order, a curve per run;
/// the x axis as the last run read.
fn site_panels(histories: Vec<History>) -> Vec<LinePanel> {
    let names: Vec<String> = histories
        .iter()
        .flat_map(|h| h.sites.iter().map(|s| s.0.clone()))
        .collect();
    let mut per_site: BTreeMap<String, Vec<Series>> = BTreeMap::new();
    let mut x_label = String::from("t [s]");
    for h in histories {
        x_label = h.x_label;
        for (s, points) in h.sites {
            per_site.entry(s).or_default().push(Series {
                label: h.simulation.clone(),
                points,
                colour: h.colour,
                markers: false,
            });
        }
    }
    let y_label = "axial WSS [Pa]";
    ordered_sites(&names)
        .iter()
        .filter_map(|s| {
            per_site.remove(s).map(|series| LinePanel {
                title: title(s),
                x_label: x_label.clone(),
                y_label: y_label.into(),
                series,
            })
        })
        .collect()
}

/// A simulation's time axis over its last cycle as t/T, or its times when it has no period.
fn cycle_axis(times: &[f64], period: Option<f64>) -> (Vec<f64>, f64, String) {
    let end = times.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    match period {
        Some(p) if end >= p => {
            let start = end - p;
            (
                times.iter().map(|t| (t - start) / p).collect(),
                start,
                "t / T (last cycle)".into(),
            )
        }
        _ => (times.to_vec(), 0.0, "t [s]".into()),
    }
}

/// " Mean over the cycle: rigid 0.410 Pa, flexible 0.360 Pa (-12%)." for the series of one
/// panel (the trapezoidal mean of each), empty without points.
fn cycle_means(series: &[Series]) -> String {
    let means: Vec<(&str, f64)> = series
        .iter()
        .filter(|s| s.points.len() > 1)
        .map(|s| {
            let (t0, t1) = (s.points[0].0, s.points[s.points.len() - 1].0);
            let area: f64 = s
                .points
                .windows(2)
                .map(|w| 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0))
                .sum();
            (s.label.as_str(), area / (t1 - t0))
        })
        .filter(|(_, m)| m.is_finite())
        .collect();
    if means.is_empty() {
        return String::new();
    }
    let listed: Vec<String> = means
        .iter()
        .map(|(l, m)| format!("{l} {m:.3} Pa"))
        .collect();
    let change = match means.as_slice() {
        [(_, a), (_, b)] if *a != 0.0 => format!(" ({:+.0}%)", 100.0 * (b - a) / a.abs()),
        _ => String::new(),
    };
    format!(" Mean over the cycle: {}{change}.", listed.join(", "))
}

/// The row indices of each distinct value of `key`, in first-seen order.
fn group<K: Ord + Clone>(keys: &[K]) -> BTreeMap<K, Vec<usize>> {
    let mut m: BTreeMap<K, Vec<usize>> = BTreeMap::new();
    for (i, k) in keys.iter().enumerate() {
        m.entry(k.clone()).or_default().push(i);
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cycle_means_are_trapezoidal_over_unequal_steps() {
        let series = |label: &str, points: Vec<(f64, f64)>| Series {
            label: label.into(),
            points,
            colour: 0,
            markers: false,
        };
        // The rule is exact for a ramp (0 → 2 averages 1) and a constant on uneven steps.
        let rigid = series("rigid", vec![(0.0, 0.0), (0.5, 1.0), (1.0, 2.0)]);
        let flexible = series("flexible", vec![(0.0, 0.5), (0.2, 0.5), (1.0, 0.5)]);
        assert_eq!(
            cycle_means(&[rigid, flexible]),
            " Mean over the cycle: rigid 1.000 Pa, flexible 0.500 Pa (-50%)."
        );
        assert_eq!(cycle_means(&[]), "");
    }

    #[test]
    fn the_last_cycle_is_read_as_a_phase() {
        let (x, start, _) = cycle_axis(&[0.0, 0.5, 1.0, 1.5, 2.0], Some(1.0));
        assert_eq!(start, 1.0);
        assert_eq!(x, vec![-1.0, -0.5, 0.0, 0.5, 1.0]);
    }
}
