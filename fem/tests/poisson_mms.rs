//! The assembly machinery end to end on the simplest problem with a known answer: P2 Poisson
//! on the unit cube, −Δu = 3π² sin πx sin πy sin πz with u = 0 on the boundary, whose solution
//! is the product of sines. The L2 error must fall at order 3 and the H1 error at order 2.

use fem::assembler::Assembler;
use fem::cube::unit_cube;
use fem::element::{ElementValues, ReferenceValues};
use fem::quadrature::QuadratureRule;
use fem::sparsity::SparsityPattern;
use std::f64::consts::PI;

fn exact(x: &[f64; 3]) -> f64 {
    (PI * x[0]).sin() * (PI * x[1]).sin() * (PI * x[2]).sin()
}

fn grad_exact(x: &[f64; 3]) -> [f64; 3] {
    let (s, c) = (x.map(|v| (PI * v).sin()), x.map(|v| (PI * v).cos()));
    [
        PI * c[0] * s[1] * s[2],
        PI * s[0] * c[1] * s[2],
        PI * s[0] * s[1] * c[2],
    ]
}

/// Jacobi-preconditioned conjugate gradients to a relative residual of 1e-12.
fn cg(p: &SparsityPattern, a: &[f64], b: &[f64]) -> Vec<f64> {
    let n = b.len();
    let diag: Vec<f64> = (0..n).map(|r| a[p.position(r, r).unwrap()]).collect();
    let mut x = vec![0.0; n];
    let mut r = b.to_vec();
    let mut z: Vec<f64> = r.iter().zip(&diag).map(|(r, d)| r / d).collect();
    let mut d = z.clone();
    let mut rz: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
    let b_norm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
    let mut q = vec![0.0; n];
    for _ in 0..10 * n {
        p.mul(a, &d, &mut q);
        let alpha = rz / d.iter().zip(&q).map(|(a, b)| a * b).sum::<f64>();
        for i in 0..n {
            x[i] += alpha * d[i];
            r[i] -= alpha * q[i];
        }
        if r.iter().map(|v| v * v).sum::<f64>().sqrt() < 1e-12 * b_norm {
            break;
        }
        z = r.iter().zip(&diag).map(|(r, d)| r / d).collect();
        let rz_new: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
        for i in 0..n {
            d[i] = z[i] + rz_new / rz * d[i];
        }
        rz = rz_new;
    }
    x
}

/// (L2 error, H1 seminorm error) on the n × n × n cube mesh.
fn solve(n: usize) -> (f64, f64) {
    let mesh = unit_cube(n);
    let np = mesh.points.len();
    let dofs = |e: usize, out: &mut Vec<usize>| {
        out.clear();
        out.extend(mesh.tets[e].iter().map(|&i| i as usize));
    };
    let pattern = SparsityPattern::from_elements(np, mesh.tets.len(), dofs);
    let assembler = Assembler::new(np, &mesh.tets);
    let reference = ReferenceValues::new(QuadratureRule::tet(4));
    let mut a = vec![0.0; pattern.nnz()];
    let mut b = vec![0.0; np];
    assembler.assemble(&pattern, &mut a, &mut b, |e, local| {
        dofs(e, &mut local.dofs);
        local.reset(10);
        let mut ev = ElementValues::default();
        ev.reinit(&reference, &mesh.tet_nodes(e))
            .expect("valid element");
        for q in 0..reference.len() {
            let x = ev.x[q];
            let f = 3.0 * PI * PI * exact(&[x[0], x[1], x[2]]);
            for i in 0..10 {
                local.rhs[i] += f * reference.p2[q][i] * ev.dx[q];
                for j in 0..10 {
                    local.matrix[i * 10 + j] += ev.grad_p2[q][i].dot(&ev.grad_p2[q][j]) * ev.dx[q];
                }
            }
        }
    });
    // u = 0 on the boundary: identity rows and columns (the data are zero there).
    let on_boundary: Vec<bool> = mesh
        .points
        .iter()
        .map(|p| {
            p.iter()
                .any(|&c| c.abs() < 1e-12 || (c - 1.0).abs() < 1e-12)
        })
        .collect();
    for r in 0..np {
        let (s, e) = (pattern.row_ptr[r], pattern.row_ptr[r + 1]);
        for (v, &c) in a[s..e].iter_mut().zip(&pattern.cols[s..e]) {
            let c = c as usize;
            if on_boundary[r] || on_boundary[c] {
                *v = if r == c { 1.0 } else { 0.0 };
            }
        }
        if on_boundary[r] {
            b[r] = 0.0;
        }
    }
    let u = cg(&pattern, &a, &b);

    let fine = ReferenceValues::new(QuadratureRule::tet(8));
    let (mut l2, mut h1) = (0.0, 0.0);
    let mut ev = ElementValues::default();
    for e in 0..mesh.tets.len() {
        ev.reinit(&fine, &mesh.tet_nodes(e)).unwrap();
        for q in 0..fine.len() {
            let x = [ev.x[q][0], ev.x[q][1], ev.x[q][2]];
            let uh: f64 = (0..10)
                .map(|i| u[mesh.tets[e][i] as usize] * fine.p2[q][i])
                .sum();
            let gh = (0..10).fold(nalgebra::Vector3::zeros(), |g, i| {
                g + ev.grad_p2[q][i] * u[mesh.tets[e][i] as usize]
            });
            let ge = grad_exact(&x);
            l2 += (uh - exact(&x)).powi(2) * ev.dx[q];
            h1 += ((gh[0] - ge[0]).powi(2) + (gh[1] - ge[1]).powi(2) + (gh[2] - ge[2]).powi(2))
                * ev.dx[q];
        }
    }
    (l2.sqrt(), h1.sqrt())
}

#[test]
fn p2_poisson_converges_at_orders_three_and_two() {
    let levels = [2, 4, 8];
    let errors: Vec<(f64, f64)> = levels.iter().map(|&n| solve(n)).collect();
    for w in 0..levels.len() - 1 {
        let l2_order = (errors[w].0 / errors[w + 1].0).log2();
        let h1_order = (errors[w].1 / errors[w + 1].1).log2();
        println!(
            "n {} -> {}: L2 {:.3e} order {l2_order:.2}, H1 {:.3e} order {h1_order:.2}",
            levels[w],
            levels[w + 1],
            errors[w + 1].0,
            errors[w + 1].1
        );
        if w == levels.len() - 2 {
            assert!(l2_order > 2.8, "L2 order {l2_order}");
            assert!(h1_order > 1.8, "H1 order {h1_order}");
        }
    }
}
