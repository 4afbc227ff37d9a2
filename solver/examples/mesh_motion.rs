//! Probe the mesh extension offline: take the wall displacement of a flexible run's field file,
//! scale it, extend it into the fluid, and print the smallest det J/det J_ref of the fluid's
//! elements (as the step log's column): how far a run's mesh is from inverting, and a quick
//! bench for other extensions.
//!
//! `cargo run --release -p solver --example mesh_motion -- MESH_DIR FIELD.vtu [SCALE...]`

use pipeline::mesh::TaggedMesh;
use pipeline::vtu::Grid;
use solver::{FlowSystem, Fluid, MeshMotion, Solid};
use std::path::Path;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dir = Path::new(&args[1]);
    let mesh = TaggedMesh::read(&dir.join("mesh.vtu"), &dir.join("boundary.vtu")).expect("mesh");
    let grid = Grid::read(Path::new(&args[2])).expect("field file");
    let scales: Vec<f64> = args[3..]
        .iter()
        .map(|s| s.parse().expect("a scale"))
        .collect();
    let node = grid.point_field("node").expect("node ids");
    let disp = grid.point_field("displacement").expect("displacement");
    // The materials do not matter: the system is only the DOF map and the Jacobian check.
    let fluid = Fluid {
        density: 1000.0,
        viscosity: 4e-3,
    };
    let solid = Solid::from_engineering(1e6, 0.3, 1000.0);
    let system = FlowSystem::new(&mesh, fluid, Some(solid));
    let mut wall = vec![0.0; system.dofs.n_velocity()];
    for (p, &id) in node.values.iter().enumerate() {
        if let Some(d) = system.dofs.velocity_dof(id as u32, 0) {
            for c in 0..3 {
                wall[d + c] = disp.values[3 * p + c];
            }
        }
    }
    let motion = MeshMotion::new(&mesh, &system.dofs, &|_| [true; 3]).expect("extension");
    for &s in &scales {
        let mut d: Vec<f64> = wall.iter().map(|w| s * w).collect();
        motion.extend(&mut d);
        let (jmin, cell) = system.min_jacobian(&d);
        println!("scale {s}: min det J/det J_ref {jmin:.4} (cell {cell})");
    }
}
