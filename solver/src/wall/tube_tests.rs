//! The wall alone (no fluid region), through the monolithic system's assembly with the wall
//! kernel: a static check against the Lamé thick-walled cylinder, and the energy of free
//! vibration under generalized-α.
//!
//! Both use the paper's tube wall (D = 0.02 m, h = 0.002 m, L = 0.1 m, E = 1e6 Pa, ν = 0.3,
//! ρ_s = 1000 kg/m³) with clamped end rings.

use super::{Solid, WallWeights};
use crate::fluid::{Fluid, Weights};
use crate::state::State;
use crate::system::{FlowSystem, StepData};
use crate::test_support::build_tube;
use crate::time::GeneralizedAlpha;
use fem::shape::{tri6_tangents, tri6_values};
use fem::sparsity::SparsityPattern;
use linalg::LuFactor;
use nalgebra::Vector3;
use pipeline::mesh::{Region, SurfaceTag, TaggedMesh};

const TUBE: &str = "[geometry.tube]\ndiameter = 0.02\nlength = 0.1\nwall_thickness = 0.002\n";
const E: f64 = 1e6;
const NU: f64 = 0.3;
const RHO_S: f64 = 1000.0;

fn system(mesh: &TaggedMesh) -> FlowSystem<'_> {
    supported_system(mesh, 0.0, NU)
}

/// The wall (Poisson ratio `nu`) with its `outer` surface held by a tissue support of
/// stiffness `support` [Pa/m].
fn supported_system(mesh: &TaggedMesh, support: f64, nu: f64) -> FlowSystem<'_> {
    let fluid = Fluid {
        density: 1000.0,
        viscosity: 4e-3,
    };
    let solid = Solid {
        support,
        ..Solid::from_engineering(E, nu, RHO_S)
    };
    FlowSystem::new(mesh, fluid, Some(solid))
}

/// The velocity unknowns of the end rings' nodes (clamped).
fn ring_dofs(mesh: &TaggedMesh, s: &FlowSystem) -> Vec<usize> {
    let mut d: Vec<usize> = (0..mesh.faces.len())
        .filter(|&f| mesh.face_tags[f].is_ring())
        .flat_map(|f| mesh.faces[f])
        .flat_map(|n| (0..3).map(move |c| (n, c)))
        .map(|(n, c)| s.dofs.velocity_dof(n, c).unwrap())
        .collect();
    d.sort_unstable();
    d.dedup();
    d
}

/// Assemble with the wall's weights `w`, the last state `old` and ũⁿ `history`.
fn assemble(
    s: &FlowSystem,
    w: WallWeights,
    old: Option<&State>,
    history: &[f64],
) -> (Vec<f64>, Vec<f64>) {
    let mut values = vec![0.0; s.pattern.nnz()];
    let mut rhs = vec![0.0; s.n_dofs()];
    let data = StepData {
        old,
        weights: Weights::STEADY,
        wall_weights: w,
        wall_history: history,
        mesh_displacement: &[],
        mesh_velocity: &[],
    };
    s.assemble(&vec![0.0; s.n_dofs()], &data, false, &mut values, &mut rhs);
    (values, rhs)
}

fn fix(pattern: &SparsityPattern, values: &mut [f64], rhs: &mut [f64], rows: &[usize]) {
    for &d in rows {
        pattern.fix_row(values, rhs, d, 0.0);
    }
}

fn radius(p: &[f64; 3]) -> f64 {
    (p[1] * p[1] + p[2] * p[2]).sqrt()
}

/// Uniform internal pressure on the lumen of a clamped tube. Away from the ends (the bending
/// layer decays over √(Rh) ≈ 4.5 mm) the state is generalized plane strain, a uniform axial
/// strain ε_z (zero in plane strain, which is u_r(r) = (1 + ν)/E [(1 − 2ν) A r + B/r],
/// A = p a²/(b² − a²), B = p a² b²/(b² − a²)): the clamped ends hold the tube's length, but
/// their bending layers take a little of it, so the middle third has a small ε_z of its own,
/// fitted from its axial displacement. The radial displacement of the lumen and outer nodes
/// there must be within 0.5% of the Lamé solution with that ε_z, every node within 2%.
#[test]
fn pressurised_tube_matches_the_lame_thick_cylinder() {
    let (p, a, b) = (1000.0, 0.01, 0.012);
    let big_a = p * a * a / (b * b - a * a);
    let big_b = p * a * a * b * b / (b * b - a * a);
    let exact = |r: f64| (1.0 + NU) / E * ((1.0 - 2.0 * NU) * big_a * r + big_b / r);
    let general = supported_lame(p, a, b, 0.0, NU, 0.0);
    for r in [a, b] {
        assert!((general(r) - exact(r)).abs() < 1e-12 * exact(r));
    }
    check_lame("lame", 0.0, NU, p);
}

/// The same at the carotid's ν = 0.49, nearly incompressible: the P2 wall must not lock
/// (a locking element is too stiff in the volume-changing radial strain). In plane strain
/// (ε_z = 0) the middle third was 1.3% (lumen) and 1.9% (outer) above, at every mesh size
/// (0.15, 0.1 and 0.075 D): the ends' ε_z, not the discretisation.
#[test]
fn a_nearly_incompressible_wall_matches_the_lame_thick_cylinder() {
    check_lame("lame-049", 0.0, 0.49, 1000.0);
}

/// The same tube with its outer surface on a tissue support k_s = 2e7 Pa/m (about the wall's
/// own ring stiffness Eh/R², so it takes roughly half the load). Plane strain with
/// u_r = A r + B/r, σ_rr = 2(λ + μ)A − 2μB/r², and σ_rr(a) = −p, σ_rr(b) = −k_s u_r(b).
#[test]
fn a_tissue_support_takes_its_share_of_the_load() {
    let (p, a, b, k) = (1000.0, 0.01, 0.012, 2e7);
    println!(
        "lumen in plane strain: supported {:.4e} m against free {:.4e} m",
        supported_lame(p, a, b, k, NU, 0.0)(a),
        supported_lame(p, a, b, 0.0, NU, 0.0)(a)
    );
    check_lame("lame-support", k, NU, p);
}

/// u_r(r) of the thick cylinder in generalized plane strain (axial strain `eps_z`) under lumen
/// pressure `p` with a support `k` on its outer surface: u_r = A r + B/r,
/// σ_rr = 2(λ+μ)A − 2μB/r² + λε_z, σ_rr(a) = −p, σ_rr(b) = −k u_r(b):
/// [2(λ+μ), −2μ/a²; 2(λ+μ) + k b, −2μ/b² + k/b] (A, B) = (−p − λε_z, −λε_z).
fn supported_lame(p: f64, a: f64, b: f64, k: f64, nu: f64, eps_z: f64) -> impl Fn(f64) -> f64 {
    let lambda = E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
    let mu = E / (2.0 * (1.0 + nu));
    let m = nalgebra::Matrix2::new(
        2.0 * (lambda + mu),
        -2.0 * mu / (a * a),
        2.0 * (lambda + mu) + k * b,
        -2.0 * mu / (b * b) + k / b,
    );
    let ab = m
        .lu()
        .solve(&nalgebra::Vector2::new(
            -p - lambda * eps_z,
            -lambda * eps_z,
        ))
        .unwrap();
    move |r| ab[0] * r + ab[1] / r
}

/// Solve the wall (Poisson ratio `nu`) alone under the lumen pressure `p` with ends clamped
/// and `support` on `outer`; the mean radial displacement of the lumen and outer nodes in the
/// middle third within 0.5% (every node's within 2%) of [`supported_lame`] with the middle third's
/// axial strain (the least-squares slope of its nodes' axial displacement).
fn check_lame(name: &str, support: f64, nu: f64, p: f64) {
    let (a, b) = (0.01, 0.012);
    let (_, _, full, _) = build_tube(name, TUBE);
    let mesh = full.region_only(Region::Wall);
    let s = supported_system(&mesh, support, nu);
    let (mut values, mut rhs) = assemble(&s, WallWeights::STATIC, None, &[]);
    // The pressure pushes the lumen outwards: lumen faces' normals point out of the fluid,
    // into the wall, so the load is +p n.
    let rule = fem::quadrature::QuadratureRule::tri(4);
    for f in (0..full.faces.len()).filter(|&f| full.face_tags[f] == SurfaceTag::LUMEN) {
        let x = full.face_nodes(f);
        for (l, w) in rule.points.iter().zip(&rule.weights) {
            let l = [l[0], l[1], l[2]];
            let (t1, t2) = tri6_tangents(&x, l);
            let n_da = t1.cross(&t2) * *w;
            let n = tri6_values(l);
            for (node, na) in full.faces[f].iter().zip(n) {
                for c in 0..3 {
                    let d = s.dofs.velocity_dof(*node, c).unwrap();
                    rhs[d] += p * na * n_da[c];
                }
            }
        }
    }
    fix(&s.pattern, &mut values, &mut rhs, &ring_dofs(&full, &s));
    let u = LuFactor::new(&s.pattern, &values).unwrap().solve(&rhs);

    let middle = |x: &[f64; 3]| (0.1 / 3.0..0.2 / 3.0).contains(&x[0]);
    let axial: Vec<(f64, f64)> = (0..full.points.len() as u32)
        .filter(|&n| middle(&full.points[n as usize]))
        .filter_map(|n| {
            let d = s.dofs.velocity_dof(n, 0)?;
            Some((full.points[n as usize][0], u[d]))
        })
        .collect();
    let (mx, mu) = axial
        .iter()
        .fold((0.0, 0.0), |(x, y), p| (x + p.0, y + p.1));
    let (mx, mu) = (mx / axial.len() as f64, mu / axial.len() as f64);
    let eps_z = axial.iter().map(|p| (p.0 - mx) * (p.1 - mu)).sum::<f64>()
        / axial.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    let exact = supported_lame(p, a, b, support, nu, eps_z);
    println!(
        "{name}: ν = {nu}, the middle third's axial strain {eps_z:.3e} (radial strain at the lumen {:.3e})",
        exact(a) / a
    );
    for (name, tag, r) in [
        ("lumen", SurfaceTag::LUMEN, a),
        ("outer", SurfaceTag::OUTER, b),
    ] {
        let want = exact(r);
        let nodes: std::collections::BTreeSet<u32> = (0..full.faces.len())
            .filter(|&f| full.face_tags[f] == tag)
            .flat_map(|f| full.faces[f])
            .filter(|&n| middle(&full.points[n as usize]))
            .collect();
        let (mut sum, mut worst) = (0.0, 0.0f64);
        for &n in &nodes {
            let x = full.points[n as usize];
            let d = s.dofs.velocity_dof(n, 0).unwrap();
            let radial = Vector3::new(0.0, x[1], x[2]) / radius(&x);
            let ur = Vector3::new(u[d], u[d + 1], u[d + 2]).dot(&radial);
            sum += ur;
            worst = worst.max(((ur - want) / want).abs());
        }
        let mean = sum / nodes.len() as f64;
        let err = (mean - want) / want;
        println!(
            "{name}: mean radial displacement {mean:.5e} m against Lamé {want:.5e} m at r = {r} ({:+.2}%), worst node {:.2}% ({} nodes)",
            100.0 * err,
            100.0 * worst,
            nodes.len()
        );
        // Measured: means within 0.09% (ν = 0.49) and 0.02% (ν = 0.3); worst nodes 1.31%
        // and 0.31%, the P2 field's scatter at one element through the wall.
        assert!(err.abs() < 0.005, "{name}: {:.2}% off", 100.0 * err);
        assert!(worst < 0.02, "{name}: worst node {:.2}% off", 100.0 * worst);
    }
}

/// Free vibration from a small radial displacement, at rest, ends clamped. Energy
/// ½ vᵀM v + ½ uᵀK u over 100 steps: conserved to round-off at ρ∞ = 1 (the trapezoidal rule), and
/// dissipated at ρ∞ = 0.5 (not monotonically in this norm: generalized-α's dissipation is
/// that of a modified energy, so the test compares the end with the start). The start
/// u₀ ∝ r is not a mode of the thick wall, so much of its energy is in the through-thickness
/// modes (ω Δt > 1) that ρ∞ < 1 is there to damp.
#[test]
fn free_vibration_conserves_energy_at_rho_inf_one_and_dissipates_below() {
    let (_, _, full, _) = build_tube("energy", TUBE);
    let mesh = full.region_only(Region::Wall);
    let s = system(&mesh);
    let nv = s.dofs.n_velocity();
    let rings = ring_dofs(&full, &s);
    let mut on_ring = vec![false; nv];
    for &d in &rings {
        on_ring[d] = true;
    }
    // u₀ = ε (0, y, z) sin(πx/L): radial breathing, zero on the rings.
    let mut u0 = vec![0.0; nv];
    for (n, x) in full.points.iter().enumerate() {
        if let Some(d) = s.dofs.velocity_dof(n as u32, 0) {
            let f = 1e-3 * (std::f64::consts::PI * x[0] / 0.1).sin();
            u0[d + 1] = f * x[1];
            u0[d + 2] = f * x[2];
        }
    }
    for &d in &rings {
        u0[d] = 0.0;
    }
    let mass_only = WallWeights {
        mass: 1.0,
        history: 0.0,
        stiffness: 0.0,
    };
    let (m, _) = assemble(&s, mass_only, None, &[]);
    let (k, _) = assemble(&s, WallWeights::STATIC, None, &[]);
    let energy = |u: &[f64], v: &[f64]| {
        let (mut mv, mut ku) = (vec![0.0; s.n_dofs()], vec![0.0; s.n_dofs()]);
        let pad = |x: &[f64]| {
            let mut y = x.to_vec();
            y.resize(s.n_dofs(), 0.0);
            y
        };
        s.pattern.mul(&m, &pad(v), &mut mv);
        s.pattern.mul(&k, &pad(u), &mut ku);
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        0.5 * dot(&mv[..nv], v) + 0.5 * dot(&ku[..nv], u)
    };
    // M a₀ = −K u₀: the consistent start (ρ_s is in M; the mass weight is 1).
    let state0 = State {
        displacement: u0.clone(),
        ..State::rest(s.n_dofs(), nv, true)
    };
    let (mut m0, mut b0) = assemble(&s, mass_only, Some(&state0), &u0);
    fix(&s.pattern, &mut m0, &mut b0, &rings);
    let a0: Vec<f64> = LuFactor::new(&s.pattern, &m0).unwrap().solve(&b0)[..nv].to_vec();

    let run = |rho_inf: f64| -> Vec<f64> {
        let ga = GeneralizedAlpha::second_order(rho_inf);
        let dt = 1e-4;
        let w = WallWeights::generalized_alpha(&ga, dt);
        let mut state = State {
            wall_acceleration: a0.clone(),
            ..state0.clone()
        };
        let mut factor = None;
        let mut energies = vec![energy(&state.displacement, &state.solution[..nv])];
        for step in 1..=100 {
            let history: Vec<f64> = (0..nv)
                .map(|i| {
                    ga.stiffness_history(
                        state.displacement[i],
                        state.solution[i],
                        state.wall_acceleration[i],
                        dt,
                    )
                })
                .collect();
            let (mut a, mut b) = assemble(&s, w, Some(&state), &history);
            fix(&s.pattern, &mut a, &mut b, &rings);
            let lu = factor.get_or_insert_with(|| LuFactor::new(&s.pattern, &a).unwrap());
            let v = lu.solve(&b);
            let mut next = state.clone();
            for i in 0..nv {
                let (u, vo, ao) = (
                    state.displacement[i],
                    state.solution[i],
                    state.wall_acceleration[i],
                );
                next.displacement[i] = if on_ring[i] {
                    0.0
                } else {
                    ga.displacement(u, v[i], vo, ao, dt)
                };
                next.wall_acceleration[i] = ga.acceleration(v[i], vo, ao, dt);
                next.solution[i] = v[i];
            }
            next.step = step;
            state = next;
            energies.push(energy(&state.displacement, &state.solution[..nv]));
        }
        energies
    };
    let conserving = run(1.0);
    let e0 = conserving[0];
    let drift = conserving
        .iter()
        .map(|e| (e - e0).abs() / e0)
        .fold(0.0, f64::max);
    let damped = run(0.5);
    let loss = 1.0 - damped[100] / e0;
    println!(
        "energy {e0:.4e} J: ρ∞ = 1 drifts by at most {:.2e} of it over 100 steps; ρ∞ = 0.5 loses {:.2}%",
        drift,
        100.0 * loss
    );
    // Measured: drift 1.3e-14 (the trapezoidal rule conserves this energy exactly, so only
    // round-off is left), loss 72%.
    assert!(drift < 1e-12, "ρ∞ = 1: energy drift {drift:.3e}");
    assert!(loss > 0.5, "ρ∞ = 0.5: lost only {loss:.3e}");
}
