//! Parallel assembly without atomics: elements are coloured so that no two of one colour share
//! a node, hence an unknown, hence a matrix row; the elements of a colour are assembled in
//! parallel into disjoint rows, and the colours in order, so every entry is summed in the same
//! order on every run (bit-for-bit reproducible results).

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
}
