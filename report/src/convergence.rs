//! Mesh and time-step convergence: the quantities a study reads off each run (the sites'
//! cycle-mean and peak axial WSS, section A's peak velocity), the observed order and grid
//! convergence index of three levels (Roache; Celik et al. 2008), and the table
//! `convergence plan`/`table` leave for the page (docs/convergence.md).

use crate::findings::{section_a, site_histories};
use crate::format::{escape, table};
use crate::study::{site_title, Study, StudyCase, SECTION_A_PHASE};
use crate::table::{ReportError, Table};
use pipeline::case::Case;
use pipeline::convergence::Plan;
use pipeline::tables::convergence as col;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Roache's safety factor for three levels.
pub const SAFETY: f64 = 1.25;

/// The convergence of one quantity over three levels refined by a constant ratio.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gci {
    /// p = |ln|ε₃₂/ε₂₁|| / ln r, ε₃₂ = f₃ − f₂ and ε₂₁ = f₂ − f₁ (1 the finest).
    pub order: f64,
    /// Richardson's f_ext = (rᵖ f₁ − f₂)/(rᵖ − 1).
    pub extrapolated: f64,
    /// GCI₂₁ = F_s |(f₁ − f₂)/f₁| / (rᵖ − 1): the fine level's relative uncertainty.
    pub gci: f64,
    /// ε₃₂/ε₂₁ < 0: the levels oscillate, and p and the GCI are only indicative.
    pub oscillatory: bool,
    /// p > 2q, q the scheme's formal order: the levels are not in the asymptotic range (the
    /// error falls faster than any term of the scheme's), so the extrapolation and the GCI
    /// use p = q, a bound rather than an estimate.
    pub above_formal: bool,
}

/// [`Gci`] of `f` = [coarse, medium, fine], each level refined by `ratio` > 1, for a scheme of
/// formal order `formal`. Identical levels converge with GCI 0; two equal levels beside a
/// third, or an order ≤ 0 (the levels diverge), give NaN for the order's consequences.
pub fn gci(f: [f64; 3], ratio: f64, formal: f64) -> Gci {
    let (e32, e21) = (f[0] - f[1], f[1] - f[2]);
    if e32 == 0.0 && e21 == 0.0 {
        return Gci {
            order: f64::NAN,
            extrapolated: f[2],
            gci: 0.0,
            oscillatory: false,
            above_formal: false,
        };
    }
    let order = (e32 / e21).abs().ln().abs() / ratio.ln();
    let grows = e32.abs() <= e21.abs();
    let above_formal = order > 2.0 * formal;
    let rp = ratio.powf(if above_formal { formal } else { order });
    let (extrapolated, gci) = if order.is_finite() && order > 0.0 && !grows {
        let scale = if f[2] != 0.0 { f[2].abs() } else { 1.0 };
        (
            (rp * f[2] - f[1]) / (rp - 1.0),
            SAFETY * (e21 / scale).abs() / (rp - 1.0),
        )
    } else {
        (f64::NAN, f64::NAN)
    };
    Gci {
        order,
        extrapolated,
        gci,
        oscillatory: e32 * e21 < 0.0,
        above_formal,
    }
}

/// The scheme's formal order for a quantity of a study: the P2 velocity's O(h³) and its
/// gradient's (the WSS) O(h²) in the mesh study, generalized-α's O(Δt²) in the time study.
pub fn formal_order(study: &str, quantity: &str) -> f64 {
    match study {
        "mesh" if quantity.contains("velocity") => 3.0,
        _ => 2.0,
    }
}

/// The quantities a convergence study follows in the run in `dir`, over its last cycle of
/// `period`: each site's cycle-mean and peak axial WSS, and section A's peak axial velocity
/// at t/T ≈ [`SECTION_A_PHASE`].
pub fn quantities(dir: &Path, period: f64) -> Result<Vec<(String, f64)>, ReportError> {
    let mut out = Vec::new();
    if let Some(h) = site_histories(dir, Some(period))? {
        for (site, c) in h.sites {
            out.push((format!("{site}: cycle-mean axial WSS [Pa]"), c.mean));
            out.push((format!("{site}: peak axial WSS [Pa]"), c.peak));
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

/// Where a case's convergence study writes: `out/convergence/<case>/<profile>/`.
pub fn dir(study: &Study, case: &str) -> PathBuf {
    study
        .out
        .join("convergence")
        .join(case)
        .join(&study.profile)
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
                    if name == SINUS_MEAN {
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
                    quantity: format!("{SINUS_MEAN}, flexible − rigid"),
                    values: std::array::from_fn(|k| f[k] - r[k]),
                    ratio,
                });
            }
        }
    }
    Ok((out, missing))
}

/// The quantity whose rigid–flexible difference the study follows.
const SINUS_MEAN: &str = "sinus_center: cycle-mean axial WSS [Pa]";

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

/// One row of the page's convergence table.
struct Row {
    study: String,
    simulation: String,
    quantity: String,
    levels: [f64; 3],
    ratio: f64,
    gci: Gci,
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

/// A case's convergence table, if its study wrote one.
fn read(study: &Study, c: &StudyCase) -> Result<Option<Vec<Row>>, ReportError> {
    let path = dir(study, &c.case.name).join(col::PATH);
    let Some(t) = Table::read(&path, col::COLUMNS)? else {
        return Ok(None);
    };
    let (st, sim, q) = (
        t.str(col::STUDY)?,
        t.str(col::SIMULATION)?,
        t.str(col::QUANTITY)?,
    );
    let (f3, f2, f1, r) = (
        t.f64(col::COARSE)?,
        t.f64(col::MEDIUM)?,
        t.f64(col::FINE)?,
        t.f64(col::RATIO)?,
    );
    Ok(Some(
        (0..st.len())
            .map(|i| Row {
                study: st[i].clone(),
                simulation: sim[i].clone(),
                quantity: q[i].clone(),
                levels: [f3[i], f2[i], f1[i]],
                ratio: r[i],
                gci: gci([f3[i], f2[i], f1[i]], r[i], formal_order(&st[i], &q[i])),
            })
            .collect(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// f(h) = 1 + 0.3 h² on h = 1, 1/r, 1/r²: order 2, the exact limit, and a GCI of F_s
    /// times the fine level's true relative error (Richardson is exact for a pure power).
    #[test]
    fn a_second_order_sequence_has_order_two_and_its_true_error() {
        let r = 1.3f64;
        let f = |h: f64| 1.0 + 0.3 * h * h;
        let levels = [f(1.0), f(1.0 / r), f(1.0 / (r * r))];
        let g = gci(levels, r, 2.0);
        assert!((g.order - 2.0).abs() < 1e-9, "{g:?}");
        assert!((g.extrapolated - 1.0).abs() < 1e-12, "{g:?}");
        let true_error = (levels[2] - 1.0) / levels[2];
        assert!((g.gci / (SAFETY * true_error) - 1.0).abs() < 1e-9, "{g:?}");
        assert!(!g.oscillatory);
    }

    /// A first-order sequence with a second-order part: the order lies between, and the
    /// extrapolation is nearer the limit than the fine level; an oscillating one is flagged;
    /// diverging levels give no GCI; identical levels a GCI of zero.
    #[test]
    fn mixed_oscillating_and_diverging_levels() {
        let r = 2.0f64;
        let f = |h: f64| 2.0 - 0.1 * h - 0.05 * h * h;
        let levels = [f(1.0), f(0.5), f(0.25)];
        let g = gci(levels, r, 2.0);
        assert!(g.order > 1.0 && g.order < 2.0, "{g:?}");
        assert!(
            (g.extrapolated - 2.0).abs() < 0.25 * (levels[2] - 2.0).abs(),
            "{g:?}"
        );
        let o = gci([1.0, 1.1, 1.05], r, 2.0);
        assert!(o.oscillatory && (o.order - 1.0).abs() < 1e-12, "{o:?}");
        let d = gci([1.0, 1.01, 1.1], r, 2.0);
        assert!(d.gci.is_nan() && d.extrapolated.is_nan(), "{d:?}");
        assert_eq!(gci([0.5; 3], r, 2.0).gci, 0.0);
        // The apex's mean WSS on the rigid carotid (docs/convergence.md): p = 9.5 against
        // q = 2, so the GCI takes p = 2: 1.25 |ε₂₁/f₁| / (r² − 1), not the 0.6% of p = 9.5.
        let apex = gci([0.1827, 0.4566, 0.4340], 1.3, 2.0);
        assert!(apex.above_formal && apex.oscillatory, "{apex:?}");
        let bound = 1.25 * (0.0226 / 0.4340) / (1.69 - 1.0);
        assert!((apex.gci - bound).abs() < 1e-12, "{apex:?} against {bound}");
    }
}
