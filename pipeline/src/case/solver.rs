//! `[simulation.NAME.solver]`: the nonlinear and linear solvers' settings.

use serde::Deserialize;

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum LinearMethod {
    /// FGMRES with the block preconditioner on rigid walls (for any size); with a wall, the
    /// frozen LU on small systems and the split from `solver::strategy::SPLIT_FROM` unknowns:
    /// the default.
    #[default]
    Iterative,
    /// FGMRES preconditioned by the LU factors of an earlier matrix of the run, refactored when
    /// they stop paying: what `iterative` does with a wall; on a rigid wall it is faster where
    /// the factors fit in memory (the coarse carotid: 2× per step, 0.56 GB).
    FrozenLu,
    /// With a flexible wall, FGMRES on the fluid–wall split (docs/method.md eq. 28): the fluid by
    /// the block preconditioner, the wall by a Cholesky factor of its block, no factorisation
    /// of the whole system. At the carotid's paper profile 0.46× the frozen LU's memory and
    /// 0.76× its time; on the coarse meshes no faster (docs/fsi.md); on a rigid wall it is
    /// `iterative`.
    Split,
    /// Sparse LU: the reference, for small problems.
    Direct,
}

impl LinearMethod {
    pub const ALL: [LinearMethod; 4] = [
        LinearMethod::Iterative,
        LinearMethod::FrozenLu,
        LinearMethod::Split,
        LinearMethod::Direct,
    ];

    /// The method's name as a case file writes it.
    pub fn name(self) -> &'static str {
        match self {
            LinearMethod::Iterative => "iterative",
            LinearMethod::FrozenLu => "frozen-lu",
            LinearMethod::Split => "split",
            LinearMethod::Direct => "direct",
        }
    }

    /// The method a case file's `name` names.
    pub fn named(name: &str) -> Option<LinearMethod> {
        LinearMethod::ALL.into_iter().find(|m| m.name() == name)
    }
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SolverSettings {
    /// Stop a step's nonlinear iterations when the residual falls below this fraction of the
    /// step's first residual.
    pub nonlinear_tolerance: f64,
    /// Nonlinear iterations allowed per step before the run stops as diverged.
    pub max_nonlinear: usize,
    /// Newton iterations once the residual is below 1e-1 of the step's first, from the first
    /// iteration with a flexible wall (Picard throughout when false, the geometry then a fixed
    /// point).
    pub newton: bool,
    pub linear: LinearMethod,
    /// Relative residual of the linear solves.
    pub linear_tolerance: f64,
    /// The fluid's stabilisation: the paper's streamline upwinding (eq. 5), the consistent
    /// residual-based SUPG (eq. 5b), or none (Galerkin).
    pub stabilisation: Stabilisation,
}

/// `solver.stabilisation = "upwind" | "supg" | "none"`.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
pub enum Stabilisation {
    /// The paper's streamline-upwind weight on the convection term alone (eq. 5).
    #[default]
    #[serde(rename = "upwind")]
    Upwind,
    /// Streamline-upwind/Petrov–Galerkin on the whole momentum residual (eq. 5b): consistent,
    /// so it vanishes for the exact solution.
    #[serde(rename = "supg")]
    Supg,
    /// The plain Galerkin form.
    #[serde(rename = "none")]
    Galerkin,
}

impl Stabilisation {
    /// Its name in a case file.
    pub fn name(self) -> &'static str {
        match self {
            Stabilisation::Upwind => "upwind",
            Stabilisation::Supg => "supg",
            Stabilisation::Galerkin => "none",
        }
    }
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings {
            nonlinear_tolerance: 1e-6,
            max_nonlinear: 30,
            newton: true,
            linear: LinearMethod::Iterative,
            linear_tolerance: 1e-8,
            stabilisation: Stabilisation::Upwind,
        }
    }
}
