//! Mesh-stage benchmark (prints, asserts nothing): for both geometries and both profiles, the
//! element counts and the time of gmsh and of the whole stage. `MESH_BENCH_REPEAT=n` repeats
//! each and reports medians (the machine is shared; single runs are noisy).
//!
//! Run: `just bench-mesh` (or `cargo bench -p meshing --bench mesh`).

use pipeline::case::{Case, Profile};
use std::path::Path;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let repeat: usize = std::env::var("MESH_BENCH_REPEAT")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    println!(
        "{:<9} {:<7} {:>9} {:>9} {:>9} {:>10} {:>9} {:>9} {:>12}",
        "case", "profile", "fluid", "wall", "nodes", "straight.", "gmsh s", "total s", "geometry s"
    );
    for name in ["tube", "carotid"] {
        let case = Case::load(&repo.join("cases").join(format!("{name}.toml"))).expect("case");
        for profile in [Profile::Coarse, Profile::Paper] {
            let dir = repo.join("target").join("bench-out").join(name);
            let (mut gm, mut tot, mut geo) = (vec![], vec![], vec![]);
            let mut last = None;
            for _ in 0..repeat {
                let model = geometry::model(&case, &repo.join("cases")).expect("model");
                geo.push(model.build(&dir).expect("geometry"));
                let (_, report) =
                    meshing::run(&case, &repo.join("cases"), &dir, profile).expect("mesh");
                gm.push(report.gmsh_seconds);
                tot.push(report.total_seconds);
                last = Some(report);
            }
            let r = last.expect("one run");
            println!(
                "{:<9} {:<7} {:>9} {:>9} {:>9} {:>10} {:>9.1} {:>9.1} {:>12.1}",
                name,
                profile.name(),
                r.region("fluid").map_or(0, |x| x.tets),
                r.region("wall").map_or(0, |x| x.tets),
                r.nodes,
                r.straightened_edges,
                median(gm),
                median(tot),
                median(geo)
            );
        }
    }
}
