//! The monolithic FSI solver, built up from its parts: the fluid element kernel ([`fluid`]) —
//! Oseen-linearised ALE Navier–Stokes on P2/P1 Taylor–Hood tetrahedra with the paper's
//! streamline-upwind term — and the linear solvers behind one interface ([`linear`]).
//! Inlet data: the case's signals and waveform files (`pipeline::signal`) and the analytic
//! Womersley profile they drive in a rigid pipe (`analytic::womersley`).
//!
//! A simulation ([`run`]) resolves a case's conditions on the mesh ([`boundary`]),
//! builds the discrete problem once ([`system`]), steps it with generalized-α ([`time`]) and
//! Picard iterations, and writes fields, logs and checkpoints ([`output`]).

// Index loops over nodes and components read like the weak form; iterator chains would not.
#![allow(clippy::needless_range_loop)]

pub mod boundary;
pub mod fluid;
pub mod krylov;
pub mod linear;
pub mod motion;
pub mod output;
pub mod run;
pub mod system;
pub mod time;
pub mod wall;
