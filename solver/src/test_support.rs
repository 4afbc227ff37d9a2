//! What the crate's unit tests share: a small steady problem on the unit cube (no gmsh), and
//! the coarse tube of a case text, built and meshed by gmsh as the integration tests' is.

use pipeline::case::{Case, Profile};
use pipeline::mesh::TaggedMesh;
use pipeline::sidecar::Sidecar;
use std::path::{Path, PathBuf};

/// Geometry and coarse mesh of the tube case `text`, in `target/test-out/<name>` (as
/// `solver/tests/common`'s `build_tube`).
pub(crate) fn build_tube(name: &str, text: &str) -> (Case, PathBuf, TaggedMesh, Sidecar) {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let dir = repo.join("target").join("test-out").join(name);
    std::fs::create_dir_all(&dir).unwrap();
    let case = Case::parse(text, &dir.join(format!("{name}.toml")), name).unwrap();
    geometry::model(&case, std::path::Path::new("."))
        .unwrap()
        .build(&dir)
        .unwrap();
    meshing::run(&case, &dir, &dir, Profile::Coarse).unwrap();
    let m = dir.join("coarse");
    let mesh = TaggedMesh::read(&m.join("mesh.vtu"), &m.join("boundary.vtu")).unwrap();
    let sidecar = Sidecar::read(&dir.join("geometry.json")).unwrap();
    (case, dir, mesh, sidecar)
}

/// Steady flow in the unit cube ([`fem::cube::unit_cube`], one fluid region) driven by its
/// boundary: the velocity of `solver/tests/navier_stokes_mms.rs`'s manufactured solution on
/// every boundary node, no body force, the pressure pinned at 0 at the first tetrahedron's
/// first vertex (the origin, where the manufactured pressure is 0). Assembled by
/// [`FlowSystem`] as a run's steps are.
pub(crate) mod cube {
    use crate::fluid::{Fluid, Weights};
    use crate::system::{FlowSystem, Imposed, StepData};
    use crate::wall::WallWeights;
    use nalgebra::Vector3;
    use pipeline::case::Stabilisation;
    use pipeline::mesh::TaggedMesh;
    use std::f64::consts::PI;

    /// The MMS test's fluid: ρ = 1, μ = 0.1, so Re = ρUL/μ ≈ 10.
    pub(crate) const FLUID: Fluid = Fluid {
        density: 1.0,
        viscosity: 0.1,
    };

    /// The divergence-free velocity u = (sin πx (cos πy − cos πz), sin πy (cos πz − cos πx),
    /// sin πz (cos πx − cos πy)).
    pub(crate) fn u_exact(x: &Vector3<f64>) -> Vector3<f64> {
        let (s, c) = (x.map(|v| (PI * v).sin()), x.map(|v| (PI * v).cos()));
        Vector3::new(
            s[0] * c[1] - s[0] * c[2],
            s[1] * c[2] - s[1] * c[0],
            s[2] * c[0] - s[2] * c[1],
        )
    }

    /// The nodes on the cube's faces.
    pub(crate) fn boundary_nodes(mesh: &TaggedMesh) -> Vec<u32> {
        (0..mesh.points.len() as u32)
            .filter(|&i| {
                mesh.points[i as usize]
                    .iter()
                    .any(|&c| c.abs() < 1e-12 || (c - 1.0).abs() < 1e-12)
            })
            .collect()
    }

    /// The problem's conditions on `system`'s unknowns: [`u_exact`] on the boundary, the pin.
    pub(crate) fn imposed(system: &FlowSystem) -> Imposed {
        let (mesh, dofs) = (system.mesh, &system.dofs);
        let mut values = Vec::new();
        for node in boundary_nodes(mesh) {
            let u = u_exact(&Vector3::from(mesh.points[node as usize]));
            for c in 0..3 {
                values.push((dofs.velocity_dof(node, c).unwrap(), u[c]));
            }
        }
        values.push((dofs.pressure_dof(mesh.tets[0][0]).unwrap(), 0.0));
        Imposed::values(values, system.n_dofs())
    }

    /// The unknowns with velocity `f` at every node and pressure 0.
    pub(crate) fn interpolate(
        system: &FlowSystem,
        f: impl Fn(&Vector3<f64>) -> Vector3<f64>,
    ) -> Vec<f64> {
        let mut x = vec![0.0; system.n_dofs()];
        for (n, p) in system.mesh.points.iter().enumerate() {
            if let Some(d) = system.dofs.velocity_dof(n as u32, 0) {
                x[d..d + 3].copy_from_slice(f(&Vector3::from(*p)).as_slice());
            }
        }
        x
    }

    /// The steady system at the iterate `x` (Oseen's, or Newton's with `newton`) with the
    /// conditions `imposed` as identity rows: matrix values on `system.pattern`, right-hand side.
    pub(crate) fn steady_system(
        system: &FlowSystem,
        imposed: &Imposed,
        x: &[f64],
        stabilisation: Stabilisation,
        newton: bool,
    ) -> (Vec<f64>, Vec<f64>) {
        let data = StepData {
            old: None,
            weights: Weights {
                stabilisation,
                ..Weights::STEADY
            },
            wall_weights: WallWeights::STATIC,
            wall_history: &[],
            mesh_displacement: &[],
            mesh_velocity: &[],
        };
        let mut values = vec![0.0; system.pattern.nnz()];
        let mut rhs = vec![0.0; system.n_dofs()];
        system.assemble(x, &data, newton, &mut values, &mut rhs);
        system.fix_rows(imposed, &mut values, &mut rhs);
        (values, rhs)
    }
}
