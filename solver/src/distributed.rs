//! The solve on several MPI ranks (the `mpi` feature; docs/distributed.md): PETSc's parallel
//! matrices, vectors and Krylov solvers under the same [`LinearSolver`] interface as the
//! serial strategies.
//!
//! Every rank reads the mesh and holds the whole state; it owns one slab of the unknowns
//! ([`Layout`]), assembles only the elements that touch its rows (its own, and the layer of
//! its neighbours' that borders them: [`fem::assembler::Scatter::restrict`]) and passes those
//! rows to PETSc, which solves the distributed system; the correction comes back to every
//! rank whole. What the serial run computes once per step on the whole state (the mesh's
//! extension, the boundary's flows, the time update) each rank computes alike.

use crate::strategy::FactorAge;
use crate::system::FlowSystem;
use fem::sparsity::SparsityPattern;
use linalg::{LinearError, LinearSolver, Operator};
use petsc::{Gather, Ksp, Local, Matrix, Shell, Vector};
use pipeline::case::LinearMethod;

/// FGMRES restart and iteration cap, as the serial strategies'.
const RESTART: &str = "200";
const MAX_LINEAR: usize = 2000;

/// Which rank owns each unknown, and its index in PETSc's numbering (the ranks' rows in turn).
#[derive(Debug, Clone)]
pub struct Layout {
    /// PETSc's index of each unknown.
    pub global: Vec<i32>,
    /// The unknown at each PETSc index.
    pub order: Vec<usize>,
    /// This rank's PETSc indices are `start..start + rows`.
    pub start: usize,
    pub rows: usize,
    /// Whether this rank owns each unknown.
    pub owned: Vec<bool>,
    /// The velocity unknowns (first in our numbering), the rest pressure.
    pub n_velocity: usize,
}

impl Layout {
    /// Rank `rank` of `size`, given the rank of each velocity node and of each pressure
    /// unknown. PETSc numbers the ranks' unknowns in turn, each rank's velocity then its
    /// pressure, in our (banded) order within.
    pub fn from_owners(
        velocity_owner: &[usize],
        pressure_owner: &[usize],
        rank: usize,
        size: usize,
    ) -> Layout {
        let n_velocity = 3 * velocity_owner.len();
        let n = n_velocity + pressure_owner.len();
        let mut order = Vec::with_capacity(n);
        let (mut start, mut rows) = (0, 0);
        for r in 0..size {
            let first = order.len();
            for (a, _) in velocity_owner.iter().enumerate().filter(|(_, o)| **o == r) {
                order.extend(3 * a..3 * a + 3);
            }
            for (k, _) in pressure_owner.iter().enumerate().filter(|(_, o)| **o == r) {
                order.push(n_velocity + k);
            }
            if r == rank {
                (start, rows) = (first, order.len() - first);
            }
        }
        let mut global = vec![0; n];
        let mut owned = vec![false; n];
        for (k, &d) in order.iter().enumerate() {
            global[d] = k as i32;
            owned[d] = (start..start + rows).contains(&k);
        }
        Layout {
            global,
            order,
            start,
            rows,
            owned,
            n_velocity,
        }
    }

    /// Slabs: rank r owns the r-th of `size` contiguous ranges of the velocity nodes and the
    /// r-th of the pressure unknowns. In the banded (reverse Cuthill–McKee) order each is a
    /// slab of the mesh, the pressure vertices in their velocity nodes' order, so a rank's
    /// velocity and pressure lie together; but its border is a cross-section of the mesh
    /// whatever the rank's share.
    pub fn slabs(n_velocity: usize, n_pressure: usize, rank: usize, size: usize) -> Layout {
        let nodes = n_velocity / 3;
        let velocity: Vec<usize> = (0..nodes).map(|a| a * size / nodes.max(1)).collect();
        let pressure: Vec<usize> = (0..n_pressure)
            .map(|k| k * size / n_pressure.max(1))
            .collect();
        Layout::from_owners(&velocity, &pressure, rank, size)
    }

    /// The part (of `parts`) of each of `system`'s velocity nodes by PT-Scotch (through
    /// PETSc's MatPartitioning), on the graph of the nodes that share an element. Every rank
    /// gives its slab of the graph and gets the whole partition back.
    pub fn partition(system: &FlowSystem, parts: usize) -> Result<Vec<usize>, String> {
        let (pattern, nv) = (&system.pattern, system.dofs.n_velocity());
        let nodes = nv / 3;
        let world = petsc::world().ok_or("PETSc is not initialised")?;
        let first = nodes * world.rank / world.size;
        let last = nodes * (world.rank + 1) / world.size;
        let (mut ptr, mut adj) = (vec![0i32], Vec::new());
        for a in first..last {
            let row = 3 * a;
            let columns = &pattern.cols[pattern.row_ptr[row]..pattern.row_ptr[row + 1]];
            adj.extend(
                columns
                    .iter()
                    .map(|&c| c as usize)
                    .filter(|&c| c < nv && c % 3 == 0 && c / 3 != a)
                    .map(|c| (c / 3) as i32),
            );
            ptr.push(adj.len() as i32);
        }
        let local = petsc::partition(nodes, &ptr, &adj, parts).map_err(|e| e.to_string())?;
        let mut owner = vec![0.0; nodes];
        for (a, p) in (first..last).zip(local) {
            owner[a] = p as f64;
        }
        world.sum(&mut owner).map_err(|e| e.to_string())?;
        Ok(owner.into_iter().map(|p| p as usize).collect())
    }

    /// The layout of `system` for rank `rank` of `size`: its velocity nodes partitioned by
    /// PT-Scotch ([`Layout::partition`]), each pressure unknown with its vertex; or, with the
    /// PETSc option `-fsi_partition slabs`, [`Layout::slabs`].
    pub fn of(system: &FlowSystem, rank: usize, size: usize) -> Result<Layout, String> {
        let (nv, np) = (system.dofs.n_velocity(), system.dofs.n_pressure);
        match petsc::option("-fsi_partition")
            .map_err(|e| e.to_string())?
            .as_deref()
        {
            Some("slabs") => return Ok(Layout::slabs(nv, np, rank, size)),
            None | Some("ptscotch") => {}
            Some(other) => {
                return Err(format!(
                    "PETSc option -fsi_partition: {other}; expected ptscotch or slabs"
                ))
            }
        }
        let velocity = match size {
            1 => vec![0; nv / 3],
            _ => Layout::partition(system, size)?,
        };
        Ok(Layout::with_nodes(system, &velocity, rank, size))
    }

    /// The layout of `system` with its velocity nodes on the ranks `velocity`, each pressure
    /// unknown on its vertex's rank.
    pub fn with_nodes(system: &FlowSystem, velocity: &[usize], rank: usize, size: usize) -> Layout {
        let dofs = &system.dofs;
        let mut pressure = vec![0; dofs.n_pressure];
        for (n, &k) in dofs.pressure_node.iter().enumerate() {
            if k != fem::dofmap::NONE {
                pressure[k as usize] = velocity[dofs.velocity_node[n] as usize];
            }
        }
        Layout::from_owners(velocity, &pressure, rank, size)
    }

    /// This rank's unknowns in PETSc's order.
    pub fn local(&self) -> &[usize] {
        &self.order[self.start..self.start + self.rows]
    }

    /// This rank's entries of `whole` (our numbering) into `local`, in PETSc's order.
    pub fn take_local(&self, whole: &[f64], local: &mut Vec<f64>) {
        local.clear();
        local.extend(self.local().iter().map(|&d| whole[d]));
    }

    /// A whole vector in PETSc's order (`petsc`) into our numbering (`ours`).
    pub fn unpermute(&self, petsc: &[f64], ours: &mut [f64]) {
        for (&v, &d) in petsc.iter().zip(&self.order) {
            ours[d] = v;
        }
    }

    /// The unknowns a rank needs but does not own: the other ranks' columns in its rows
    /// (what a ghost exchange of the iterate would carry), on `pattern`.
    pub fn ghosts(&self, pattern: &SparsityPattern) -> usize {
        let mut ghost = vec![false; self.global.len()];
        for &d in self.local() {
            for &c in &pattern.cols[pattern.row_ptr[d]..pattern.row_ptr[d + 1]] {
                ghost[c as usize] |= !self.owned[c as usize];
            }
        }
        ghost.iter().filter(|g| **g).count()
    }
}

/// Σ over the ranks, in place (for the residual's norm on the rows each owns).
pub fn sum_over_ranks(x: &mut [f64]) {
    petsc::world()
        .expect("PETSc initialised before a distributed solve")
        .sum(x)
        .unwrap_or_else(|e| panic!("{e}"));
}

/// How a distributed solve preconditions.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    /// MUMPS's LU of each matrix (`direct`).
    Direct,
    /// MUMPS's LU of an earlier matrix under FGMRES, refactored when it stops paying
    /// (`frozen-lu`, and `iterative` with a flexible wall, as in the serial run).
    Frozen,
    /// FGMRES with PETSc's fieldsplit, the serial block preconditioner's counterpart: upper
    /// block triangular, the velocity block by block-Jacobi ILU(0) (a block per rank), the
    /// Schur complement by B diag(A)⁻¹ Bᵀ under hypre's BoomerAMG (`iterative` on a rigid
    /// wall).
    Fieldsplit,
    /// FGMRES with the fluid–wall split's counterpart (eq. 28): the volume mode's correction,
    /// then a multiplicative fieldsplit, the fluid (its velocity and every pressure) by the
    /// rigid wall's fieldsplit on it, then the wall's velocity by MUMPS's LU of its block,
    /// kept while the time step is (`split`).
    Split,
}

/// The strategy a distributed run uses for the (serial) `method`, or why there is none.
pub fn kind_of(method: LinearMethod) -> Result<&'static str, String> {
    Ok(kind(method)?.1)
}

fn kind(method: LinearMethod) -> Result<(Kind, &'static str), String> {
    match method {
        LinearMethod::Direct => Ok((Kind::Direct, "PETSc: MUMPS LU")),
        LinearMethod::FrozenLu => Ok((Kind::Frozen, "PETSc: FGMRES on frozen MUMPS LU")),
        LinearMethod::Iterative => Ok((
            Kind::Fieldsplit,
            "PETSc: FGMRES, fieldsplit (ILU(0) velocity, BoomerAMG Schur)",
        )),
        LinearMethod::Split => Ok((
            Kind::Split,
            "PETSc: FGMRES, fluid–wall split (volume mode, fieldsplit fluid, MUMPS LU wall)",
        )),
    }
}

/// One rank's part of every solve of a run: the PETSc matrix of its rows (pattern fixed, values
/// refreshed per solve), the right-hand side and solution vectors, and the Krylov solvers.
pub struct Distributed {
    kind: Kind,
    layout: Layout,
    /// This rank's rows in PETSc's numbering: row indices, row starts, columns.
    rows: Vec<i32>,
    row_ptr: Vec<i32>,
    cols: Vec<i32>,
    /// Each local entry's position in the serial pattern's values.
    positions: Vec<usize>,
    buffer: Vec<f64>,
    matrix: Matrix,
    shell: Shell,
    b: Vector,
    x: Vector,
    gather: Gather,
    /// The solver of `solve` (the matrix itself) and of `solve_with` (a matrix-free operator).
    plain: Option<(Ksp, FactorAge)>,
    coupled: Option<(Ksp, FactorAge)>,
    /// The fluid's and the wall's unknowns of this rank (PETSc's numbering), of `Kind::Split`.
    fluid_rows: Vec<i32>,
    wall_rows: Vec<i32>,
    tol: f64,
    iterations: usize,
    mass_weight: f64,
}

impl Distributed {
    /// The solver for `method` on `system`'s pattern, laid out by `layout`.
    pub fn new(
        method: LinearMethod,
        system: &FlowSystem,
        layout: Layout,
    ) -> Result<Distributed, String> {
        let (kind, _) = kind(method)?;
        let fail = |e: petsc::Error| e.to_string();
        let pattern = &system.pattern;
        let n = pattern.n;
        let (mut rows, mut row_ptr, mut cols, mut positions) =
            (Vec::new(), vec![0i32], Vec::new(), Vec::new());
        let (mut diagonal, mut off_diagonal) = (Vec::new(), Vec::new());
        let local_range = layout.start..layout.start + layout.rows;
        for &d in layout.local() {
            rows.push(layout.global[d]);
            let (mut on, mut off) = (0, 0);
            for k in pattern.row_ptr[d]..pattern.row_ptr[d + 1] {
                let c = layout.global[pattern.cols[k] as usize];
                cols.push(c);
                positions.push(k);
                match local_range.contains(&(c as usize)) {
                    true => on += 1,
                    false => off += 1,
                }
            }
            row_ptr.push(cols.len() as i32);
            diagonal.push(on);
            off_diagonal.push(off);
        }
        let m = layout.rows;
        let matrix = Matrix::new(m, n, &diagonal, &off_diagonal).map_err(fail)?;
        let b = Vector::new(m, n).map_err(fail)?;
        let x = Vector::new(m, n).map_err(fail)?;
        let gather = Gather::new(&x, n).map_err(fail)?;
        let shell = Shell::new(m, n).map_err(fail)?;
        if kind == Kind::Fieldsplit {
            for (name, value) in [
                ("-pc_fieldsplit_type", "schur"),
                ("-pc_fieldsplit_schur_fact_type", "upper"),
                ("-pc_fieldsplit_schur_precondition", "selfp"),
                ("-fieldsplit_u_ksp_type", "preonly"),
                ("-fieldsplit_u_pc_type", "bjacobi"),
                ("-fieldsplit_u_sub_pc_type", "ilu"),
                ("-fieldsplit_p_ksp_type", "preonly"),
                ("-fieldsplit_p_pc_type", "hypre"),
            ] {
                petsc::option_default(name, value).map_err(fail)?;
            }
        }
        if kind == Kind::Split {
            // The fieldsplit is the second of the composite's preconditioners (`sub_1_`).
            for (name, value) in [
                ("-sub_1_pc_fieldsplit_type", "multiplicative"),
                ("-sub_1_fieldsplit_f_ksp_type", "preonly"),
                ("-sub_1_fieldsplit_f_pc_fieldsplit_type", "schur"),
                ("-sub_1_fieldsplit_f_pc_fieldsplit_schur_fact_type", "upper"),
                (
                    "-sub_1_fieldsplit_f_pc_fieldsplit_schur_precondition",
                    "selfp",
                ),
                ("-sub_1_fieldsplit_f_fieldsplit_u_ksp_type", "preonly"),
                ("-sub_1_fieldsplit_f_fieldsplit_u_pc_type", "bjacobi"),
                ("-sub_1_fieldsplit_f_fieldsplit_u_sub_pc_type", "ilu"),
                ("-sub_1_fieldsplit_f_fieldsplit_p_ksp_type", "preonly"),
                ("-sub_1_fieldsplit_f_fieldsplit_p_pc_type", "hypre"),
                ("-sub_1_fieldsplit_w_ksp_type", "preonly"),
                ("-sub_1_fieldsplit_w_pc_type", "lu"),
                ("-sub_1_fieldsplit_w_pc_factor_mat_solver_type", "mumps"),
                // The wall is linear: its block changes only by the fluid's share of the
                // lumen rows, so its factor is kept while the time step is (as the serial
                // split's).
                ("-sub_1_fieldsplit_w_ksp_reuse_preconditioner", "true"),
            ] {
                petsc::option_default(name, value).map_err(fail)?;
            }
        }
        let (mut fluid_rows, mut wall_rows) = (Vec::new(), Vec::new());
        for &d in layout.local() {
            let wall = d < layout.n_velocity && system.wall_node[d / 3];
            match wall {
                true => wall_rows.push(layout.global[d]),
                false => fluid_rows.push(layout.global[d]),
            }
        }
        petsc::option_default("-ksp_gmres_restart", RESTART).map_err(fail)?;
        Ok(Distributed {
            kind,
            buffer: vec![0.0; cols.len()],
            layout,
            rows,
            row_ptr,
            cols,
            positions,
            matrix,
            shell,
            b,
            x,
            gather,
            plain: None,
            coupled: None,
            fluid_rows,
            wall_rows,
            tol: 1e-12,
            iterations: 0,
            mass_weight: 0.0,
        })
    }

    /// Refill the PETSc matrix with this rank's rows of `values`.
    fn fill(&mut self, values: &[f64]) -> Result<(), LinearError> {
        for (v, &k) in self.buffer.iter_mut().zip(&self.positions) {
            *v = values[k];
        }
        Ok(self
            .matrix
            .set_rows(&self.rows, &self.row_ptr, &self.cols, &self.buffer)?)
    }

    /// Whether the fluid's block of the matrix `values` leaves the pressure free by a constant:
    /// Bᵀ1 zero on every fluid velocity row (to 1e-10 of the rows' largest |B|1), as when every
    /// opening's velocity is imposed or held with the lumen held (docs/fsi.md, the split).
    fn pressure_free(&self, values: &[f64]) -> Result<bool, LinearError> {
        let (mut sum, mut size) = (0.0f64, 0.0f64);
        for (i, &g) in self.rows.iter().enumerate() {
            let d = self.layout.order[g as usize];
            if d >= self.layout.n_velocity || self.wall_rows.binary_search(&g).is_ok() {
                continue;
            }
            let (mut s, mut a) = (0.0, 0.0);
            for k in self.row_ptr[i] as usize..self.row_ptr[i + 1] as usize {
                if self.layout.order[self.cols[k] as usize] >= self.layout.n_velocity {
                    let v = values[self.positions[k]];
                    (s, a) = (s + v, a + v.abs());
                }
            }
            (sum, size) = (sum.max(s.abs()), size.max(a));
        }
        let mut largest = [sum, size];
        petsc::world()
            .expect("PETSc initialised before a distributed solve")
            .max(&mut largest)?;
        Ok(largest[0] <= 1e-10 * largest[1])
    }

    /// A new Krylov solver of this kind; `operator` says whether it applies an operator other
    /// than the preconditioning matrix (then FGMRES even for a direct solve).
    fn krylov(&self, operator: bool) -> Result<Ksp, LinearError> {
        let (ksp_type, pc_type, package) = match (self.kind, operator) {
            (Kind::Direct, false) => ("preonly", "lu", Some("mumps")),
            (Kind::Direct | Kind::Frozen, _) => ("fgmres", "lu", Some("mumps")),
            (Kind::Fieldsplit, _) => ("fgmres", "fieldsplit", None),
            (Kind::Split, _) => ("fgmres", "composite", None),
        };
        let mut ksp = Ksp::new(ksp_type, pc_type, package, self.tol, MAX_LINEAR)?;
        let layout = &self.layout;
        match self.kind {
            Kind::Fieldsplit => {
                let (mut u_rows, mut p_rows) = (Vec::new(), Vec::new());
                for &d in layout.local() {
                    match d < layout.n_velocity {
                        true => u_rows.push(layout.global[d]),
                        false => p_rows.push(layout.global[d]),
                    }
                }
                ksp.fields(("u", &u_rows), ("p", &p_rows))?;
            }
            Kind::Split => {
                // The fluid's block numbers its rows by the ranks' fluid unknowns in turn,
                // each rank's velocity before its pressure (PETSc's order within the rank).
                let world = petsc::world().expect("PETSc initialised before a distributed solve");
                let mut counts = vec![0.0; world.size];
                counts[world.rank] = self.fluid_rows.len() as f64;
                world.sum(&mut counts)?;
                let first = counts[..world.rank].iter().sum::<f64>() as i32;
                let velocity = self
                    .fluid_rows
                    .iter()
                    .filter(|&&g| layout.order[g as usize] < layout.n_velocity)
                    .count() as i32;
                let all = first + self.fluid_rows.len() as i32;
                let u: Vec<i32> = (first..first + velocity).collect();
                let p: Vec<i32> = (first + velocity..all).collect();
                let unit: Vec<f64> = layout
                    .local()
                    .iter()
                    .map(|&d| f64::from(u8::from(d >= layout.n_velocity)))
                    .collect();
                let pinned = (world.rank == 0 && !p.is_empty()).then_some(p[0]);
                ksp.split((&self.fluid_rows, &self.wall_rows), (&u, &p), &unit, pinned)?;
            }
            Kind::Direct | Kind::Frozen => {}
        }
        Ok(ksp)
    }

    /// The whole of `x` on every rank, in our numbering.
    fn gather_whole(&mut self) -> Result<Vec<f64>, LinearError> {
        let n = self.layout.global.len();
        let (mut all, mut x) = (vec![0.0; n], vec![0.0; n]);
        self.gather.gather(&self.x, &mut all)?;
        self.layout.unpermute(&all, &mut x);
        Ok(x)
    }

    /// Solve with the kept solver of `coupled` (made if there is none), reusing its factors
    /// while they pay, with `product` the operator when it is not the matrix.
    fn run(
        &mut self,
        values: &[f64],
        rhs: &[f64],
        product: Option<&Operator>,
    ) -> Result<Vec<f64>, LinearError> {
        self.fill(values)?;
        let mut local = Vec::new();
        self.layout.take_local(rhs, &mut local);
        self.b.write(&local)?;
        let coupled = product.is_some();
        let kept = match coupled {
            true => self.coupled.take(),
            false => self.plain.take(),
        };
        let (mut ksp, mut age) = match kept {
            Some(k) => k,
            None => (self.krylov(coupled)?, FactorAge::default()),
        };
        ksp.set_tolerance(self.tol)?;
        if self.kind == Kind::Split {
            ksp.pin(self.pressure_free(values)?)?;
        }
        // Frozen factors: the preconditioner of an earlier matrix while it pays.
        let reuse = self.kind == Kind::Frozen && age.solves > 0 && !age.stale;
        let mut solved = self.solve_once(&mut ksp, product, reuse)?;
        if solved.reason <= 0 && reuse {
            // Too stale to converge: refactor and solve again.
            age = FactorAge::default();
            solved = self.solve_once(&mut ksp, product, false)?;
        }
        if !reuse {
            age = FactorAge::default();
        }
        let result = match solved.reason > 0 {
            true => {
                self.iterations = solved.iterations.max(1);
                age.record(solved.iterations);
                self.gather_whole()
            }
            false => {
                // PETSc gives the residual's norm; the error states it relative to ‖b‖.
                let mut b = [local.iter().map(|v| v * v).sum::<f64>()];
                sum_over_ranks(&mut b);
                Err(LinearError::NotConverged {
                    residual: solved.residual / b[0].sqrt().max(f64::MIN_POSITIVE),
                    iterations: solved.iterations,
                })
            }
        };
        match coupled {
            true => self.coupled = Some((ksp, age)),
            false => self.plain = Some((ksp, age)),
        }
        result
    }

    fn solve_once(
        &mut self,
        ksp: &mut Ksp,
        product: Option<&Operator>,
        reuse: bool,
    ) -> Result<petsc::Solved, LinearError> {
        let Some(operator) = product else {
            return Ok(ksp.solve(&self.matrix, reuse, &self.b, &mut self.x)?);
        };
        let (layout, gather) = (&self.layout, &self.gather);
        let n = layout.global.len();
        // The products' work vectors, once per solve: gathered, ours, Op x, this rank's rows.
        let work = std::cell::RefCell::new((vec![0.0; n], vec![0.0; n], vec![0.0; n], Vec::new()));
        // y = Op x: x gathered whole to every rank, Op applied there, this rank's rows kept.
        let apply = |x: &Local, y: &mut Local| -> bool {
            let (all, whole, out, local) = &mut *work.borrow_mut();
            if gather.gather_local(x, all).is_err() {
                return false;
            }
            layout.unpermute(all, whole);
            operator(whole, out);
            layout.take_local(out, local);
            y.write(local).is_ok()
        };
        Ok(ksp.solve_shell(
            &self.shell,
            &apply,
            &self.matrix,
            reuse,
            &self.b,
            &mut self.x,
        )?)
    }
}

impl LinearSolver for Distributed {
    fn solve(
        &mut self,
        _pattern: &SparsityPattern,
        values: &[f64],
        rhs: &[f64],
    ) -> Result<Vec<f64>, LinearError> {
        self.run(values, rhs, None)
    }

    fn solve_with(
        &mut self,
        _pattern: &SparsityPattern,
        values: &[f64],
        operator: &Operator,
        rhs: &[f64],
    ) -> Result<Vec<f64>, LinearError> {
        self.run(values, rhs, Some(operator))
    }

    fn iterations(&self) -> usize {
        self.iterations
    }

    fn set_tolerance(&mut self, tolerance: f64) {
        self.tol = tolerance;
    }

    fn renew(&mut self, mass_weight: f64) {
        for (_, age) in self.plain.iter_mut().chain(self.coupled.iter_mut()) {
            age.stale = true;
        }
        // The split's wall factor holds for one time step's weights (as the serial split's).
        if self.kind == Kind::Split && mass_weight != self.mass_weight {
            self.mass_weight = mass_weight;
            self.forget();
        }
    }

    fn forget(&mut self) {
        (self.plain, self.coupled) = (None, None);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every unknown has one owner; PETSc's numbering is a permutation; each rank's velocity
    /// rows are whole nodes.
    #[test]
    fn the_ranks_share_the_unknowns_out() {
        let (nv, np) = (3 * 101, 37);
        let layouts: Vec<Layout> = (0..3).map(|r| Layout::slabs(nv, np, r, 3)).collect();
        for d in 0..nv + np {
            assert_eq!(
                layouts.iter().filter(|l| l.owned[d]).count(),
                1,
                "unknown {d}"
            );
            assert!(layouts.iter().all(|l| l.global == layouts[0].global));
        }
        let mut seen = layouts[0].global.clone();
        seen.sort_unstable();
        assert!(seen.iter().enumerate().all(|(k, &g)| g as usize == k));
        let starts: Vec<usize> = layouts.iter().map(|l| l.start).collect();
        assert_eq!(starts[0], 0);
        for l in &layouts {
            assert!(l.local().iter().all(|&d| l.owned[d]));
            let velocity = l.local().iter().filter(|&&d| d < nv).count();
            assert_eq!(velocity % 3, 0);
        }
    }
}
