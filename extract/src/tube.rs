//! The validation tube's own outputs: the outer wall's radial displacement along a generator
//! line, the pressure wave's speed from the arrival of the wall's motion, and the errors against
//! Poiseuille's and Womersley's solutions.

use analytic::tube_wave;
use nalgebra::Vector3;
use pipeline::case::{BoundaryCondition, Case, GeometryKind, Signal, Simulation, Start, WallEnds};
use pipeline::mesh::{SurfaceTag, TaggedMesh};
use pipeline::sidecar::Sidecar;

/// Half-angle of the wedge around the generator line whose outer-wall nodes are kept.
const GENERATOR_HALF_ANGLE: f64 = std::f64::consts::PI / 24.0;
/// Stations of the wave-speed measurement, as fractions of the length.
pub const WAVE_STATIONS: [f64; 9] = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9];

/// The tube's axis: origin (inlet centre), unit direction, length, and the generator's
/// direction (the sections' in-plane vector).
#[derive(Debug, Clone, Copy)]
pub struct TubeAxis {
    pub origin: Vector3<f64>,
    pub direction: Vector3<f64>,
    pub length: f64,
    pub generator: Vector3<f64>,
}

impl TubeAxis {
    pub fn of(sidecar: &Sidecar) -> Result<TubeAxis, String> {
        let line = sidecar
            .centerlines
            .iter()
            .find(|c| c.name == "tube")
            .ok_or("geometry.json: centerlines: no 'tube' centerline")?;
        let (a, b) = (
            Vector3::from(line.points[0]),
            Vector3::from(*line.points.last().expect("points")),
        );
        let direction = (b - a).normalize();
        let g = Vector3::from(
            sidecar
                .sections
                .first()
                .ok_or("geometry.json: sections: none")?
                .in_plane,
        );
        Ok(TubeAxis {
            origin: a,
            direction,
            length: (b - a).norm(),
            generator: (g - direction * direction.dot(&g)).normalize(),
        })
    }

    /// Axial coordinate z of a point.
    pub fn z(&self, p: [f64; 3]) -> f64 {
        (Vector3::from(p) - self.origin).dot(&self.direction)
    }

    /// Unit radial vector at a point.
    pub fn radial(&self, p: [f64; 3]) -> Vector3<f64> {
        let d = Vector3::from(p) - self.origin;
        (d - self.direction * d.dot(&self.direction)).normalize()
    }
}

/// The outer wall's nodes within the generator's wedge, by increasing z: (node, z).
pub fn generator_nodes(mesh: &TaggedMesh, axis: &TubeAxis) -> Vec<(u32, f64)> {
    let mut nodes: Vec<u32> = (0..mesh.faces.len())
        .filter(|&f| mesh.face_tags[f] == SurfaceTag::Outer)
        .flat_map(|f| mesh.faces[f])
        .collect();
    nodes.sort_unstable();
    nodes.dedup();
    let cos = GENERATOR_HALF_ANGLE.cos();
    let mut out: Vec<(u32, f64)> = nodes
        .into_iter()
        .filter(|&n| axis.radial(mesh.points[n as usize]).dot(&axis.generator) >= cos)
        .map(|n| (n, axis.z(mesh.points[n as usize])))
        .collect();
    out.sort_by(|a, b| a.1.total_cmp(&b.1));
    out
}

/// The axisymmetric reference (`tube_wave`) of a tube simulation, where it solves the same
/// problem: an elastic wall with clamped end rings, free outside (no external pressure, no
/// tissue support), starting at rest; a bare pressure at the inlet (no profile, no resistance);
/// the outlet traction-free. Returns the reference tube and the inlet's pressure.
pub fn wave_reference<'a>(
    case: &Case,
    sim: &'a Simulation,
) -> Option<(tube_wave::Tube, &'a Signal)> {
    let GeometryKind::Tube(geometry) = case.geometry_kind() else {
        return None;
    };
    let wall = sim.wall.elastic()?;
    let plain = |c: &BoundaryCondition| {
        c.velocity.is_none() && c.profile.is_none() && c.resistance.is_none()
    };
    let inlet = sim.boundary.get("inlet").filter(|c| plain(c))?;
    let outlet_free = sim.boundary.get("outlet").is_none_or(|c| {
        plain(c)
            && c.pressure
                .as_ref()
                .is_none_or(|p| *p == Signal::Constant(0.0))
    });
    let at_rest = sim.start == Start::Rest;
    let held = wall.ends == WallEnds::Clamped
        && wall.external_pressure == 0.0
        && wall.support_stiffness == 0.0;
    if !(outlet_free && at_rest && held && sim.time.is_some()) {
        return None;
    }
    Some((
        tube_wave::Tube {
            radius: 0.5 * geometry.diameter,
            thickness: geometry.wall_thickness,
            length: geometry.length,
            youngs_modulus: wall.youngs_modulus,
            poisson_ratio: wall.poisson_ratio,
            wall_density: wall.density,
            fluid_density: case.fluid?.density,
        },
        inlet.pressure.as_ref()?,
    ))
}
