//! The validation tube's own outputs: the outer wall's radial displacement along a generator
//! line, the pressure wave's speed from the arrival of the wall's motion, and the errors against
//! Poiseuille's and Womersley's solutions.

use crate::table::{Table, Value};
use crate::ExtractError;
use analytic::tube_wave;
use nalgebra::Vector3;
use pipeline::case::{BoundaryCondition, Case, GeometryKind, Signal, Simulation, Start, WallEnds};
use pipeline::mesh::{SurfaceTag, TaggedMesh};
use pipeline::sidecar::Sidecar;
use pipeline::signal::TimeSignal;
use pipeline::tables;
use std::path::Path;
use Value::{F, S};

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
        .filter(|&f| mesh.face_tags[f] == SurfaceTag::OUTER)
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
        && case.support_stiffness(wall).value == 0.0;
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

/// The tube's wall as the extraction samples it: its axis, the generator line's (node, z), the
/// wave-speed stations' (z, node), and the reference's outer radial displacement at the
/// generator's nodes (same order) where [`wave_reference`] has one.
pub struct TubeWall {
    pub axis: TubeAxis,
    pub generator: Vec<(u32, f64)>,
    pub stations: Vec<(f64, u32)>,
    pub reference: Option<tube_wave::Response>,
}

impl TubeWall {
    /// The wall of simulation `name` (`sim`) of the tube `case`, on `mesh`; waveform files are
    /// read relative to `case_file_dir`, and `sidecar_path` names the sidecar in errors.
    pub fn new(
        case: &Case,
        name: &str,
        sim: &Simulation,
        case_file_dir: &Path,
        mesh: &TaggedMesh,
        sidecar: &Sidecar,
        sidecar_path: &Path,
    ) -> Result<TubeWall, ExtractError> {
        let axis = TubeAxis::of(sidecar).map_err(|e| ExtractError::input(sidecar_path, e))?;
        let generator = generator_nodes(mesh, &axis);
        let stations: Vec<(f64, u32)> = if generator.is_empty() {
            Vec::new()
        } else {
            WAVE_STATIONS
                .iter()
                .map(|f| {
                    let z = f * axis.length;
                    let &(node, zn) = generator
                        .iter()
                        .min_by(|p, q| (p.1 - z).abs().total_cmp(&(q.1 - z).abs()))
                        .expect("not empty");
                    (zn, node)
                })
                .collect()
        };
        // The axisymmetric linear solution of the same tube (`tube_wave`), where there is one,
        // at the generator's nodes (the wave's stations are among them): the wall's motion and
        // the front's arrival are compared with it (a step's front is not the long-wave speed).
        let reference = match wave_reference(case, sim) {
            Some((tube, pressure)) if !generator.is_empty() => {
                let field = format!("simulation.{name}.boundary.inlet.pressure");
                let p = TimeSignal::new(pressure, case_file_dir, &field)
                    .map_err(|e| ExtractError::Other(e.to_string()))?;
                let zs: Vec<f64> = generator
                    .iter()
                    .map(|g| g.1.clamp(0.0, tube.length))
                    .collect();
                let t_end = sim.time.as_ref().map_or(0.0, |t| t.end);
                let res = tube_wave::Resolution::DEFAULT;
                let r = tube_wave::response(&tube, &|t| p.value(t), &zs, t_end, 1, res)
                    .map_err(|e| ExtractError::Other(format!("the tube-wave reference: {e}")))?;
                Some(r)
            }
            _ => None,
        };
        Ok(TubeWall {
            axis,
            generator,
            stations,
            reference,
        })
    }

    /// The wave-speed table: per station its half-peak arrival (of `histories`, the stations'
    /// radial displacements at `times`) and the reference's, then the row `fit` with the
    /// least-squares speeds of both.
    pub fn wave_speed(&self, times: &[f64], histories: &[Vec<f64>]) -> Table {
        let mut t = Table::new(tables::wave_speed::COLUMNS);
        let (mut pairs, mut reference_pairs) = (Vec::new(), Vec::new());
        for (k, ((z, node), u)) in self.stations.iter().zip(histories).enumerate() {
            let arrival = tube_wave::half_peak_arrival(times, u);
            if let Some(a) = arrival {
                pairs.push((a, *z));
            }
            // A station is a generator node: the reference's history of that node.
            let reference_arrival = self.reference.as_ref().and_then(|r| {
                let g = self.generator.iter().position(|(n, _)| n == node)?;
                tube_wave::half_peak_arrival(&r.time, &r.outer[g])
            });
            if let Some(a) = reference_arrival {
                reference_pairs.push((a, *z));
            }
            t.push(&[
                S(&k.to_string()),
                F(*z),
                F(arrival.unwrap_or(f64::NAN)),
                F(f64::NAN),
                F(reference_arrival.unwrap_or(f64::NAN)),
                F(f64::NAN),
            ]);
        }
        let speed = tube_wave::fitted_speed(&pairs).unwrap_or(f64::NAN);
        let reference_speed = tube_wave::fitted_speed(&reference_pairs).unwrap_or(f64::NAN);
        t.push(&[
            S(tables::wave_speed::FIT),
            F(f64::NAN),
            F(f64::NAN),
            F(speed),
            F(f64::NAN),
            F(reference_speed),
        ]);
        t
    }
}
