//! Steady flow in the carotid bifurcation at Re 270 (the paper's Sec. 4.1), through the stage
//! binaries as a user runs them: geometry → mesh (coarse) → solve `steady`. Checks that the
//! Picard iterations converge, that the imposed flow division holds with the net outflow at
//! round-off, and the shape of the axial velocity across section A (the paper's Fig. 5a after
//! Gijsen et al.): skewed towards the divider wall, reversed near the non-divider wall.

mod common;

use common::*;
use fem::shape::tet10_values;
use nalgebra::{Matrix3, Vector3};
use pipeline::vtu::Grid;

/// The velocity of the VTU's quadratic-tetrahedron field at `p` (the cell is found by the
/// barycentric coordinates of its vertices; None outside every cell).
fn sample(grid: &Grid, p: Vector3<f64>) -> Option<Vector3<f64>> {
    let v = &grid.point_field("velocity").unwrap().values;
    for cell in grid.connectivity.chunks(10) {
        let x: [Vector3<f64>; 4] =
            std::array::from_fn(|i| Vector3::from(grid.points[cell[i] as usize]));
        let m = Matrix3::from_columns(&[x[1] - x[0], x[2] - x[0], x[3] - x[0]]);
        let Some(inv) = m.try_inverse() else { continue };
        let l = inv * (p - x[0]);
        let bary = [1.0 - l.sum(), l[0], l[1], l[2]];
        if bary.iter().all(|&b| b >= -1e-9) {
            let n = tet10_values(bary);
            return Some(
                (0..10)
                    .map(|a| {
                        let k = 3 * cell[a] as usize;
                        Vector3::new(v[k], v[k + 1], v[k + 2]) * n[a]
                    })
                    .sum(),
            );
        }
    }
    None
}

#[test]
fn steady_carotid_flow_at_re_270() {
    let dir = scratch("steady-carotid");
    let case = repo().join("cases").join("carotid.toml");
    let (c, o) = (case.to_str().unwrap(), dir.to_str().unwrap());
    for (exe, args) in [
        (env!("CARGO_BIN_EXE_geometry"), vec![c, "--out", o]),
        (env!("CARGO_BIN_EXE_mesh"), vec![c, "--out", o]),
        (env!("CARGO_BIN_EXE_solve"), vec![c, "steady", "--out", o]),
    ] {
        let r = run(exe, &args);
        assert_eq!(r.status, 0, "{exe}: {}", r.stderr);
        print!("{}", r.stdout.lines().last().unwrap_or(""));
        println!();
    }
    let out = dir.join("coarse").join("steady");
    let log = pipeline::table::read_parquet(&out.join("log.parquet")).unwrap();
    let col = |n: &str| log.column(n).unwrap().f64().unwrap().get(0).unwrap();
    let (inflow, net) = (col("inflow"), col("net_outflow"));
    println!(
        "converged: residual {:.2e} from {:.2e}; inflow {inflow:.6e} m³/s, net outflow {net:.1e}",
        col("residual"),
        col("first_residual")
    );
    assert!((inflow - 3.489173117391217e-6).abs() < 1e-12 * inflow);
    assert!(net.abs() < 1e-10 * inflow, "net outflow {net:e}");

    // Axial velocity along section A's bifurcation-plane line, divider wall (−R) to
    // non-divider wall (+R).
    let sidecar = pipeline::sidecar::Sidecar::read(&dir.join("geometry.json")).unwrap();
    let a = sidecar.section("A").unwrap();
    let (origin, normal, e) = (
        Vector3::from(a.origin),
        Vector3::from(a.normal),
        Vector3::from(a.in_plane),
    );
    let grid = Grid::read(&out.join("fields").join("step_000001.vtu")).unwrap();
    let r = a.lumen_radius;
    let profile: Vec<(f64, f64)> = (0..=40)
        .map(|k| -0.95 + 1.9 * k as f64 / 40.0)
        .filter_map(|s| sample(&grid, origin + e * (s * r)).map(|v| (s, v.dot(&normal))))
        .collect();
    assert!(profile.len() > 35, "only {} points inside", profile.len());
    let (s_peak, peak) =
        profile
            .iter()
            .copied()
            .fold((0.0, f64::MIN), |m, p| if p.1 > m.1 { p } else { m });
    let near = |lo: f64, hi: f64| {
        profile
            .iter()
            .filter(|(s, _)| *s >= lo && *s <= hi)
            .map(|p| p.1)
            .fold(f64::MIN, f64::max)
    };
    let (divider, outer) = (near(-0.85, -0.7), near(0.7, 0.85));
    let slowest_outer = profile
        .iter()
        .filter(|(s, _)| *s > 0.5)
        .map(|p| p.1)
        .fold(f64::MAX, f64::min);
    println!(
        "section A: peak {peak:.4} m/s at {s_peak:+.2} R; near the divider wall {divider:.4}, near the non-divider wall {outer:.4}; slowest on the non-divider side {slowest_outer:+.5} m/s"
    );
    for (s, u) in &profile {
        println!("  {s:+.3} {u:+.5}");
    }
    assert!(s_peak < -0.2, "the peak is not towards the divider wall");
    assert!(divider > 0.5 * peak, "slow at the divider wall");
    assert!(outer < 0.1 * peak, "fast at the non-divider wall");
    // The separation on the non-divider wall of the sinus reaches section A (Gijsen et al.'s
    // reverse flow there).
    assert!(
        slowest_outer < 0.0,
        "no reverse flow near the non-divider wall: {slowest_outer:+.5} m/s"
    );

    // The separation bubble along the ICA, from its centreline: at each station the slowest
    // axial velocity over the outer half of the non-divider side (0.5–0.95 of the nominal
    // radius) and of the divider side. Where the bubble starts and ends does not depend on
    // where section A was put.
    let ica = sidecar
        .centerlines
        .iter()
        .find(|c| c.name == "ica")
        .expect("an ICA centreline");
    let plane_normal = Vector3::from(a.normal).cross(&Vector3::from(a.in_plane));
    let d = sidecar.reference_diameter;
    let mut arc = vec![0.0];
    for w in ica.points.windows(2) {
        let step = (Vector3::from(w[1]) - Vector3::from(w[0])).norm();
        arc.push(arc.last().unwrap() + step);
    }
    let slowest = |k: usize, side: f64| -> f64 {
        let (p, r) = (Vector3::from(ica.points[k]), ica.radii[k]);
        let t = (Vector3::from(ica.points[k + 1]) - Vector3::from(ica.points[k.max(1) - 1]))
            .normalize();
        let e = plane_normal.cross(&t);
        (0..10)
            .filter_map(|j| {
                let f = side * (0.5 + 0.05 * j as f64);
                sample(&grid, p + e * (f * r)).map(|v| v.dot(&t))
            })
            .fold(f64::MAX, f64::min)
    };
    let stations: Vec<(f64, f64, f64)> = (1..ica.points.len() - 1)
        .filter(|&k| arc[k] <= 6.0 * d)
        .map(|k| (arc[k] / d, slowest(k, 1.0), slowest(k, -1.0)))
        .collect();
    println!("along the ICA (s/D from the bifurcation point): slowest axial velocity, non-divider | divider side");
    for (s, outer, inner) in &stations {
        println!("  {s:5.2} {outer:+.5} | {inner:+.5}");
    }
    let reversed: Vec<f64> = stations.iter().filter(|x| x.1 < 0.0).map(|x| x.0).collect();
    let (start, end) = (
        reversed
            .first()
            .copied()
            .expect("no separation on the non-divider wall"),
        reversed.last().copied().unwrap(),
    );
    let loaded = pipeline::case::Case::load(&case).unwrap();
    let pipeline::case::GeometryKind::Carotid(carotid) = loaded.geometry_kind() else {
        panic!("cases/carotid.toml is a carotid");
    };
    let bulb_end = carotid.sinus_position + carotid.sinus_taper;
    println!(
        "separation on the non-divider wall from {start:.2} D to {end:.2} D; the sinus is widest at {} D and tapers back by {bulb_end} D",
        carotid.sinus_position
    );
    // One bubble: every station between its ends is reversed.
    assert!(
        stations
            .iter()
            .filter(|x| x.0 >= start && x.0 <= end)
            .all(|x| x.1 < 0.0),
        "the reverse flow on the non-divider wall is not one region"
    );
    assert!(
        start > 0.0 && start < carotid.sinus_position,
        "it starts at {start:.2} D, not in the widening bulb"
    );
    assert!(end < bulb_end, "it reaches {end:.2} D, past the bulb's end");
    let divider_min = stations.iter().map(|x| x.2).fold(f64::MAX, f64::min);
    assert!(
        divider_min > 0.0,
        "reverse flow on the divider wall too: {divider_min:+.5} m/s"
    );
}
