//! Deterministic parallel vector operations: fixed chunks, partial sums added in chunk order.

use rayon::prelude::*;

/// Vector length of one parallel task in the reductions and vector updates: the chunks are
/// fixed, and their partial sums added in chunk order, so every reduction gives the same bits
/// on every run whatever the number of threads.
pub(crate) const CHUNK: usize = 4096;

/// Deterministic parallel dot product (fixed chunks, partial sums added in order).
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let partial: Vec<f64> = a
        .par_chunks(CHUNK)
        .zip(b.par_chunks(CHUNK))
        .map(|(a, b)| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>())
        .collect();
    partial.iter().sum()
}

/// x ← x + a y, in parallel over fixed chunks.
pub fn axpy(a: f64, y: &[f64], x: &mut [f64]) {
    x.par_chunks_mut(CHUNK)
        .zip(y.par_chunks(CHUNK))
        .for_each(|(x, y)| x.iter_mut().zip(y).for_each(|(x, y)| *x += a * y));
}
