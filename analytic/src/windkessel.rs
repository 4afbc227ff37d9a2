//! The three-element Windkessel (RCR) in the frequency domain: its impedance
//! Z(ω) = R_p + R_d/(1 + iωR_dC), the periodic pressure at the root of outlets in parallel
//! under a periodic inflow, p(t) = P_d + Re Σ_k Z_∥(kω) Q̂_k e^{ikωt}, and the tuning of such a
//! set to a diastolic and a systolic pressure (docs/windkessel.md).

use nalgebra::Complex;
use std::f64::consts::PI;

/// One RCR: R_p, R_d [Pa·s/m³] and C [m³/Pa].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rcr {
    pub proximal: f64,
    pub capacitance: f64,
    pub distal: f64,
}

impl Rcr {
    /// Z(ω) = R_p + R_d/(1 + iωR_dC).
    pub fn impedance(&self, omega: f64) -> Complex<f64> {
        Complex::new(self.proximal, 0.0)
            + Complex::new(self.distal, 0.0)
                / Complex::new(1.0, omega * self.distal * self.capacitance)
    }
}

/// Z_∥ = 1/Σ 1/Z_j of outlets in parallel (the vessel between them taken as lossless).
pub fn parallel(outlets: &[Rcr], omega: f64) -> Complex<f64> {
    Complex::new(1.0, 0.0)
        / outlets
            .iter()
            .map(|o| Complex::new(1.0, 0.0) / o.impedance(omega))
            .sum::<Complex<f64>>()
}

/// The periodic pressure above P_d at time `t` under the inflow Re Σ_k q_k e^{ikωt}
/// (`flow`: the mean and harmonics, as `pipeline::waveform::Waveform::fourier` gives them).
pub fn periodic_pressure(outlets: &[Rcr], flow: &[Complex<f64>], period: f64, t: f64) -> f64 {
    let omega = 2.0 * PI / period;
    flow.iter()
        .enumerate()
        .map(|(k, q)| {
            let kw = k as f64 * omega;
            (parallel(outlets, kw) * q * Complex::from_polar(1.0, kw * t)).re
        })
        .sum()
}

/// The periodic pressure of outlet `j`'s capacitor above P_d at `t`: P_c = p − R_p Q_j,
/// Q_j = p/Z_j, harmonic by harmonic.
pub fn capacitor_pressure(
    outlets: &[Rcr],
    j: usize,
    flow: &[Complex<f64>],
    period: f64,
    t: f64,
) -> f64 {
    let omega = 2.0 * PI / period;
    let o = &outlets[j];
    flow.iter()
        .enumerate()
        .map(|(k, q)| {
            let kw = k as f64 * omega;
            let p = parallel(outlets, kw) * q;
            let pc = p - p * o.proximal / o.impedance(kw);
            (pc * Complex::from_polar(1.0, kw * t)).re
        })
        .sum()
}

/// The smallest and largest pressure above P_d over a period, sampled at `n` instants.
pub fn pressure_range(outlets: &[Rcr], flow: &[Complex<f64>], period: f64, n: usize) -> (f64, f64) {
    (0..n)
        .map(|i| periodic_pressure(outlets, flow, period, period * i as f64 / n as f64))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p), hi.max(p))
        })
}

/// Outlets tuned to a diastolic and a systolic pressure above P_d: outlet j keeps its
/// proximal resistance `proximal[j]` (the branch's characteristic impedance), takes a total
/// resistance R_p + R_d = P̄/Q̄_j so that the mean flows split as `mean_flows` (P̄ the mean
/// pressure), and every outlet has the same time constant τ = R_dC. P̄ and τ are set so the
/// pressure's minimum is `diastolic` and its range `pulse` (bisection in each; the pulse falls
/// as τ grows, the minimum rises with P̄).
pub fn tune(
    flow: &[Complex<f64>],
    period: f64,
    mean_flows: &[f64],
    proximal: &[f64],
    diastolic: f64,
    pulse: f64,
) -> Vec<Rcr> {
    let outlets = |mean: f64, tau: f64| -> Vec<Rcr> {
        mean_flows
            .iter()
            .zip(proximal)
            .map(|(&q, &r_p)| {
                let distal = mean / q - r_p;
                Rcr {
                    proximal: r_p,
                    capacitance: tau / distal,
                    distal,
                }
            })
            .collect()
    };
    let samples = 2000;
    let bisect = |mut lo: f64, mut hi: f64, f: &dyn Fn(f64) -> f64| -> f64 {
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if f(mid) > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi)
    };
    // The mean pressure whose minimum is `diastolic` at a given τ.
    let mean_for = |tau: f64| -> f64 {
        bisect(diastolic, diastolic + 10.0 * pulse, &|mean| {
            pressure_range(&outlets(mean, tau), flow, period, samples).0 - diastolic
        })
    };
    let tau = bisect(1e-4 * period, 1e2 * period, &|tau| {
        let (lo, hi) = pressure_range(&outlets(mean_for(tau), tau), flow, period, samples);
        pulse - (hi - lo)
    });
    outlets(mean_for(tau), tau)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With C → 0 an RCR is its total resistance; with one harmonic the pressure's range is
    /// 2|Z(ω)||q₁| about the mean.
    #[test]
    fn the_periodic_pressure_is_the_impedance_times_the_flow() {
        let o = [Rcr {
            proximal: 1e8,
            capacitance: 1e-9,
            distal: 1e9,
        }];
        let flow = [Complex::new(2e-6, 0.0), Complex::new(1e-6, 0.5e-6)];
        let (lo, hi) = pressure_range(&o, &flow, 1.0, 4000);
        let z = o[0].impedance(2.0 * PI);
        let mean = 1.1e9 * 2e-6;
        assert!(((hi + lo) / 2.0 - mean).abs() < 1e-3 * mean);
        let amp = z.norm() * flow[1].norm();
        assert!(
            ((hi - lo) / 2.0 - amp).abs() < 1e-4 * amp,
            "{} {amp}",
            (hi - lo) / 2.0
        );
    }

    /// The tuned pair meets its targets, splits the mean flow as asked and keeps R_p.
    #[test]
    fn tuning_meets_the_diastolic_and_systolic_pressures() {
        let flow = [
            Complex::new(3.5e-6, 0.0),
            Complex::new(1.0e-6, -2.0e-6),
            Complex::new(-0.5e-6, 0.6e-6),
        ];
        let o = tune(
            &flow,
            0.951,
            &[1.925e-6, 1.575e-6],
            &[2.6e8, 3.8e8],
            10666.0,
            5333.0,
        );
        let (lo, hi) = pressure_range(&o, &flow, 0.951, 2000);
        assert!((lo - 10666.0).abs() < 1e-6 * 10666.0, "diastole {lo}");
        assert!(
            (hi - lo - 5333.0).abs() < 1e-6 * 5333.0,
            "pulse {}",
            hi - lo
        );
        let g: Vec<f64> = o.iter().map(|o| 1.0 / (o.proximal + o.distal)).collect();
        assert!((g[1] / (g[0] + g[1]) - 0.45).abs() < 1e-12);
        assert_eq!(o[0].proximal, 2.6e8);
    }
}
