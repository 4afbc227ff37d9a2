//! Manufactured solution for steady Navier–Stokes on the unit cube with P2/P1 Taylor–Hood
//! elements, Picard iterations and the direct solver: a divergence-free velocity
//!   u = (sin πx cos πy − sin πx cos πz, sin πy cos πz − sin πy cos πx, sin πz cos πx − sin πz cos πy),
//! p = sin πx sin πy sin πz, forced by f = ρ (u·∇)u − μ Δu + ∇p with Δu = −2π² u.
//! Velocity on the whole boundary, pressure pinned at one vertex. Over three refinements the
//! velocity must converge at order ≥ 2.8 in L2 and ≥ 1.8 in H1, the pressure ≥ 1.8 in L2.

use fem::assembler::{Assembler, Scatter};
use fem::cube::unit_cube;
use fem::dofmap::DofMap;
use fem::element::{ElementValues, ReferenceValues};
use fem::quadrature::QuadratureRule;
use fem::sparsity::SparsityPattern;
use linalg::{DirectLu, LinearSolver};
use nalgebra::{Matrix3, Vector3};
use pipeline::case::Stabilisation;
use pipeline::mesh::Region;
use solver::{add_supg, fluid_element, Fluid, History, Weights};
use std::f64::consts::PI;

const FLUID: Fluid = Fluid {
    density: 1.0,
    viscosity: 0.1,
};

fn u_exact(x: &Vector3<f64>) -> Vector3<f64> {
    let (s, c) = (x.map(|v| (PI * v).sin()), x.map(|v| (PI * v).cos()));
    Vector3::new(
        s[0] * c[1] - s[0] * c[2],
        s[1] * c[2] - s[1] * c[0],
        s[2] * c[0] - s[2] * c[1],
    )
}

/// ∇u with entries (a, b) = ∂u_a/∂x_b.
fn grad_u(x: &Vector3<f64>) -> Matrix3<f64> {
    let (s, c) = (x.map(|v| (PI * v).sin()), x.map(|v| (PI * v).cos()));
    PI * Matrix3::new(
        c[0] * c[1] - c[0] * c[2],
        -s[0] * s[1],
        s[0] * s[2],
        s[1] * s[0],
        c[1] * c[2] - c[1] * c[0],
        -s[1] * s[2],
        -s[2] * s[0],
        s[2] * s[1],
        c[2] * c[0] - c[2] * c[1],
    )
}

fn p_exact(x: &Vector3<f64>) -> f64 {
    (PI * x[0]).sin() * (PI * x[1]).sin() * (PI * x[2]).sin()
}

fn grad_p(x: &Vector3<f64>) -> Vector3<f64> {
    let (s, c) = (x.map(|v| (PI * v).sin()), x.map(|v| (PI * v).cos()));
    PI * Vector3::new(c[0] * s[1] * s[2], s[0] * c[1] * s[2], s[0] * s[1] * c[2])
}

/// The same flow at a hundredth of the viscosity: Re = ρUL/μ = 100, cell Péclet numbers
/// 6–25 on the meshes of [`orders`], where the stabilisation is active.
const CONVECTIVE: Fluid = Fluid {
    density: 1.0,
    viscosity: 0.01,
};

fn force(fluid: &Fluid, x: &Vector3<f64>) -> Vector3<f64> {
    let u = u_exact(x);
    fluid.density * grad_u(x) * u + 2.0 * PI * PI * fluid.viscosity * u + grad_p(x)
}

struct Errors {
    u_l2: f64,
    u_h1: f64,
    p_l2: f64,
    picard: usize,
}

/// The cube problem at refinement n: mesh, unknowns, pattern, colouring, boundary.
struct Problem {
    mesh: pipeline::mesh::TaggedMesh,
    dofs: DofMap,
    pattern: SparsityPattern,
    assembler: Assembler,
    scatter: Scatter,
    reference: ReferenceValues,
    boundary: Vec<u32>,
    pinned: u32,
    fluid: Fluid,
}

impl Problem {
    fn new(n: usize) -> Problem {
        Problem::of(n, FLUID)
    }

    fn of(n: usize, fluid: Fluid) -> Problem {
        let mesh = unit_cube(n);
        let np = mesh.points.len();
        let regions = vec![Region::Fluid; mesh.tets.len()];
        let dofs = DofMap::new(np, &mesh.tets, &regions, &[Region::Fluid]);
        let pattern = SparsityPattern::from_elements(dofs.n_dofs(), mesh.tets.len(), |e, out| {
            dofs.element_dofs(&mesh.tets[e], Region::Fluid, out)
        });
        let assembler = Assembler::new(np, &mesh.tets);
        let scatter = Scatter::new(&pattern, mesh.tets.len(), |e, out| {
            dofs.element_dofs(&mesh.tets[e], Region::Fluid, out)
        });
        let boundary = (0..np as u32)
            .filter(|&i| {
                mesh.points[i as usize]
                    .iter()
                    .any(|&c| c.abs() < 1e-12 || (c - 1.0).abs() < 1e-12)
            })
            .collect();
        let pinned = mesh.tets[0][0];
        Problem {
            mesh,
            dofs,
            pattern,
            assembler,
            scatter,
            reference: ReferenceValues::new(QuadratureRule::tet_symmetric(5)),
            boundary,
            pinned,
            fluid,
        }
    }

    /// The Oseen system linearised about the velocity in `xk`, with its Dirichlet rows.
    fn system(&self, xk: &[f64], stabilisation: Stabilisation) -> (Vec<f64>, Vec<f64>) {
        let (mesh, dofs, pattern) = (&self.mesh, &self.dofs, &self.pattern);
        let weights = Weights {
            stabilisation,
            ..Weights::STEADY
        };
        let supg = stabilisation == Stabilisation::Supg;
        let mut values = vec![0.0; pattern.nnz()];
        let mut rhs = vec![0.0; dofs.n_dofs()];
        self.assembler.assemble_with(
            &self.scatter,
            &mut values,
            &mut rhs,
            ElementValues::default,
            |e, ev, local| {
                let nodes = mesh.tet_nodes(e);
                match supg {
                    true => ev.reinit_with_hessians(&self.reference, &nodes),
                    false => ev.reinit(&self.reference, &nodes),
                }
                .expect("valid element");
                let beta: [Vector3<f64>; 10] = std::array::from_fn(|a| {
                    Vector3::from_fn(|c, _| xk[dofs.velocity_dof(mesh.tets[e][a], c).unwrap()])
                });
                fluid_element(
                    &self.reference,
                    ev,
                    &beta,
                    &History::ZERO,
                    None,
                    &self.fluid,
                    &weights,
                    |x| force(&self.fluid, x),
                    local,
                );
                if supg {
                    add_supg(
                        &self.reference,
                        ev,
                        &beta,
                        &History::ZERO,
                        None,
                        &self.fluid,
                        &weights,
                        |x| force(&self.fluid, x),
                        local,
                    );
                }
            },
        );
        for &node in &self.boundary {
            let u = u_exact(&Vector3::from(mesh.points[node as usize]));
            for c in 0..3 {
                pattern.fix_row(
                    &mut values,
                    &mut rhs,
                    dofs.velocity_dof(node, c).unwrap(),
                    u[c],
                );
            }
        }
        let p0 = p_exact(&Vector3::from(mesh.points[self.pinned as usize]));
        pattern.fix_row(
            &mut values,
            &mut rhs,
            dofs.pressure_dof(self.pinned).unwrap(),
            p0,
        );
        (values, rhs)
    }
}

fn solve(n: usize, stabilisation: Stabilisation, fluid: Fluid) -> Errors {
    let problem = Problem::of(n, fluid);
    let (mesh, dofs) = (&problem.mesh, &problem.dofs);
    let mut x = vec![0.0; dofs.n_dofs()];
    let mut picard = 0;
    for it in 1..=30 {
        picard = it;
        let (values, rhs) = problem.system(&x, stabilisation);
        let xk = std::mem::replace(
            &mut x,
            DirectLu::default()
                .solve(&problem.pattern, &values, &rhs)
                .unwrap(),
        );
        let change = x
            .iter()
            .zip(&xk)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
        let size = x.iter().map(|a| a * a).sum::<f64>().sqrt();
        if change < 1e-10 * size {
            break;
        }
    }

    let fine = ReferenceValues::new(QuadratureRule::tet(8));
    let mut ev = ElementValues::default();
    let (mut u_l2, mut u_h1, mut p_mean, mut vol) = (0.0, 0.0, 0.0, 0.0);
    let mut p_samples = Vec::new();
    for e in 0..mesh.tets.len() {
        let t = &mesh.tets[e];
        ev.reinit(&fine, &mesh.tet_nodes(e)).unwrap();
        for q in 0..fine.len() {
            let xq = ev.x[q];
            let mut uh = Vector3::zeros();
            let mut gh = Matrix3::zeros();
            for a in 0..10 {
                let va = Vector3::from_fn(|c, _| x[dofs.velocity_dof(t[a], c).unwrap()]);
                uh += va * fine.p2[q][a];
                gh += va * ev.grad_p2[q][a].transpose();
            }
            let l = fine.rule.points[q];
            let ph: f64 = (0..4)
                .map(|k| x[dofs.pressure_dof(t[k]).unwrap()] * l[k])
                .sum();
            u_l2 += (uh - u_exact(&xq)).norm_squared() * ev.dx[q];
            u_h1 += (gh - grad_u(&xq)).norm_squared() * ev.dx[q];
            let dp = ph - p_exact(&xq);
            p_mean += dp * ev.dx[q];
            vol += ev.dx[q];
            p_samples.push((dp, ev.dx[q]));
        }
    }
    // The pressure is compared up to a constant: the pin fixes it at one vertex only.
    let shift = p_mean / vol;
    let p_l2 = p_samples
        .iter()
        .map(|(dp, w)| (dp - shift).powi(2) * w)
        .sum::<f64>()
        .sqrt();
    Errors {
        u_l2: u_l2.sqrt(),
        u_h1: u_h1.sqrt(),
        p_l2,
        picard,
    }
}

fn orders(stabilisation: Stabilisation, fluid: Fluid) -> (f64, f64, f64) {
    let levels = [2usize, 4, 8];
    let e: Vec<Errors> = levels
        .iter()
        .map(|&n| solve(n, stabilisation, fluid))
        .collect();
    let mut last = (0.0, 0.0, 0.0);
    for w in 0..2 {
        let o = |a: f64, b: f64| (a / b).log2();
        last = (
            o(e[w].u_l2, e[w + 1].u_l2),
            o(e[w].u_h1, e[w + 1].u_h1),
            o(e[w].p_l2, e[w + 1].p_l2),
        );
        println!(
            "{}, μ = {}: n {} -> {}: u L2 {:.3e} (order {:.2}), u H1 {:.3e} ({:.2}), p L2 {:.3e} ({:.2}), {} Picard iterations",
            stabilisation.name(),
            fluid.viscosity,
            levels[w], levels[w + 1], e[w + 1].u_l2, last.0, e[w + 1].u_h1, last.1, e[w + 1].p_l2, last.2, e[w + 1].picard
        );
    }
    last
}

#[test]
fn navier_stokes_converges_at_taylor_hood_orders() {
    let (u_l2, u_h1, p_l2) = orders(Stabilisation::Galerkin, FLUID);
    assert!(u_l2 >= 2.8, "velocity L2 order {u_l2}");
    assert!(u_h1 >= 1.8, "velocity H1 order {u_h1}");
    assert!(p_l2 >= 1.8, "pressure L2 order {p_l2}");
}

/// The paper's streamline upwind acts on the convection term only (not residual-based), so it
/// is not consistent: with τ ∝ h² below cell Péclet 3 it perturbs the equations at O(h²), which
/// caps the velocity's L2 order near 2 while leaving the H1 and pressure orders. This records
/// what it costs; the L2 figure is printed, not asserted.
#[test]
fn streamline_upwind_keeps_the_h1_and_pressure_orders() {
    let (u_l2, u_h1, p_l2) = orders(Stabilisation::Upwind, FLUID);
    println!("with streamline upwind: velocity L2 order {u_l2:.2}");
    assert!(u_h1 >= 1.8, "velocity H1 order {u_h1}");
    assert!(p_l2 >= 1.8, "pressure L2 order {p_l2}");
}

/// SUPG (eq. 5b) is residual-based, so consistent: it must keep the Galerkin form's orders,
/// the velocity's L2 order ≥ 2.8 included, where it is active (μ = 0.01; at μ = 0.1 its τ is
/// too small for a missing term to show).
#[test]
fn supg_keeps_the_taylor_hood_orders() {
    let (u_l2, u_h1, p_l2) = orders(Stabilisation::Supg, CONVECTIVE);
    assert!(u_l2 >= 2.8, "velocity L2 order {u_l2}");
    assert!(u_h1 >= 1.8, "velocity H1 order {u_h1}");
    assert!(p_l2 >= 1.8, "pressure L2 order {p_l2}");
}

/// The three stabilisations' orders at μ = 0.01, printed (benchmark: about 4 minutes).
#[test]
#[ignore]
fn stabilisation_orders_at_re_100() {
    for s in [
        Stabilisation::Galerkin,
        Stabilisation::Upwind,
        Stabilisation::Supg,
    ] {
        let (u_l2, u_h1, p_l2) = orders(s, CONVECTIVE);
        println!(
            "{}: orders u L2 {u_l2:.2}, u H1 {u_h1:.2}, p L2 {p_l2:.2}",
            s.name()
        );
    }
}

/// The iterative path against the direct one on the same Oseen system (linearised about the
/// exact velocity, with streamline upwind): FGMRES with the block-triangular preconditioner to
/// a relative residual of 1e-12 must reproduce the LU solution to 1e-8.
#[test]
fn iterative_and_direct_solves_agree() {
    use linalg::{BlockTriangular, Fgmres, Ilu0, Schur};
    let problem = Problem::new(4);
    let (mesh, dofs) = (&problem.mesh, &problem.dofs);
    let mut xk = vec![0.0; dofs.n_dofs()];
    for n in 0..mesh.points.len() as u32 {
        let u = u_exact(&Vector3::from(mesh.points[n as usize]));
        for c in 0..3 {
            xk[dofs.velocity_dof(n, c).unwrap()] = u[c];
        }
    }
    let (values, rhs) = problem.system(&xk, Stabilisation::Upwind);
    let direct = DirectLu::default()
        .solve(&problem.pattern, &values, &rhs)
        .unwrap();

    // Lumped P1 pressure mass, ∫ L_i over the fluid.
    let nv = dofs.n_velocity();
    let mut mass = vec![0.0; dofs.n_pressure];
    let mut ev = ElementValues::default();
    for e in 0..mesh.tets.len() {
        ev.reinit(&problem.reference, &mesh.tet_nodes(e)).unwrap();
        for q in 0..problem.reference.len() {
            let l = problem.reference.rule.points[q];
            for k in 0..4 {
                mass[dofs.pressure_dof(mesh.tets[e][k]).unwrap() - nv] += l[k] * ev.dx[q];
            }
        }
    }
    let pinned = dofs.pressure_dof(problem.pinned).unwrap() - nv;
    let schur_inverse = (0..dofs.n_pressure)
        .map(|i| {
            if i == pinned {
                1.0
            } else {
                -problem.fluid.viscosity / mass[i]
            }
        })
        .collect();
    let preconditioner = BlockTriangular::new(
        &problem.pattern,
        &values,
        nv,
        Ilu0::new(&problem.pattern, &values, nv).unwrap(),
        Schur::Diagonal(schur_inverse),
    );
    let mut fgmres = Fgmres {
        preconditioner,
        restart: 200,
        tol: 1e-12,
        max_iterations: 2000,
        iterations: 0,
    };
    let iterative = fgmres.solve(&problem.pattern, &values, &rhs).unwrap();
    // Deterministic: the same bits again, and with 1 or 3 threads (fixed-chunk reductions).
    for threads in [1, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let again = pool.install(|| fgmres.solve(&problem.pattern, &values, &rhs).unwrap());
        assert!(
            again == iterative,
            "FGMRES differs with {threads} thread(s)"
        );
    }
    let diff = iterative
        .iter()
        .zip(&direct)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt();
    let size = direct.iter().map(|a| a * a).sum::<f64>().sqrt();
    println!(
        "{} unknowns: FGMRES {} iterations, relative difference to LU {:.2e}",
        dofs.n_dofs(),
        fgmres.iterations,
        diff / size
    );
    // The error is bounded by the condition number times the residual: the saddle point with a
    // pinned pressure has κ of a few thousand here, so 1e-12 on the residual gives ~1e-9.
    assert!(
        diff <= 1e-8 * size,
        "relative difference {:.2e}",
        diff / size
    );
}
