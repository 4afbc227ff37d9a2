//! A few steps of the coarse flexible carotid (`pulsatile-windkessel` from rest: the rigid
//! case's inflow, RCR outlets, the wall moving), checking what every flexible figure rests on:
//! - mass: the fluid's flux out of its whole deformed boundary, openings and lumen, is zero
//!   (inflow − outflow is the lumen's flux ∫_Γ v·n dA, v the wall's velocity there), measured by
//!   face quadrature on the deformed mesh, not by the assembly's volume terms;
//! - the mesh motion's volume: V(dⁿ⁺¹) − V(dⁿ) is Δt ∫₀¹ ∮ w·n dA ds, w = (dⁿ⁺¹ − dⁿ)/Δt, over
//!   the boundary moving linearly between the two (Simpson's rule is exact: V is cubic in s);
//! - the two together: the lumen's volume rate from the mesh motion against the fluid's
//!   inflow − outflow, which agree only to the time discretisation (no discrete geometric
//!   conservation law is enforced, docs/method.md);
//! - the wall's displacement is Newmark's of its velocity (eq. 11, written out here from ρ∞);
//! - every fluid element stays valid (det J/det J_ref bounded below).

mod common;

use common::repo;
use nalgebra::Vector3;
use pipeline::case::{Case, Profile};
use pipeline::mesh::{Region, SurfaceTag, TaggedMesh};
use pipeline::sidecar::Sidecar;
use pipeline::signal::TimeSignal;
use solver::{Run, RunPaths, State};

const SIMULATION: &str = "pulsatile-windkessel";
const STEPS: usize = 4;
const DT: f64 = 0.00951;
const RHO_INF: f64 = 0.5;

/// The case's Windkessel simulation, started from rest and cut to `STEPS` steps.
fn case_text() -> String {
    let text = std::fs::read_to_string(repo().join("cases").join("carotid.toml")).unwrap();
    let at = text
        .find(&format!("[simulation.{SIMULATION}]"))
        .expect("the case has the Windkessel simulation");
    let (head, section) = text.split_at(at);
    let section = section
        .replace(
            "start = { from = \"pulsatile-rigid\", time = 1.902, wall = \"loaded\" }\n",
            "",
        )
        .replace("end = 3.804", &format!("end = {:e}", STEPS as f64 * DT));
    assert!(!section.contains("start ="), "the start is removed");
    format!("{head}{section}")
}

/// The mesh with every node moved by the displacement `d` (per velocity unknown).
fn deformed(mesh: &TaggedMesh, run: &Run, d: &[f64]) -> TaggedMesh {
    let mut out = mesh.clone();
    for (n, p) in out.points.iter_mut().enumerate() {
        if let Some(k) = run.system.dofs.velocity_dof(n as u32, 0) {
            for c in 0..3 {
                p[c] += d[k + c];
            }
        }
    }
    out
}

/// ∮ f·n dA over `faces` of `mesh` (normals out of the fluid) for the nodal field `f`.
fn flux(run: &Run, mesh: &TaggedMesh, faces: &[usize], f: &[f64]) -> f64 {
    let dofs = &run.system.dofs;
    run.conditions.flux(mesh, faces, |n| {
        let k = dofs.velocity_dof(n, 0).expect("a fluid node");
        Vector3::new(f[k], f[k + 1], f[k + 2])
    })
}

#[test]
fn a_moving_wall_conserves_mass_and_volume_and_keeps_newmark() {
    let dir = repo()
        .join("target")
        .join("test-out")
        .join("flexible_carotid");
    let _ = std::fs::remove_dir_all(&dir);
    let cases = repo().join("cases");
    let case = Case::parse(&case_text(), &cases.join("carotid.toml"), "carotid").unwrap();
    geometry::model(&case, std::path::Path::new("."))
        .unwrap()
        .build(&dir)
        .unwrap();
    meshing::run(&case, &cases, &dir, Profile::Coarse).unwrap();
    let m = dir.join("coarse");
    let mesh = TaggedMesh::read(&m.join("mesh.vtu"), &m.join("boundary.vtu")).unwrap();
    let sidecar = Sidecar::read(&dir.join("geometry.json")).unwrap();
    let paths = RunPaths {
        case_file_dir: cases.clone(),
        geometry_dir: dir.clone(),
        mesh_dir: m.clone(),
        out_dir: m.join(SIMULATION),
    };
    let mut run = Run::new(&case, SIMULATION, &mesh, &sidecar, &paths).unwrap();
    run.quiet = std::env::var_os("FLEXIBLE_VERBOSE").is_none();

    // The peak of the imposed inflow over its cycle: the scale of every flow below.
    let inflow = &case.simulation[SIMULATION].boundary["inlet"];
    let signal = TimeSignal::new(&inflow.velocity.as_ref().unwrap().flow, &cases, "flow").unwrap();
    let peak = (0..1000)
        .map(|k| signal.value(0.951 * k as f64 / 1000.0).abs())
        .fold(0.0f64, f64::max);

    let fluid_faces = |tags: &[SurfaceTag]| -> Vec<usize> {
        (0..mesh.faces.len())
            .filter(|&f| {
                tags.contains(&mesh.face_tags[f])
                    && mesh.regions[mesh.face_cells[f] as usize] == Region::Fluid
            })
            .collect()
    };
    let disks: Vec<SurfaceTag> = case
        .openings()
        .iter()
        .map(|name| {
            let (disk, _) = sidecar
                .opening_tags(name, &dir.join("geometry.json"))
                .unwrap();
            disk
        })
        .collect();
    let openings = fluid_faces(&disks);
    let lumen = fluid_faces(&[SurfaceTag::LUMEN]);
    let boundary: Vec<usize> = openings.iter().chain(&lumen).copied().collect();
    assert!(!openings.is_empty() && !lumen.is_empty());

    // Chung–Hulbert's second-order parameters of the wall (eq. 11), from ρ∞ alone.
    let alpha_m = (2.0 - RHO_INF) / (1.0 + RHO_INF);
    let alpha_f = 1.0 / (1.0 + RHO_INF);
    let gamma = 0.5 + alpha_m - alpha_f;
    let beta = 0.25 * (1.0 + alpha_m - alpha_f).powi(2);

    let nv = run.system.dofs.n_velocity();
    let wall: Vec<usize> = (0..nv).filter(|&k| run.system.wall_node[k / 3]).collect();
    let mut states = vec![State::rest(run.system.n_dofs(), nv, true)];
    let summary = run
        .run_observed(false, &mut |s: &State| states.push(s.clone()))
        .unwrap();
    assert_eq!(summary.steps.len(), STEPS);
    let (mut mass, mut volume, mut newmark, mut link) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut min_jacobian = f64::INFINITY;
    let mut swept = 0.0f64;
    // The fluxes out through the openings and the lumen of each state, on its own mesh.
    let fluxes: Vec<(f64, f64)> = states
        .iter()
        .map(|s| {
            let now = deformed(&mesh, &run, &s.displacement);
            let v = &s.solution[..nv];
            (flux(&run, &now, &openings, v), flux(&run, &now, &lumen, v))
        })
        .collect();
    for (k, pair) in states.windows(2).enumerate() {
        let (old, new) = (&pair[0], &pair[1]);
        let (d0, d1) = (&old.displacement, &new.displacement);
        let ((_, q_lumen_old), (q_open, q_lumen)) = (fluxes[k], fluxes[k + 1]);
        mass = mass.max((q_open + q_lumen).abs() / peak);

        let w: Vec<f64> = d1.iter().zip(d0).map(|(a, b)| (a - b) / DT).collect();
        let at = |s: f64| -> f64 {
            let d: Vec<f64> = d0.iter().zip(d1).map(|(a, b)| a + s * (b - a)).collect();
            flux(&run, &deformed(&mesh, &run, &d), &boundary, &w)
        };
        let simpson = (at(0.0) + 4.0 * at(0.5) + at(1.0)) / 6.0;
        let (v0, v1) = (run.system.fluid_volume(d0), run.system.fluid_volume(d1));
        volume = volume.max(((v1 - v0) / DT - simpson).abs() / peak);
        swept = swept.max(simpson.abs() / peak);
        // The step's volume change against the trapezoid of the lumen's flux: O(Δt²) apart,
        // by Newmark's (γ, β) at ρ∞ < 1.
        let trapezoid = 0.5 * (q_lumen_old + q_lumen);
        link = link.max(((v1 - v0) / DT - trapezoid).abs() / peak);

        let scale = |x: &[f64]| wall.iter().map(|&k| x[k].abs()).fold(1e-300, f64::max);
        let (du, dd) = (scale(&new.solution), scale(d1));
        for &k in &wall {
            let (a0, a1) = (old.wall_acceleration[k], new.wall_acceleration[k]);
            let velocity =
                new.solution[k] - old.solution[k] - DT * ((1.0 - gamma) * a0 + gamma * a1);
            let displacement =
                d1[k] - d0[k] - DT * old.solution[k] - DT * DT * ((0.5 - beta) * a0 + beta * a1);
            newmark = newmark
                .max((velocity / du).abs())
                .max((displacement / dd).abs());
        }
        min_jacobian = min_jacobian.min(run.system.min_jacobian(d1).0);
        println!(
            "step {}: inflow − outflow {:+.4e} m³/s, lumen flux {:+.4e} (over the step {:+.4e}), mesh volume rate {:+.4e}",
            new.step,
            -q_open,
            q_lumen,
            trapezoid,
            (v1 - v0) / DT
        );
    }
    println!(
        "of the peak inflow {peak:.4e} m³/s: mass balance {mass:.1e}, mesh volume against Simpson \
         {volume:.1e} (volume rate up to {swept:.2e}), mesh volume rate against the lumen flux's \
         trapezoid {link:.2e}; Newmark {newmark:.1e}; smallest det J/J_ref {min_jacobian:.4}"
    );
    // Measured: mass 7.8e-9 (Newton stops there), volume 5.8e-13 (round-off), the
    // wall's volume rate up to 7.7e-2 of the peak inflow, Newmark 1.3e-15, det J 0.991.
    assert!(
        mass < 1e-6,
        "the fluid's boundary flux is {mass:e} of the peak inflow"
    );
    assert!(
        volume < 1e-11,
        "the mesh volume is {volume:e} off the swept flux"
    );
    assert!(swept > 1e-2, "the wall barely moves: {swept:e}");
    assert!(
        newmark < 1e-12,
        "Newmark's relations are off by {newmark:e}"
    );
    assert!(min_jacobian > 0.9, "det J/J_ref falls to {min_jacobian}");
    // Measured 2.6e-3 (steps 1–4 from rest).
    assert!(
        link < 1e-2,
        "the mesh's volume rate is {link:e} of the peak inflow off the lumen's flux"
    );
}
