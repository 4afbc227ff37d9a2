//! The figures of an artery, the parametric carotid bifurcation in the paper's order: the
//! steady flow's profiles (Fig. 5) and mid-plane pressure (Fig. 6), the pulsatile runs' WSS
//! histories (Figs. 8–9) and section A (Fig. 10), the wall's shear as surface views and the
//! spectra at the openings; a surface case's sections and sites through the same figures.

pub(super) mod indices;
pub(super) mod midplane;
pub(super) mod profiles;
pub(super) mod section_a;
pub(super) mod spectrum;
pub(super) mod wss;

/// The spacing of a regular grid's coordinate over `rows` (one grid: sections A and B each
/// have their own, whose values interleave): the smallest gap between distinct values.
fn spacing(values: &[f64], rows: &[usize]) -> f64 {
    let mut v: Vec<f64> = rows
        .iter()
        .map(|&i| values[i])
        .filter(|x| x.is_finite())
        .collect();
    v.sort_by(f64::total_cmp);
    let extent = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let gap = v
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| *d > 1e-9 * extent)
        .fold(f64::INFINITY, f64::min);
    if gap.is_finite() {
        gap
    } else {
        // A single row or column of samples: a cell a tenth of the extent stays visible.
        0.1 * extent.max(1e-3)
    }
}
