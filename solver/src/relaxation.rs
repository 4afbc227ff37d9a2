//! Aitken's dynamic relaxation of a fixed-point iteration x ← G(x) (Irons & Tuck 1969; for
//! FSI, Küttler & Wall 2008):
//!
//! ```text
//! r_k = G(x_{k−1}) − x_{k−1},   x_k = x_{k−1} + ω_k r_k,
//! ω_k = −ω_{k−1} r_{k−1}·(r_k − r_{k−1}) / |r_k − r_{k−1}|²,   ω_1 = 1,
//! ```
//!
//! from x_0 = the first value given (the step's predictor: it is not the image of anything,
//! so it starts the sequence and no residual is taken from it).
//!
//! The step loop applies it to the lumen's displacement, the geometry the flow sees: the
//! Newton matrix leaves out how the geometry depends on the velocity, so within a step the
//! geometry converges as a fixed point, and at the pressures of early systole that fixed
//! point contracts slowly and then diverges (docs/fsi.md). ω is the secant estimate of the
//! inverse of (1 − the map's slope) along the last residual: it damps a diverging mode and
//! speeds a slow one.

/// Bound on |ω|: the secant estimate is wild when two residuals are nearly equal.
const MAX_OMEGA: f64 = 2.0;

/// Bound below on |ω|: ω = 0 would stop the iteration (and every later ω, a multiple of it).
const MIN_OMEGA: f64 = 0.05;

#[derive(Debug, Clone, Default)]
pub struct Aitken {
    current: Vec<f64>,
    residual: Vec<f64>,
    omega: f64,
    calls: usize,
    /// |r_k| of the last call (infinite before the first residual).
    pub residual_norm: f64,
}

impl Aitken {
    pub fn new() -> Aitken {
        Aitken {
            omega: 1.0,
            residual_norm: f64::INFINITY,
            ..Aitken::default()
        }
    }

    /// The relaxation factor of the last call.
    pub fn omega(&self) -> f64 {
        self.omega
    }

    /// Take G(x_{k−1}) = `target` (at the first call, x_0 itself); returns x_k.
    pub fn relax(&mut self, target: &[f64]) -> &[f64] {
        self.calls += 1;
        if self.calls == 1 {
            self.current = target.to_vec();
            return &self.current;
        }
        let r: Vec<f64> = target
            .iter()
            .zip(&self.current)
            .map(|(g, x)| g - x)
            .collect();
        if self.calls > 2 {
            let (mut num, mut den) = (0.0, 0.0);
            for (ri, pi) in r.iter().zip(&self.residual) {
                let d = ri - pi;
                num += pi * d;
                den += d * d;
            }
            if den > 0.0 {
                let omega = -self.omega * num / den;
                self.omega = omega.signum() * omega.abs().clamp(MIN_OMEGA, MAX_OMEGA);
            }
        }
        self.residual_norm = r.iter().map(|v| v * v).sum::<f64>().sqrt();
        for (x, ri) in self.current.iter_mut().zip(&r) {
            *x += self.omega * ri;
        }
        self.residual = r;
        &self.current
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Iterate the affine map G(x) = A x + b from 0 until |G(x) − x| < 1e-12; the count.
    fn iterate(a: [[f64; 2]; 2], b: [f64; 2], relaxed: bool) -> Option<usize> {
        let mut aitken = Aitken::new();
        let mut x = [0.0, 0.0];
        aitken.relax(&x);
        for k in 0..200 {
            let g = [
                a[0][0] * x[0] + a[0][1] * x[1] + b[0],
                a[1][0] * x[0] + a[1][1] * x[1] + b[1],
            ];
            if ((g[0] - x[0]).powi(2) + (g[1] - x[1]).powi(2)).sqrt() < 1e-12 {
                return Some(k);
            }
            if relaxed {
                let n = aitken.relax(&g);
                x = [n[0], n[1]];
            } else {
                x = g;
            }
        }
        None
    }

    #[test]
    fn converges_a_diverging_map_and_speeds_a_slow_one() {
        // Slopes −1.5 and 0.3: plain iteration diverges.
        let diverging = [[-1.5, 0.0], [0.0, 0.3]];
        assert_eq!(iterate(diverging, [1.0, 1.0], false), None);
        let k = iterate(diverging, [1.0, 1.0], true).expect("Aitken converges");
        assert!(k < 40, "{k} iterations");
        // A slope of 0.9 takes plain iteration ~260 steps to 1e-12; Aitken a handful.
        let slow = [[0.9, 0.05], [0.0, 0.5]];
        let plain = iterate(slow, [1.0, 0.5], false);
        let relaxed = iterate(slow, [1.0, 0.5], true).expect("Aitken converges");
        assert!(
            plain.is_none() || relaxed * 4 < plain.unwrap(),
            "{plain:?} vs {relaxed}"
        );
    }
}
