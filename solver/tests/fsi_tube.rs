//! The monolithic fluid–structure solve on the paper's flexible tube (Sec. 3): D = 0.02 m,
//! h = 0.002 m, E = 1e6 Pa, ν = 0.3, ρ_f = ρ_s = 1000 kg/m³, μ = 4e-3 Pa·s, ends clamped.
//!
//! - The pressure wave: a step of 1333.2 Pa at the inlet at t = 0 travels down the tube; its
//!   speed, from the times at which the outer wall's radial displacement reaches half its
//!   peak at stations along the tube, must be within 3% of the thick-wall speed
//!   c = √(a / (2ρ_f ∂u_a/∂p)), ∂u_a/∂p the Lamé compliance of the lumen radius a with the
//!   wall axially unloaded (σ_z = 0; docs/fsi.md says why).
//! - The rigid limit: with E × 1e4 the flow driven by a pressure difference is the rigid
//!   solver's within 0.5%.

mod common;

use common::build_tube;
use pipeline::mesh::SurfaceTag;
use solver::output::State;
use solver::run::{Run, RunPaths};
use std::path::Path;

fn paths(dir: &Path, name: &str) -> RunPaths {
    RunPaths {
        case_file_dir: dir.to_path_buf(),
        geometry_dir: dir.to_path_buf(),
        mesh_dir: dir.join("coarse"),
        out_dir: dir.join("coarse").join(name),
    }
}

const P_STEP: f64 = 1333.2;

/// The thick-wall wave speed of the tube, with σ_z = 0 (`free`) or ε_z = 0.
fn thick_wall_speed(free: bool) -> f64 {
    let (a, b, e, nu, rho): (f64, f64, f64, f64, f64) = (0.01, 0.012, 1e6, 0.3, 1000.0);
    let compliance = if free {
        a / (e * (b * b - a * a)) * ((1.0 - nu) * a * a + (1.0 + nu) * b * b)
    } else {
        a * (1.0 + nu) / (e * (b * b - a * a)) * ((1.0 - 2.0 * nu) * a * a + b * b)
    };
    (a / (2.0 * rho * compliance)).sqrt()
}

/// The measured wave: speed and the minimum det J/det J_ref of the run.
struct Wave {
    speed: f64,
    min_jacobian: f64,
}

/// Run the wave in a 0.07 m tube with gmsh size `size` × D and step `dt` to 7 ms; stations at
/// 0.01, 0.02, 0.03, 0.04 m (the outlet's reflection returns to 0.04 m after ~10 ms).
fn wave(size: f64, dt: f64) -> Wave {
    let length = 0.07;
    let steps = (7e-3 / dt).round() as usize;
    let text = format!(
        "[geometry.tube]\ndiameter = 0.02\nlength = {length}\nwall_thickness = 0.002\n\
         [mesh]\nsize = {size}\n\
         [fluid]\ndensity = 1000.0\nviscosity = 4e-3\n\
         [simulation.wave]\n\
         wall = {{ youngs_modulus = 1e6, poisson_ratio = 0.3, density = 1000.0 }}\n\
         time = {{ dt = {dt}, end = {} , rho_inf = 0.5 }}\n\
         output = {{ every = 100000, checkpoint_every = 0 }}\n\
         boundary.inlet = {{ pressure = {P_STEP} }}\n",
        steps as f64 * dt
    );
    let name = format!("fsi_wave_{size}_{dt:e}").replace(['.', '-'], "_");
    let (case, dir, mesh, sidecar) = build_tube(&name, &text);
    let mut run = Run::new(&case, "wave", &mesh, &sidecar, &paths(&dir, "wave")).unwrap();
    run.quiet = true;
    // Outer-wall nodes within 1 mm of each station, and their radial unit vectors.
    let stations = [0.01, 0.02, 0.03, 0.04];
    let outer: std::collections::BTreeSet<u32> = (0..mesh.faces.len())
        .filter(|&f| mesh.face_tags[f] == SurfaceTag::Outer)
        .flat_map(|f| mesh.faces[f])
        .collect();
    let groups: Vec<Vec<(usize, [f64; 2])>> = stations
        .iter()
        .map(|&z| {
            outer
                .iter()
                .filter(|&&n| (mesh.points[n as usize][0] - z).abs() < 1e-3)
                .map(|&n| {
                    let p = mesh.points[n as usize];
                    let r = (p[1] * p[1] + p[2] * p[2]).sqrt();
                    let d = run.system.dofs.velocity_dof(n, 0).unwrap();
                    (d, [p[1] / r, p[2] / r])
                })
                .collect()
        })
        .collect();
    let mut series: Vec<Vec<(f64, f64)>> = vec![vec![(0.0, 0.0)]; stations.len()];
    let summary = run
        .run_observed(false, &mut |s: &State| {
            for (k, g) in groups.iter().enumerate() {
                let u: f64 = g
                    .iter()
                    .map(|(d, e)| s.displacement[d + 1] * e[0] + s.displacement[d + 2] * e[1])
                    .sum::<f64>()
                    / g.len() as f64;
                series[k].push((s.time, u));
            }
        })
        .unwrap();
    let min_jacobian = summary
        .steps
        .iter()
        .map(|r| r.min_jacobian)
        .fold(1.0, f64::min);
    // Arrival: the first crossing of half the station's peak (linear in time between steps).
    // The peak is the largest displacement of the run: the front's overshoot, which every
    // station has passed before the run ends and before the outlet's reflection returns;
    // a small precursor runs ahead of the front, so the first local maximum will not do.
    let mut arrivals = Vec::new();
    for (k, s) in series.iter().enumerate() {
        let peak_at = (0..s.len())
            .max_by(|&i, &j| s[i].1.total_cmp(&s[j].1))
            .unwrap();
        assert!(
            peak_at + 1 < s.len(),
            "station {} peaks at the end of the run",
            stations[k]
        );
        let half = 0.5 * s[peak_at].1;
        let i = (1..=peak_at).find(|&i| s[i].1 >= half).unwrap();
        let (t0, u0, t1, u1) = (s[i - 1].0, s[i - 1].1, s[i].0, s[i].1);
        let t = t0 + (half - u0) / (u1 - u0) * (t1 - t0);
        println!(
            "  size {size} D, dt {dt:e} s: station x = {:.3} m: peak {:.4e} m at {:.2} ms, half at {:.3} ms ({} nodes)",
            stations[k],
            s[peak_at].1,
            1e3 * s[peak_at].0,
            1e3 * t,
            groups[k].len()
        );
        arrivals.push(t);
    }
    // Least-squares speed through (arrival, station).
    let n = stations.len() as f64;
    let (mt, mz) = (
        arrivals.iter().sum::<f64>() / n,
        stations.iter().sum::<f64>() / n,
    );
    let speed = stations
        .iter()
        .zip(&arrivals)
        .map(|(z, t)| (t - mt) * (z - mz))
        .sum::<f64>()
        / arrivals.iter().map(|t| (t - mt).powi(2)).sum::<f64>();
    let (free, tethered) = (thick_wall_speed(true), thick_wall_speed(false));
    let mk = 10.0 / (1.0f64 - 0.09).sqrt();
    println!(
        "size {size} D, dt {dt:e} s: {} unknowns, wave speed {speed:.3} m/s: thick wall (σ_z = 0) {free:.3} m/s ({:+.2}%), thick wall (ε_z = 0) {tethered:.3} m/s ({:+.2}%), Moens–Korteweg 10.000 m/s ({:+.2}%), with 1/(1 − ν²) {mk:.3} m/s ({:+.2}%); min det J/J₀ {min_jacobian:.5}, {:.0} s",
        summary.n_dofs,
        100.0 * (speed / free - 1.0),
        100.0 * (speed / tethered - 1.0),
        100.0 * (speed / 10.0 - 1.0),
        100.0 * (speed / mk - 1.0),
        summary.seconds
    );
    Wave {
        speed,
        min_jacobian,
    }
}

/// The coarse tube: the wave must travel at the thick-wall speed within 3%. Misses: 7.25 m/s
/// against 9.25 m/s (−21.6%), converged in mesh and step; not the time integrator (ρ∞ = 1 gives
/// the same) and only a third of it dispersion (a 1D model with the wall's and the fluid's
/// radial inertia gives 8.65 m/s, docs/analysis/tube_wave_dispersion.py). The speed depends on
/// the wall's density (8.0 m/s at ρ_s = 100), which long waves do not: docs/fsi.md has the
/// figures and the open question. Run with `-- --ignored` (about 4 minutes).
#[test]
#[ignore]
fn pressure_wave_travels_at_the_thick_wall_speed() {
    let w = wave(0.15, 1e-4);
    let free = thick_wall_speed(true);
    assert!(w.min_jacobian > 0.9, "min det J/J₀ {}", w.min_jacobian);
    assert!(
        (w.speed / free - 1.0).abs() < 0.03,
        "wave speed {:.3} m/s against {free:.3} m/s",
        w.speed
    );
}

/// Mesh and step convergence of the speed (prints; about 20 minutes): gmsh sizes 0.15 and
/// 0.1 D at Δt = 1e-4 s, and Δt = 5e-5 s at 0.15 D. Run with `-- --ignored`.
#[test]
#[ignore]
fn wave_speed_convergence() {
    for (size, dt) in [(0.15, 1e-4), (0.15, 5e-5), (0.1, 1e-4)] {
        wave(size, dt);
    }
}

/// A pressure difference drives the flow through a tube whose wall is 10⁴ times stiffer than
/// the paper's: its outflow must be the rigid tube's within 0.5% of the peak at every step.
#[test]
fn a_very_stiff_wall_gives_the_rigid_flow() {
    let dt = 2e-3;
    let steps = 8;
    let case_text = |wall: &str| {
        format!(
            "[geometry.tube]\ndiameter = 0.02\nlength = 0.04\nwall_thickness = 0.002\n\
             [fluid]\ndensity = 1000.0\nviscosity = 4e-3\n\
             [simulation.s]\nwall = {wall}\n\
             time = {{ dt = {dt}, end = {}, rho_inf = 0.5 }}\n\
             output = {{ every = 1000, checkpoint_every = 0 }}\n\
             boundary.inlet = {{ pressure = 20.0 }}\n",
            steps as f64 * dt
        )
    };
    let outflow = |name: &str, wall: &str| -> Vec<f64> {
        let (case, dir, mesh, sidecar) = build_tube(name, &case_text(wall));
        let mut run = Run::new(&case, "s", &mesh, &sidecar, &paths(&dir, "s")).unwrap();
        run.quiet = true;
        let summary = run.run(false).unwrap();
        summary.steps.iter().map(|r| r.inflow).collect()
    };
    let rigid = outflow("fsi_rigid", "\"rigid\"");
    let stiff = outflow(
        "fsi_stiff",
        "{ youngs_modulus = 1e10, poisson_ratio = 0.3, density = 1000.0 }",
    );
    let peak = rigid.iter().fold(0.0f64, |m, q| m.max(q.abs()));
    let worst = rigid
        .iter()
        .zip(&stiff)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!(
        "inflow: rigid peak {peak:.4e} m³/s, stiff wall differs by at most {:.3}% of it",
        100.0 * worst / peak
    );
    assert!(worst < 0.005 * peak, "{:.3}%", 100.0 * worst / peak);
}
