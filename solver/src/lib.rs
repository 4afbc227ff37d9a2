//! The monolithic FSI solver, from the weak form up.
//!
//! - The element kernels: the fluid's ALE Navier–Stokes on P2/P1 Taylor–Hood tetrahedra with
//!   the paper's streamline upwinding ([`fluid`]), the wall's linear elastodynamics in
//!   velocity form ([`wall`]); the fluid's weak form term by term, the fast kernel's reference
//!   ([`weak_form`]).
//! - The discrete problem, fixed for a run ([`system`]): DOF map, pattern, assembly and the
//!   imposed conditions ([`boundary`]); the defective conditions as held modes
//!   ([`defective`]), Windkessel outlets among them ([`windkessel`]); the fluid mesh's motion ([`motion`]).
//! - Time ([`time`], [`state`]): generalized-α with the fluid's first-order and the wall's
//!   second-order parameters, and the Newmark updates.
//! - The solves: the nonlinear iteration of a step ([`nonlinear`]) over a linear strategy
//!   chosen once per run ([`strategy`]) from the linear solvers of the `linalg` crate; on
//!   several MPI ranks, PETSc's behind the same interface (`distributed`, the `mpi` feature).
//! - A simulation ([`run`]): where it starts ([`start`]), the time loop, and what it records
//!   ([`recorder`], in the formats of [`output`]); why it could not ([`error`]).
//!
//! Inlet data: the case's signals and waveform files (`pipeline::signal`) and the analytic
//! Womersley profile they drive in a rigid pipe (`analytic::womersley`).

// Index loops over nodes and components read like the weak form; iterator chains would not.
#![allow(clippy::needless_range_loop)]

pub mod boundary;
pub mod coupling;
pub mod defective;
#[cfg(feature = "mpi")]
pub mod distributed;
pub mod error;
pub mod fluid;
pub mod motion;
pub mod nonlinear;
pub mod output;
pub mod recorder;
pub mod run;
pub mod shape;
pub mod start;
pub mod state;
pub mod strategy;
pub mod supg;
pub mod system;
pub mod time;
pub mod wall;
pub mod weak_form;
pub mod windkessel;
