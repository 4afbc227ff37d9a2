//! Named lumen sites whose wall shear stress history is recorded, and the local vessel axis
//! that gives τ_w its sign (negative: reverse flow).

use crate::sample::{bifurcation_plane, Frame};
use crate::surface::Lumen;
use crate::table::{Table, Value};
use nalgebra::Vector3;
use pipeline::mesh::{Point, TaggedMesh};
use pipeline::sidecar::Sidecar;
use pipeline::tables;
use Value::{F, S, U};

/// A site: the lumen node nearest to a nominal point.
#[derive(Debug, Clone, PartialEq)]
pub struct Site {
    pub name: String,
    /// Mesh node, and its index on the lumen surface.
    pub node: u32,
    pub surface_index: usize,
    /// The node's position in the mesh (undeformed).
    pub position: Point,
    /// Unit tangent of the nearest centerline, downstream.
    pub axis: Vector3<f64>,
}

/// Carotid: `ica_outer_A` and `ica_inner_A` (section A's plane, bifurcation plane, non-divider
/// and divider side), `sinus_center` (non-divider wall at `sinus_max`), `apex`, `cca` (two
/// CCA diameters downstream of the inlet, on the ICA side of the bifurcation plane).
/// Tube: `mid` (the wall at mid-length). A surface: the case's `sites`.
pub fn find_sites(
    sidecar: &Sidecar,
    mesh: &TaggedMesh,
    lumen: &Lumen,
) -> Result<Vec<Site>, String> {
    let section = |name: &str| {
        sidecar
            .section(name)
            .map(Frame::of)
            .ok_or_else(|| format!("geometry.json: sections: no section '{name}'"))
    };
    let mut nominal: Vec<(&str, Vector3<f64>)> = Vec::new();
    if sidecar.kind == "tube" {
        let mid = section("mid")?;
        nominal.push(("mid", mid.origin + mid.a * mid.radius));
    } else if sidecar.kind == "surface" {
        for s in &sidecar.sites {
            nominal.push((s.name.as_str(), Vector3::from(s.point)));
        }
    } else {
        let a = section("A")?;
        let sinus = section("sinus_max")?;
        let apex = sidecar.apex.ok_or("geometry.json: apex: missing")?;
        let inlet = sidecar
            .opening("inlet")
            .ok_or("geometry.json: openings: no 'inlet'")?;
        let side = bifurcation_plane(sidecar)?.b;
        let downstream = -Vector3::from(inlet.normal);
        nominal.push(("ica_outer_A", a.origin + a.a * a.radius));
        nominal.push(("ica_inner_A", a.origin - a.a * a.radius));
        nominal.push(("sinus_center", sinus.origin + sinus.a * sinus.radius));
        nominal.push(("apex", Vector3::from(apex)));
        nominal.push((
            "cca",
            Vector3::from(inlet.center)
                + downstream * (4.0 * inlet.lumen_radius)
                + side * inlet.lumen_radius,
        ));
    }
    Ok(nominal
        .into_iter()
        .map(|(name, p)| {
            let (surface_index, &node) = lumen
                .nodes
                .iter()
                .enumerate()
                .min_by(|(_, &m), (_, &n)| {
                    let d = |k: u32| (Vector3::from(mesh.points[k as usize]) - p).norm();
                    d(m).total_cmp(&d(n))
                })
                .expect("a lumen with nodes");
            let position = mesh.points[node as usize];
            Site {
                name: name.into(),
                node,
                surface_index,
                position,
                axis: local_axis(sidecar, Vector3::from(position)),
            }
        })
        .collect())
}

/// The downstream tangent of the centerline segment nearest to `p`.
pub fn local_axis(sidecar: &Sidecar, p: Vector3<f64>) -> Vector3<f64> {
    let mut best = (f64::INFINITY, Vector3::x());
    for line in &sidecar.centerlines {
        for w in line.points.windows(2) {
            let (a, b) = (Vector3::from(w[0]), Vector3::from(w[1]));
            let t = b - a;
            let s = ((p - a).dot(&t) / t.norm_squared()).clamp(0.0, 1.0);
            let d = (a + t * s - p).norm();
            if d < best.0 {
                best = (d, t.normalize());
            }
        }
    }
    best.1
}

/// The sites' table: name, node and position.
pub fn table(sites: &[Site]) -> Table {
    let mut t = Table::new(tables::sites::COLUMNS);
    for s in sites {
        t.push(&[
            S(&s.name),
            U(s.node as u64),
            F(s.position[0]),
            F(s.position[1]),
            F(s.position[2]),
        ]);
    }
    t
}
