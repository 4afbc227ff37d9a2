//! Fig. 7: the waveforms imposed on the openings over one period, from the case file as the
//! solver reads it (both geometries).

use crate::figures::save;
use crate::plot::{LinePanel, Lines, Series};
use crate::study::{Contents, StudyCase};
use crate::table::ReportError;
use pipeline::signal::TimeSignal;
use std::collections::BTreeMap;
use std::path::Path;

/// A case's distinct conditions that vary in time, by opening and signal: pressures and flow
/// rates, each with its opening's name; the longest period `t_end` [s].
struct Waveforms {
    pressure: BTreeMap<String, (String, TimeSignal)>,
    flow: BTreeMap<String, (String, TimeSignal)>,
    t_end: f64,
}

/// The imposed waveforms over one period (Fig. 7), from the case files as the solver reads
/// them: pressures in one panel, flow rates in the other.
pub fn figure(c: &StudyCase, dir: &Path, out: &mut Contents) -> Result<(), ReportError> {
    match load(c)? {
        Some(w) => draw(&w, c, dir, out),
        None => Ok(()),
    }
}

/// The conditions of the transient simulations with a waveform among them; None without one.
fn load(c: &StudyCase) -> Result<Option<Waveforms>, ReportError> {
    let case_dir = c.file.parent().unwrap_or(Path::new(""));
    // One curve per distinct condition: the rigid and flexible runs share theirs.
    let mut pressure: BTreeMap<String, (String, TimeSignal)> = BTreeMap::new();
    let mut flow: BTreeMap<String, (String, TimeSignal)> = BTreeMap::new();
    let mut t_end: f64 = 0.0;
    for (name, sim) in &c.case.simulation {
        if sim.time.is_none() {
            continue;
        }
        let mut any_waveform = false;
        let mut here = Vec::new();
        for (opening, bc) in &sim.boundary {
            let (signal, is_pressure) = match (&bc.velocity, &bc.pressure) {
                (Some(v), _) => (&v.flow, false),
                (None, Some(p)) => (p, true),
                _ => continue,
            };
            let field = format!("simulation.{name}.boundary.{opening}");
            let ts = TimeSignal::new(signal, case_dir, &field)
                .map_err(|e| ReportError::file(&c.file, e))?;
            if let TimeSignal::Waveform { waveform, .. } = &ts {
                any_waveform = true;
                t_end = t_end.max(waveform.period());
            }
            here.push((opening.clone(), is_pressure, format!("{signal:?}"), ts));
        }
        if !any_waveform {
            continue;
        }
        for (opening, is_pressure, key, ts) in here {
            let map = if is_pressure {
                &mut pressure
            } else {
                &mut flow
            };
            map.entry(format!("{opening} {key}"))
                .or_insert((opening, ts));
        }
    }
    if t_end == 0.0 {
        return Ok(None);
    }
    Ok(Some(Waveforms {
        pressure,
        flow,
        t_end,
    }))
}

/// Pressures in one panel, flow rates [mL/s] in the other, each sampled at 401 instants.
fn draw(w: &Waveforms, c: &StudyCase, dir: &Path, out: &mut Contents) -> Result<(), ReportError> {
    let t_end = w.t_end;
    let n = 400;
    let curve = |ts: &TimeSignal, scale: f64| -> Vec<(f64, f64)> {
        (0..=n)
            .map(|k| {
                let t = t_end * k as f64 / n as f64;
                (t, scale * ts.value(t))
            })
            .collect()
    };
    let mut panels = Vec::new();
    for (title, y_label, map, scale) in [
        ("Pressure", "pressure [Pa]", &w.pressure, 1.0),
        ("Flow rate", "flow rate [mL/s]", &w.flow, 1e6),
    ] {
        if map.is_empty() {
            continue;
        }
        panels.push(LinePanel {
            title: title.into(),
            x_label: "t [s]".into(),
            y_label: y_label.into(),
            series: map
                .values()
                .enumerate()
                .map(|(k, (opening, ts))| Series {
                    label: opening.clone(),
                    points: curve(ts, scale),
                    colour: k,
                    markers: false,
                })
                .collect(),
        });
    }
    save(
        &Lines {
            panels,
            columns: 2,
            panel_size: (640, 460),
        },
        dir,
        format!("fig7_{}_waveforms", c.case.name),
        format!("Fig. 7 — {}: imposed waveforms", c.case.name),
        "The pressure and flow rates imposed on the openings over one period, s·w(t) + o as the \
         case file gives them (flow rates positive downstream)."
            .into(),
        out,
    )
}
