//! Parallel assembly without atomics: elements are coloured so that no two of one colour share
//! a node, hence an unknown, hence a matrix row; the elements of a colour are assembled in
//! parallel into disjoint rows, and the colours in order, so every entry is summed in the same
//! order on every run (bit-for-bit reproducible results).
//!
//! [`Assembler::assemble`] finds each entry's place in the pattern by searching its row.
//! [`Assembler::assemble_with`] takes the places from a [`Scatter`] computed once per mesh and
//! pattern, gives the kernel per-thread scratch (element values), and replaces the colours by
//! row ownership, for memory locality: the elements are sorted by their lowest unknown (with
//! banded numbering, a sweep through the domain), each row belongs to the part of that order
//! where it is first touched, and each part, in parallel, computes every element that touches
//! its rows, in the sorted order, adding only its own rows. Every entry still receives its
//! contributions in one fixed order — the sorted element order, whatever the number of parts
//! or threads — so the results are the same bits on every run; the price is that the elements
//! on the parts' borders are computed by both parts (a few per cent).

use crate::sparsity::SparsityPattern;
use rayon::prelude::*;

/// One element's contribution: its unknowns, its dense matrix (row-major) and vector.
#[derive(Debug, Clone, Default)]
pub struct LocalSystem {
    pub dofs: Vec<usize>,
    pub matrix: Vec<f64>,
    pub rhs: Vec<f64>,
}

impl LocalSystem {
    /// Size the buffers for `n` unknowns, zeroed.
    pub fn reset(&mut self, n: usize) {
        self.matrix.clear();
        self.matrix.resize(n * n, 0.0);
        self.rhs.clear();
        self.rhs.resize(n, 0.0);
    }

    /// The matrix entry of local unknowns (`row`, `col`) (row-major, sized by [`Self::reset`]).
    pub fn entry(&mut self, row: usize, col: usize) -> &mut f64 {
        let n = self.rhs.len();
        &mut self.matrix[row * n + col]
    }
}

/// Each element's unknowns and the value-array position of each entry of its dense local
/// matrix (row-major) in one [`SparsityPattern`]: computed once per mesh and pattern
/// (4 bytes an entry: 4.5 MB per thousand 34-unknown elements).
#[derive(Debug, Clone)]
pub struct Scatter {
    n: usize,
    nnz: usize,
    dof_ptr: Vec<usize>,
    dofs: Vec<u32>,
    pos_ptr: Vec<usize>,
    positions: Vec<u32>,
    /// The elements each part computes, in the sorted order.
    parts: Vec<Vec<u32>>,
    /// The part each row belongs to.
    owner: Vec<u32>,
}

impl Scatter {
    /// `element_dofs(e, out)` lists the unknowns of element e, as for
    /// [`SparsityPattern::from_elements`] (an empty list: the element is skipped). Panics if an
    /// entry is not in the pattern or the pattern has 2³² nonzeros or more.
    pub fn new(
        pattern: &SparsityPattern,
        n_elements: usize,
        element_dofs: impl Fn(usize, &mut Vec<usize>) + Sync,
    ) -> Scatter {
        assert!(
            pattern.nnz() < u32::MAX as usize,
            "pattern too large for u32 positions"
        );
        let (mut dof_ptr, mut pos_ptr) = (vec![0], vec![0]);
        let mut dofs = Vec::new();
        let mut out = Vec::new();
        for e in 0..n_elements {
            element_dofs(e, &mut out);
            dofs.extend(out.iter().map(|&d| d as u32));
            dof_ptr.push(dofs.len());
            pos_ptr.push(pos_ptr[e] + out.len() * out.len());
        }
        // Positions of blocks of elements in parallel, each row by one merge of its sorted
        // columns against the element's unknowns in sorted order.
        const BLOCK: usize = 256;
        let blocks: Vec<Vec<u32>> = (0..n_elements.div_ceil(BLOCK))
            .into_par_iter()
            .map(|b| {
                let range = b * BLOCK..((b + 1) * BLOCK).min(n_elements);
                let mut out = Vec::with_capacity(pos_ptr[range.end] - pos_ptr[range.start]);
                let mut order: Vec<usize> = Vec::new();
                let mut row_pos: Vec<u32> = Vec::new();
                for e in range {
                    let d = &dofs[dof_ptr[e]..dof_ptr[e + 1]];
                    order.clear();
                    order.extend(0..d.len());
                    order.sort_unstable_by_key(|&j| d[j]);
                    for &r in d {
                        let (s, end) =
                            (pattern.row_ptr[r as usize], pattern.row_ptr[r as usize + 1]);
                        let row = &pattern.cols[s..end];
                        row_pos.clear();
                        row_pos.resize(d.len(), 0);
                        let mut k = 0;
                        for &j in &order {
                            while k < row.len() && row[k] < d[j] {
                                k += 1;
                            }
                            assert!(k < row.len() && row[k] == d[j], "entry in the pattern");
                            row_pos[j] = (s + k) as u32;
                        }
                        out.extend_from_slice(&row_pos);
                    }
                }
                out
            })
            .collect();
        let positions = blocks.concat();
        // Row ownership: elements sorted by their lowest unknown, cut into parts of equal
        // element count (two per thread, for balance); a row belongs to the part of the
        // first element that touches it; a part computes every element touching its rows.
        let mut order: Vec<u32> = (0..n_elements as u32)
            .filter(|&e| dof_ptr[e as usize + 1] > dof_ptr[e as usize])
            .collect();
        let lowest = |e: u32| {
            dofs[dof_ptr[e as usize]..dof_ptr[e as usize + 1]]
                .iter()
                .min()
                .copied()
        };
        order.sort_by_key(|&e| (lowest(e), e));
        let n_parts = (2 * rayon::current_num_threads()).clamp(1, order.len().max(1));
        let mut owner = vec![u32::MAX; pattern.n];
        let mut parts: Vec<Vec<u32>> = vec![Vec::new(); n_parts];
        let mut touched = Vec::new();
        for (k, &e) in order.iter().enumerate() {
            let part = (k * n_parts / order.len()) as u32;
            touched.clear();
            for &r in &dofs[dof_ptr[e as usize]..dof_ptr[e as usize + 1]] {
                let o = &mut owner[r as usize];
                if *o == u32::MAX {
                    *o = part;
                }
                touched.push(*o);
            }
            touched.sort_unstable();
            touched.dedup();
            for &p in &touched {
                parts[p as usize].push(e);
            }
        }
        Scatter {
            n: pattern.n,
            nnz: pattern.nnz(),
            dof_ptr,
            dofs,
            pos_ptr,
            positions,
            parts,
            owner,
        }
    }

    /// Keep only the rows where `owned` is true (one rank's of a distributed system): the
    /// assembly then computes the elements that touch them, the rank's own and the layer of
    /// its neighbours' that border them, and writes those rows alone, with the same sums in
    /// the same order as the whole system's.
    pub fn restrict(&mut self, owned: &[bool]) {
        assert_eq!(owned.len(), self.n);
        for (o, &keep) in self.owner.iter_mut().zip(owned) {
            if !keep {
                *o = u32::MAX;
            }
        }
        let (dof_ptr, dofs, owner) = (&self.dof_ptr, &self.dofs, &self.owner);
        for (part, elements) in self.parts.iter_mut().enumerate() {
            elements.retain(|&e| {
                let e = e as usize;
                dofs[dof_ptr[e]..dof_ptr[e + 1]]
                    .iter()
                    .any(|&r| owner[r as usize] == part as u32)
            });
        }
    }

    /// The elements an assembly computes (with the parts' borders counted twice).
    pub fn computed(&self) -> usize {
        self.parts.iter().map(Vec::len).sum()
    }

    /// Element computations per assembly over elements: above 1 by the elements that border
    /// two parts.
    pub fn duplication(&self) -> f64 {
        let computed: usize = self.parts.iter().map(Vec::len).sum();
        let elements = self.dof_ptr.windows(2).filter(|w| w[1] > w[0]).count();
        computed as f64 / elements.max(1) as f64
    }

    /// Element e's unknowns and its entries' positions (row-major).
    pub fn element(&self, e: usize) -> (&[u32], &[u32]) {
        (
            &self.dofs[self.dof_ptr[e]..self.dof_ptr[e + 1]],
            &self.positions[self.pos_ptr[e]..self.pos_ptr[e + 1]],
        )
    }
}

/// The element colouring of a mesh, computed once.
#[derive(Debug, Clone)]
pub struct Assembler {
    pub colours: Vec<Vec<u32>>,
}

/// Writes into disjoint parts of one slice from several threads.
#[derive(Clone, Copy)]
struct Shared(*mut f64);
// SAFETY: used only while the elements of one colour are assembled; they share no unknown, so
// no two threads touch the same row of the matrix or entry of the vector.
unsafe impl Send for Shared {}
unsafe impl Sync for Shared {}

impl Shared {
    /// Through a method, so that closures capture the `Send + Sync` wrapper, not its field.
    fn at(self, k: usize) -> *mut f64 {
        // SAFETY: callers stay within the slice the pointer was taken from.
        unsafe { self.0.add(k) }
    }
}

impl Assembler {
    /// Greedy colouring by shared nodes: each element takes the smallest colour not used by an
    /// element already coloured that shares one of its nodes.
    pub fn new(n_points: usize, elements: &[[u32; 10]]) -> Assembler {
        let mut node_elems: Vec<Vec<u32>> = vec![Vec::new(); n_points];
        for (e, t) in elements.iter().enumerate() {
            for &n in t {
                node_elems[n as usize].push(e as u32);
            }
        }
        let mut colour = vec![u32::MAX; elements.len()];
        let mut used: Vec<u32> = Vec::new();
        let mut colours: Vec<Vec<u32>> = Vec::new();
        for (e, t) in elements.iter().enumerate() {
            used.clear();
            for &n in t {
                used.extend(
                    node_elems[n as usize]
                        .iter()
                        .map(|&o| colour[o as usize])
                        .filter(|&c| c != u32::MAX),
                );
            }
            used.sort_unstable();
            used.dedup();
            let c = (0..)
                .find(|c| used.binary_search(c).is_err())
                .expect("a free colour");
            colour[e] = c;
            if c as usize == colours.len() {
                colours.push(Vec::new());
            }
            colours[c as usize].push(e as u32);
        }
        Assembler { colours }
    }

    /// Zero `values` and `rhs`, then add every element's local system. `kernel(e, local)` fills
    /// `local.dofs`, `local.matrix`, `local.rhs` for element e (leaving `dofs` empty skips it).
    pub fn assemble<K>(
        &self,
        pattern: &SparsityPattern,
        values: &mut [f64],
        rhs: &mut [f64],
        kernel: K,
    ) where
        K: Fn(usize, &mut LocalSystem) + Sync,
    {
        assert_eq!(values.len(), pattern.nnz());
        assert_eq!(rhs.len(), pattern.n);
        values.par_iter_mut().for_each(|v| *v = 0.0);
        rhs.par_iter_mut().for_each(|v| *v = 0.0);
        let (pv, pr) = (Shared(values.as_mut_ptr()), Shared(rhs.as_mut_ptr()));
        for colour in &self.colours {
            colour
                .par_iter()
                .for_each_init(LocalSystem::default, |local, &e| {
                    kernel(e as usize, local);
                    let n = local.dofs.len();
                    for (i, &r) in local.dofs.iter().enumerate() {
                        let (s, end) = (pattern.row_ptr[r], pattern.row_ptr[r + 1]);
                        let row = &pattern.cols[s..end];
                        for (j, &c) in local.dofs.iter().enumerate() {
                            let k = s + row
                                .binary_search(&(c as u32))
                                .expect("entry in the pattern");
                            // SAFETY: row r belongs to this element alone within the colour.
                            unsafe { *pv.at(k) += local.matrix[i * n + j] };
                        }
                        // SAFETY: as above, entry r of the vector.
                        unsafe { *pr.at(r) += local.rhs[i] };
                    }
                });
        }
    }

    /// As [`Assembler::assemble`], with the entries' positions from `scatter` (built for the
    /// pattern of `values` and the elements of this colouring) and per-thread scratch made by
    /// `init` (for instance `ElementValues::default`, refilled per element with `reinit`).
    /// `kernel(e, scratch, local)` finds `local.dofs` already set to element e's unknowns and
    /// fills `local.matrix` and `local.rhs` (it may call `local.reset`); it may be called more
    /// than once for an element (see the module's note on row ownership), so it must be a
    /// function of e alone.
    pub fn assemble_with<S, I, K>(
        &self,
        scatter: &Scatter,
        values: &mut [f64],
        rhs: &mut [f64],
        init: I,
        kernel: K,
    ) where
        I: Fn() -> S + Sync + Send,
        K: Fn(usize, &mut S, &mut LocalSystem) + Sync,
    {
        assert_eq!(values.len(), scatter.nnz);
        assert_eq!(rhs.len(), scatter.n);
        values.par_iter_mut().for_each(|v| *v = 0.0);
        rhs.par_iter_mut().for_each(|v| *v = 0.0);
        let (pv, pr) = (Shared(values.as_mut_ptr()), Shared(rhs.as_mut_ptr()));
        scatter.parts.par_iter().enumerate().for_each_init(
            || (init(), LocalSystem::default()),
            |(scratch, local), (part, elements)| {
                for &e in elements {
                    let (dofs, positions) = scatter.element(e as usize);
                    local.dofs.clear();
                    local.dofs.extend(dofs.iter().map(|&d| d as usize));
                    kernel(e as usize, scratch, local);
                    let n = dofs.len();
                    assert_eq!(local.matrix.len(), n * n, "local matrix size");
                    for (i, &r) in dofs.iter().enumerate() {
                        if scatter.owner[r as usize] != part as u32 {
                            continue;
                        }
                        let row = &local.matrix[i * n..(i + 1) * n];
                        for (&k, &a) in positions[i * n..(i + 1) * n].iter().zip(row) {
                            // SAFETY: k is in row r of the pattern (Scatter::new), and row r
                            // is written by its owning part alone.
                            unsafe { *pv.at(k as usize) += a };
                        }
                        // SAFETY: as above, entry r of the vector.
                        unsafe { *pr.at(r as usize) += local.rhs[i] };
                    }
                }
            },
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cube::unit_cube;
    use crate::dofmap::DofMap;
    use pipeline::mesh::{Region, TaggedMesh};

    /// The fluid unknowns of `mesh`: DOF map, pattern, assembler.
    fn fluid_system(mesh: &TaggedMesh) -> (DofMap, SparsityPattern, Assembler) {
        let regions = vec![Region::Fluid; mesh.tets.len()];
        let dofs = DofMap::new(mesh.points.len(), &mesh.tets, &regions, &[Region::Fluid]);
        let element_dofs =
            |e: usize, out: &mut Vec<usize>| dofs.element_dofs(&mesh.tets[e], Region::Fluid, out);
        let pattern = SparsityPattern::from_elements(dofs.n_dofs(), mesh.tets.len(), element_dofs);
        let assembler = Assembler::new(mesh.points.len(), &mesh.tets);
        (dofs, pattern, assembler)
    }

    /// Entries that depend on the element and the position, so that order matters.
    fn order_dependent(e: usize, local: &mut LocalSystem) {
        let n = local.dofs.len();
        local.reset(n);
        for (k, a) in local.matrix.iter_mut().enumerate() {
            *a = ((e * 31 + k * 7) % 97) as f64 / 13.0 + 1e-3 * e as f64;
        }
        for (k, b) in local.rhs.iter_mut().enumerate() {
            *b = ((e + k) % 11) as f64 / 3.0;
        }
    }

    /// Searching the rows (colour order) and taking the positions from a [`Scatter`] (sorted
    /// element order, row ownership) add the same numbers in different fixed orders: equal to
    /// round-off; and the scatter assembly gives the same bits whatever the number of threads
    /// it is built and run with (the parts change, the order of the sums does not).
    #[test]
    fn scatter_assembly_is_reproducible_across_thread_counts() {
        let mesh = unit_cube(3);
        let (dofs, pattern, assembler) = fluid_system(&mesh);
        let element_dofs =
            |e: usize, out: &mut Vec<usize>| dofs.element_dofs(&mesh.tets[e], Region::Fluid, out);
        let fill = |e: usize, local: &mut LocalSystem| order_dependent(e, local);
        let mut a = (vec![0.0; pattern.nnz()], vec![0.0; pattern.n]);
        assembler.assemble(&pattern, &mut a.0, &mut a.1, |e, local| {
            element_dofs(e, &mut local.dofs);
            fill(e, local);
        });
        let mut first: Option<(Vec<f64>, Vec<f64>)> = None;
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let scatter = pool.install(|| Scatter::new(&pattern, mesh.tets.len(), element_dofs));
            for run_threads in [1, 2] {
                let run = rayon::ThreadPoolBuilder::new()
                    .num_threads(run_threads)
                    .build()
                    .unwrap();
                let mut b = (vec![1.0; pattern.nnz()], vec![1.0; pattern.n]);
                run.install(|| {
                    assembler.assemble_with(
                        &scatter,
                        &mut b.0,
                        &mut b.1,
                        || (),
                        |e, _, local| fill(e, local),
                    )
                });
                for (x, y) in a.0.iter().zip(&b.0).chain(a.1.iter().zip(&b.1)) {
                    assert!((x - y).abs() <= 1e-13 * x.abs().max(1.0), "{x} vs {y}");
                }
                match &first {
                    None => first = Some(b),
                    Some(f) => assert!(f.0 == b.0 && f.1 == b.1, "{threads}/{run_threads} threads"),
                }
            }
        }
        assert!(a.0.iter().all(|v| v.is_finite()) && a.0.iter().any(|&v| v != 0.0));
    }

    /// Two ranks' restricted assemblies, each of its own rows, put together are the whole
    /// system's assembly, bit for bit; each computes only the elements touching its rows.
    #[test]
    fn restricted_assemblies_add_up_to_the_whole() {
        let mesh = unit_cube(6);
        let (dofs, pattern, assembler) = fluid_system(&mesh);
        let element_dofs =
            |e: usize, out: &mut Vec<usize>| dofs.element_dofs(&mesh.tets[e], Region::Fluid, out);
        let fill = |e: usize, _: &mut (), local: &mut LocalSystem| order_dependent(e, local);
        let whole = Scatter::new(&pattern, mesh.tets.len(), element_dofs);
        let mut all = (vec![0.0; pattern.nnz()], vec![0.0; pattern.n]);
        assembler.assemble_with(&whole, &mut all.0, &mut all.1, || (), fill);
        // Each rank the first or second half of each block (velocity, pressure): both halves
        // of the mesh's banded order.
        let (nv, np) = (dofs.n_velocity(), dofs.n_pressure);
        let first = |r: usize| match r < nv {
            true => r < nv / 6 * 3,
            false => r - nv < np / 2,
        };
        for owned in [
            (0..pattern.n).map(first).collect::<Vec<_>>(),
            (0..pattern.n).map(|r| !first(r)).collect(),
        ] {
            let mut scatter = whole.clone();
            scatter.restrict(&owned);
            assert!(
                scatter.computed() < whole.computed(),
                "a rank computes fewer elements"
            );
            let mut part = (vec![0.0; pattern.nnz()], vec![0.0; pattern.n]);
            assembler.assemble_with(&scatter, &mut part.0, &mut part.1, || (), fill);
            for r in 0..pattern.n {
                let row = pattern.row_ptr[r]..pattern.row_ptr[r + 1];
                match owned[r] {
                    true => {
                        assert_eq!(part.0[row.clone()], all.0[row], "row {r}");
                        assert_eq!(part.1[r], all.1[r]);
                    }
                    false => assert!(part.0[row].iter().all(|v| *v == 0.0) && part.1[r] == 0.0),
                }
            }
        }
    }
}
