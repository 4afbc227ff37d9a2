//! The time-stepping state: the unknowns after a step with the histories the next step's
//! equations need, and how a converged step advances them (eqs. 10–11).

use crate::time::TimeStep;

/// The solver state after a step: velocity and pressure unknowns (the system's order), the
/// accelerations per velocity unknown — one history per side, since the fluid's and the
/// wall's generalized-α parameters differ — the displacement, and where in time it is.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    pub step: usize,
    pub time: f64,
    /// [velocity block; pressure block], as the system numbers them.
    pub solution: Vec<f64>,
    /// Fluid acceleration (eq. 10 with the fluid's γ), per velocity unknown.
    pub acceleration: Vec<f64>,
    /// Wall acceleration (eq. 10 with the wall's γ), per velocity unknown; empty for a rigid
    /// wall.
    pub wall_acceleration: Vec<f64>,
    /// Displacement per velocity unknown: the wall's (eq. 11) on wall nodes, the mesh's
    /// (the extension of the lumen's) on fluid nodes; empty for a rigid wall.
    pub displacement: Vec<f64>,
    /// The Windkessel outlets' capacitor pressures P_c (eq. 29), one per outlet in the
    /// conditions' order.
    pub windkessel: Vec<f64>,
}

impl State {
    /// At rest at t = 0 with `n_dofs` unknowns, `n_velocity` of them velocities, and the
    /// wall's arrays when `flexible`.
    pub fn rest(n_dofs: usize, n_velocity: usize, flexible: bool) -> State {
        let wall = if flexible { n_velocity } else { 0 };
        State {
            step: 0,
            time: 0.0,
            solution: vec![0.0; n_dofs],
            acceleration: vec![0.0; n_velocity],
            wall_acceleration: vec![0.0; wall],
            displacement: vec![0.0; wall],
            windkessel: Vec::new(),
        }
    }

    /// The state after `step` converged to `solution` with the mesh at `displacement` and the
    /// capacitors at `windkessel`: each side's acceleration by eq. (10) with its own γ, from
    /// the same velocity. A steady step keeps the accelerations.
    pub(crate) fn advance(
        self,
        step: &TimeStep,
        solution: Vec<f64>,
        displacement: Vec<f64>,
        windkessel: Vec<f64>,
    ) -> State {
        let (acceleration, wall_acceleration) = match &step.integrator {
            Some(i) => {
                let newmark = |ga: &crate::time::GeneralizedAlpha, a: &[f64]| -> Vec<f64> {
                    (0..a.len())
                        .map(|k| ga.acceleration(solution[k], self.solution[k], a[k], i.dt))
                        .collect()
                };
                let fluid = newmark(&i.fluid, &self.acceleration);
                let wall = newmark(&i.wall, &self.wall_acceleration);
                (fluid, wall)
            }
            None => (self.acceleration, self.wall_acceleration),
        };
        State {
            step: step.step,
            time: step.time,
            solution,
            acceleration,
            wall_acceleration,
            displacement,
            windkessel,
        }
    }
}

/// One row of the run's log: a step.
#[derive(Debug, Clone, PartialEq)]
pub struct StepRecord {
    pub step: usize,
    pub time: f64,
    pub nonlinear_iterations: usize,
    pub linear_iterations: usize,
    /// Nonlinear residual before the step's first solve and at convergence (free rows, 2-norm).
    pub first_residual: f64,
    pub residual: f64,
    pub assembly_seconds: f64,
    pub solve_seconds: f64,
    /// Flow rate in through the inlet, and the net flow out through every opening [m³/s].
    pub inflow: f64,
    pub net_outflow: f64,
    /// Flexible wall: the smallest det J/det J_ref of the fluid mesh (1 at rest), the lumen's
    /// volume \[m³\] (the fluid's, for a rigid wall), and the geometry updates of the step (0 for
    /// a rigid wall) with the mesh extension's linear iterations.
    pub min_jacobian: f64,
    /// The mesh cell (of mesh.vtu) where det J/det J_ref is smallest.
    pub min_jacobian_cell: usize,
    pub lumen_volume: f64,
    pub interface_iterations: usize,
    pub mesh_linear_iterations: usize,
    /// The linear strategy the step ran on, as a case file names it.
    pub linear_solver: &'static str,
}

impl StepRecord {
    /// The row of a step not yet iterated on `linear_solver`: counts and times zero, the mesh
    /// undeformed.
    pub fn new(step: usize, time: f64, linear_solver: &'static str) -> StepRecord {
        StepRecord {
            step,
            time,
            nonlinear_iterations: 0,
            linear_iterations: 0,
            first_residual: 0.0,
            residual: 0.0,
            assembly_seconds: 0.0,
            solve_seconds: 0.0,
            inflow: 0.0,
            net_outflow: 0.0,
            min_jacobian: 1.0,
            min_jacobian_cell: 0,
            lumen_volume: 0.0,
            interface_iterations: 0,
            mesh_linear_iterations: 0,
            linear_solver,
        }
    }
}

/// One nonlinear iteration, for the residual history.
#[derive(Debug, Clone, PartialEq)]
pub struct IterationRecord {
    pub step: usize,
    pub iteration: usize,
    pub residual: f64,
    pub linear_iterations: usize,
}
