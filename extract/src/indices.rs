//! Time-averaged wall shear stress indices over a cycle [t₀, t₀ + T], each integral by the
//! trapezoid rule over the output steps:
//!
//! - TAWSS = (1/T) ∫ |τ_w| dt
//! - OSI   = ½ (1 − |∫ τ_w dt| / ∫ |τ_w| dt)            (0: unidirectional, ½: reversing)
//! - RRT   = 1 / ((1 − 2 OSI) TAWSS) = T / |∫ τ_w dt|    (relative residence time)
//! - ECAP  = OSI / TAWSS                                 (endothelial cell activation potential)
//!
//! A single step (a steady run) gives TAWSS = |τ_w| and OSI = 0.

use nalgebra::Vector3;

/// The indices at each surface node.
#[derive(Debug, Clone, PartialEq)]
pub struct Indices {
    pub tawss: Vec<f64>,
    pub osi: Vec<f64>,
    pub rrt: Vec<f64>,
    pub ecap: Vec<f64>,
}

/// The indices of the histories `wss[k][node]` at `times[k]` (increasing).
pub fn hemodynamic_indices(times: &[f64], wss: &[Vec<Vector3<f64>>]) -> Indices {
    assert_eq!(times.len(), wss.len(), "a τ_w field per time");
    assert!(!times.is_empty(), "at least one step");
    let n = wss[0].len();
    let mut out = Indices {
        tawss: Vec::with_capacity(n),
        osi: Vec::with_capacity(n),
        rrt: Vec::with_capacity(n),
        ecap: Vec::with_capacity(n),
    };
    let span = times[times.len() - 1] - times[0];
    for a in 0..n {
        let (tawss, osi) = if times.len() == 1 || span <= 0.0 {
            (wss[0][a].norm(), 0.0)
        } else {
            let (mut magnitude, mut vector) = (0.0, Vector3::zeros());
            for k in 1..times.len() {
                let dt = times[k] - times[k - 1];
                magnitude += 0.5 * dt * (wss[k - 1][a].norm() + wss[k][a].norm());
                vector += 0.5 * dt * (wss[k - 1][a] + wss[k][a]);
            }
            let osi = if magnitude > 0.0 {
                // Rounding can put |∫τ| a hair above ∫|τ| in unidirectional flow.
                (0.5 * (1.0 - vector.norm() / magnitude)).max(0.0)
            } else {
                0.0
            };
            (magnitude / span, osi)
        };
        out.tawss.push(tawss);
        out.osi.push(osi);
        out.rrt.push(1.0 / ((1.0 - 2.0 * osi) * tawss));
        out.ecap.push(osi / tawss);
    }
    out
}

/// The output steps of the last cycle of length `period` ending at the last step: those at
/// t ≥ t_end − T (all of them if the run is shorter than a cycle, or without a period).
pub fn last_cycle(times: &[f64], period: Option<f64>) -> std::ops::Range<usize> {
    let Some(period) = period else {
        return 0..times.len();
    };
    let end = times[times.len() - 1];
    // A step time meant to be t_end − T may be a rounding below it.
    let start = end - period * (1.0 + 1e-9);
    let first = times.iter().position(|&t| t >= start).unwrap_or(0);
    first..times.len()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn steady_flow_has_no_oscillation() {
        let tau = vec![vec![Vector3::new(1.5, -0.5, 0.2), Vector3::zeros()]; 1];
        let i = hemodynamic_indices(&[0.0], &tau);
        assert_eq!(i.osi, vec![0.0, 0.0]);
        assert!((i.tawss[0] - tau[0][0].norm()).abs() < 1e-15);
        // The same constant over many steps.
        let times: Vec<f64> = (0..11).map(|k| 0.1 * k as f64).collect();
        let i = hemodynamic_indices(&times, &vec![tau[0].clone(); 11]);
        assert!(i.osi[0].abs() < 1e-15, "{}", i.osi[0]);
        assert!((i.tawss[0] - tau[0][0].norm()).abs() < 1e-14);
        assert!((i.rrt[0] - 1.0 / tau[0][0].norm()).abs() < 1e-12);
        assert_eq!(i.ecap[0], 0.0);
    }

    /// τ_w = A sin(2πt/T) e over one period: OSI = ½, TAWSS = 2A/π (the mean of |sin|), and
    /// TAWSS equals the trapezoid mean of the sampled magnitudes.
    #[test]
    fn sinusoidal_shear_is_fully_oscillatory() {
        let (a, period, n) = (2.0, 0.8, 400);
        let e = Vector3::new(0.6, 0.0, 0.8);
        let times: Vec<f64> = (0..=n).map(|k| period * k as f64 / n as f64).collect();
        let wss: Vec<Vec<Vector3<f64>>> = times
            .iter()
            .map(|&t| vec![e * (a * (2.0 * PI * t / period).sin())])
            .collect();
        let i = hemodynamic_indices(&times, &wss);
        assert!((i.osi[0] - 0.5).abs() < 1e-12, "OSI {}", i.osi[0]);
        let mean_magnitude: f64 = (1..times.len())
            .map(|k| 0.5 * (times[k] - times[k - 1]) * (wss[k][0].norm() + wss[k - 1][0].norm()))
            .sum::<f64>()
            / period;
        assert!((i.tawss[0] - mean_magnitude).abs() < 1e-14 * a);
        let exact = 2.0 * a / PI;
        assert!(
            (i.tawss[0] - exact).abs() < 1e-4 * exact,
            "TAWSS {} against 2A/π = {exact}",
            i.tawss[0]
        );
    }

    #[test]
    fn last_cycle_of_a_periodic_run() {
        let times: Vec<f64> = (1..=200).map(|k| 0.01 * k as f64).collect();
        let r = last_cycle(&times, Some(1.0));
        assert_eq!(r, 99..200); // t = 1.00 to 2.00
        assert_eq!(last_cycle(&times, None), 0..200);
        assert_eq!(last_cycle(&times, Some(5.0)), 0..200);
    }
}
