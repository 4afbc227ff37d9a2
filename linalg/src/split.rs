//! The flexible wall's preconditioner (eq. 28): the monolithic matrix split into the fluid and
//! the wall, so that FGMRES runs without a factorisation of the whole FSI system.
//!
//! The unknowns split into F, the velocities of nodes in fluid elements only and every
//! pressure, and W, the velocities of the wall's nodes, the lumen's included:
//!
//! ```text
//! A = [A_FF A_FW; A_WF A_WW],
//! P⁻¹ r:  x = z (zᵀ r)/(zᵀ A z),
//!         x_F += P_F⁻¹ (r − A x)_F,
//!         x_W += A_WW⁻¹ (r − A x)_W,
//! ```
//!
//! with P_F the block preconditioner ([`crate::block::BlockTriangular`]: ILU(0) and SIMPLE's
//! Schur approximation of A_FF's own blocks) on the fluid with the lumen's velocity held, and
//! A_WW by a Cholesky factor made once. Why each piece:
//! - The wall is stiff against the fluid at the lumen (its rows' diagonal ~10⁵ the fluid's on
//!   the carotid), so from the fluid's side the lumen is nearly held, and a sweep fluid then
//!   wall converges, where the interface with the fluid (wall then fluid) is a poor split.
//! - With the lumen held, every opening's velocity imposed or held (eq. 21) leaves the fluid's
//!   pressure free by a constant: only the wall's compliance fixes it. z is that volume mode,
//!   a unit pressure with the wall's response z_W = −A_WW⁻¹ A_WF z_F, corrected on its own.
//! - The wall is linear: A_WW changes only by the fluid's share of the lumen rows, so its
//!   factor is kept for the run (the fluid's preconditioner is rebuilt for every matrix).

use crate::block::{BlockTriangular, Schur};
use crate::fgmres::Preconditioner;
use crate::ilu::Ilu0;
use crate::linear::LinearError;
use crate::vector::dot;
use cholmod::Cholesky;
use fem::sparsity::{SparsityPattern, SubMatrix};

/// Which unknowns are the fluid's (F) and which the wall's (W), ascending.
pub struct Partition {
    pub fluid: Vec<usize>,
    pub wall: Vec<usize>,
    /// The fluid's velocity unknowns: F's first ones, before its pressures.
    pub fluid_velocity: usize,
}

impl Partition {
    /// From which velocity nodes are in a wall element (`wall_node`), for `n_dofs` unknowns
    /// of which the first `3 wall_node.len()` are velocity.
    pub fn new(wall_node: &[bool], n_dofs: usize) -> Partition {
        let nv = 3 * wall_node.len();
        let (mut fluid, mut wall) = (Vec::new(), Vec::new());
        for d in 0..nv {
            if wall_node[d / 3] {
                wall.push(d);
            } else {
                fluid.push(d);
            }
        }
        let fluid_velocity = fluid.len();
        fluid.extend(nv..n_dofs);
        Partition {
            fluid,
            wall,
            fluid_velocity,
        }
    }
}

/// The preconditioner of eq. 28 for one matrix (the wall's factors from an earlier one).
pub struct WallSplit {
    partition: Partition,
    /// A_FF, and its preconditioner P_F.
    fluid_block: SubMatrix,
    fluid: BlockTriangular,
    /// A_WF.
    wall_from_fluid: SubMatrix,
    /// The Cholesky factor of A_WW's symmetric part, from the matrix it was made for.
    wall: Cholesky,
    /// The volume mode z, A z and zᵀ A z.
    volume: Vec<f64>,
    volume_image: Vec<f64>,
    volume_energy: f64,
}

impl WallSplit {
    /// For the matrix (`pattern`, `values`) split by `partition`: P_F with SIMPLE's Schur
    /// approximation of the fluid's block and block-Jacobi ILU(0) in `ilu_blocks` blocks, A_WW
    /// factored.
    pub fn new(
        pattern: &SparsityPattern,
        values: &[f64],
        partition: Partition,
        ilu_blocks: usize,
    ) -> Result<WallSplit, LinearError> {
        let (f, w) = (&partition.fluid, &partition.wall);
        let fluid_block = SubMatrix::new(pattern, values, f, f);
        let nv = partition.fluid_velocity;
        let (fp, fv) = (&fluid_block.pattern, &fluid_block.values);
        let velocity = Ilu0::block_jacobi(fp, fv, nv, ilu_blocks)?;
        let schur = Schur::simple(fp, fv, nv)?;
        let fluid = BlockTriangular::new(fp, fv, nv, velocity, schur);
        let wall_from_fluid = SubMatrix::new(pattern, values, w, f);
        let wall = wall_factor(&SubMatrix::new(pattern, values, w, w))?;
        let mut split = WallSplit {
            partition,
            fluid_block,
            fluid,
            wall_from_fluid,
            wall,
            volume: Vec::new(),
            volume_image: Vec::new(),
            volume_energy: 0.0,
        };
        split.volume_mode(pattern, values);
        Ok(split)
    }

    /// New `values` on the same pattern: P_F and the couplings follow them, the wall's factors
    /// are kept.
    pub fn refresh(
        &mut self,
        pattern: &SparsityPattern,
        values: &[f64],
    ) -> Result<(), LinearError> {
        self.fluid_block.refresh(values);
        self.fluid
            .refresh(&self.fluid_block.pattern, &self.fluid_block.values)?;
        self.wall_from_fluid.refresh(values);
        self.volume_mode(pattern, values);
        Ok(())
    }

    /// The wall's factor for A_WW of `values`.
    pub fn refactor_wall(
        &mut self,
        pattern: &SparsityPattern,
        values: &[f64],
    ) -> Result<(), LinearError> {
        let p = &self.partition;
        self.wall = wall_factor(&SubMatrix::new(pattern, values, &p.wall, &p.wall))?;
        Ok(())
    }

    /// z, A z and zᵀ A z of the volume mode.
    fn volume_mode(&mut self, pattern: &SparsityPattern, values: &[f64]) {
        let p = &self.partition;
        let mut z_fluid = vec![0.0; p.fluid.len()];
        z_fluid[p.fluid_velocity..].fill(1.0);
        let load: Vec<f64> = self
            .wall_from_fluid
            .mul(&z_fluid)
            .iter()
            .map(|b| -b)
            .collect();
        let mut z_wall = vec![0.0; load.len()];
        self.wall
            .solve_into(&load, &mut z_wall)
            .expect("a right-hand side of the wall's size");
        let mut z = vec![0.0; pattern.n];
        scatter_add(&p.fluid, &z_fluid, &mut z);
        scatter_add(&p.wall, &z_wall, &mut z);
        let mut image = vec![0.0; pattern.n];
        pattern.mul(values, &z, &mut image);
        self.volume_energy = dot(&z, &image);
        self.volume = z;
        self.volume_image = image;
    }
}

/// The Cholesky factor of the symmetric part of the wall's block A_WW, whose imposed rows
/// (identity rows) are held by clearing their columns too. Why the symmetric part: the wall's
/// own terms (13) are symmetric, and the fluid's share of the lumen rows, the only
/// unsymmetric part, is ~10⁻⁵ of them. Why the columns may go: every vector FGMRES gives the
/// preconditioner is zero on the imposed rows (its right-hand sides are, and J is the
/// identity there).
fn wall_factor(block: &SubMatrix) -> Result<Cholesky, LinearError> {
    let (pattern, a) = (&block.pattern, &block.values);
    let n = pattern.n;
    let identity: Vec<bool> = (0..n)
        .map(|r| {
            (pattern.row_ptr[r]..pattern.row_ptr[r + 1]).all(|k| {
                a[k] == if pattern.cols[k] as usize == r {
                    1.0
                } else {
                    0.0
                }
            })
        })
        .collect();
    let (mut row_ptr, mut cols, mut values) = (vec![0], Vec::new(), Vec::new());
    for r in 0..n {
        for k in pattern.row_ptr[r]..pattern.row_ptr[r + 1] {
            let c = pattern.cols[k] as usize;
            if c < r || (identity[r] || identity[c]) && c != r {
                continue;
            }
            let transposed = pattern.position(c, r).map_or(0.0, |t| a[t]);
            cols.push(c as u32);
            values.push(if identity[r] {
                1.0
            } else {
                0.5 * (a[k] + transposed)
            });
        }
        row_ptr.push(cols.len());
    }
    Ok(Cholesky::new(n, &row_ptr, &cols, &values)?)
}

/// x[dofs[k]] += y[k].
fn scatter_add(dofs: &[usize], y: &[f64], x: &mut [f64]) {
    for (&d, y) in dofs.iter().zip(y) {
        x[d] += y;
    }
}

impl Preconditioner for WallSplit {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        let p = &self.partition;
        let alpha = dot(&self.volume, r) / self.volume_energy;
        let after_volume = |d: usize| r[d] - alpha * self.volume_image[d];
        let r_fluid: Vec<f64> = p.fluid.iter().map(|&d| after_volume(d)).collect();
        let mut x_fluid = vec![0.0; p.fluid.len()];
        self.fluid.apply(&r_fluid, &mut x_fluid);
        let coupled = self.wall_from_fluid.mul(&x_fluid);
        let r_wall: Vec<f64> = p
            .wall
            .iter()
            .zip(&coupled)
            .map(|(&d, c)| after_volume(d) - c)
            .collect();
        let mut x_wall = vec![0.0; r_wall.len()];
        self.wall
            .solve_into(&r_wall, &mut x_wall)
            .expect("a right-hand side of the wall's size");
        for (z, v) in z.iter_mut().zip(&self.volume) {
            *z = alpha * v;
        }
        scatter_add(&p.fluid, &x_fluid, z);
        scatter_add(&p.wall, &x_wall, z);
    }
}
