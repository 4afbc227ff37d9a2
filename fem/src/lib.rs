//! The finite-element core, one module a concept:
//! [`quadrature`] (rules on the tetrahedron and triangle), [`shape`] (the Tet10 and Tri6 shape
//! functions, their derivatives, Jacobians and tangents), [`measure`] (the tagged mesh's curved
//! volumes, areas and Jacobian ratios), [`element`] (the 10-node quadratic
//! and 4-node linear tetrahedra and their values at quadrature points), [`dofmap`] (one P2
//! velocity field over fluid ∪ wall nodes, P1 pressure on fluid vertices), [`sparsity`] (the CSR
//! pattern built once per mesh, with each element's scatter positions) and [`assembler`]
//! (parallel, deterministic assembly by element colours). [`cube`] builds structured meshes of
//! the unit cube for convergence tests.
//!
//! ```
//! use fem::{cube, dofmap::DofMap, element::{ElementValues, ReferenceValues}, quadrature::QuadratureRule};
//! use pipeline::mesh::Region;
//!
//! // The unit cube in 2³ cubes of six tetrahedra: P2 velocity on (2n+1)³ nodes, P1 pressure
//! // on (n+1)³ vertices.
//! let mesh = cube::unit_cube(2);
//! let dofs = DofMap::new(mesh.points.len(), &mesh.tets, &mesh.regions, &[Region::Fluid]);
//! assert_eq!((dofs.n_velocity(), dofs.n_pressure), (3 * 125, 27));
//!
//! // Integrated element by element, the volume is 1 and ∫ ∇·x dΩ = 3 (∇N of the P2 basis
//! // applied to the coordinates).
//! let reference = ReferenceValues::new(QuadratureRule::tet(2));
//! let mut ev = ElementValues::default();
//! let (mut volume, mut divergence) = (0.0, 0.0);
//! for t in 0..mesh.tets.len() {
//!     let nodes = mesh.tet_nodes(t);
//!     ev.reinit(&reference, &nodes).expect("a valid element");
//!     for q in 0..reference.len() {
//!         volume += ev.dx[q];
//!         let div: f64 = (0..10).map(|a| (0..3).map(|c| nodes[a][c] * ev.grad_p2[q][a][c]).sum::<f64>()).sum();
//!         divergence += div * ev.dx[q];
//!     }
//! }
//! assert!((volume - 1.0).abs() < 1e-13 && (divergence - 3.0).abs() < 1e-12);
//! ```

// Index loops over nodes and components read like the weak form; iterator chains would not.
#![allow(clippy::needless_range_loop)]

pub mod assembler;
pub mod cube;
pub mod dofmap;
pub mod element;
pub mod measure;
pub mod quadrature;
pub mod shape;
pub mod sparsity;
