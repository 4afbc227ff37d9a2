//! The points sampled at every step, fixed in space — the sections' lines and grids and the
//! bifurcation plane's grid — and where they are in a step's geometry.

use crate::locate::{Location, Locator};
use crate::sample::{self, Frame};
use crate::ExtractError;
use nalgebra::Vector3;
use pipeline::mesh::{Point, Region, TaggedMesh};
use pipeline::sidecar::Sidecar;
use rayon::prelude::*;
use std::path::Path;

/// Everything sampled that depends only on the geometry of a step: the mesh at the step's
/// positions and where each sample point is.
pub struct Placement {
    pub mesh: TaggedMesh,
    pub profiles: Vec<Option<Location>>,
    pub secondary: Vec<Option<Location>>,
    pub midplane: Vec<Option<Location>>,
}

/// A sample point of a section's line or grid.
pub struct SectionPoint {
    pub section: String,
    pub line: &'static str,
    pub i: usize,
    pub j: usize,
    pub a: f64,
    pub b: f64,
    pub frame: Frame,
    pub point: Point,
}

/// The points sampled at every step, fixed in space.
pub struct Plan {
    pub profiles: Vec<SectionPoint>,
    /// Per section line or grid: the range of its points and the index of its centre.
    pub profile_groups: Vec<(std::ops::Range<usize>, usize)>,
    pub secondary: Vec<SectionPoint>,
    pub secondary_groups: Vec<(std::ops::Range<usize>, usize)>,
    pub midplane: Vec<PlanePoint>,
}

/// A point of the bifurcation-plane grid: indices along a and b, coordinates, position.
pub struct PlanePoint {
    pub i: usize,
    pub j: usize,
    pub a: f64,
    pub b: f64,
    pub point: Point,
}

impl Plan {
    pub fn new(frames: &[(String, Frame)], midplane: Vec<PlanePoint>) -> Plan {
        let mut plan = Plan {
            profiles: Vec::new(),
            profile_groups: Vec::new(),
            secondary: Vec::new(),
            secondary_groups: Vec::new(),
            midplane,
        };
        for (name, frame) in frames {
            for (line, dir) in sample::profile_lines(frame) {
                let start = plan.profiles.len();
                for (k, s) in sample::profile_s(frame).into_iter().enumerate() {
                    let p = frame.origin + dir * s;
                    plan.profiles.push(SectionPoint {
                        section: name.clone(),
                        line,
                        i: k,
                        j: 0,
                        a: s,
                        b: 0.0,
                        frame: *frame,
                        point: p.into(),
                    });
                }
                let end = plan.profiles.len();
                plan.profile_groups
                    .push((start..end, sample::PROFILE_POINTS / 2));
            }
            let start = plan.secondary.len();
            let c = sample::grid_coordinates(frame);
            for (i, &a) in c.iter().enumerate() {
                for (j, &b) in c.iter().enumerate() {
                    plan.secondary.push(SectionPoint {
                        section: name.clone(),
                        line: "",
                        i,
                        j,
                        a,
                        b,
                        frame: *frame,
                        point: frame.point(a, b),
                    });
                }
            }
            let n = sample::SECTION_GRID;
            plan.secondary_groups
                .push((start..plan.secondary.len(), (n / 2) * n + n / 2));
        }
        plan
    }

    /// Where the sample points are in `mesh` (a step's geometry).
    pub fn place(&self, mesh: TaggedMesh) -> Placement {
        let locator = Locator::new(&mesh, &mesh.points);
        let locate = |points: Vec<Point>| -> Vec<Option<Location>> {
            points.par_iter().map(|&p| locator.locate(p)).collect()
        };
        let profiles = locate(self.profiles.iter().map(|p| p.point).collect());
        let secondary = locate(self.secondary.iter().map(|p| p.point).collect());
        let midplane = locate(self.midplane.iter().map(|p| p.point).collect());
        Placement {
            mesh,
            profiles,
            secondary,
            midplane,
        }
    }

    /// Which profile and grid points count as inside: located, connected to the centre, and
    /// (grids) within the section's disk.
    pub fn masks(&self, placed: &Placement) -> (Vec<bool>, Vec<bool>) {
        let mut profiles = vec![false; self.profiles.len()];
        for (range, centre) in &self.profile_groups {
            let located: Vec<bool> = placed.profiles[range.clone()]
                .iter()
                .map(Option::is_some)
                .collect();
            let inside = sample::connected_line(&located, *centre);
            profiles[range.clone()].copy_from_slice(&inside);
        }
        let mut secondary = vec![false; self.secondary.len()];
        let n = sample::SECTION_GRID;
        for (range, centre) in &self.secondary_groups {
            let located: Vec<bool> = range
                .clone()
                .map(|k| {
                    let p = &self.secondary[k];
                    let in_disk = p.a.hypot(p.b) <= sample::SECTION_EXTENT * p.frame.radius;
                    placed.secondary[k].is_some() && in_disk
                })
                .collect();
            let inside = sample::connected_grid(&located, n, n, *centre);
            secondary[range.clone()].copy_from_slice(&inside);
        }
        (profiles, secondary)
    }
}

/// The bifurcation-plane grid over the fluid's extent in that plane: (i, j, a, b, point); none
/// for a surface, which has no bifurcation plane of its own.
pub fn midplane_points(
    sidecar: &Sidecar,
    mesh: &TaggedMesh,
    sidecar_path: &Path,
) -> Result<Vec<PlanePoint>, ExtractError> {
    if sidecar.kind == "surface" {
        return Ok(Vec::new());
    }
    let plane =
        sample::bifurcation_plane(sidecar).map_err(|e| ExtractError::input(sidecar_path, e))?;
    let (origin, ea, eb) = (plane.origin, plane.a, plane.b);
    let h = sample::MIDPLANE_SPACING * sidecar.reference_diameter;
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for (t, tet) in mesh.tets.iter().enumerate() {
        if mesh.regions[t] != Region::Fluid {
            continue;
        }
        for &n in &tet[..4] {
            let d = Vector3::from(mesh.points[n as usize]) - origin;
            for (c, e) in [ea, eb].iter().enumerate() {
                lo[c] = lo[c].min(d.dot(e));
                hi[c] = hi[c].max(d.dot(e));
            }
        }
    }
    // Grid lines on multiples of h from the origin, so that the apex is a grid point.
    let first = |c: usize| (lo[c] / h).floor() as i64;
    let last = |c: usize| (hi[c] / h).ceil() as i64;
    let mut out = Vec::new();
    for (i, ka) in (first(0)..=last(0)).enumerate() {
        for (j, kb) in (first(1)..=last(1)).enumerate() {
            let (a, b) = (ka as f64 * h, kb as f64 * h);
            out.push(PlanePoint {
                i,
                j,
                a,
                b,
                point: (origin + ea * a + eb * b).into(),
            });
        }
    }
    Ok(out)
}
