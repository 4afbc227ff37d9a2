//! Mesh and time-step convergence: the quantities a study reads off each run (the sites'
//! cycle-mean and peak axial WSS, section A's peak velocity), the table `convergence
//! plan`/`table` leave for the page, and its section (docs/convergence.md; the order and GCI
//! are [`crate::gci`]'s).

use crate::findings::{section_a, site_histories};
use crate::format::{escape, table};
use crate::gci::{dir, mean_wss, peak_wss, read};
use crate::study::{site_title, Study, SECTION_A_PHASE};
use crate::table::ReportError;
use pipeline::case::Case;
use pipeline::convergence::Plan;
use pipeline::tables::convergence as col;
use std::fmt::Write;
use std::path::Path;

/// The quantities a convergence study follows in the run in `dir`, over its last cycle of
/// `period`: each site's cycle-mean and peak axial WSS, and section A's peak axial velocity
/// at t/T ≈ [`SECTION_A_PHASE`].
pub fn quantities(dir: &Path, period: f64) -> Result<Vec<(String, f64)>, ReportError> {
    let mut out = Vec::new();
    if let Some(h) = site_histories(dir, Some(period))? {
        for (site, c) in h.sites {
            out.push((mean_wss(&site), c.mean));
            out.push((peak_wss(&site), c.peak));
        }
    }
    if let Some((u, _)) = section_a(dir, period)? {
        out.push((
            format!("section A: peak axial velocity at t/T = {SECTION_A_PHASE} [m/s]"),
            u,
        ));
    }
    Ok(out)
}

/// One quantity of one study on its three levels, as `convergence.parquet` holds it.
#[derive(Debug, Clone, PartialEq)]
pub struct Levels {
    pub study: String,
    pub simulation: String,
    pub quantity: String,
    /// Coarse, medium, fine.
    pub values: [f64; 3],
    pub ratio: f64,
}

/// The study's table from the variants' runs under `root` (`root/runs/<variant>/<profile>/`):
/// for the mesh and the time study, each simulation's [`quantities`] on the three levels, and
/// for each flexible simulation the sinus centre's cycle-mean axial WSS less the first rigid
/// one's. `case` is the study's case (its simulations' walls and periods, waveforms read from
/// `case_file_dir`). A simulation with a run that has no tables yet is left out of that study,
/// and the second list says which run.
pub fn levels(
    plan: &Plan,
    case: &Case,
    case_file_dir: &Path,
    root: &Path,
    profile: &str,
) -> Result<(Vec<Levels>, Vec<String>), ReportError> {
    let mut out = Vec::new();
    let mut missing = Vec::new();
    let rigid = plan
        .simulations
        .iter()
        .find(|s| case.simulation[*s].wall.elastic().is_none());
    for (study, ratio) in [("mesh", plan.mesh_ratio), ("time", plan.time_ratio as f64)] {
        let variants = plan.levels(study);
        if variants.len() != 3 {
            return Err(ReportError::file(
                &root.join("plan.json"),
                format!(
                    "the {study} study has {} levels; expected 3",
                    variants.len()
                ),
            ));
        }
        let mut sinus: Vec<(String, [f64; 3])> = Vec::new();
        for sim in &plan.simulations {
            let period = case.simulation[sim]
                .period(case_file_dir)
                .ok()
                .flatten()
                .ok_or_else(|| {
                    ReportError::file(&root.join("plan.json"), format!("{sim} is not periodic"))
                })?;
            let mut per_level = Vec::new();
            for v in &variants {
                let dir = root.join("runs").join(&v.name).join(profile).join(sim);
                let q = quantities(&dir, period)?;
                if q.is_empty() {
                    missing.push(format!(
                        "{}: no wss_history or profiles table (the {study} study leaves {sim} out)",
                        dir.display()
                    ));
                    break;
                }
                per_level.push(q);
            }
            if per_level.len() < 3 {
                continue;
            }
            for (name, coarse) in &per_level[0] {
                let value = |k: usize| per_level[k].iter().find(|q| &q.0 == name).map(|q| q.1);
                if let (Some(medium), Some(fine)) = (value(1), value(2)) {
                    out.push(Levels {
                        study: study.into(),
                        simulation: sim.clone(),
                        quantity: name.clone(),
                        values: [*coarse, medium, fine],
                        ratio,
                    });
                    if *name == mean_wss(SINUS) {
                        sinus.push((sim.clone(), [*coarse, medium, fine]));
                    }
                }
            }
        }
        if let Some((_, r)) = rigid.and_then(|r| sinus.iter().find(|s| &s.0 == r)) {
            for (sim, f) in sinus.iter().filter(|s| Some(&s.0) != rigid) {
                out.push(Levels {
                    study: study.into(),
                    simulation: format!("{sim} − {}", rigid.unwrap()),
                    quantity: format!("{}, flexible − rigid", mean_wss(SINUS)),
                    values: std::array::from_fn(|k| f[k] - r[k]),
                    ratio,
                });
            }
        }
    }
    Ok((out, missing))
}

/// The site whose cycle-mean WSS the study follows rigid against flexible.
const SINUS: &str = "sinus_center";

/// Write `levels` as `path` (`convergence.parquet`, its columns `pipeline::tables::convergence`).
pub fn write(path: &Path, levels: &[Levels]) -> Result<(), ReportError> {
    use polars::prelude::*;
    let text = |f: fn(&Levels) -> &String| -> Vec<String> {
        levels.iter().map(|l| f(l).clone()).collect()
    };
    let value = |k: usize| -> Vec<f64> { levels.iter().map(|l| l.values[k]).collect() };
    let mut df = DataFrame::new(vec![
        Column::new(col::STUDY.into(), text(|l| &l.study)),
        Column::new(col::SIMULATION.into(), text(|l| &l.simulation)),
        Column::new(col::QUANTITY.into(), text(|l| &l.quantity)),
        Column::new(col::COARSE.into(), value(0)),
        Column::new(col::MEDIUM.into(), value(1)),
        Column::new(col::FINE.into(), value(2)),
        Column::new(
            col::RATIO.into(),
            levels.iter().map(|l| l.ratio).collect::<Vec<f64>>(),
        ),
    ])
    .map_err(|e| ReportError::file(path, e))?;
    pipeline::table::write_parquet(path, &mut df).map_err(|e| ReportError::file(path, e))
}

/// The convergence section of each case with a table, or nothing.
pub fn section(s: &mut String, study: &Study) -> Result<(), ReportError> {
    for c in &study.cases {
        let Some(rows) = read(study, c)? else {
            continue;
        };
        let _ = writeln!(
            s,
            "<h3 id=\"convergence\">{}: mesh and time-step convergence</h3>",
            escape(&c.case.name)
        );
        let _ = writeln!(
            s,
            "<p>Three levels each, coarse to fine (`just convergence`, {}): the observed order p, Richardson's extrapolation and the fine level's grid convergence index GCI = 1.25 |f₁ − f₂|/|f₁| / (rᵖ − 1). Where the levels oscillate or diverge the row says so and the GCI is not an error bar. Where p is above twice the scheme's formal order q (the mesh study: 2 for the WSS, 3 for the velocity; the time study: 2) the levels are not in the asymptotic range, and the extrapolation and the GCI use p = q.</p>",
            escape(&dir(study, &c.case.name).display().to_string())
        );
        let head = [
            "study",
            "simulation",
            "quantity",
            "coarse",
            "medium",
            "fine",
            "r",
            "p",
            "extrapolated",
            "GCI (fine)",
        ];
        let cells: Vec<Vec<String>> = rows
            .iter()
            .map(|r| {
                let g = &r.gci;
                vec![
                    r.study.clone(),
                    r.simulation.clone(),
                    quantity_title(&r.quantity),
                    format!("{:.4}", r.levels[0]),
                    format!("{:.4}", r.levels[1]),
                    format!("{:.4}", r.levels[2]),
                    format!("{:.3}", r.ratio),
                    if g.order.is_finite() {
                        let notes: Vec<&str> = [
                            (g.oscillatory, "oscillating"),
                            (g.above_formal, "above 2q: not asymptotic"),
                        ]
                        .iter()
                        .filter_map(|(on, note)| on.then_some(*note))
                        .collect();
                        if notes.is_empty() {
                            format!("{:.2}", g.order)
                        } else {
                            format!("{:.2} ({})", g.order, notes.join("; "))
                        }
                    } else {
                        "—".into()
                    },
                    if g.extrapolated.is_finite() {
                        format!("{:.4}", g.extrapolated)
                    } else {
                        "—".into()
                    },
                    if g.gci.is_finite() {
                        format!(
                            "{:.2}%{}",
                            100.0 * g.gci,
                            if g.above_formal { " (with p = q)" } else { "" }
                        )
                    } else {
                        "not converging".into()
                    },
                ]
            })
            .collect();
        s.push_str("<div id=\"convergence-table\">");
        table(s, &head, &cells, 3);
        s.push_str("</div>\n");
    }
    Ok(())
}

/// A quantity's name with its site's title.
fn quantity_title(q: &str) -> String {
    match q.split_once(": ") {
        Some((site, rest)) if !site.starts_with("section") => {
            format!("{}: {rest}", site_title(site))
        }
        _ => q.to_string(),
    }
}
