//! The validation tube through the geometry and mesh stages: volumes and areas against the
//! exact cylinder, conformity of the fluid/wall interface, and third-party reading.

mod common;

use common::*;
use fem::measure::Measure;
use pipeline::mesh::{Region, SurfaceTag};

/// Fluid volume πR²L, wall volume π((R+h)² − R²)L and lumen area 2πRL within `tol`.
fn check_measures(profile: &str, tol: f64) {
    let dir = scratch(&format!("tube-{profile}"));
    let (mesh, sidecar, _) = geometry_and_mesh("tube.toml", &dir, profile);
    let n = &sidecar.nominal;
    let fluid = mesh.region_volume(Region::Fluid);
    let wall = mesh.region_volume(Region::Wall);
    let lumen = mesh.tag_area(SurfaceTag::LUMEN);
    let errs = [
        ("fluid volume", rel_err(fluid, n.fluid_volume.unwrap())),
        ("wall volume", rel_err(wall, n.wall_volume.unwrap())),
        ("lumen area", rel_err(lumen, n.lumen_area.unwrap())),
    ];
    println!("tube {profile}: {errs:?}");
    for (what, e) in errs {
        assert!(
            e < tol,
            "{profile}: {what} off by {:.3}% (limit {:.1}%)",
            100.0 * e,
            100.0 * tol
        );
    }
    check_conformity(&mesh, &sidecar, &["inlet", "outlet"]);
    check_with_meshio(&dir.join(profile));
}

#[test]
fn coarse_tube_measures_within_one_percent() {
    check_measures("coarse", 0.01);
}

#[test]
fn paper_tube_measures_within_three_tenths_of_a_percent() {
    check_measures("paper", 0.003);
}
