//! The preconditioned solvers against the direct LU on small saddle-point systems built here:
//! a node-blocked velocity block (3 unknowns a node, each node coupled to its neighbours) and
//! pressures coupled to the fluid's nodes, [A Bᵀ; B 0].

use fem::sparsity::SparsityPattern;
use linalg::{
    BlockTriangular, DirectLu, Fgmres, Ilu0, LinearSolver, Partition, Preconditioner, Schur,
    WallSplit,
};

/// `nodes` velocity nodes on a line, each coupled to those within 2; `np` pressures, pressure k
/// coupled to the fluid nodes i with i % np == k or (i + 1) % np == k. The velocity block is
/// symmetric and diagonally dominant plus `skew` (a convection-like unsymmetric part on the
/// fluid's rows), B = Gᵀ.
fn saddle(
    nodes: usize,
    np: usize,
    fluid: &dyn Fn(usize) -> bool,
    skew: f64,
) -> (SparsityPattern, Vec<f64>, Vec<f64>) {
    let nv = 3 * nodes;
    let n = nv + np;
    let couples = |i: usize, k: usize| fluid(i) && (i % np == k || (i + 1) % np == k);
    let g = |i: usize, a: usize, k: usize| 1.0 + 0.3 * a as f64 - 0.2 * ((i + k) % 3) as f64;
    let mut row_ptr = vec![0];
    let (mut cols, mut values) = (Vec::new(), Vec::new());
    for r in 0..nv {
        let (i, a) = (r / 3, r % 3);
        for j in i.saturating_sub(2)..(i + 3).min(nodes) {
            for b in 0..3 {
                let c = 3 * j + b;
                cols.push(c as u32);
                values.push(if r == c {
                    20.0 + (i % 5) as f64
                } else {
                    let sym = -1.0 / (1.0 + (a + b + i.abs_diff(j)) as f64);
                    let conv = if fluid(i) && fluid(j) {
                        skew * (j as f64 - i as f64)
                    } else {
                        0.0
                    };
                    sym + conv
                });
            }
        }
        for k in 0..np {
            if couples(i, k) {
                cols.push((nv + k) as u32);
                values.push(g(i, a, k));
            }
        }
        row_ptr.push(cols.len());
    }
    for k in 0..np {
        for i in 0..nodes {
            if couples(i, k) {
                for a in 0..3 {
                    cols.push((3 * i + a) as u32);
                    values.push(g(i, a, k));
                }
            }
        }
        row_ptr.push(cols.len());
    }
    let rhs = (0..n).map(|d| (d as f64 * 0.37).sin() + 0.5).collect();
    (SparsityPattern { n, row_ptr, cols }, values, rhs)
}

fn largest_difference(x: &[f64], y: &[f64]) -> f64 {
    let big = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    x.iter()
        .zip(y)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / big
}

/// FGMRES on `preconditioner` against the direct LU: asserts the solutions agree to 1e-8 of the
/// largest and FGMRES took at most `bound` iterations.
fn check_against_lu<P: Preconditioner>(
    name: &str,
    (pattern, values, rhs): &(SparsityPattern, Vec<f64>, Vec<f64>),
    preconditioner: P,
    bound: usize,
) {
    let exact = DirectLu::default().solve(pattern, values, rhs).unwrap();
    let mut fgmres = Fgmres {
        preconditioner,
        restart: 100,
        tol: 1e-10,
        max_iterations: 300,
        iterations: 0,
    };
    let x = fgmres.solve(pattern, values, rhs).unwrap();
    let d = largest_difference(&x, &exact);
    let its = fgmres.iterations;
    println!("{name}: {its} iterations, {d:.2e} of the largest");
    assert!(
        d < 1e-8,
        "{name}: FGMRES differs from the LU by {d:.2e} of the largest"
    );
    assert!(its <= bound, "{name}: {its} iterations");
}

#[test]
fn block_triangular_with_simple_schur_gives_the_direct_solution() {
    let nodes = 60;
    let system = saddle(nodes, 25, &|_| true, 0.2);
    let (pattern, values, _) = &system;
    let nv = 3 * nodes;
    let preconditioner = BlockTriangular::new(
        pattern,
        values,
        nv,
        Ilu0::new(pattern, values, nv).unwrap(),
        Schur::simple(pattern, values, nv).unwrap(),
    );
    // The inverse would converge in 1; ILU(0) with SIMPLE's approximation took 11.
    check_against_lu("block triangular", &system, preconditioner, 15);
}

#[test]
fn wall_split_gives_the_direct_solution() {
    // Nodes 0–29 fluid only, 30–39 shared (the lumen), 40–79 wall only.
    let nodes = 80;
    let system = saddle(nodes, 12, &|i| i < 40, 0.05);
    let (pattern, values, _) = &system;
    let wall_node: Vec<bool> = (0..nodes).map(|i| i >= 30).collect();
    let split = WallSplit::new(pattern, values, Partition::new(&wall_node, pattern.n), 2).unwrap();
    // 12 measured.
    check_against_lu("split", &system, split, 15);
}
