//! Bad input: each invalid parameter gives a one-line error naming the file and the field, a
//! non-zero exit, and no output file.

mod common;

use common::*;

/// Write `text` as a case file in a scratch folder, run the geometry stage on it with an output
/// folder beside it, and check the error.
fn rejects(name: &str, text: &str, field: &str) {
    let dir = scratch(&format!("bad-{name}"));
    let case = dir.join(format!("{name}.toml"));
    std::fs::write(&case, text).unwrap();
    let out = dir.join("out");
    let r = run(
        env!("CARGO_BIN_EXE_geometry"),
        &[case.to_str().unwrap(), "--out", out.to_str().unwrap()],
    );
    assert_ne!(r.status, 0, "{name}: accepted");
    let err = r.stderr.trim_end();
    assert_eq!(
        err.lines().count(),
        1,
        "{name}: error is not one line:\n{err}"
    );
    assert!(err.starts_with("error: "), "{name}: {err}");
    assert!(
        err.contains(case.to_str().unwrap()),
        "{name}: error does not name the file: {err}"
    );
    assert!(
        err.contains(field),
        "{name}: error does not name {field}: {err}"
    );
    assert!(!err.contains("panicked"), "{name}: {err}");
    assert!(!out.exists(), "{name}: left output behind");
    println!("{name}: {err}");
}

#[test]
fn wider_branch_than_the_cca() {
    rejects(
        "wide-ica",
        "[geometry.carotid]\nica_diameter = 1.2\n",
        "geometry.carotid.ica_diameter",
    );
    rejects(
        "wide-eca",
        "[geometry.carotid]\neca_diameter = 1.0\n",
        "geometry.carotid.eca_diameter",
    );
}

#[test]
fn wall_as_thick_as_the_radius() {
    rejects(
        "thick-carotid",
        "[geometry.carotid]\nwall_thickness_ratio = 0.5\n",
        "geometry.carotid.wall_thickness_ratio",
    );
    rejects(
        "thick-tube",
        "[geometry.tube]\ndiameter = 0.02\nwall_thickness = 0.01\n",
        "geometry.tube.wall_thickness",
    );
}

/// A bend tighter than the wall's outer radius: the lofted sections would cross (gmsh hung for
/// 12 minutes on `bend_radius = 0.5`).
#[test]
fn bend_tighter_than_the_wall() {
    rejects(
        "tight-bend",
        "[geometry.carotid]\nbend_radius = 0.5\n",
        "geometry.carotid.bend_radius",
    );
}

#[test]
fn angles_out_of_range() {
    rejects(
        "steep-ica",
        "[geometry.carotid]\nica_angle = 80.0\n",
        "geometry.carotid.ica_angle",
    );
    rejects(
        "flat-eca",
        "[geometry.carotid]\neca_angle = 2.0\n",
        "geometry.carotid.eca_angle",
    );
}

#[test]
fn unknown_keys_and_wrong_types() {
    rejects(
        "typo",
        "[geometry.carotid]\nica_diamter = 0.7\n",
        "ica_diamter",
    );
    rejects(
        "stray-table",
        "[geometry.carotid]\n[solver]\ntol = 1\n",
        "solver",
    );
    rejects(
        "type",
        "[geometry.tube]\nlength = \"long\"\n",
        "geometry.tube.length",
    );
    rejects("no-geometry", "[mesh]\nprofile = \"coarse\"\n", "geometry");
    rejects(
        "profile",
        "[geometry.tube]\n[mesh]\nprofile = \"fine\"\n",
        "mesh.profile",
    );
}

#[test]
fn mesh_without_geometry_says_so() {
    let dir = scratch("bad-no-geometry");
    let case = repo().join("cases").join("tube.toml");
    let r = run(
        env!("CARGO_BIN_EXE_mesh"),
        &[case.to_str().unwrap(), "--out", dir.to_str().unwrap()],
    );
    assert_ne!(r.status, 0);
    let err = r.stderr.trim_end();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("geometry.brep") && err.contains("geometry stage"),
        "{err}"
    );
    assert!(!dir.join("coarse").join("mesh.vtu").exists());
}

#[test]
fn a_gmsh_run_past_its_time_limit_stops_cleanly() {
    let dir = scratch("bad-timeout");
    let case = repo().join("cases").join("carotid.toml");
    let (case, out) = (case.to_str().unwrap(), dir.to_str().unwrap());
    assert_eq!(
        run(env!("CARGO_BIN_EXE_geometry"), &[case, "--out", out]).status,
        0
    );
    let r = run_with_env(
        env!("CARGO_BIN_EXE_mesh"),
        &[case, "--out", out],
        &[("GMSH_TIMEOUT", "1")],
    );
    assert_ne!(r.status, 0);
    let err = r.stderr.trim_end();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("did not finish") && err.contains("GMSH_TIMEOUT"),
        "{err}"
    );
    let left: Vec<_> = std::fs::read_dir(dir.join("coarse"))
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        left,
        vec![std::ffi::OsString::from("mesh.log")],
        "left behind: {left:?}"
    );
}

/// The solve stage: a missing mesh, a missing waveform file, and an unknown simulation each
/// give one line naming what is wrong, a non-zero exit, and no simulation output.
#[test]
fn solve_stage_errors_are_one_line() {
    let dir = scratch("bad-solve");
    let case = dir.join("pipe.toml");
    std::fs::write(
        &case,
        "[geometry.tube]\nlength = 0.04\n[fluid]\ndensity = 1000.0\nviscosity = 4e-3\n\
         [simulation.s]\ntime = { dt = 1e-3, end = 2e-3 }\n\
         boundary.inlet = { velocity = { flow = { waveform = \"missing.txt\" } } }\n",
    )
    .unwrap();
    let (c, out) = (case.to_str().unwrap(), dir.join("out"));
    let o = out.to_str().unwrap();
    let one_line = |r: &Stage, needles: &[&str]| {
        assert_ne!(r.status, 0);
        let err = r.stderr.trim_end();
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(!err.contains("panicked"), "{err}");
        for n in needles {
            assert!(err.contains(n), "{err} should say {n}");
        }
        println!("{err}");
    };
    let solve = env!("CARGO_BIN_EXE_solve");
    one_line(
        &run(solve, &[c, "--out", o]),
        &["mesh.vtu", "run the mesh stage first"],
    );
    assert_eq!(
        run(env!("CARGO_BIN_EXE_geometry"), &[c, "--out", o]).status,
        0
    );
    assert_eq!(run(env!("CARGO_BIN_EXE_mesh"), &[c, "--out", o]).status, 0);
    one_line(
        &run(solve, &[c, "--out", o]),
        &[
            "simulation.s.boundary.inlet.velocity.flow.waveform",
            "missing.txt",
        ],
    );
    one_line(
        &run(solve, &[c, "steady", "--out", o]),
        &["no [simulation.steady]", "it has s"],
    );
    assert!(!out.join("coarse").join("s").exists());
}
