//! The monolithic FSI solver, built up from its parts: the fluid element kernel ([`fluid`]) —
//! Oseen-linearised ALE Navier–Stokes on P2/P1 Taylor–Hood tetrahedra with the paper's
//! streamline-upwind term — and the linear solvers behind one interface ([`linear`]).
//! Inlet data: periodic waveforms read from files ([`waveform`]) and the analytic Womersley
//! profile they drive in a rigid pipe ([`womersley`]), also an exact solution to test against.
//!
//! A simulation ([`run`]) resolves a case's conditions on the mesh ([`boundary`], [`signal`]),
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
pub mod signal;
pub mod system;
pub mod time;
pub mod wall;
pub mod waveform;
pub mod womersley;
pub mod wss;
