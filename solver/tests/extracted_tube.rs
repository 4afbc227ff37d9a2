//! Solved flows in the validation tube through the extraction stage: steady Poiseuille flow,
//! solved, then extracted, the recovered wall shear stress against the
//! analytic one in the extraction's own validation table. (Moved here from extract's tests so
//! that extract does not depend on the solver, not even to test.) The Womersley flow's extraction
//! shares its solve with solver/tests/womersley_tube.rs.

mod common;

use common::{build_tube, validation_rows};
use extract::surface::Recovery;
use extract::{extract_simulation, ExtractPaths, Options};
use std::path::Path;

const R: f64 = 0.01;
const L: f64 = 0.1;
const MU: f64 = 4e-3;

fn case_text(simulations: &str) -> String {
    format!(
        "[geometry.tube]\ndiameter = {}\nlength = {L}\nwall_thickness = 0.002\n\
         [fluid]\ndensity = 1000.0\nviscosity = {MU}\n{simulations}",
        2.0 * R
    )
}

fn paths(dir: &Path, sim: &str) -> ExtractPaths {
    ExtractPaths {
        case_file_dir: dir.to_path_buf(),
        geometry_dir: dir.to_path_buf(),
        mesh_dir: dir.join("coarse"),
        sim_dir: dir.join("coarse").join(sim),
    }
}

/// Steady Poiseuille flow solved on the coarse tube (parabolic profile at both openings),
/// extracted: the recovered WSS over the middle third within 2% of 4μQ/(πR³) on average and
/// at every lumen node, for the default recovery (the L2 projection); the nodal average is
/// measured beside it.
#[test]
fn poiseuille_wall_shear_stress_through_the_extraction() {
    let q = 0.1 * std::f64::consts::PI * R * R;
    let flow = format!("velocity = {{ profile = \"parabolic\", flow = {q:e} }}");
    let text = case_text(&format!(
        "[simulation.poiseuille]\nsolver = {{ linear = \"direct\", nonlinear_tolerance = 1e-10 }}\n\
         boundary.inlet = {{ {flow} }}\nboundary.outlet = {{ {flow} }}\n"
    ));
    let (case, dir, _, _) = build_tube("extract-poiseuille", &text);
    let run_paths = solver::RunPaths {
        case_file_dir: dir.clone(),
        geometry_dir: dir.clone(),
        mesh_dir: dir.join("coarse"),
        out_dir: dir.join("coarse").join("poiseuille"),
    };
    solver::run_simulation(&case, "poiseuille", &run_paths, false, true, &mut |_| {
        Ok(true)
    })
    .unwrap();
    let mut results = Vec::new();
    for recovery in [Recovery::NodalAverage, Recovery::Projection] {
        let p = paths(&dir, "poiseuille");
        extract_simulation(
            &case,
            "poiseuille",
            &p,
            &Options {
                quiet: true,
                recovery,
            },
        )
        .unwrap();
        let rows = validation_rows(&p.sim_dir);
        for (quantity, measured, analytic, error) in &rows {
            println!(
                "{recovery:?}: {quantity}: {measured:.6e} against {analytic:.6e} ({:.3}%)",
                100.0 * error
            );
        }
        results.push(rows);
    }
    // The last extraction (the default recovery) is the one left on disk and checked.
    let rows = results.pop().unwrap();
    let get = |name: &str| rows.iter().find(|r| r.0 == name).unwrap().3;
    assert!(get("wss_mean_middle_third") < 0.02);
    assert!(get("wss_worst_node_middle_third") < 0.02);
    assert!(get("pressure_drop") < 0.01);
}
