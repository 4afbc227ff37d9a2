//! The extraction on the coarse carotid with a linear field written to its nodes: sections A
//! and B and the bifurcation plane sampled exactly, the sites on the walls they are named for.

mod common;

use common::*;
use extract::{extract_simulation, ExtractPaths, Options};
use nalgebra::Vector3;
use pipeline::case::{Case, Profile};
use pipeline::mesh::TaggedMesh;
use pipeline::sidecar::Sidecar;
use std::path::Path;

#[test]
fn carotid_sections_and_sites_of_a_linear_field() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let case = Case::load(&repo.join("cases").join("carotid.toml")).unwrap();
    let dir = repo.join("target").join("test-out").join("extract-carotid");
    geometry::model(&case, std::path::Path::new("."))
        .unwrap()
        .build(&dir)
        .unwrap();
    meshing::run(&case, &dir, &dir, Profile::Coarse).unwrap();
    let m = dir.join("coarse");
    let mesh = TaggedMesh::read(&m.join("mesh.vtu"), &m.join("boundary.vtu")).unwrap();
    let sidecar = Sidecar::read(&dir.join("geometry.json")).unwrap();
    let sim_dir = m.join("steady");
    write_fields(&mesh, &sim_dir, &[(1, 0.0)], false, |_, p| {
        (linear_velocity(p), linear_pressure(p), None)
    });
    let paths = ExtractPaths {
        case_file_dir: repo.join("cases"),
        geometry_dir: dir.clone(),
        mesh_dir: m.clone(),
        sim_dir: sim_dir.clone(),
    };
    let options = Options {
        quiet: true,
        ..Default::default()
    };
    extract_simulation(&case, "steady", &paths, &options).unwrap();

    let profiles = read(&dir, "steady", "profiles.parquet");
    assert_eq!(profiles.height(), 2 * 2 * 101);
    let normal = Vector3::from(sidecar.section("A").unwrap().normal);
    let (worst, inside) = worst_linear_error(&profiles, &[("axial_velocity", normal)]);
    println!("profiles A, B: {inside} of 404 inside, worst error {worst:.2e} m/s");
    assert!(worst < 1e-10 * 0.1);
    // The lumen along each line spans about a diameter around the centreline.
    let (section, line) = (strings(&profiles, "section"), strings(&profiles, "line"));
    let (s, flags) = (floats(&profiles, "s_over_r"), bools(&profiles, "inside"));
    for sec in ["A", "B"] {
        for l in ["bifurcation", "perpendicular"] {
            let span: Vec<f64> = (0..s.len())
                .filter(|&k| section[k] == sec && line[k] == l && flags[k])
                .map(|k| s[k])
                .collect();
            let (lo, hi) = (span[0], span[span.len() - 1]);
            println!("section {sec}, {l}: lumen from s/R = {lo:.3} to {hi:.3}");
            assert!((-1.3..-0.6).contains(&lo) && (0.6..1.3).contains(&hi));
        }
    }
    let secondary = read(&dir, "steady", "secondary.parquet");
    let frame_a = sidecar.section("A").unwrap();
    let ea = Vector3::from(frame_a.in_plane);
    let (worst, inside) = worst_linear_error(
        &secondary,
        &[
            ("axial_velocity", normal),
            ("secondary_a", ea),
            ("secondary_b", normal.cross(&ea)),
        ],
    );
    println!("section grids: {inside} points inside, worst error {worst:.2e} m/s");
    assert!(worst < 1e-10 * 0.1);

    let sites = read(&dir, "steady", "sites.parquet");
    let names = strings(&sites, "site");
    assert_eq!(
        names,
        ["ica_outer_A", "ica_inner_A", "sinus_center", "apex", "cca"]
    );
    let (x, y, z) = (
        floats(&sites, "x"),
        floats(&sites, "y"),
        floats(&sites, "z"),
    );
    let at = |k: usize| Vector3::new(x[k], y[k], z[k]);
    let origin = Vector3::from(frame_a.origin);
    let r = frame_a.lumen_radius;
    let outer = (at(0) - origin).dot(&ea) / r;
    let inner = (at(1) - origin).dot(&ea) / r;
    let apex = (at(3) - Vector3::from(sidecar.apex.unwrap())).norm();
    println!(
        "sites: ica_outer_A at {outer:.3} R, ica_inner_A at {inner:.3} R along in_plane; apex node {:.3} mm from the apex",
        1e3 * apex
    );
    assert!(outer > 0.8 && inner < -0.8);
    assert!(apex < 0.5e-3);
    let history = read(&dir, "steady", "wss_history.parquet");
    assert_eq!(history.height(), 5);
    let openings = read(&dir, "steady", "openings.parquet");
    assert_eq!(
        strings(&openings, "opening"),
        ["inlet", "outlet_ica", "outlet_eca"]
    );
}
