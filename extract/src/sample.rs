//! Where the fields are sampled: lines and grids in the sidecar's section planes, and a grid on
//! the bifurcation plane. Points outside the fluid, or in fluid not connected to the section's
//! centre within the sampled set (another branch crossing the same plane), are `inside = false`.

use nalgebra::Vector3;
use pipeline::mesh::Point;
use pipeline::sidecar::{Section, Sidecar};
use std::collections::VecDeque;

/// Points per profile line.
pub const PROFILE_POINTS: usize = 101;
/// Points per side of a section's secondary-flow grid.
pub const SECTION_GRID: usize = 41;
/// Half-width of the profile lines and section grids, in lumen radii: past the wall.
pub const SECTION_EXTENT: f64 = 1.3;
/// Spacing of the bifurcation-plane grid, in reference diameters (1 mm on the carotid).
pub const MIDPLANE_SPACING: f64 = 1.0 / 8.0;

/// A section's in-plane axes: a along `in_plane` (divider to non-divider wall), b along
/// normal × in_plane.
#[derive(Debug, Clone, Copy)]
pub struct Frame {
    pub origin: Vector3<f64>,
    pub normal: Vector3<f64>,
    pub a: Vector3<f64>,
    pub b: Vector3<f64>,
    pub radius: f64,
}

impl Frame {
    pub fn of(section: &Section) -> Frame {
        let normal = Vector3::from(section.normal).normalize();
        let a = Vector3::from(section.in_plane).normalize();
        Frame {
            origin: Vector3::from(section.origin),
            normal,
            a,
            b: normal.cross(&a),
            radius: section.lumen_radius,
        }
    }

    pub fn point(&self, a: f64, b: f64) -> Point {
        (self.origin + self.a * a + self.b * b).into()
    }
}

/// The two profile lines of a section: name, and the direction along which s runs.
pub fn profile_lines(frame: &Frame) -> [(&'static str, Vector3<f64>); 2] {
    [("bifurcation", frame.a), ("perpendicular", frame.b)]
}

/// Signed distances of the profile points: −1.3 R to 1.3 R, the origin in the middle.
pub fn profile_s(frame: &Frame) -> Vec<f64> {
    let half = SECTION_EXTENT * frame.radius;
    (0..PROFILE_POINTS)
        .map(|k| -half + 2.0 * half * k as f64 / (PROFILE_POINTS - 1) as f64)
        .collect()
}

/// In-plane coordinates of the section grid, the same along a and b.
pub fn grid_coordinates(frame: &Frame) -> Vec<f64> {
    let half = SECTION_EXTENT * frame.radius;
    (0..SECTION_GRID)
        .map(|k| -half + 2.0 * half * k as f64 / (SECTION_GRID - 1) as f64)
        .collect()
}

/// The points of a line reachable from index `centre` without leaving `located`.
pub fn connected_line(located: &[bool], centre: usize) -> Vec<bool> {
    let mut out = vec![false; located.len()];
    if !located[centre] {
        return out;
    }
    for k in (0..=centre).rev() {
        if !located[k] {
            break;
        }
        out[k] = true;
    }
    for k in centre..located.len() {
        if !located[k] {
            break;
        }
        out[k] = true;
    }
    out
}

/// The points of an n_i × n_j grid (index i n_j + j) reachable from `centre` through
/// 4-neighbours in `located`.
pub fn connected_grid(located: &[bool], n_i: usize, n_j: usize, centre: usize) -> Vec<bool> {
    let mut out = vec![false; located.len()];
    if !located[centre] {
        return out;
    }
    let mut queue = VecDeque::from([centre]);
    out[centre] = true;
    while let Some(k) = queue.pop_front() {
        let (i, j) = (k / n_j, k % n_j);
        let mut visit = |i: usize, j: usize| {
            let m = i * n_j + j;
            if located[m] && !out[m] {
                out[m] = true;
                queue.push_back(m);
            }
        };
        if i > 0 {
            visit(i - 1, j);
        }
        if i + 1 < n_i {
            visit(i + 1, j);
        }
        if j > 0 {
            visit(i, j - 1);
        }
        if j + 1 < n_j {
            visit(i, j + 1);
        }
    }
    out
}

/// A plane through `origin` with orthonormal in-plane axes `a` and `b`.
#[derive(Debug, Clone, Copy)]
pub struct Plane {
    pub origin: Vector3<f64>,
    pub a: Vector3<f64>,
    pub b: Vector3<f64>,
}

/// The bifurcation plane: through the apex (the tube: its inlet centre), spanned by the CCA
/// axis (a) and the sections' in-plane direction made orthogonal to it (b); b points to the
/// ICA side.
pub fn bifurcation_plane(sidecar: &Sidecar) -> Result<Plane, String> {
    let axis_line = sidecar
        .centerlines
        .iter()
        .find(|c| c.name == "cca" || c.name == "tube")
        .ok_or("geometry.json: centerlines: no 'cca' or 'tube' centerline")?;
    let (p0, p1) = (
        Vector3::from(axis_line.points[0]),
        Vector3::from(*axis_line.points.last().expect("a centerline has points")),
    );
    let a = (p1 - p0).normalize();
    let section = sidecar
        .sections
        .first()
        .ok_or("geometry.json: sections: none to take the in-plane direction from")?;
    let in_plane = Vector3::from(section.in_plane);
    let b = (in_plane - a * a.dot(&in_plane)).normalize();
    let origin = sidecar.apex.map(Vector3::from).unwrap_or(p0);
    Ok(Plane { origin, a, b })
}
