//! The ALE mesh motion on its own, on the coarse tube (no wall solve):
//! - a uniform flow is an exact discrete solution of a step whatever the mesh does (a rigid
//!   translation, a rigid rotation, the extension of a bulging wall): its residual vanishes to
//!   round-off. In this non-conservative ALE form that holds for any mesh velocity (∇v = 0), so
//!   it checks the moving mesh's geometry, not the mesh velocity; no discrete geometric
//!   conservation law on element volumes is enforced (docs/method.md);
//! - Galilean invariance: a non-uniform flow on a mesh translating at velocity c, the flow
//!   carried with it (v + c), has the residual of the same flow on the mesh at rest, with the
//!   mesh velocity the solver's own (eq. 17, [`mesh_velocity`]); a mesh velocity 1% off
//!   changes that residual by far more than the tolerance, which the test also checks;
//! - the extension (method.md eq. 16) keeps the openings planar when their normal component is
//!   held, gives the lumen the wall's displacement, and carries a rigid translation of the wall
//!   through the fluid exactly.

use super::{mesh_velocity, MeshMotion};
use crate::fluid::{Fluid, Weights};
use crate::state::State;
use crate::system::{FlowSystem, StepData};
use crate::test_support::build_tube;
use crate::time::Integrator;
use crate::wall::WallWeights;
use nalgebra::{Rotation3, Vector3};
use pipeline::case::Stabilisation;
use pipeline::mesh::{SurfaceTag, TaggedMesh};

const CASE: &str = "[geometry.tube]\ndiameter = 0.02\nlength = 0.03\nwall_thickness = 0.002\n\
    [fluid]\ndensity = 1000.0\nviscosity = 4e-3\n";

const DT: f64 = 1e-3;

fn fluid() -> Fluid {
    Fluid {
        density: 1000.0,
        viscosity: 4e-3,
    }
}

/// The residual b − A x of one generalized-α step (no conditions imposed: every row is the
/// weak form's volume terms) at `x` after `old`, the mesh displaced by `d` with mesh velocity
/// `w` (per velocity unknown).
fn residual(system: &FlowSystem, x: &[f64], old: &State, d: &[f64], w: &[f64]) -> Vec<f64> {
    let i = Integrator::new(DT, 0.5);
    let data = StepData {
        old: Some(old),
        weights: Weights::generalized_alpha(&i.fluid, DT, Stabilisation::Upwind),
        wall_weights: WallWeights::STATIC,
        wall_history: &[],
        mesh_displacement: d,
        mesh_velocity: w,
    };
    let mut values = vec![0.0; system.pattern.nnz()];
    let mut rhs = vec![0.0; x.len()];
    system.assemble(x, &data, false, &mut values, &mut rhs);
    let mut ax = vec![0.0; x.len()];
    system.pattern.mul(&values, x, &mut ax);
    rhs.iter().zip(&ax).map(|(b, a)| b - a).collect()
}

/// A velocity-block array from a vector field of the node's reference position.
fn nodal(system: &FlowSystem, f: &dyn Fn(Vector3<f64>) -> Vector3<f64>) -> Vec<f64> {
    let mut out = vec![0.0; system.dofs.n_velocity()];
    for (node, p) in system.mesh.points.iter().enumerate() {
        if let Some(d) = system.dofs.velocity_dof(node as u32, 0) {
            let v = f(Vector3::from(*p));
            out[d..d + 3].copy_from_slice(v.as_slice());
        }
    }
    out
}

/// A state whose velocity block is `v` and pressure 0, at rest in acceleration.
fn state(system: &FlowSystem, v: &[f64]) -> State {
    let mut s = State::rest(system.n_dofs(), v.len(), false);
    s.solution[..v.len()].copy_from_slice(v);
    s
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

fn lumen_nodes(mesh: &TaggedMesh) -> Vec<u32> {
    let mut nodes: Vec<u32> = (0..mesh.faces.len())
        .filter(|&f| mesh.face_tags[f] == SurfaceTag::LUMEN)
        .flat_map(|f| mesh.faces[f].to_vec())
        .collect();
    nodes.sort_unstable();
    nodes.dedup();
    nodes
}

fn opening_nodes(mesh: &TaggedMesh) -> Vec<u32> {
    let mut nodes: Vec<u32> = (0..mesh.faces.len())
        .filter(|&f| mesh.face_tags[f].is_disk())
        .flat_map(|f| mesh.faces[f].to_vec())
        .collect();
    nodes.sort_unstable();
    nodes.dedup();
    nodes
}

/// A bulge of the wall, 0.2 mm at mid-length on the lumen (radius 10 mm), radial about the
/// tube's axis (x), zero at the ends; on every velocity node (the extension reads the lumen's).
fn bulge(system: &FlowSystem, length: f64) -> Vec<f64> {
    nodal(system, &|p| {
        let r = Vector3::new(0.0, p.y, p.z);
        let s = (std::f64::consts::PI * p.x / length).sin();
        r * (2e-4 / 0.01 * s)
    })
}

#[test]
fn mesh_motion_keeps_uniform_flow_is_galilean_and_keeps_the_openings() {
    let (_, _, mesh, sidecar) = build_tube("mesh_motion", CASE);
    let axis = Vector3::from(sidecar.opening("inlet").unwrap().normal);
    assert!(
        (axis.x.abs() - 1.0).abs() < 1e-12,
        "the tube lies along x: {axis:?}"
    );
    let length = 0.03;
    let system = FlowSystem::new(&mesh, fluid(), None);
    let nv = system.dofs.n_velocity();

    // The extension with the openings' normal (x) component held: sliding ends.
    let sliding = MeshMotion::new(&mesh, &system.dofs, &|_| [true, false, false]).unwrap();
    let mut d_bulge = bulge(&system, length);
    let wall = d_bulge.clone();
    sliding.extend(&mut d_bulge);
    let node_value = |v: &[f64], n: u32| {
        let d = system.dofs.velocity_dof(n, 0).unwrap();
        Vector3::new(v[d], v[d + 1], v[d + 2])
    };
    let off_plane = opening_nodes(&mesh)
        .iter()
        .map(|&n| node_value(&d_bulge, n).x.abs())
        .fold(0.0f64, f64::max);
    let lumen_off = lumen_nodes(&mesh)
        .iter()
        .map(|&n| (node_value(&d_bulge, n) - node_value(&wall, n)).norm())
        .fold(0.0f64, f64::max);
    let inner = max_abs(&d_bulge);
    println!(
        "bulge of 0.2 mm: openings' normal displacement at most {off_plane:.1e} m, lumen off the wall by {lumen_off:.1e} m, largest {inner:.3e} m"
    );
    assert!(
        off_plane <= 1e-12 * 2e-4,
        "an opening leaves its plane: {off_plane:e} m"
    );
    assert!(
        lumen_off <= 1e-12 * 2e-4,
        "the lumen is off the wall's displacement by {lumen_off:e} m"
    );
    assert!(inner <= 2e-4 * (1.0 + 1e-9));

    // A rigid translation of the wall, openings free: the fluid follows it exactly.
    let free = MeshMotion::new(&mesh, &system.dofs, &|_| [false; 3]).unwrap();
    let c = Vector3::new(1e-4, -2e-4, 5e-5);
    let mut d_shift = nodal(&system, &|_| c);
    free.extend(&mut d_shift);
    let shift_error = (0..nv / 3)
        .map(|k| (Vector3::new(d_shift[3 * k], d_shift[3 * k + 1], d_shift[3 * k + 2]) - c).norm())
        .fold(0.0f64, f64::max);
    println!(
        "rigid translation extended: off by {:.1e} of it",
        shift_error / c.norm()
    );
    assert!(shift_error < 1e-10 * c.norm(), "{shift_error:e} m");

    // A uniform flow on every motion, w = d/Δt (dⁿ = 0).
    let u = Vector3::new(0.1, 0.05, -0.02);
    let uniform = nodal(&system, &|_| u);
    let x = state(&system, &uniform).solution;
    let old = state(&system, &uniform);
    let rotation = Rotation3::from_axis_angle(&Vector3::x_axis(), 0.3)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), 0.1);
    let centre = Vector3::new(0.5 * length, 0.001, 0.0);
    let d_rotation = nodal(&system, &|p| rotation * (p - centre) + centre - p);
    let at_rest = residual(&system, &x, &old, &[], &[]);
    // The scale: the step's inertia term c_m ρ (w, u) alone (the flow from rest).
    let from_rest = State::rest(system.n_dofs(), nv, false);
    let scale = max_abs(&residual(&system, &x, &from_rest, &[], &[])[..nv]);
    println!(
        "uniform flow, mesh at rest: residual {:.1e} of the inertia term",
        max_abs(&at_rest) / scale
    );
    for (name, d) in [
        ("translation", d_shift.clone()),
        ("rotation (0.3 rad about x, 0.1 rad about y)", d_rotation),
        ("bulging wall", d_bulge.clone()),
    ] {
        let w: Vec<f64> = d.iter().map(|v| v / DT).collect();
        let r = residual(&system, &x, &old, &d, &w);
        println!(
            "uniform flow, {name}: residual {:.1e} of the inertia term",
            max_abs(&r) / scale
        );
        // Measured 5.4e-16 to 6.8e-16.
        assert!(
            max_abs(&r) < 1e-13 * scale,
            "{name}: residual {:e}",
            max_abs(&r)
        );
    }

    // Galilean invariance: a non-uniform flow (and its last step) carried by a mesh moving at c.
    let field = |p: Vector3<f64>| {
        Vector3::new(
            0.2 * (1.0 - (p.y * p.y + p.z * p.z) / 1e-4) + 3.0 * p.x * p.y,
            0.5 * p.x * p.z,
            -0.7 * p.y * p.x + 2.0 * p.z * p.z,
        )
    };
    let v = nodal(&system, &field);
    let v_old = nodal(&system, &|p| 0.9 * field(p));
    let mut x = state(&system, &v).solution;
    for (k, p) in x[nv..].iter_mut().enumerate() {
        *p = 10.0 * (k % 7) as f64;
    }
    let old = state(&system, &v_old);
    let still = residual(&system, &x, &old, &[], &[]);
    let speed = c / DT;
    let carried = |a: &[f64]| -> Vec<f64> {
        a.iter()
            .enumerate()
            .map(|(k, v)| if k < nv { v + speed[k % 3] } else { *v })
            .collect()
    };
    let mut moving_old = old.clone();
    moving_old.solution = carried(&old.solution);
    let d_translated = nodal(&system, &|_| c);
    let mut w = vec![0.0; nv];
    mesh_velocity(
        &system.fluid_node,
        &d_translated,
        &vec![0.0; nv],
        DT,
        &mut w,
    );
    let galilean = |w: &[f64]| {
        let moved = residual(&system, &carried(&x), &moving_old, &d_translated, w);
        still
            .iter()
            .zip(&moved)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
            / max_abs(&still)
    };
    let diff = galilean(&w);
    let off: Vec<f64> = w.iter().map(|v| 1.01 * v).collect();
    let diff_off = galilean(&off);
    println!(
        "non-uniform flow carried at {:.2} m/s: residual differs by {diff:.1e} of its largest entry ({diff_off:.1e} with the mesh velocity 1% off)",
        speed.norm(),
    );
    // Measured 5.6e-15; 1% off in the mesh velocity gives 2.1e-3.
    let tolerance = 1e-12;
    assert!(diff < tolerance, "{diff:e} of the residual");
    assert!(
        diff_off > 1e3 * tolerance,
        "a 1% error in the mesh velocity changes the residual by only {diff_off:e}"
    );
}
