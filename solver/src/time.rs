//! Generalized-α in the paper's velocity form (method.md eqs. 6–15), with the convention
//! x^{n+1−α} = (1 − α) x^{n+1} + α x^n. Velocity is the unknown on every node; acceleration and
//! (for the wall) displacement follow from the Newmark relations
//!
//!   a^{n+1} = (v^{n+1} − v^n)/(γΔt) − ((1 − γ)/γ) a^n                                  (10)
//!   u^{n+1} = u^n + (Δt/γ)[β v^{n+1} + (γ − β) v^n] + (Δt²/(2γ))(γ − 2β) a^n           (11)
//!
//! The fluid uses the first-order parameters (eq. 14), the wall the second-order ones (eq. 15),
//! so an interface node keeps one acceleration history per side.

use pipeline::case::Stabilisation;

/// The parameters of one generalized-α family member.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeneralizedAlpha {
    pub alpha_m: f64,
    pub alpha_f: f64,
    pub gamma: f64,
    /// Used by the displacement update (11); the first-order family has no β of its own and
    /// takes the second-order formula's value for the same α's.
    pub beta: f64,
}

impl GeneralizedAlpha {
    /// First-order systems (the fluid), eq. (14): α_m = ½(3ρ∞ − 1)/(1 + ρ∞), α_f = ρ∞/(1 + ρ∞),
    /// γ = ½ − α_m + α_f.
    pub fn first_order(rho_inf: f64) -> GeneralizedAlpha {
        let alpha_m = 0.5 * (3.0 * rho_inf - 1.0) / (1.0 + rho_inf);
        let alpha_f = rho_inf / (1.0 + rho_inf);
        let gamma = 0.5 - alpha_m + alpha_f;
        GeneralizedAlpha {
            alpha_m,
            alpha_f,
            gamma,
            beta: 0.25 * (1.0 - alpha_m + alpha_f).powi(2),
        }
    }

    /// Second-order systems (the wall), eq. (15): α_m = (2ρ∞ − 1)/(1 + ρ∞), α_f = ρ∞/(1 + ρ∞),
    /// γ = ½ − α_m + α_f, β = ¼(1 − α_m + α_f)².
    pub fn second_order(rho_inf: f64) -> GeneralizedAlpha {
        let alpha_m = (2.0 * rho_inf - 1.0) / (1.0 + rho_inf);
        let alpha_f = rho_inf / (1.0 + rho_inf);
        GeneralizedAlpha {
            alpha_m,
            alpha_f,
            gamma: 0.5 - alpha_m + alpha_f,
            beta: 0.25 * (1.0 - alpha_m + alpha_f).powi(2),
        }
    }

    /// Weight of M v^{n+1} (and of M v^n on the right): (1 − α_m)/(γΔt).
    pub fn mass_weight(&self, dt: f64) -> f64 {
        (1.0 - self.alpha_m) / (self.gamma * dt)
    }

    /// Weight of M a^n on the right: (1 − α_m)(1 − γ)/γ − α_m.
    pub fn history_acceleration_weight(&self) -> f64 {
        (1.0 - self.alpha_m) * (1.0 - self.gamma) / self.gamma - self.alpha_m
    }

    /// Weight of the implicit operator on v^{n+1}: 1 − α_f (and α_f on v^n, on the right).
    pub fn implicit_weight(&self) -> f64 {
        1.0 - self.alpha_f
    }

    /// Weight of K v^{n+1} in the wall's equation (13): (1 − α_f)βΔt/γ.
    pub fn stiffness_weight(&self, dt: f64) -> f64 {
        (1.0 - self.alpha_f) * self.beta * dt / self.gamma
    }

    /// The displacement K acts on from the last step in (13):
    /// u^n + (1 − α_f)(γ − β)Δt/γ v^n + (1 − α_f)(γ − 2β)Δt²/(2γ) a^n.
    pub fn stiffness_history(&self, u: f64, v: f64, a: f64, dt: f64) -> f64 {
        let g = self.gamma;
        u + (1.0 - self.alpha_f) * (g - self.beta) * dt / g * v
            + (1.0 - self.alpha_f) * (g - 2.0 * self.beta) * dt * dt / (2.0 * g) * a
    }

    /// Eq. (10).
    pub fn acceleration(&self, v_new: f64, v: f64, a: f64, dt: f64) -> f64 {
        (v_new - v) / (self.gamma * dt) - (1.0 - self.gamma) / self.gamma * a
    }

    /// Eq. (11).
    pub fn displacement(&self, u: f64, v_new: f64, v: f64, a: f64, dt: f64) -> f64 {
        let g = self.gamma;
        u + dt / g * (self.beta * v_new + (g - self.beta) * v)
            + dt * dt / (2.0 * g) * (g - 2.0 * self.beta) * a
    }
}

/// One step of a simulation: its number, the time it ends at, and how it integrates in time
/// (a steady solve: at t = 0 with no integrator).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeStep {
    pub step: usize,
    /// t^{n+1} \[s\].
    pub time: f64,
    /// Δt and the two families, fluid first (eq. 14) and wall second (eq. 15); `None` for a
    /// steady solve.
    pub integrator: Option<Integrator>,
    /// The fluid's stabilisation (eqs. 5, 5b).
    pub stabilisation: Stabilisation,
}

/// Generalized-α with step Δt: the fluid's first-order and the wall's second-order parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Integrator {
    pub dt: f64,
    pub fluid: GeneralizedAlpha,
    pub wall: GeneralizedAlpha,
}

impl Integrator {
    /// Both families from the one ρ∞ of a case's `time` table.
    pub fn new(dt: f64, rho_inf: f64) -> Integrator {
        Integrator {
            dt,
            fluid: GeneralizedAlpha::first_order(rho_inf),
            wall: GeneralizedAlpha::second_order(rho_inf),
        }
    }

    /// Step `step`, ending at t = step Δt.
    pub fn step(&self, step: usize, stabilisation: Stabilisation) -> TimeStep {
        TimeStep {
            step,
            time: step as f64 * self.dt,
            integrator: Some(*self),
            stabilisation,
        }
    }
}

impl TimeStep {
    /// The steady problem as step `step`, at t = 0 with no time derivative.
    pub fn steady(step: usize, stabilisation: Stabilisation) -> TimeStep {
        TimeStep {
            step,
            time: 0.0,
            integrator: None,
            stabilisation,
        }
    }

    pub fn is_transient(&self) -> bool {
        self.integrator.is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One step of m v' = −k v (first order) as eq. (12) writes it, for scalars.
    fn first_order_step(ga: &GeneralizedAlpha, k: f64, v: f64, a: f64, dt: f64) -> (f64, f64) {
        let lhs = ga.mass_weight(dt) + ga.implicit_weight() * k;
        let rhs =
            ga.mass_weight(dt) * v + ga.history_acceleration_weight() * a - ga.alpha_f * k * v;
        let v_new = rhs / lhs;
        (v_new, ga.acceleration(v_new, v, a, dt))
    }

    /// One step of u'' = −ω² u in velocity form, eq. (13) for scalars.
    fn second_order_step(
        ga: &GeneralizedAlpha,
        w2: f64,
        u: f64,
        v: f64,
        a: f64,
        dt: f64,
    ) -> (f64, f64, f64) {
        let lhs = ga.mass_weight(dt) + ga.stiffness_weight(dt) * w2;
        let rhs = ga.mass_weight(dt) * v + ga.history_acceleration_weight() * a
            - w2 * ga.stiffness_history(u, v, a, dt);
        let v_new = rhs / lhs;
        (
            ga.displacement(u, v_new, v, a, dt),
            v_new,
            ga.acceleration(v_new, v, a, dt),
        )
    }

    #[test]
    fn first_order_is_second_order_accurate_and_damps_to_rho_inf() {
        for rho in [0.0, 0.5, 1.0] {
            let ga = GeneralizedAlpha::first_order(rho);
            let err = |n: usize| {
                let dt = 1.0 / n as f64;
                let (mut v, mut a) = (1.0, -1.0);
                for _ in 0..n {
                    (v, a) = first_order_step(&ga, 1.0, v, a, dt);
                }
                (v - (-1.0f64).exp()).abs()
            };
            let order = (err(40) / err(80)).log2();
            assert!(order > 1.9, "ρ∞ {rho}: order {order}");
            // Amplification for k Δt → ∞: the spectral radius of (v, a) ↦ (v', a') is ρ∞.
            let dt = 1e8;
            let m = [
                first_order_step(&ga, 1.0, 1.0, 0.0, dt),
                first_order_step(&ga, 1.0, 0.0, 1.0, dt),
            ];
            let (tr, det) = (m[0].0 + m[1].1, m[0].0 * m[1].1 - m[0].1 * m[1].0);
            let disc = (tr * tr - 4.0 * det).max(0.0).sqrt();
            let radius = ((tr.abs() + disc) / 2.0).max(det.abs().sqrt());
            // (ρ∞ = 0 is a double root, approached as (kΔt)^(-1/2), hence the tolerance.)
            assert!(
                (radius - rho).abs() < 1e-3,
                "ρ∞ {rho}: spectral radius {radius}"
            );
        }
    }

    #[test]
    fn second_order_conserves_energy_at_rho_one_and_dissipates_below() {
        let energy = |u: f64, v: f64, w2: f64| 0.5 * (v * v + w2 * u * u);
        let run = |rho: f64, w: f64, dt: f64, steps: usize| {
            let ga = GeneralizedAlpha::second_order(rho);
            let w2 = w * w;
            let (mut u, mut v, mut a) = (1.0, 0.0, -w2);
            let e0 = energy(u, v, w2);
            let mut worst: f64 = 0.0;
            for _ in 0..steps {
                (u, v, a) = second_order_step(&ga, w2, u, v, a, dt);
                worst = worst.max((energy(u, v, w2) / e0 - 1.0).abs());
            }
            (u, energy(u, v, w2) / e0, worst)
        };
        let (_, _, drift) = run(1.0, 1.0, 0.1, 100);
        assert!(drift < 0.01, "energy drift {drift} at ρ∞ = 1");
        let (_, ratio, _) = run(0.5, 10.0, 1.0, 100);
        assert!(ratio < 0.5, "energy ratio {ratio} at ρ∞ = 0.5 and ωΔt = 10");
        // Second-order accuracy in u at t = 1, u = cos t.
        let err = |n: usize| (run(0.5, 1.0, 1.0 / n as f64, n).0 - 1f64.cos()).abs();
        let order = (err(40) / err(80)).log2();
        assert!(order > 1.9, "order {order}");
    }
}
