//! The extract stage as a user runs it: on a meshed tube with synthetic field files (a moving
//! wall, so that every output is written), its tables read back with pyarrow and its surface
//! VTUs with meshio; bad inputs give one line naming the file and field, a non-zero exit, and
//! no output.

mod common;

use common::{repo, run, scratch};
use nalgebra::Vector3;
use pipeline::mesh::TaggedMesh;
use pipeline::vtu::{Field, Grid, VTK_QUADRATIC_TETRA};
use std::path::Path;
use std::process::Command;

const CASE: &str = "[geometry.tube]\ndiameter = 0.02\nlength = 0.1\nwall_thickness = 0.002\n\
    [fluid]\ndensity = 1000.0\nviscosity = 4e-3\n\
    [simulation.pulse]\ntime = { dt = 1e-3, end = 4e-3 }\n\
    boundary.inlet = { velocity = { profile = \"parabolic\", flow = 3e-5 } }\n";

/// Fields of a pulse: a parabolic velocity, a linear pressure, the wall moving outward as a
/// front passes, every node (fluid and wall) at its displaced position.
fn write_fields(mesh: &TaggedMesh, sim_dir: &Path, steps: usize) {
    let mut entries = Vec::new();
    for step in 1..=steps {
        let t = 1e-3 * step as f64;
        let mut points = Vec::new();
        let (mut velocity, mut pressure, mut displacement) = (Vec::new(), Vec::new(), Vec::new());
        for p in &mesh.points {
            let r = Vector3::new(0.0, p[1], p[2]);
            let front = ((t - p[0] / 25.0) / 2e-3).clamp(0.0, 1.0);
            let d = r * (1e-3 * front);
            points.push((Vector3::from(*p) + d).into());
            velocity.extend([0.2 * (1.0 - r.norm_squared() / 1e-4).max(0.0), 0.0, 0.0]);
            pressure.push(100.0 * (1.0 - p[0] / 0.1));
            displacement.extend([d.x, d.y, d.z]);
        }
        let grid = Grid {
            points,
            nodes_per_cell: 10,
            cell_type: VTK_QUADRATIC_TETRA,
            connectivity: mesh.tets.iter().flatten().copied().collect(),
            point_data: vec![
                Field::real("velocity", 3, velocity),
                Field::real("pressure", 1, pressure),
                Field::ids("node", 0..mesh.points.len() as i64),
                Field::real("displacement", 3, displacement),
            ],
            cell_data: vec![Field::ids(
                "region",
                mesh.regions.iter().map(|r| r.id() as i64),
            )],
        };
        let file = format!("fields/step_{step:06}.vtu");
        grid.write(&sim_dir.join(&file)).unwrap();
        entries.push((t, file));
    }
    pipeline::vtu::write_pvd(&sim_dir.join("flow.pvd"), &entries).unwrap();
}

fn extract(case: &Path, out: &Path) -> common::Stage {
    run(
        env!("CARGO_BIN_EXE_extract"),
        &[
            case.to_str().unwrap(),
            "pulse",
            "--out",
            out.to_str().unwrap(),
            "--profile",
            "coarse",
        ],
    )
}

/// Bad input: status 1, one line on stderr containing every one of `expected`, and neither
/// `extract/` nor a partial folder left in the simulation folder.
fn refused(stage: &common::Stage, sim_dir: &Path, expected: &[&str]) {
    assert_eq!(stage.status, 1, "{}{}", stage.stdout, stage.stderr);
    assert_eq!(
        stage.stderr.trim().lines().count(),
        1,
        "one line: {}",
        stage.stderr
    );
    for e in expected {
        assert!(stage.stderr.contains(e), "'{e}' in: {}", stage.stderr);
    }
    let left: Vec<String> = std::fs::read_dir(sim_dir)
        .map(|d| {
            d.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    // The folder lock beside `extract/` names its last holder; it is not an output.
    assert!(
        !left
            .iter()
            .any(|n| n.contains("extract") && !n.ends_with(".lock")),
        "no output after a failure: {left:?}"
    );
}

#[test]
fn extract_stage_outputs_read_back_and_bad_input_is_refused() {
    let dir = scratch("extract-cli");
    let case = dir.join("tube.toml");
    std::fs::write(&case, CASE).unwrap();
    let (c, d) = (case.to_str().unwrap(), dir.to_str().unwrap());
    for (exe, extra) in [
        (env!("CARGO_BIN_EXE_geometry"), vec![]),
        (env!("CARGO_BIN_EXE_mesh"), vec!["--profile", "coarse"]),
    ] {
        let mut args = vec![c, "--out", d];
        args.extend(extra);
        let s = run(exe, &args);
        assert_eq!(s.status, 0, "{}{}", s.stdout, s.stderr);
    }
    let mesh_dir = dir.join("coarse");
    let sim_dir = mesh_dir.join("pulse");
    let mesh =
        TaggedMesh::read(&mesh_dir.join("mesh.vtu"), &mesh_dir.join("boundary.vtu")).unwrap();

    // No fields yet.
    let s = extract(&case, &dir);
    refused(&s, &sim_dir, &["pulse/fields", "run the solve stage first"]);

    // A step without velocity.
    write_fields(&mesh, &sim_dir, 4);
    let bad = sim_dir.join("fields").join("step_000003.vtu");
    let mut grid = Grid::read(&bad).unwrap();
    let good = grid.clone();
    grid.point_data.retain(|f| f.name != "velocity");
    grid.write(&bad).unwrap();
    let s = extract(&case, &dir);
    refused(&s, &sim_dir, &["step_000003.vtu", "'velocity'"]);
    good.write(&bad).unwrap();

    // A sidecar without the tube's section.
    let sidecar = dir.join("geometry.json");
    let text = std::fs::read_to_string(&sidecar).unwrap();
    std::fs::write(&sidecar, text.replace("\"mid\"", "\"middle\"")).unwrap();
    let s = extract(&case, &dir);
    refused(
        &s,
        &sim_dir,
        &["geometry.json", "not the file the geometry stage wrote"],
    );
    // As if the geometry stage had written it: the extraction's own check of the sidecar.
    let stamp_as_written = || {
        let outputs = [sidecar.clone()];
        pipeline::stamp::record(&dir, &pipeline::stamp::Inputs::new("geometry"), &outputs).unwrap()
    };
    stamp_as_written();
    let s = extract(&case, &dir);
    refused(&s, &sim_dir, &["geometry.json", "'mid'"]);
    std::fs::write(&sidecar, text).unwrap();
    stamp_as_written();

    // An unknown simulation.
    let s = run(env!("CARGO_BIN_EXE_extract"), &[c, "nope", "--out", d]);
    refused(&s, &mesh_dir.join("nope"), &["[simulation.nope]"]);

    let s = extract(&case, &dir);
    assert_eq!(s.status, 0, "{}{}", s.stdout, s.stderr);
    println!("{}", s.stdout);
    let out = Command::new("python3")
        .arg(repo().join("tests").join("python").join("check_extract.py"))
        .arg(sim_dir.join("extract"))
        .args(["4", "1", "tube-moving", "validation"])
        .output()
        .expect("python3 runs");
    assert!(
        out.status.success(),
        "pyarrow/meshio check failed:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    println!("{}", String::from_utf8_lossy(&out.stdout));
}
