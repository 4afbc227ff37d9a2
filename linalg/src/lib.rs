//! The linear algebra of the solves, below the solver that chooses among them.
//!
//! Its modules, from the bottom up, each using only those before it (the crate's face is the
//! items re-exported here):
//! - `vector`: dot products and updates that give the same bits for any thread count;
//! - `linear`: the [`LinearSolver`] interface, the operator it inverts, a [`Coupling`] added to
//!   a sparse matrix, and [`LinearError`];
//! - `fgmres`: right-preconditioned flexible GMRES(m) and the [`Preconditioner`] it takes;
//! - `lu`: UMFPACK's sparse LU, kept for repeated solves ([`LuFactor`]) or fresh per solve
//!   ([`DirectLu`], the reference every iterative solver is tested against);
//! - `ilu`: ILU(0), scalar or in 3 × 3 node blocks, whole or block Jacobi;
//! - `block`: the block upper-triangular preconditioner of the saddle-point system and its
//!   Schur approximations (docs/method.md eq. 28's fluid block);
//! - `split`: the flexible wall's fluid–wall split (eq. 28), the wall by CHOLMOD.
//!
//! ```
//! use fem::sparsity::SparsityPattern;
//! use linalg::{DirectLu, Fgmres, Ilu0, LinearSolver};
//!
//! // A tridiagonal system, by FGMRES on ILU(0) (exact here: no fill is lost) and by the LU.
//! let n: usize = 5;
//! let (mut row_ptr, mut cols, mut values) = (vec![0], vec![], vec![]);
//! for r in 0..n {
//!     for c in r.saturating_sub(1)..(r + 2).min(n) {
//!         cols.push(c as u32);
//!         values.push(if r == c { 4.0 } else { -1.0 });
//!     }
//!     row_ptr.push(cols.len());
//! }
//! let pattern = SparsityPattern { n, row_ptr, cols };
//! let b = vec![1.0; n];
//! let mut fgmres = Fgmres {
//!     preconditioner: Ilu0::new(&pattern, &values, n).unwrap(),
//!     restart: 10,
//!     tol: 1e-12,
//!     max_iterations: 10,
//!     iterations: 0,
//! };
//! let x = fgmres.solve(&pattern, &values, &b).unwrap();
//! let exact = DirectLu::default().solve(&pattern, &values, &b).unwrap();
//! assert_eq!(fgmres.iterations, 1);
//! assert!(x.iter().zip(&exact).all(|(a, e)| (a - e).abs() < 1e-12));
//! ```

// Index loops over rows and nodes read like the algorithms; iterator chains would not.
#![allow(clippy::needless_range_loop)]

mod block;
mod fgmres;
mod ilu;
mod linear;
mod lu;
mod split;
mod vector;

pub use block::{BlockTriangular, Schur, SimpleSchur};
pub use fgmres::{Fgmres, Preconditioner};
pub use ilu::Ilu0;
pub use linear::{coupled_product, Coupling, LinearError, LinearSolver, Operator};
pub use lu::{DirectLu, LuFactor};
pub use split::{Partition, WallSplit};
pub use vector::dot;
