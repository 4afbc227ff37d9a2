//! Probe the mesh extension offline: take the wall displacement of a flexible run's field file,
//! scale it, extend it into the fluid, and print the smallest det J/det J_ref of the fluid's
//! elements: how far a run's mesh is from inverting, and a quick bench for other extensions.
//!
//! `cargo run --release -p solver --example mesh_motion -- MESH_DIR FIELD.vtu [SCALE...]`

use fem::dofmap::DofMap;
use pipeline::mesh::{Region, TaggedMesh};
use pipeline::vtu::Grid;
use solver::motion::MeshMotion;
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
    let dofs = DofMap::new(
        mesh.points.len(),
        &mesh.tets,
        &mesh.regions,
        &[Region::Fluid, Region::Wall],
    );
    let mut wall = vec![0.0; dofs.n_velocity()];
    for (p, &id) in node.values.iter().enumerate() {
        if let Some(d) = dofs.velocity_dof(id as u32, 0) {
            for c in 0..3 {
                wall[d + c] = disp.values[3 * p + c];
            }
        }
    }
    let mut motion = MeshMotion::new(&mesh, &dofs, &|_| [true; 3]).expect("extension");
    for &s in &scales {
        let mut d: Vec<f64> = wall.iter().map(|w| s * w).collect();
        motion.extend(&mut d).expect("extension solve");
        let (jmin, cell) = min_jacobian(&mesh, &dofs, &d);
        println!("scale {s}: min det J/det J_ref {jmin:.4} (cell {cell})");
    }
}

/// Over the quadrature points of the solver's rule (degree 5), as the step log's column.
fn min_jacobian(mesh: &TaggedMesh, dofs: &DofMap, d: &[f64]) -> (f64, usize) {
    let rule = fem::quadrature::QuadratureRule::tet_symmetric(5);
    let mut worst = (f64::INFINITY, 0);
    for t in (0..mesh.tets.len()).filter(|&t| mesh.regions[t] == Region::Fluid) {
        let x0 = mesh.tet_nodes(t);
        let x = mesh.tets[t].map(|n| {
            let v = dofs.velocity_dof(n, 0).expect("fluid node");
            let p = mesh.points[n as usize];
            [p[0] + d[v], p[1] + d[v + 1], p[2] + d[v + 2]]
        });
        for l in &rule.points {
            let l = [l[0], l[1], l[2], l[3]];
            let j = pipeline::mesh::tet10_jacobian(&x, l).determinant()
                / pipeline::mesh::tet10_jacobian(&x0, l).determinant();
            if j < worst.0 {
                worst = (j, t);
            }
        }
    }
    worst
}
