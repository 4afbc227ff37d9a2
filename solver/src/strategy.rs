//! The linear strategy of a run, chosen once from its settings and its wall: a fresh LU per
//! solve, FGMRES with the block preconditioner, or FGMRES on the frozen LU factors of an
//! earlier matrix. Each is a [`LinearSolver`] that keeps what it built between solves.

use crate::system::FlowSystem;
use fem::assembler::{Assembler, Scatter};
use fem::dofmap::DofMap;
use fem::element::{ElementValues, ReferenceValues};
use fem::sparsity::SparsityPattern;
use linalg::{BlockTriangular, Fgmres, Ilu0, Preconditioner, Schur};
use linalg::{DirectLu, LinearError, LinearSolver, LuFactor, Operator};
use linalg::{Partition, WallSplit};
use pipeline::case::LinearMethod;
use pipeline::mesh::{Region, TaggedMesh};

/// FGMRES restart length and iteration cap.
const RESTART: usize = 200;
const MAX_LINEAR: usize = 2000;

/// Block-Jacobi ILU(0) blocks of the velocity preconditioner: one per core of the machine this
/// was tuned on (2 blocks: 16 FGMRES iterations against 12 for one, but both cores factor and
/// solve; docs/solver.md). Fixed, not taken from the thread count, so that results do not
/// depend on the machine.
const ILU_BLOCKS: usize = 2;

/// What a factorisation costs, in FGMRES iterations (an LU solve and a matrix product each):
/// on the flexible carotid's matrix 5.4 s against 0.21 s. A count, not a clock, so that a run
/// takes the same decisions, and gives the same numbers, every time.
const FACTOR_COST: f64 = 25.0;

/// From this many unknowns up, `iterative` with a flexible wall runs on the split (eq. 28)
/// instead of frozen LU factors, for memory first: the frozen factors' peak grows as
/// N^1.28–1.29 from 38k unknowns on, the split's as N^1.01–1.08 to 100k and N^1.34 beyond (the
/// wall's Cholesky factor; `just bench-fsi`), 2.2–2.6× less at every size; at the carotid's
/// paper profile (283,248) 6.35 GB against 2.92 GB. Time is mixed there
/// (docs/fsi.md): the frozen factors took 0.65× the split's on the 38k tube wave and 0.68× on
/// the 248k one (rarely refactored at Δt = 1e-4 s), the same on the coarse carotid (99k), and
/// 1.3× the split's at its paper profile (refactored about every other step at Δt = T/100).
pub const SPLIT_FROM: usize = 150_000;

/// The strategy a run of `unknowns` uses for `method` as its case names it, and why it
/// differs when it does. With a flexible wall, `iterative` runs on frozen factors below
/// [`SPLIT_FROM`] unknowns and on the split of eq. 28 from there (on MPI ranks on frozen
/// factors at any size: the distributed split is not yet reliable on held openings,
/// docs/distributed.md); `split` on a rigid wall has no wall to split.
pub fn choose(
    method: LinearMethod,
    flexible: bool,
    unknowns: usize,
    distributed: bool,
) -> (LinearMethod, Option<String>) {
    match method {
        LinearMethod::Iterative if flexible && distributed => (
            LinearMethod::FrozenLu,
            Some("with a flexible wall on MPI ranks, frozen factors: the distributed split diverges where every opening's flow is held (docs/distributed.md)".to_string()),
        ),
        LinearMethod::Iterative if flexible && unknowns < SPLIT_FROM => (
            LinearMethod::FrozenLu,
            Some(format!("with a flexible wall below {SPLIT_FROM} unknowns, frozen factors: faster there, where they fit")),
        ),
        LinearMethod::Iterative if flexible => (
            LinearMethod::Split,
            Some(format!("with a flexible wall from {SPLIT_FROM} unknowns, the fluid–wall split: no factorisation of the whole system")),
        ),
        LinearMethod::Split if !flexible => (
            LinearMethod::Iterative,
            Some("a rigid wall has no wall block to split".to_string()),
        ),
        m => (m, None),
    }
}

/// The solver of `method` for `system`; `pressure_fixed` are the fluid vertices where the
/// pressure level is set (the block preconditioner's Laplacian holds them).
pub fn build(
    method: LinearMethod,
    system: &FlowSystem,
    pressure_fixed: &[u32],
) -> Box<dyn LinearSolver> {
    match method {
        LinearMethod::Direct => Box::new(DirectLu::default()),
        LinearMethod::FrozenLu => Box::new(FrozenFactors {
            kept: None,
            tol: 0.0,
        }),
        LinearMethod::Split => Box::new(split(system)),
        LinearMethod::Iterative => Box::new(rigid(system, pressure_fixed)),
    }
}

/// The Cahouet–Chabard Schur approximation's operators, built once per mesh: μ/(M_p)_ii of the
/// lumped P1 pressure mass, and the P1 pressure Laplacian with p = 0 where the pressure level
/// is set (traction openings or the pinned vertex).
struct PressureParts {
    viscosity_over_mass: Vec<f64>,
    laplacian: (SparsityPattern, Vec<f64>),
}

impl PressureParts {
    fn new(system: &FlowSystem, pressure_fixed: &[u32]) -> PressureParts {
        let (mesh, dofs) = (system.mesh, &system.dofs);
        let n_fluid = system
            .regions
            .iter()
            .filter(|r| **r == Region::Fluid)
            .count();
        let fluid_assembler = Assembler::new(mesh.points.len(), &system.tets[..n_fluid]);
        let (ppattern, mut lap, mass) = pressure_operators(
            mesh,
            &system.cells[..n_fluid],
            &system.tets[..n_fluid],
            dofs,
            &fluid_assembler,
            &system.reference,
        );
        let mut scratch = vec![0.0; dofs.n_pressure];
        for &v in pressure_fixed {
            let k = dofs.pressure_node[v as usize] as usize;
            ppattern.fix_row(&mut lap, &mut scratch, k, 0.0);
        }
        PressureParts {
            viscosity_over_mass: mass.iter().map(|m| system.fluid.viscosity / m).collect(),
            laplacian: (ppattern, lap),
        }
    }

    /// The Schur approximation for matrices whose mass term is weighted by ρ c_m = `rho_cm`.
    fn schur(&self, rho_cm: f64) -> Result<Schur, LinearError> {
        let (lp, lv) = &self.laplacian;
        Ok(Schur::CahouetChabard {
            mass: self.viscosity_over_mass.clone(),
            laplacian: Box::new(LuFactor::new(lp, lv)?),
            rho_cm,
        })
    }
}

/// A preconditioner kept between solves: refreshed for new values on its pattern, and, after
/// a solve that did not converge, perhaps renewed so that a second try may.
pub trait Refreshed: Preconditioner + Sized {
    fn follow(&mut self, pattern: &SparsityPattern, values: &[f64]) -> Result<(), LinearError>;

    /// After a failed solve: renew from `values` and say whether to try again.
    fn recover(
        &mut self,
        _pattern: &SparsityPattern,
        _values: &[f64],
    ) -> Result<bool, LinearError> {
        Ok(false)
    }
}

/// Builds a preconditioner for a matrix whose mass term is weighted by ρ c_m (the last
/// argument).
type Builder<P> = Box<dyn Fn(&SparsityPattern, &[f64], f64) -> Result<P, LinearError>>;

/// FGMRES with a block preconditioner: on rigid walls ILU(0) on the velocity block and the
/// Cahouet–Chabard Schur approximation on the pressure ([`BlockTriangular`]); with a wall and
/// `split`, the fluid–wall split of eq. 28 ([`WallSplit`]). What is built once per mesh (the
/// Laplacian, the partition) lives in the builder; the preconditioner is built once per kind
/// of matrix and refreshed for each.
pub struct BlockPreconditioned<P> {
    build: Builder<P>,
    /// ρ c_m of the matrices solved now.
    mass_weight: f64,
    kept: Option<Fgmres<P>>,
    tol: f64,
}

impl<P: Refreshed> BlockPreconditioned<P> {
    fn new(build: Builder<P>) -> BlockPreconditioned<P> {
        BlockPreconditioned {
            build,
            mass_weight: 0.0,
            kept: None,
            tol: 0.0,
        }
    }
}

impl Refreshed for BlockTriangular {
    fn follow(&mut self, pattern: &SparsityPattern, values: &[f64]) -> Result<(), LinearError> {
        self.refresh(pattern, values)
    }
}

impl Refreshed for WallSplit {
    fn follow(&mut self, pattern: &SparsityPattern, values: &[f64]) -> Result<(), LinearError> {
        self.refresh(pattern, values)
    }

    /// The wall's factor, kept for the run, is made again from these values.
    fn recover(&mut self, pattern: &SparsityPattern, values: &[f64]) -> Result<bool, LinearError> {
        self.refactor_wall(pattern, values)?;
        Ok(true)
    }
}

/// The rigid wall's preconditioner for `system`.
fn rigid(system: &FlowSystem, pressure_fixed: &[u32]) -> BlockPreconditioned<BlockTriangular> {
    let nv = system.dofs.n_velocity();
    let pressure = PressureParts::new(system, pressure_fixed);
    BlockPreconditioned::new(Box::new(move |pattern, values, rho_cm| {
        let velocity = Ilu0::block_jacobi(pattern, values, nv, ILU_BLOCKS)?;
        // A steady matrix has no mass term for SIMPLE's diagonal to stand for: μ M_p⁻¹ there.
        let schur = match rho_cm > 0.0 {
            true => Schur::simple(pattern, values, nv)?,
            false => pressure.schur(rho_cm)?,
        };
        Ok(BlockTriangular::new(pattern, values, nv, velocity, schur))
    }))
}

/// The flexible wall's split preconditioner (eq. 28) for `system`.
fn split(system: &FlowSystem) -> BlockPreconditioned<WallSplit> {
    let wall_node = system.wall_node.clone();
    BlockPreconditioned::new(Box::new(move |pattern, values, _rho_cm| {
        let partition = Partition::new(&wall_node, pattern.n);
        WallSplit::new(pattern, values, partition, ILU_BLOCKS)
    }))
}

impl<P: Refreshed> LinearSolver for BlockPreconditioned<P> {
    /// Preconditioned from the matrix (`pattern`, `values`).
    fn solve_with(
        &mut self,
        pattern: &SparsityPattern,
        values: &[f64],
        apply: &Operator,
        rhs: &[f64],
    ) -> Result<Vec<f64>, LinearError> {
        let fresh = self.kept.is_none();
        let solver = match &mut self.kept {
            Some(solver) => {
                solver.preconditioner.follow(pattern, values)?;
                solver
            }
            None => self.kept.insert(Fgmres {
                preconditioner: (self.build)(pattern, values, self.mass_weight)?,
                restart: RESTART,
                tol: self.tol,
                max_iterations: MAX_LINEAR,
                iterations: 0,
            }),
        };
        solver.tol = self.tol;
        match solver.solve_operator(apply, rhs) {
            Err(e) if !fresh => match solver.preconditioner.recover(pattern, values)? {
                true => solver.solve_operator(apply, rhs),
                false => Err(e),
            },
            result => result,
        }
    }

    fn iterations(&self) -> usize {
        self.kept.as_ref().map_or(0, |s| s.iterations)
    }

    fn set_tolerance(&mut self, tolerance: f64) {
        self.tol = tolerance;
    }

    /// What is built depends on ρ c_m: rebuilt when it changes.
    fn renew(&mut self, mass_weight: f64) {
        if mass_weight != self.mass_weight {
            self.mass_weight = mass_weight;
            self.kept = None;
        }
    }

    fn forget(&mut self) {
        self.kept = None;
    }
}

/// FGMRES preconditioned by the LU factors of an earlier matrix of the run, refactored only
/// when they stop paying for themselves.
///
/// Why, for the flexible wall: the monolithic matrix changes little from step to step (the
/// wall is linear, the mesh moves by a fraction of a percent), so the factors of one matrix
/// precondition the next ones to a few iterations each, and the factorisation is paid once
/// every few solves.
#[derive(Default)]
pub struct FrozenFactors {
    kept: Option<Fgmres<FrozenLu>>,
    tol: f64,
}

impl LinearSolver for FrozenFactors {
    /// On the frozen factors, refactoring (`pattern`, `values`) when they are stale or too
    /// stale to converge.
    fn solve_with(
        &mut self,
        pattern: &SparsityPattern,
        values: &[f64],
        apply: &Operator,
        rhs: &[f64],
    ) -> Result<Vec<f64>, LinearError> {
        let solver = match &mut self.kept {
            Some(solver) => {
                if solver.preconditioner.age.stale {
                    solver.preconditioner.refactor(values)?;
                }
                solver
            }
            None => self.kept.insert(Fgmres {
                preconditioner: FrozenLu::new(pattern, values)?,
                restart: RESTART,
                tol: self.tol,
                max_iterations: MAX_LINEAR,
                iterations: 0,
            }),
        };
        solver.tol = self.tol;
        let solution = match solver.solve_operator(apply, rhs) {
            Ok(x) => x,
            // Too stale to converge: refactor and solve again.
            Err(_) if solver.preconditioner.age.solves > 0 => {
                solver.preconditioner.refactor(values)?;
                solver.solve_operator(apply, rhs)?
            }
            Err(e) => return Err(e),
        };
        solver.preconditioner.age.record(solver.iterations);
        Ok(solution)
    }

    fn iterations(&self) -> usize {
        self.kept.as_ref().map_or(0, |s| s.iterations)
    }

    fn set_tolerance(&mut self, tolerance: f64) {
        self.tol = tolerance;
    }

    /// Refactor at the next solve.
    fn renew(&mut self, _mass_weight: f64) {
        if let Some(solver) = self.kept.as_mut() {
            solver.preconditioner.age.stale = true;
        }
    }

    /// Not a refactorisation on the kept ordering: a fresh one, as a resumed run makes.
    fn forget(&mut self) {
        self.kept = None;
    }
}

/// The LU factors of an earlier matrix as a preconditioner, with the count that decides when
/// to refactor.
pub struct FrozenLu {
    lu: LuFactor,
    age: FactorAge,
}

impl FrozenLu {
    fn new(pattern: &SparsityPattern, values: &[f64]) -> Result<FrozenLu, LinearError> {
        Ok(FrozenLu {
            lu: LuFactor::new(pattern, values)?,
            age: FactorAge::default(),
        })
    }

    /// Factors `values` on the kept ordering (the pattern is the mesh's).
    fn refactor(&mut self, values: &[f64]) -> Result<(), LinearError> {
        self.lu.refactor(values)?;
        self.age = FactorAge::default();
        Ok(())
    }
}

/// How frozen factors have paid since they were made: the FGMRES iterations they took, the
/// factorisation counted as `FACTOR_COST` of them, and whether to refactor.
#[derive(Debug, Clone, Copy)]
pub struct FactorAge {
    spent: f64,
    pub solves: usize,
    pub stale: bool,
}

impl Default for FactorAge {
    fn default() -> FactorAge {
        FactorAge {
            spent: FACTOR_COST,
            solves: 0,
            stale: false,
        }
    }
}

impl FactorAge {
    /// Counts a solve of `iterations`; the factors go stale when it cost more than the mean
    /// since the factorisation, whose cost is shared among them: for factors that precondition
    /// later matrices less and less well, refactoring then minimises the mean cost per solve,
    /// (F + Σ_{j≤k} c_j)/k, which falls with k exactly while c_{k+1} is below it.
    pub fn record(&mut self, iterations: usize) {
        self.solves += 1;
        self.spent += iterations as f64;
        self.stale = iterations as f64 > self.spent / self.solves as f64;
    }
}

impl Preconditioner for FrozenLu {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        self.lu.solve_into(r, z);
    }
}

/// The P1 pressure operators of the Cahouet–Chabard Schur approximation, once per mesh: the
/// Laplacian (∇q_i, ∇q_j) on its pattern and the lumped mass ∫ q_i, over the fluid elements
/// `tets` (mesh cells `cells`).
pub fn pressure_operators(
    mesh: &TaggedMesh,
    cells: &[usize],
    tets: &[[u32; 10]],
    dofs: &DofMap,
    assembler: &Assembler,
    reference: &ReferenceValues,
) -> (SparsityPattern, Vec<f64>, Vec<f64>) {
    let np = dofs.n_pressure;
    let pdofs = |e: usize, out: &mut Vec<usize>| {
        out.clear();
        out.extend(
            tets[e][..4]
                .iter()
                .map(|&v| dofs.pressure_node[v as usize] as usize),
        );
    };
    let pattern = SparsityPattern::from_elements(np, tets.len(), pdofs);
    let scatter = Scatter::new(&pattern, tets.len(), pdofs);
    let mut lap = vec![0.0; pattern.nnz()];
    let mut mass = vec![0.0; np];
    assembler.assemble_with(
        &scatter,
        &mut lap,
        &mut mass,
        ElementValues::default,
        |e, ev, local| {
            local.reset(4);
            ev.reinit(reference, &mesh.tet_nodes(cells[e]))
                .expect("a valid element");
            for q in 0..reference.len() {
                let l = reference.rule.points[q];
                for i in 0..4 {
                    local.rhs[i] += l[i] * ev.dx[q];
                    for j in 0..4 {
                        local.matrix[i * 4 + j] +=
                            ev.grad_p1[q][i].dot(&ev.grad_p1[q][j]) * ev.dx[q];
                    }
                }
            }
        },
    );
    (pattern, lap, mass)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::cube;
    use pipeline::case::Stabilisation;

    /// The rule of `choose`, case by case: what the case names runs unless a wall, the size or
    /// the ranks say otherwise, and every change says why.
    #[test]
    fn the_strategy_follows_the_wall_the_size_and_the_ranks() {
        use LinearMethod::*;
        let (small, large) = (SPLIT_FROM - 1, SPLIT_FROM);
        let cases = [
            // (named, flexible, unknowns, distributed) → runs
            ((Iterative, false, large, false), Iterative),
            ((Iterative, false, small, true), Iterative),
            ((Iterative, true, small, false), FrozenLu),
            ((Iterative, true, large, false), Split),
            ((Iterative, true, large, true), FrozenLu),
            ((Split, false, large, false), Iterative),
            ((Split, true, small, false), Split),
            ((Split, true, large, true), Split),
            ((FrozenLu, true, large, false), FrozenLu),
            ((Direct, true, large, true), Direct),
            ((Direct, false, small, false), Direct),
        ];
        for ((named, flexible, unknowns, distributed), runs) in cases {
            let (chosen, why) = choose(named, flexible, unknowns, distributed);
            assert_eq!(
                chosen, runs,
                "{named:?}, flexible {flexible}, {unknowns} unknowns, distributed {distributed}"
            );
            assert_eq!(
                why.is_some(),
                chosen != named,
                "{named:?} → {chosen:?}: {why:?}"
            );
        }
    }

    /// The relative 2-norm difference of two vectors.
    fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
        let diff: f64 = a.iter().zip(b).map(|(a, b)| (a - b).powi(2)).sum();
        (diff / b.iter().map(|b| b * b).sum::<f64>()).sqrt()
    }

    /// Frozen factors: FGMRES on the LU factors of one Oseen matrix solves another (linearised
    /// about a different velocity) to the LU solution of that one, in more than one iteration (the
    /// factors are an earlier matrix's); renewed, they are the new matrix's and take one. On the
    /// unit cube's steady problem (`test_support::cube`), with streamline upwind.
    #[test]
    fn frozen_factors_precondition_a_later_matrix() {
        let mesh = fem::cube::unit_cube(3);
        let system = FlowSystem::new(&mesh, cube::FLUID, None);
        let imposed = cube::imposed(&system);
        let pattern = &system.pattern;
        let mut xk = cube::interpolate(&system, cube::u_exact);
        let (first, rhs) =
            cube::steady_system(&system, &imposed, &xk, Stabilisation::Upwind, false);
        xk.iter_mut().for_each(|x| *x *= 1.5);
        let (later, _) = cube::steady_system(&system, &imposed, &xk, Stabilisation::Upwind, false);
        let exact = DirectLu::default().solve(pattern, &later, &rhs).unwrap();
        let mut frozen = FrozenFactors::default();
        frozen.set_tolerance(1e-12);
        frozen.solve(pattern, &first, &rhs).unwrap();
        let x = frozen.solve(pattern, &later, &rhs).unwrap();
        let stale = frozen.iterations();
        frozen.renew(0.0);
        let y = frozen.solve(pattern, &later, &rhs).unwrap();
        let fresh = frozen.iterations();
        println!("frozen factors: {stale} iterations on a later matrix, {fresh} renewed");
        assert!(relative_difference(&x, &exact) <= 1e-8);
        assert!(relative_difference(&y, &exact) <= 1e-8);
        assert!(stale > 1 && fresh == 1, "{stale} then {fresh} iterations");
    }
}
