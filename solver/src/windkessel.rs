//! Three-element Windkessel (RCR) outlets, coupled implicitly (method.md eq. 29). The outlet's
//! pressure is p = R_p Q + P_c, the capacitor's pressure following
//! C dP_c/dt = Q − (P_c − P_d)/R_d. The ODE is integrated by the trapezoidal rule alongside the
//! fluid's step, so that over the step
//!
//!   p^{n+1} = R_eff Q^{n+1} + p₀,   R_eff = R_p + 1/(2D),   D = C/Δt + 1/(2R_d),
//!   p₀ = [P_c^n (C/Δt − 1/(2R_d)) + Q^n/2 + P_d/R_d] / D,                              (29)
//!
//! and P_c^{n+1} = p₀ + Q^{n+1}/(2D). R_eff is the series resistance of the opening's held mode,
//! in Newton's matrix (eq. 21); p₀ is the step's pressure load, known at its start.
//!
//! A run's outlets, in their order (`Conditions::windkessels`): their outflows ([`outflows`])
//! and their capacitors' pressures at the start ([`initial_pressures`]) and after each step
//! ([`capacitors`]).

use analytic::windkessel::Rcr as Elements;
use pipeline::case::Windkessel;

/// One outlet's RCR, with the step size it is integrated at (`None`: steady, C dP_c/dt = 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rcr {
    /// R_p, C, R_d (the 0D model's, whose impedance they have).
    pub elements: Elements,
    pub distal_pressure: f64,
    pub initial_pressure: f64,
    dt: Option<f64>,
}

impl Rcr {
    pub fn new(w: &Windkessel, dt: Option<f64>) -> Rcr {
        Rcr {
            elements: Elements {
                proximal: w.proximal_resistance,
                capacitance: w.capacitance,
                distal: w.distal_resistance,
            },
            distal_pressure: w.distal_pressure,
            initial_pressure: w.initial_pressure.unwrap_or(w.distal_pressure),
            dt,
        }
    }

    /// D = C/Δt + 1/(2R_d) of eq. (29).
    fn d(&self, dt: f64) -> f64 {
        self.elements.capacitance / dt + 0.5 / self.elements.distal
    }

    /// R_eff of eq. (29); steady: R_p + R_d.
    pub fn effective_resistance(&self) -> f64 {
        match self.dt {
            Some(dt) => self.elements.proximal + 0.5 / self.d(dt),
            None => self.elements.proximal + self.elements.distal,
        }
    }

    /// p₀ of eq. (29) from the capacitor's pressure `p_c` and the outflow `q` at the step's
    /// start; steady: P_d.
    pub fn step_pressure(&self, p_c: f64, q: f64) -> f64 {
        match self.dt {
            Some(dt) => {
                let c = self.elements.capacitance / dt;
                (p_c * (c - 0.5 / self.elements.distal)
                    + 0.5 * q
                    + self.distal_pressure / self.elements.distal)
                    / self.d(dt)
            }
            None => self.distal_pressure,
        }
    }

    /// P_c^{n+1} = p₀ + Q^{n+1}/(2D); steady: P_d + R_d Q.
    pub fn advance(&self, p_c: f64, q_old: f64, q_new: f64) -> f64 {
        match self.dt {
            Some(dt) => self.step_pressure(p_c, q_old) + 0.5 * q_new / self.d(dt),
            None => self.distal_pressure + self.elements.distal * q_new,
        }
    }
}

/// The capacitors' pressures at a fresh run's start, one per outlet of `outlets`.
pub fn initial_pressures<'r>(outlets: impl Iterator<Item = &'r Rcr>) -> Vec<f64> {
    outlets.map(|w| w.initial_pressure).collect()
}

/// The outflow through each outlet, `flux` giving it through an outlet's `faces`.
pub fn outflows<'f>(
    faces: impl Iterator<Item = &'f [usize]>,
    flux: impl Fn(&[usize]) -> f64,
) -> Vec<f64> {
    faces.map(flux).collect()
}

/// The capacitors' pressures after a step (eq. 29) from theirs, `old`, and the outflows at
/// its start, `q_old`, and at its end, `q_new`: one of each per outlet of `outlets`, in order.
pub fn capacitors<'r>(
    outlets: impl Iterator<Item = &'r Rcr>,
    old: &[f64],
    q_old: &[f64],
    q_new: &[f64],
) -> Vec<f64> {
    outlets
        .enumerate()
        .map(|(k, w)| w.advance(old[k], q_old[k], q_new[k]))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rcr(dt: Option<f64>) -> Rcr {
        Rcr::new(
            &Windkessel {
                proximal_resistance: 1e8,
                capacitance: 1e-9,
                distal_resistance: 1e9,
                distal_pressure: 500.0,
                initial_pressure: None,
            },
            dt,
        )
    }

    /// The trapezoidal rule integrates the capacitor to second order: under Q = sin ωt from the
    /// periodic state, P_c at t = 1 s against the exact periodic solution, halving Δt.
    #[test]
    fn the_capacitor_is_integrated_to_second_order() {
        let omega = 2.0 * std::f64::consts::PI;
        let errors: Vec<f64> = [0.02, 0.01, 0.005]
            .iter()
            .map(|&dt| {
                let r = rcr(Some(dt));
                // Periodic P_c: P_d + Im(R_d/(1 + iωτ) e^{iωt}), τ = R_d C.
                let exact = |t: f64| {
                    let tau = r.elements.distal * r.elements.capacitance;
                    let (a, b) = (1.0 / (1.0 + (omega * tau).powi(2)), -omega * tau);
                    let (re, im) = (a * r.elements.distal, a * b * r.elements.distal);
                    r.distal_pressure + re * (omega * t).sin() + im * (omega * t).cos()
                };
                let n = (1.0 / dt).round() as usize;
                let mut p = exact(0.0);
                for k in 0..n {
                    let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
                    p = r.advance(p, (omega * t0).sin(), (omega * t1).sin());
                }
                (p - exact(1.0)).abs()
            })
            .collect();
        let orders: Vec<f64> = errors.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
        println!("errors {errors:?}, orders {orders:?}");
        assert!(orders.iter().all(|&o| o > 1.9), "orders {orders:?}");
    }

    /// The step's pressure is affine in Q^{n+1} with slope R_eff, and steady it is Poiseuille's
    /// series law p = (R_p + R_d) Q + P_d.
    #[test]
    fn the_outlet_pressure_is_the_series_law() {
        let r = rcr(Some(0.01));
        let (p_c, q0, q1) = (800.0, 2e-6, 3e-6);
        let p = r.elements.proximal * q1 + r.advance(p_c, q0, q1);
        let affine = r.effective_resistance() * q1 + r.step_pressure(p_c, q0);
        assert!((p - affine).abs() < 1e-9 * p.abs(), "{p} against {affine}");
        let s = rcr(None);
        let p = s.elements.proximal * q1 + s.advance(p_c, q0, q1);
        assert!((p - (1.1e9 * q1 + 500.0)).abs() < 1e-9 * p);
        assert_eq!(s.effective_resistance() * q1 + s.step_pressure(p_c, q0), p);
    }
}
