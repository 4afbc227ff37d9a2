//! A lumen surface of your own (`[geometry.surface]`) through the geometry and mesh stages, as a
//! user runs them: a tube written as an STL in millimetres, its openings named by points, the
//! wall a tenth of the local diameter thick. Checked: the openings' names and planes, the
//! closed lumen's volume against the polygonal prism's, the meshed fluid volume against it (the
//! lumen's edge nodes on the input: with them at the straight edges' midpoints it was 2.86% and
//! 0.74% off), a conforming interface with every surface tagged, and meshio reading the files.

mod common;

use common::*;
use fem::measure::Measure;
use pipeline::mesh::{Region, SurfaceTag};
use std::f64::consts::PI;
use std::fmt::Write;
use std::path::Path;

const TAGS: [SurfaceTag; 6] = [
    SurfaceTag::Lumen,
    SurfaceTag::Outer,
    SurfaceTag::Inlet,
    SurfaceTag::Outlet,
    SurfaceTag::InletRing,
    SurfaceTag::OutletRing,
];

/// An open tube along +x in millimetres: radius `r`, length `l`, `m` vertices around, `n`
/// rings, as ASCII STL (full precision), its triangles facing into the lumen.
fn tube_stl(path: &Path, r: f64, l: f64, m: usize, n: usize) {
    let p = |k: usize, j: usize| {
        let a = 2.0 * PI * (j % m) as f64 / m as f64;
        [l * k as f64 / n as f64, r * a.cos(), r * a.sin()]
    };
    let mut s = String::from("solid tube\n");
    for k in 0..n {
        for j in 0..m {
            for t in [
                [p(k, j), p(k, j + 1), p(k + 1, j)],
                [p(k, j + 1), p(k + 1, j + 1), p(k + 1, j)],
            ] {
                s.push_str("facet normal 0 0 0\nouter loop\n");
                for v in t {
                    writeln!(s, "vertex {:e} {:e} {:e}", v[0], v[1], v[2]).unwrap();
                }
                s.push_str("endloop\nendfacet\n");
            }
        }
    }
    s.push_str("endsolid tube\n");
    std::fs::write(path, s).unwrap();
}

#[test]
fn a_tube_surface_meshes_to_its_volume() {
    let dir = scratch("surface-tube");
    let (r, l, m) = (4.0, 40.0, 48);
    tube_stl(&dir.join("tube.stl"), r, l, m, 60);
    let prism = 0.5 * m as f64 * r * r * (2.0 * PI / m as f64).sin() * l * 1e-9;
    let mut errors = Vec::new();
    for refinement in [1.0, 2.0] {
        let case = dir.join(format!("tube-{refinement}.toml"));
        std::fs::write(
            &case,
            format!(
                "[mesh]\nrefinement = {refinement:?}\n\n[geometry.surface]\nfile = \"tube.stl\"\n\
                 unit = \"mm\"\ninlet = [0.5, 0.0, 0.0]\noutlets = {{ outlet = [39.0, 1.0, 0.0] }}\n\
                 wall_thickness_ratio = 0.1\n"
            ),
        )
        .unwrap();
        let out = dir.join(format!("out-{refinement}"));
        let (c, o) = (case.to_str().unwrap(), out.to_str().unwrap());
        for (stage, extra) in [("geometry", vec![]), ("mesh", vec!["--profile", "coarse"])] {
            let exe = match stage {
                "geometry" => env!("CARGO_BIN_EXE_geometry"),
                _ => env!("CARGO_BIN_EXE_mesh"),
            };
            let mut args = vec![c, "--out", o];
            args.extend(extra);
            let s = run(exe, &args);
            assert_eq!(s.status, 0, "{stage}: {}", s.stderr);
        }
        let sidecar = pipeline::Sidecar::read(&out.join("geometry.json")).unwrap();
        let names: Vec<&str> = sidecar.openings.iter().map(|o| o.name.as_str()).collect();
        assert_eq!(names, ["inlet", "outlet"]);
        let (inlet, outlet) = (&sidecar.openings[0], &sidecar.openings[1]);
        assert_eq!(inlet.normal.map(|x| x.round()), [-1.0, 0.0, 0.0]);
        assert_eq!(outlet.normal.map(|x| x.round()), [1.0, 0.0, 0.0]);
        assert!(
            (outlet.center[0] - 0.04).abs() < 1e-12,
            "{:?}",
            outlet.center
        );
        // stl_io reads single precision (measured 1.9e-8 off).
        let closed = sidecar.nominal.fluid_volume.unwrap();
        assert!(
            (closed - prism).abs() < 1e-7 * prism,
            "{closed} against {prism}"
        );
        let profile = out.join("coarse");
        let mesh =
            pipeline::TaggedMesh::read(&profile.join("mesh.vtu"), &profile.join("boundary.vtu"))
                .unwrap();
        check_conformity(&mesh, &TAGS);
        let fluid = mesh.region_volume(Region::Fluid);
        errors.push(rel_err(fluid, closed));
        if refinement == 2.0 {
            check_with_meshio(&profile);
        }
    }
    // Measured 0.22% and 0.004%.
    println!("fluid volume off the surface's: {errors:?}");
    assert!(errors[0] < 5e-3 && errors[1] < 2e-4, "{errors:?}");
}
