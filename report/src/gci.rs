//! The observed order and grid convergence index of three levels refined by a constant ratio
//! (Roache 1994; Celik et al. 2008, J. Fluids Eng. 130, 078001), and a case's convergence
//! table as `convergence table` wrote it (docs/convergence.md).

use crate::study::{Study, StudyCase};
use crate::table::{ReportError, Table};
use pipeline::tables::convergence as col;
use std::path::PathBuf;

/// The study's names of a site's cycle-mean and peak axial WSS.
pub fn mean_wss(site: &str) -> String {
    format!("{site}: cycle-mean axial WSS [Pa]")
}

pub fn peak_wss(site: &str) -> String {
    format!("{site}: peak axial WSS [Pa]")
}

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

/// Where a case's convergence study writes: `out/convergence/<case>/<profile>/`.
pub fn dir(study: &Study, case: &str) -> PathBuf {
    study
        .out
        .join("convergence")
        .join(case)
        .join(&study.profile)
}

/// One row of the page's convergence table.
pub struct Row {
    pub study: String,
    pub simulation: String,
    pub quantity: String,
    /// Coarse, medium, fine.
    pub levels: [f64; 3],
    pub ratio: f64,
    pub gci: Gci,
}

/// A case's convergence table, if its study wrote one.
pub fn read(study: &Study, c: &StudyCase) -> Result<Option<Vec<Row>>, ReportError> {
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
