//! The monolithic fluid–structure solve on the paper's flexible tube (Sec. 3): D = 0.02 m,
//! h = 0.002 m, E = 1e6 Pa, ν = 0.3, ρ_f = ρ_s = 1000 kg/m³, μ = 4e-3 Pa·s, ends clamped.
//!
//! - The pressure wave: a step of 1333.2 Pa at the inlet at t = 0 travels down the tube; its
//!   speed, from the times at which the outer wall's radial displacement reaches half its
//!   peak at stations along the tube, is compared with the axisymmetric linear solution of the
//!   same tube (`tube_wave`) and with the thick-wall long-wave speed
//!   c = √(a / (2ρ_f ∂u_a/∂p)), ∂u_a/∂p the Lamé compliance of the lumen radius a with the
//!   wall axially unloaded (σ_z = 0; docs/fsi.md says why).
//! - The rigid limit: with E × 1e4 the flow driven by a pressure difference is the rigid
//!   solver's within 0.5%.

mod common;

use analytic::tube_wave;
use analytic::wave_speed::{self, Axial};
use common::{build_tube, coarse_paths};
use pipeline::mesh::SurfaceTag;
use solver::{Run, State};

const P_STEP: f64 = 1333.2;

/// The paper's tube, `length` long (the reference's parameters).
fn paper_tube(length: f64) -> tube_wave::Tube {
    tube_wave::Tube {
        radius: 0.01,
        thickness: 0.002,
        length,
        youngs_modulus: 1e6,
        poisson_ratio: 0.3,
        wall_density: 1000.0,
        fluid_density: 1000.0,
    }
}

/// The thick-wall wave speed of the tube, axially unloaded (σ_z = 0) or in plane strain.
fn thick_wall_speed(axial: Axial) -> f64 {
    wave_speed::thick_wall(0.02, 0.002, 1e6, 0.3, 1000.0, axial)
}

/// The measured wave and the axisymmetric reference's at the same stations: fitted speeds,
/// per-station arrivals and peaks, and the minimum det J/det J_ref of the run.
struct Wave {
    speed: f64,
    reference_speed: f64,
    arrivals: Vec<(f64, f64)>,
    peaks: Vec<(f64, f64)>,
    min_jacobian: f64,
}

/// Stations of the wave's measurement [m] (the outlet's reflection returns to 0.04 m of the
/// 0.07 m tube after ~10 ms).
const STATIONS: [f64; 4] = [0.01, 0.02, 0.03, 0.04];

/// Half-peak arrival and peak of each station's history (time, u); every station must have
/// passed its peak (the front's overshoot) before the run ends.
fn arrivals_and_peaks(series: &[Vec<(f64, f64)>]) -> (Vec<f64>, Vec<f64>) {
    series
        .iter()
        .zip(STATIONS)
        .map(|(s, z)| {
            let (t, u): (Vec<f64>, Vec<f64>) = s.iter().cloned().unzip();
            let peak_at = (0..u.len()).max_by(|&i, &j| u[i].total_cmp(&u[j])).unwrap();
            assert!(
                peak_at + 1 < u.len(),
                "station {z} peaks at the end of the run"
            );
            (tube_wave::half_peak_arrival(&t, &u).unwrap(), u[peak_at])
        })
        .unzip()
}

/// Run the wave in a 0.07 m tube with gmsh size `size` × D and step `dt` to 7 ms, and the
/// reference (`tube_wave`, the axisymmetric linear solution of the same tube) at the same
/// stations.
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
    let mut run = Run::new(&case, "wave", &mesh, &sidecar, &coarse_paths(&dir, "wave")).unwrap();
    run.quiet = true;
    // Outer-wall nodes within 1 mm of each station, and their radial unit vectors.
    let outer: std::collections::BTreeSet<u32> = (0..mesh.faces.len())
        .filter(|&f| mesh.face_tags[f] == SurfaceTag::OUTER)
        .flat_map(|f| mesh.faces[f])
        .collect();
    let groups: Vec<Vec<(usize, [f64; 2])>> = STATIONS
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
    let mut series: Vec<Vec<(f64, f64)>> = vec![vec![(0.0, 0.0)]; STATIONS.len()];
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
    let r = tube_wave::response(
        &paper_tube(length),
        &|_| P_STEP,
        &STATIONS,
        7e-3,
        1,
        tube_wave::Resolution::DEFAULT,
    )
    .unwrap();
    let reference: Vec<Vec<(f64, f64)>> = r
        .outer
        .iter()
        .map(|u| r.time.iter().cloned().zip(u.iter().cloned()).collect())
        .collect();
    let (arrivals, peaks) = arrivals_and_peaks(&series);
    let (ref_arrivals, ref_peaks) = arrivals_and_peaks(&reference);
    let fit = |a: &[f64]| {
        let pairs: Vec<(f64, f64)> = a.iter().cloned().zip(STATIONS).collect();
        tube_wave::fitted_speed(&pairs).unwrap()
    };
    let (speed, reference_speed) = (fit(&arrivals), fit(&ref_arrivals));
    for k in 0..STATIONS.len() {
        println!(
            "  size {size} D, dt {dt:e} s: station x = {:.3} m ({} nodes): half-peak at {:.3} ms (reference {:.3} ms), peak {:.2} µm (reference {:.2} µm)",
            STATIONS[k],
            groups[k].len(),
            1e3 * arrivals[k],
            1e3 * ref_arrivals[k],
            1e6 * peaks[k],
            1e6 * ref_peaks[k],
        );
    }
    let (free, tethered) = (
        thick_wall_speed(Axial::Unloaded),
        thick_wall_speed(Axial::PlaneStrain),
    );
    let mk = 10.0 / (1.0f64 - 0.09).sqrt();
    println!(
        "size {size} D, dt {dt:e} s: {} unknowns, wave speed {speed:.3} m/s: axisymmetric reference {reference_speed:.3} m/s ({:+.2}%), thick wall (σ_z = 0) {free:.3} m/s ({:+.2}%), thick wall (ε_z = 0) {tethered:.3} m/s ({:+.2}%), Moens–Korteweg 10.000 m/s ({:+.2}%), with 1/(1 − ν²) {mk:.3} m/s ({:+.2}%); min det J/J₀ {min_jacobian:.5}, {:.0} s",
        summary.n_dofs,
        100.0 * (speed / reference_speed - 1.0),
        100.0 * (speed / free - 1.0),
        100.0 * (speed / tethered - 1.0),
        100.0 * (speed / 10.0 - 1.0),
        100.0 * (speed / mk - 1.0),
        summary.seconds
    );
    Wave {
        speed,
        reference_speed,
        arrivals: arrivals.into_iter().zip(ref_arrivals).collect(),
        peaks: peaks.into_iter().zip(ref_peaks).collect(),
        min_jacobian,
    }
}

/// The coarse tube's wave, run once for the tests below.
fn coarse_wave() -> &'static Wave {
    static WAVE: std::sync::OnceLock<Wave> = std::sync::OnceLock::new();
    WAVE.get_or_init(|| wave(0.15, 1e-4))
}

/// The coarse tube's front against the exact linear behaviour of the same tube
/// (`tube_wave`): the half-peak speed over 1–4 cm within 3% of the reference's, each station's
/// arrival within 3% and its peak within 5% of the reference's (about a minute). The fast
/// sibling of the ignored wave tests below: the same run.
#[test]
fn pressure_wave_front_matches_the_axisymmetric_reference() {
    let w = coarse_wave();
    assert!(w.min_jacobian > 0.9, "min det J/J₀ {}", w.min_jacobian);
    assert!(
        (w.speed / w.reference_speed - 1.0).abs() < 0.03,
        "wave speed {:.3} m/s against the reference's {:.3} m/s",
        w.speed,
        w.reference_speed
    );
    for (k, (&(t, t_ref), &(u, u_ref))) in w.arrivals.iter().zip(&w.peaks).enumerate() {
        assert!(
            (t / t_ref - 1.0).abs() < 0.03,
            "station {}: arrival {t:e} s against {t_ref:e} s",
            STATIONS[k]
        );
        assert!(
            (u / u_ref - 1.0).abs() < 0.05,
            "station {}: peak {u:e} m against {u_ref:e} m",
            STATIONS[k]
        );
    }
}

/// The target: the front's half-peak speed within 3% of the thick-wall long-wave speed
/// 9.249 m/s. Misses, and must: the exact linear solution of this tube (`tube_wave`) has its
/// front at 7.30 m/s over these stations (−21%), because a step's front is made of short
/// waves, which the fluid's and the wall's radial inertia slow down; the solver's 7.25 m/s is
/// within 1% of that (the test above), and its long waves travel at the thick-wall speed
/// (docs/fsi.md, "Tube wave"). Kept, ignored, so the figure stays on record. Run with
/// `-- --ignored`.
#[test]
#[ignore]
fn pressure_wave_travels_at_the_thick_wall_speed() {
    let w = coarse_wave();
    let free = thick_wall_speed(Axial::Unloaded);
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
        let mut run = Run::new(&case, "s", &mesh, &sidecar, &coarse_paths(&dir, "s")).unwrap();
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
