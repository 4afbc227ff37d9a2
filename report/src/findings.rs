//! The findings the page opens with: per carotid case, its transient runs side by side at the
//! named WSS sites (over each run's last cycle), at section A, in their periodicity and in
//! their logs' inflow and lumen volume. Only measured numbers; the sentences are generated
//! from them.

use crate::figures::select::{compared, period, steady, step_near};
use crate::format::{escape, extremes, num, table, volume_text};
use crate::gci::{mean_wss, peak_wss, Row};
use crate::study::{
    distinct, ordered_sites, site_title, Contents, Findings, RunRow, Study, StudyCase,
    CAROTID_SITES, SECTION_A_PHASE,
};
use crate::table::{ReportError, Table};
use analytic::windkessel::MMHG;
use pipeline::case::{BoundaryCondition, GeometryKind, Simulation};
use pipeline::periodicity::cycle_difference;
use pipeline::tables::{log, openings, periodicity, profiles, wss_history};
use std::fmt::Write;
use std::path::Path;

/// The axial WSS of one site over one cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SiteCycle {
    /// (1/T) ∫ τ dt, trapezoidal \[Pa\].
    pub mean: f64,
    pub peak: f64,
    pub min: f64,
    /// The share of the cycle with τ < 0, τ linear between samples.
    pub negative: f64,
}

/// [`SiteCycle`] of samples (t, τ) sorted by t spanning one cycle; a single sample (a steady
/// state) is its own cycle; None without samples.
pub fn site_cycle(points: &[(f64, f64)]) -> Option<SiteCycle> {
    let (first, last) = (points.first()?, points.last()?);
    if let [(_, v)] = points {
        return Some(SiteCycle {
            mean: *v,
            peak: *v,
            min: *v,
            negative: f64::from(u8::from(*v < 0.0)),
        });
    }
    let span = last.0 - first.0;
    if points.len() < 2 || span <= 0.0 {
        return None;
    }
    let (mut area, mut negative) = (0.0, 0.0);
    for w in points.windows(2) {
        let ((t0, a), (t1, b)) = (w[0], w[1]);
        let dt = t1 - t0;
        area += 0.5 * (a + b) * dt;
        // The part of [t0, t1] where the linear interpolant is negative.
        negative += if a < 0.0 && b < 0.0 {
            dt
        } else if a < 0.0 || b < 0.0 {
            dt * a.min(b).abs() / (a - b).abs()
        } else {
            0.0
        };
    }
    let (min, peak) = extremes(&points.iter().map(|p| p.1).collect::<Vec<_>>())?;
    Some(SiteCycle {
        mean: area / span,
        peak,
        min,
        negative: negative / span,
    })
}

/// A periodic run's last check: the cycle it ended on, and each quantity's change from the
/// cycle before, relative to its peak (the lumen volume's to its swing).
struct Checked {
    cycle: i64,
    quantities: Vec<(String, f64)>,
}

impl Checked {
    fn of(&self, quantity: &str) -> Option<f64> {
        self.quantities
            .iter()
            .find(|q| q.0 == quantity)
            .map(|q| q.1)
    }
}

/// What one run contributes: its sites over the last cycle, periodicity, section A, log.
struct RunFindings {
    name: String,
    /// Whether its wall moves, and its conditions' set-up.
    flexible: bool,
    set_up: SetUp,
    cycles: Option<f64>,
    sites: Vec<(String, SiteCycle)>,
    /// (relative difference, site) of the worst site.
    periodicity: Option<(f64, String)>,
    /// The solve stage's last periodicity check (`time.periodic`).
    checked: Option<Checked>,
    /// (peak axial velocity [m/s], the phase t/T it was sampled at).
    section_a: Option<(f64, f64)>,
    inflow: Option<(f64, f64)>,
    lumen_volume: Option<(f64, f64)>,
    /// Over the last cycle (a steady run: its state): the inlet's mean pressure range [Pa],
    /// each outlet's share of the mean outflow, and each section's peak axial velocity [m/s].
    inlet_pressure: Option<(f64, f64)>,
    outflow_shares: Vec<(String, f64)>,
    section_peaks: Vec<(String, f64)>,
}

/// How a transient run's openings are driven, which sets how a flexible wall fills.
#[derive(Debug, Clone, PartialEq)]
enum SetUp {
    /// The paper's (Sec. 4.2): a pressure at the inlet, every outlet's flow held.
    Paper,
    /// The inlet's flow imposed, every outlet a Windkessel.
    InflowWindkessel,
    /// Anything else, described.
    Other(String),
}

impl SetUp {
    fn of(sim: &Simulation) -> SetUp {
        let kind = |bc: &BoundaryCondition| {
            if bc.windkessel.is_some() {
                "Windkessel"
            } else if bc.pressure.is_some() {
                "pressure"
            } else if bc.velocity.is_some() {
                "flow"
            } else {
                "traction-free"
            }
        };
        let inlet = sim.boundary.get("inlet").map_or("traction-free", kind);
        let outlets: Vec<&str> = sim
            .boundary
            .iter()
            .filter(|(o, _)| o.as_str() != "inlet")
            .map(|(_, bc)| kind(bc))
            .collect();
        let all = |k: &str| !outlets.is_empty() && outlets.iter().all(|o| *o == k);
        match inlet {
            "pressure" if all("flow") => SetUp::Paper,
            "flow" if all("Windkessel") => SetUp::InflowWindkessel,
            _ => SetUp::Other(format!("inlet: {inlet}; outlets: {}", outlets.join(", "))),
        }
    }

    fn text(&self) -> String {
        match self {
            SetUp::Paper => {
                "the paper's (Sec. 4.2): pressure at the inlet, the outlets' flows held".into()
            }
            SetUp::InflowWindkessel => "the inflow imposed at the inlet, RCR outlets".into(),
            SetUp::Other(s) => s.clone(),
        }
    }
}

/// The findings of every carotid case with transient runs, into `out.findings`.
pub fn all(study: &Study, out: &mut Contents) -> Result<(), ReportError> {
    for c in &study.cases {
        let mut names = compared(c);
        match c.case.geometry_kind() {
            GeometryKind::Carotid(_) => {}
            // A surface has no figure of the paper's to validate its steady runs against: they
            // are findings too.
            GeometryKind::Surface(_) => names.extend(steady(c).into_iter().map(String::as_str)),
            GeometryKind::Tube(_) => continue,
        }
        if names.is_empty() {
            continue;
        }
        let mut runs = Vec::new();
        for name in names {
            if let Some(r) = run(study, c, name, &out.runs)? {
                runs.push(r);
            }
        }
        if !runs.is_empty() {
            let mesh = out
                .runs
                .iter()
                .find(|r| r.case == c.case.name)
                .map_or("—".to_string(), |r| r.mesh.clone());
            let mesh = format!("{} profile ({mesh})", study.profile);
            let levels = crate::gci::read(study, c)?.unwrap_or_default();
            let mut f = tabulate(&c.case.name, mesh, &runs, &levels);
            if runs.iter().any(|r| r.cycles.is_none()) {
                f.heading = "its runs, the steady ones at their state".into();
            }
            out.findings.push(f);
        }
    }
    Ok(())
}

/// A run's findings from its tables; None when it has neither WSS histories nor a log.
fn run(
    study: &Study,
    c: &StudyCase,
    name: &str,
    logs: &[RunRow],
) -> Result<Option<RunFindings>, ReportError> {
    let dir = study.simulation_dir(&c.case, name);
    let t_period = period(c, name);
    let sim = &c.case.simulation[name];
    let mut r = RunFindings {
        name: name.into(),
        flexible: sim.wall.elastic().is_some(),
        set_up: SetUp::of(sim),
        cycles: None,
        sites: Vec::new(),
        periodicity: None,
        checked: None,
        section_a: None,
        inflow: None,
        lumen_volume: None,
        inlet_pressure: None,
        outflow_shares: Vec::new(),
        section_peaks: Vec::new(),
    };
    if let Some(h) = site_histories(&dir, t_period)? {
        r.sites = h.sites;
        r.periodicity = h.periodicity;
        r.cycles = h.cycles;
    }
    let ccols = [
        periodicity::CYCLE,
        periodicity::QUANTITY,
        periodicity::RELATIVE,
    ];
    if let Some(t) = Table::read(&dir.join(periodicity::PATH), &ccols)? {
        let (cycle, quantity, relative) = (
            t.i64(periodicity::CYCLE)?,
            t.str(periodicity::QUANTITY)?,
            t.f64(periodicity::RELATIVE)?,
        );
        if let Some(&last) = cycle.iter().max() {
            r.checked = Some(Checked {
                cycle: last,
                quantities: (0..cycle.len())
                    .filter(|&i| cycle[i] == last)
                    .map(|i| (quantity[i].clone(), relative[i]))
                    .collect(),
            });
        }
    }
    if let Some(p) = t_period {
        r.section_a = section_a(&dir, p)?;
    }
    r.section_peaks = section_peaks(&dir, t_period)?;
    let ocols = [
        openings::OPENING,
        openings::TIME,
        openings::FLOW,
        openings::MEAN_PRESSURE,
    ];
    if let Some(t) = Table::read(&dir.join(openings::PATH), &ocols)? {
        let (opening, time, flow, pressure) = (
            t.str(openings::OPENING)?,
            t.f64(openings::TIME)?,
            t.f64(openings::FLOW)?,
            t.f64(openings::MEAN_PRESSURE)?,
        );
        let end = time.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        // The last cycle's samples, its first instant left out (it is the last one again).
        let start = t_period.map_or(f64::NEG_INFINITY, |p| end - p + 1e-9 * p);
        let last = |name: &str, v: &[f64]| -> Vec<f64> {
            (0..opening.len())
                .filter(|&i| opening[i] == name && time[i] > start)
                .map(|i| v[i])
                .collect()
        };
        r.inlet_pressure = extremes(&last("inlet", &pressure));
        let mean = |v: Vec<f64>| v.iter().sum::<f64>() / v.len().max(1) as f64;
        let outlets: Vec<(String, f64)> = distinct(&opening)
            .into_iter()
            .filter(|o| o != "inlet")
            .map(|o| {
                let q = mean(last(&o, &flow));
                (o, q)
            })
            .collect();
        let total: f64 = outlets.iter().map(|o| o.1).sum();
        if total != 0.0 {
            r.outflow_shares = outlets.into_iter().map(|(o, q)| (o, q / total)).collect();
        }
    }
    let log_path = dir.join(log::PATH);
    if let Some(t) = Table::read(&log_path, &[log::INFLOW])? {
        r.inflow = extremes(&t.f64(log::INFLOW)?);
    }
    r.lumen_volume = logs
        .iter()
        .find(|l| l.case == c.case.name && l.name == name)
        .and_then(|l| l.lumen_volume);
    let has_any = !r.sites.is_empty() || r.inflow.is_some() || r.section_a.is_some();
    Ok(has_any.then_some(r))
}

/// A run's WSS sites over its last cycle, from `wss_history`: each site's cycle, the worst
/// site's cycle-to-cycle difference, and how many periods the histories cover.
pub struct SiteHistories {
    pub sites: Vec<(String, SiteCycle)>,
    pub periodicity: Option<(f64, String)>,
    pub cycles: Option<f64>,
}

/// [`SiteHistories`] of the run in `dir` (None without its `wss_history` table); `period`
/// None reads the whole history as its cycle.
pub fn site_histories(
    dir: &Path,
    period: Option<f64>,
) -> Result<Option<SiteHistories>, ReportError> {
    let cols = [wss_history::SITE, wss_history::TIME, wss_history::WSS_AXIAL];
    let Some(t) = Table::read(&dir.join(wss_history::PATH), &cols)? else {
        return Ok(None);
    };
    let (site, time, wss) = (
        t.str(wss_history::SITE)?,
        t.f64(wss_history::TIME)?,
        t.f64(wss_history::WSS_AXIAL)?,
    );
    let mut h = SiteHistories {
        sites: Vec::new(),
        periodicity: None,
        cycles: None,
    };
    let end = time.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let first = time.iter().copied().fold(f64::INFINITY, f64::min);
    for s in ordered_sites(&site) {
        let mut points: Vec<(f64, f64)> = (0..site.len())
            .filter(|&i| site[i] == s)
            .map(|i| (time[i], wss[i]))
            .collect();
        if points.is_empty() {
            continue;
        }
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        let start = period.map_or(f64::NEG_INFINITY, |p| end - p);
        let last: Vec<(f64, f64)> = points
            .iter()
            .copied()
            .filter(|p| p.0 >= start - 1e-12)
            .collect();
        if let Some(d) = period.and_then(|p| cycle_difference(&points, p)) {
            if h.periodicity.as_ref().is_none_or(|(w, _)| d > *w) {
                h.periodicity = Some((d, s.clone()));
            }
        }
        if let Some(sc) = site_cycle(&last) {
            h.sites.push((s, sc));
        }
    }
    // The first sample is a step after the run's start: count that step in.
    let second = time
        .iter()
        .copied()
        .filter(|&t| t > first)
        .fold(f64::INFINITY, f64::min);
    let dt = if second.is_finite() {
        second - first
    } else {
        0.0
    };
    h.cycles = period.map(|p| (end - first + dt) / p);
    Ok(Some(h))
}

/// Section A's peak axial velocity in the last cycle of the run in `dir`, at the step nearest
/// the phase [`SECTION_A_PHASE`], with the phase it was sampled at; None without the
/// `profiles` table or a whole cycle.
pub fn section_a(dir: &Path, period: f64) -> Result<Option<(f64, f64)>, ReportError> {
    let pcols = [
        profiles::SECTION,
        profiles::STEP,
        profiles::TIME,
        profiles::AXIAL_VELOCITY,
        profiles::INSIDE,
    ];
    let Some(t) = Table::read(&dir.join(profiles::PATH), &pcols)? else {
        return Ok(None);
    };
    let (section, step, time, u, inside) = (
        t.str(profiles::SECTION)?,
        t.i64(profiles::STEP)?,
        t.f64(profiles::TIME)?,
        t.f64(profiles::AXIAL_VELOCITY)?,
        t.flag(profiles::INSIDE)?,
    );
    let end = time.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if end < period {
        return Ok(None);
    }
    let start = end - period;
    let Some((s, ts)) = step_near(&step, &time, Some(start + SECTION_A_PHASE * period)) else {
        return Ok(None);
    };
    let peak = (0..step.len())
        .filter(|&i| step[i] == s && section[i] == "A" && inside[i])
        .map(|i| u[i])
        .filter(|v| v.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    Ok(peak.is_finite().then_some((peak, (ts - start) / period)))
}

/// Each section's peak axial velocity inside the lumen over the last cycle of the run in `dir`
/// (the whole run without a period), in the table's order; empty without `profiles`.
fn section_peaks(dir: &Path, period: Option<f64>) -> Result<Vec<(String, f64)>, ReportError> {
    let pcols = [
        profiles::SECTION,
        profiles::TIME,
        profiles::AXIAL_VELOCITY,
        profiles::INSIDE,
    ];
    let Some(t) = Table::read(&dir.join(profiles::PATH), &pcols)? else {
        return Ok(Vec::new());
    };
    let (section, time, u, inside) = (
        t.str(profiles::SECTION)?,
        t.f64(profiles::TIME)?,
        t.f64(profiles::AXIAL_VELOCITY)?,
        t.flag(profiles::INSIDE)?,
    );
    let end = time.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let start = period.map_or(f64::NEG_INFINITY, |p| end - p - 1e-9 * p);
    Ok(distinct(&section)
        .into_iter()
        .map(|s| {
            let peak = (0..section.len())
                .filter(|&i| section[i] == s && inside[i] && time[i] >= start)
                .map(|i| u[i])
                .filter(|v| v.is_finite())
                .fold(f64::NEG_INFINITY, f64::max);
            (s, peak)
        })
        .filter(|(_, peak)| peak.is_finite())
        .collect())
}

/// The table (a row per quantity, a column per run) and the sentences of one case.
fn tabulate(case: &str, mesh: String, runs: &[RunFindings], levels: &[Row]) -> Findings {
    let mut rows: Vec<(String, Vec<String>)> = Vec::new();
    // A row no run has a number for is left out.
    let mut row = |label: String, cell: &dyn Fn(&RunFindings) -> Option<String>| {
        let cells: Vec<Option<String>> = runs.iter().map(cell).collect();
        if cells.iter().any(Option::is_some) {
            let cells = cells.into_iter().map(|c| c.unwrap_or_else(|| "—".into()));
            rows.push((label, cells.collect()));
        }
    };
    row("cycles covered".into(), &|r| {
        r.cycles.map(|c| format!("{c:.2}"))
    });
    let site = |r: &RunFindings, s: &str| r.sites.iter().find(|x| x.0 == s).map(|x| x.1);
    for s in sites_of(runs) {
        let s = s.as_str();
        let t = site_title(s);
        row(format!("{t}: cycle-mean axial WSS [Pa]"), &|r| {
            site(r, s).map(|x| format!("{:.3}", x.mean))
        });
        row(format!("{t}: peak axial WSS [Pa]"), &|r| {
            site(r, s).map(|x| format!("{:.3}", x.peak))
        });
        row(format!("{t}: minimum axial WSS [Pa]"), &|r| {
            site(r, s).map(|x| format!("{:.3}", x.min))
        });
        row(
            format!("{t}: share of the cycle with negative axial WSS"),
            &|r| site(r, s).map(|x| format!("{:.1}%", 100.0 * x.negative)),
        );
    }
    row(
        "periodicity: max over sites of |last − previous cycle| / site's peak".into(),
        &|r| {
            r.periodicity
                .as_ref()
                .map(|(d, s)| format!("{:.1}% ({})", 100.0 * d, site_title(s)))
        },
    );
    row(
        "cycles run (time.periodic: the solve stage's check)".into(),
        &|r| r.checked.as_ref().map(|c| format!("{}", c.cycle)),
    );
    for (q, what) in [
        (periodicity::INFLOW, "inflow, of its peak"),
        (periodicity::LUMEN_VOLUME, "lumen volume, of its swing"),
    ] {
        row(format!("periodicity of the {what}"), &|r| {
            r.checked
                .as_ref()
                .and_then(|c| c.of(q))
                .map(|d| format!("{:.2}%", 100.0 * d))
        });
    }
    row(
        format!("section A: peak axial velocity at t/T ≈ {SECTION_A_PHASE} [m/s]"),
        &|r| {
            r.section_a.map(|(u, phase)| {
                if (phase - SECTION_A_PHASE).abs() > 0.01 {
                    format!("{u:.3} (t/T = {phase:.3})")
                } else {
                    format!("{u:.3}")
                }
            })
        },
    );
    row("inflow [m³/s], over the run".into(), &|r| {
        r.inflow.map(|(lo, hi)| format!("{}–{}", num(lo), num(hi)))
    });
    row(
        "inlet mean pressure over the last cycle [Pa] (pulse [mmHg])".into(),
        &|r| {
            r.inlet_pressure
                // `+ 0.0` turns a rounded −0 into 0.
                .map(|(lo, hi)| {
                    let (a, b) = (lo.round() + 0.0, hi.round() + 0.0);
                    format!("{a:.0}–{b:.0} ({:.1})", (hi - lo) / MMHG)
                })
        },
    );
    let named = |pick: &dyn Fn(&RunFindings) -> &Vec<(String, f64)>| {
        distinct(
            &runs
                .iter()
                .flat_map(|r| pick(r).iter().map(|x| x.0.clone()))
                .collect::<Vec<_>>(),
        )
    };
    let value = |v: &[(String, f64)], name: &str| v.iter().find(|x| x.0 == name).map(|x| x.1);
    for o in named(&|r| &r.outflow_shares) {
        row(
            format!("{o}'s share of the mean outflow, last cycle"),
            &|r| value(&r.outflow_shares, &o).map(|f| format!("{f:.3}")),
        );
    }
    for sec in named(&|r| &r.section_peaks) {
        row(
            format!("section {sec}: peak axial velocity over the last cycle [m/s]"),
            &|r| value(&r.section_peaks, &sec).map(|u| format!("{u:.3}")),
        );
    }
    row("lumen volume, over the run".into(), &|r| {
        r.lumen_volume.map(volume_text)
    });
    let (rigid_flexible, set_ups) = rigid_against_flexible(runs, levels);
    let mut mesh_study: Vec<String> = levels
        .iter()
        .filter(|l| l.study == "mesh" && runs.iter().any(|r| r.name == l.simulation))
        .map(|l| l.simulation.clone())
        .collect();
    mesh_study.dedup();
    Findings {
        case: case.into(),
        heading: "the transient runs".into(),
        mesh,
        mesh_study,
        runs: runs.iter().map(|r| r.name.clone()).collect(),
        rows,
        sentences: sentences(runs),
        rigid_flexible,
        set_ups,
    }
}

/// Each flexible run against the first rigid one at the sinus centre (cycle-mean and peak
/// axial WSS over the last cycle, the difference relative to the rigid value), with the
/// uncertainty measured (the cycles' periodicity, and each run's distance from the mesh
/// study's extrapolation where `levels` has it); and the sentences that say which run follows
/// the paper and why the set-ups differ.
fn rigid_against_flexible(runs: &[RunFindings], levels: &[Row]) -> (Vec<Vec<String>>, Vec<String>) {
    let sinus = |r: &RunFindings| r.sites.iter().find(|x| x.0 == "sinus_center").map(|x| x.1);
    let Some((rigid, r0)) = runs
        .iter()
        .find(|r| !r.flexible)
        .and_then(|r| Some((r, sinus(r)?)))
    else {
        return (Vec::new(), Vec::new());
    };
    let percent = |a: f64, b: f64| {
        if a == 0.0 {
            "—".to_string()
        } else {
            format!("{:+.0}%", 100.0 * (b - a) / a.abs())
        }
    };
    let periodicity = |r: &RunFindings| {
        r.periodicity
            .as_ref()
            .map_or("not measured".to_string(), |(d, _)| {
                format!("{:.1}%", 100.0 * d)
            })
    };
    let mut rows = Vec::new();
    for r in runs.iter().filter(|r| r.flexible) {
        let Some(f) = sinus(r) else { continue };
        rows.push(vec![
            r.name.clone(),
            r.set_up.text(),
            format!("{:.3} → {:.3}", r0.mean, f.mean),
            percent(r0.mean, f.mean),
            format!("{:.3} → {:.3}", r0.peak, f.peak),
            percent(r0.peak, f.peak),
            format!(
                "periodicity {} ({}), {} ({}) of a site's peak; mesh: {}; {}",
                periodicity(rigid),
                rigid.name,
                periodicity(r),
                r.name,
                mesh_error(rigid, levels),
                mesh_error(r, levels)
            ),
        ]);
    }
    let mut set_ups = Vec::new();
    let paper = runs.iter().find(|r| r.flexible && r.set_up == SetUp::Paper);
    let inflow = runs
        .iter()
        .find(|r| r.flexible && r.set_up == SetUp::InflowWindkessel);
    if let Some(p) = paper {
        set_ups.push(format!(
            "{} follows the paper's set-up (Sec. 4.2: pressure at the inlet, the outlets' flows held).",
            p.name
        ));
    }
    if let (Some(p), Some(q)) = (paper, inflow) {
        let range = |r: &RunFindings| {
            r.inflow.map_or("—".to_string(), |(lo, hi)| {
                format!("{}–{} m³/s", num(lo), num(hi))
            })
        };
        set_ups.push(format!(
            "The two differ in how the distending wall is filled: with the outlets' flows held, in {} it fills through the inlet, whose inflow runs {} against {}'s {}; {} imposes the inflow, and its outlets' pressures take up the filling.",
            p.name,
            range(p),
            rigid.name,
            range(rigid),
            q.name
        ));
    }
    (rows, set_ups)
}

/// How far run `r`'s sinus-centre WSS on this mesh is from the mesh study's extrapolation,
/// with the study's GCI on its finest level, or that no study measured it.
fn mesh_error(r: &RunFindings, levels: &[Row]) -> String {
    let find = |q: String| {
        levels
            .iter()
            .find(|l| l.study == "mesh" && l.simulation == r.name && l.quantity == q)
    };
    let (Some(mean), Some(peak)) = (
        find(mean_wss("sinus_center")),
        find(peak_wss("sinus_center")),
    ) else {
        return format!("{} not in a mesh study", r.name);
    };
    let off = |l: &Row| {
        let e = l.gci.extrapolated;
        if e.is_finite() && e != 0.0 {
            format!("{:.0}%", 100.0 * (l.levels[0] - e).abs() / e.abs())
        } else {
            "—".into()
        }
    };
    let gci = |l: &Row| {
        if l.gci.gci.is_finite() {
            format!("{:.1}%", 100.0 * l.gci.gci)
        } else {
            "not converging".into()
        }
    };
    format!(
        "{} {} (mean) and {} (peak) off the mesh study's extrapolation, whose finest level has a GCI of {} and {}",
        r.name,
        off(mean),
        off(peak),
        gci(mean),
        gci(peak)
    )
}

/// Sentences read off the numbers: where each run's axial WSS reverses and for how long, the
/// cycle means at the sinus against the first run's, and how periodic each run is.
fn sentences(runs: &[RunFindings]) -> Vec<String> {
    let mut out = Vec::new();
    for s in sites_of(runs) {
        let negative: Vec<String> = runs
            .iter()
            .filter_map(|r| {
                let x = r.sites.iter().find(|x| x.0 == s)?.1;
                (x.negative >= 0.005).then(|| format!("{:.0}% in {}", 100.0 * x.negative, r.name))
            })
            .collect();
        if !negative.is_empty() {
            out.push(format!(
                "{}: the axial WSS is negative for {} of the last cycle.",
                site_title(&s),
                negative.join(", ")
            ));
        }
    }
    let sinus: Vec<(&str, f64)> = runs
        .iter()
        .filter_map(|r| {
            let x = r.sites.iter().find(|x| x.0 == "sinus_center")?.1;
            Some((r.name.as_str(), x.mean))
        })
        .collect();
    if let [(first, m0), rest @ ..] = sinus.as_slice() {
        let mut text = format!(
            "{}: cycle-mean axial WSS {m0:.3} Pa in {first}",
            site_title("sinus_center")
        );
        for (name, m) in rest {
            let _ = write!(text, ", {m:.3} Pa in {name}");
            if *m0 != 0.0 {
                let _ = write!(text, " ({:+.0}%)", 100.0 * (m - m0) / m0.abs());
            }
        }
        text.push('.');
        out.push(text);
    }
    for r in runs {
        if let Some(c) = &r.checked {
            let worst = c
                .quantities
                .iter()
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .map_or(String::new(), |(q, d)| {
                    format!(", at most {:.2}% ({})", 100.0 * d, quantity_title(q))
                });
            out.push(format!(
                "{}: {} cycles run; the last against the one before{worst}.",
                r.name, c.cycle
            ));
        }
        match (&r.periodicity, r.cycles) {
            (Some((d, s)), _) => out.push(format!(
                "{}: its last two cycles differ by up to {:.1}% of the site's peak ({}).",
                r.name,
                100.0 * d,
                site_title(s)
            )),
            (None, Some(c)) if c < 1.9 => out.push(format!(
                "{}: {c:.2} cycles, so its periodicity is not measured.",
                r.name
            )),
            _ => {}
        }
    }
    out
}

/// The sites any of `runs` sampled, the carotid's in their order first.
fn sites_of(runs: &[RunFindings]) -> Vec<String> {
    let names: Vec<String> = runs
        .iter()
        .flat_map(|r| r.sites.iter().map(|x| x.0.clone()))
        .collect();
    ordered_sites(&names)
}

/// A watched quantity's name in a sentence: a site's title, or the log's quantity.
fn quantity_title(q: &str) -> String {
    match CAROTID_SITES.iter().find(|&&s| s == q) {
        Some(s) => site_title(s).to_string(),
        None => q.replace('_', " "),
    }
}

/// The findings section: a table and its sentences per case.
pub fn section(s: &mut String, findings: &[Findings]) {
    s.push_str("<h2 id=\"findings\">Findings</h2>\n");
    if findings.is_empty() {
        s.push_str("<p>No transient carotid run nor any run of a surface case has tables to compare.</p>\n");
    }
    for f in findings {
        let _ = writeln!(s, "<h3>{}: {}</h3>", escape(&f.case), escape(&f.heading));
        let measured = if f.mesh_study.is_empty() {
            "none carries a mesh-convergence error (GCI), which has not been measured".to_string()
        } else {
            format!(
                "the mesh study below (its coarse level this mesh) gives the GCI of {}'s numbers; the others carry none",
                f.mesh_study.join(", ")
            )
        };
        let _ = writeln!(
            s,
            "<p>Every number below is from one mesh, the {}: {measured}. Each run's periodicity is in its column.</p>",
            escape(&f.mesh)
        );
        if !f.sentences.is_empty() {
            s.push_str("<ul>\n");
            for line in &f.sentences {
                let _ = writeln!(s, "<li>{}</li>", escape(line));
            }
            s.push_str("</ul>\n");
        }
        let mut head = vec!["quantity (axial WSS over each run's last cycle)"];
        head.extend(f.runs.iter().map(String::as_str));
        let rows: Vec<Vec<String>> = f
            .rows
            .iter()
            .map(|(k, cells)| std::iter::once(k.clone()).chain(cells.clone()).collect())
            .collect();
        s.push_str("<div id=\"findings-table\">");
        table(s, &head, &rows, 1);
        s.push_str("</div>\n");
        if !f.rigid_flexible.is_empty() {
            let _ = writeln!(s, "<h4>Rigid against flexible at the sinus centre</h4>");
            if !f.set_ups.is_empty() {
                s.push_str("<ul>\n");
                for line in &f.set_ups {
                    let _ = writeln!(s, "<li>{}</li>", escape(line));
                }
                s.push_str("</ul>\n");
            }
            let head = [
                "flexible run",
                "set-up",
                "cycle-mean axial WSS [Pa], rigid → flexible",
                "difference",
                "peak axial WSS [Pa], rigid → flexible",
                "difference",
                "uncertainty",
            ];
            s.push_str("<div id=\"rigid-flexible\">");
            table(s, &head, &f.rigid_flexible, 2);
            s.push_str("</div>\n");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sine_is_negative_for_half_its_cycle_with_zero_mean() {
        let n = 200;
        let p: Vec<(f64, f64)> = (0..=n)
            .map(|k| {
                let t = k as f64 / n as f64;
                (t, (2.0 * std::f64::consts::PI * t).sin())
            })
            .collect();
        let c = site_cycle(&p).unwrap();
        assert!(c.mean.abs() < 1e-12, "{}", c.mean);
        assert!((c.negative - 0.5).abs() < 1e-9, "{}", c.negative);
        assert!((c.peak - 1.0).abs() < 1e-3 && (c.min + 1.0).abs() < 1e-3);
        // A crossing inside a step counts the part below zero: −1 → 3 is negative a quarter.
        let ramp = site_cycle(&[(0.0, -1.0), (1.0, 3.0)]).unwrap();
        assert!((ramp.negative - 0.25).abs() < 1e-12);
    }

    #[test]
    fn a_steady_state_is_its_own_cycle() {
        let c = site_cycle(&[(0.3, -0.5)]).unwrap();
        assert_eq!((c.mean, c.peak, c.min, c.negative), (-0.5, -0.5, -0.5, 1.0));
        assert!(site_cycle(&[]).is_none());
    }
}
