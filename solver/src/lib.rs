//! The monolithic FSI solver, from the weak form up.
//!
//! Inside, one concept a module, all crate-private: the element kernels (the fluid's ALE
//! Navier–Stokes on P2/P1 Taylor–Hood tetrahedra with the paper's streamline upwinding or
//! SUPG, `fluid` and `supg`; the wall's linear elastodynamics in velocity form, `wall`; the
//! fluid's weak form term by term, the fast kernel's reference in its tests, `weak_form`); the
//! discrete problem fixed for a run (`system`) with the imposed conditions (`boundary`), the
//! defective ones as held modes (`defective`), Windkessel outlets among them (`windkessel`),
//! and the fluid mesh's motion (`motion`, `shape`, `coupling`); time (`time`, `state`:
//! generalized-α with the fluid's first-order and the wall's second-order parameters, and the
//! Newmark updates); the solves (the nonlinear iteration of a step, `nonlinear`, over a linear
//! strategy chosen once per run, `strategy`, from the `linalg` crate's solvers, or PETSc's
//! behind the same interface on several MPI ranks, `distributed`, the `mpi` feature); a
//! simulation (`run`: where it starts, `start`, the time loop, what it records, `recorder`,
//! in the formats of `output`, and why it could not, `error`).
//!
//! # The public face
//!
//! A simulation, for the `solve` stage and the end-to-end tests:
//! - [`run_simulation`]: read a case's mesh and sidecar and run one of its simulations;
//!   [`RunPaths`], where it reads and writes; [`Summary`], what it reports; [`CycleCheck`],
//!   the question a `time.periodic` run asks at the end of each period; [`SolveError`], why it
//!   could not run or stopped;
//! - [`Run`]: the same, step by step, on a mesh already read, with its discretisation
//!   ([`FlowSystem`]) and its conditions resolved on the mesh ([`Conditions`]), and Newton's
//!   product at an iterate for checking it against differences of the residual
//!   ([`Linearisation`]);
//! - [`start_checkpoint`]: the checkpoint a `start = { from, time }` reads.
//!
//! What a run leaves behind, for restarts, the later stages and the fuzzers:
//! - [`State`], the unknowns after a step; [`StepRecord`] and [`IterationRecord`], a row of
//!   the step log and of the residual history, read back by [`read_step_table`] and
//!   [`read_iteration_table`];
//! - [`write_checkpoint`], [`read_checkpoint`] and [`parse_checkpoint`] (the same check on
//!   bytes already read).
//!
//! The discrete problem and the fluid's element kernels, for benchmarks of the assembly and
//! the kernels' convergence tests:
//! - [`FlowSystem`]: the DOF map and sparsity pattern of a mesh's fluid (and flexible wall), the
//!   fluid's volume and the mesh's Jacobian check; [`Fluid`] and [`Solid`], its materials;
//!   [`MeshMotion`], the extension of the wall's displacement into the fluid (eq. 16);
//! - [`fluid_element`] (eqs. 3, 5, 12, 23) with [`add_supg`] (eq. 5b), their inputs [`History`]
//!   (the last step at the nodes) and [`Weights`] (the time integrator's, from
//!   [`GeneralizedAlpha`], eqs. 12, 14); [`pressure_operators`], the P1 pressure Laplacian and
//!   lumped mass of the Cahouet–Chabard Schur approximation;
//! - with the `mpi` feature, `Layout`: a distributed system's partition of the unknowns over
//!   the ranks.
//!
//! ```
//! use solver::{FlowSystem, Fluid};
//!
//! // The unit cube in 2 × 2 × 2 cubes of six Tet10 each: 5³ velocity nodes, 3³ pressure vertices.
//! let mesh = fem::cube::unit_cube(2);
//! let fluid = Fluid { density: 1000.0, viscosity: 4e-3 };
//! let system = FlowSystem::new(&mesh, fluid, None);
//! assert_eq!(system.n_dofs(), 3 * 125 + 27);
//! assert!((system.fluid_volume(&[]) - 1.0).abs() < 1e-12);
//! ```
//!
//! Inlet data: the case's signals and waveform files (`pipeline::signal`) and the analytic
//! Womersley profile they drive in a rigid pipe (`analytic::womersley`).

// Index loops over nodes and components read like the weak form; iterator chains would not.
#![allow(clippy::needless_range_loop)]

mod boundary;
mod coupling;
mod defective;
#[cfg(feature = "mpi")]
mod distributed;
mod error;
mod fluid;
mod motion;
mod nonlinear;
mod output;
mod recorder;
mod run;
mod shape;
mod start;
mod state;
mod strategy;
mod supg;
mod system;
#[cfg(test)]
mod test_support;
mod time;
mod wall;
#[cfg(test)]
mod weak_form;
mod windkessel;

// What only the crate uses of these types' members is `pub(crate)`.
pub use boundary::Conditions;
#[cfg(feature = "mpi")]
pub use distributed::Layout;
pub use error::SolveError;
pub use fluid::{fluid_element, Fluid, History, Weights};
pub use motion::MeshMotion;
pub use nonlinear::Linearisation;
pub use output::{
    parse_checkpoint, read_checkpoint, read_iteration_table, read_step_table, write_checkpoint,
};
pub use run::{run_simulation, CycleCheck, Run, RunPaths, Summary};
pub use start::start_checkpoint;
pub use state::{IterationRecord, State, StepRecord};
pub use strategy::pressure_operators;
pub use supg::add_supg;
pub use system::FlowSystem;
pub use time::GeneralizedAlpha;
pub use wall::Solid;
