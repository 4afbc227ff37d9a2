//! The mesh motion's part of Newton's matrix for a flexible wall (eq. 27).
//!
//! The fluid mesh follows the wall: its displacement is the extension E (16) of the lumen's
//! displacement, which (11) gives from the iterate's velocity as u = ũ + (Δt β/γ) v, and the
//! fluid's residual depends on where its nodes are and how fast they move (17). Newton's
//! matrix is then
//!
//! ```text
//! J = A + C E S,   S = Δt β/γ on the velocity,   C = ∂R_f/∂d (eq. 26, with v_m's 1/Δt),
//! ```
//!
//! with A the fixed-mesh Newton matrix. E is dense (every fluid node moves with every lumen
//! node), so C E S is never formed: C is assembled on the system's pattern (a fluid element's
//! rows against its nodes' displacements) and E applied by the extension's factors inside
//! each product.

use crate::motion::MeshMotion;
use fem::sparsity::SparsityPattern;
use linalg::Coupling;
use std::sync::atomic::{AtomicUsize, Ordering};

pub struct MeshCoupling<'a> {
    pub pattern: &'a SparsityPattern,
    /// C on `pattern`, all rows as assembled.
    pub shape: &'a [f64],
    pub motion: &'a MeshMotion,
    /// ∂u^{n+1}/∂v^{n+1} of (11): Δt β/γ with the wall's parameters.
    pub wall_rate: f64,
    /// Velocity unknowns.
    pub n_velocity: usize,
    /// The imposed rows, identity rows of J.
    pub fixed: &'a [bool],
    /// The extension's solves so far.
    pub solves: AtomicUsize,
}

impl MeshCoupling<'_> {
    /// C E S x on every row, the imposed ones included (the held modes' equations read them).
    pub fn product(&self, x: &[f64]) -> Vec<f64> {
        let wall: Vec<f64> = x[..self.n_velocity]
            .iter()
            .map(|v| self.wall_rate * v)
            .collect();
        let d = self.motion.extension(&wall, x.len());
        self.solves.fetch_add(1, Ordering::Relaxed);
        let mut y = vec![0.0; x.len()];
        self.pattern.mul(self.shape, &d, &mut y);
        y
    }
}

impl Coupling for MeshCoupling<'_> {
    /// y += C E S x on the free rows.
    fn add_product(&self, x: &[f64], y: &mut [f64]) {
        let t = self.product(x);
        for ((y, t), &f) in y.iter_mut().zip(&t).zip(self.fixed) {
            if !f {
                *y += t;
            }
        }
    }
}
