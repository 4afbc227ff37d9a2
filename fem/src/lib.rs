//! The finite-element core, one module a concept:
//! [`quadrature`] (rules on the tetrahedron and triangle, from `pipeline`), [`element`] (the 10-node quadratic
//! and 4-node linear tetrahedra and their values at quadrature points), [`dofmap`] (one P2
//! velocity field over fluid ∪ wall nodes, P1 pressure on fluid vertices), [`sparsity`] (the CSR
//! pattern built once per mesh, with each element's scatter positions) and [`assembler`]
//! (parallel, deterministic assembly by element colours). [`cube`] builds structured meshes of
//! the unit cube for convergence tests.

// Index loops over nodes and components read like the weak form; iterator chains would not.
#![allow(clippy::needless_range_loop)]

pub mod assembler;
pub mod cube;
pub mod dofmap;
pub mod element;
/// Quadrature rules; they live with the mesh model, which measures curved elements with them.
pub use pipeline::quadrature;
pub mod sparsity;
