//! The validation tube's own outputs: the outer wall's radial displacement along a generator
//! line, the pressure wave's speed from the arrival of the wall's motion, and the errors against
//! Poiseuille's and Womersley's solutions.

use nalgebra::Vector3;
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

/// When u(t) first reaches half of its peak (linear between samples); `None` if it never moves.
pub fn arrival_time(times: &[f64], u: &[f64]) -> Option<f64> {
    let peak = u.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if peak <= 0.0 || !peak.is_finite() {
        return None;
    }
    let half = 0.5 * peak;
    if u[0] >= half {
        return Some(times[0]);
    }
    (1..u.len()).find(|&k| u[k] >= half).map(|k| {
        let f = (half - u[k - 1]) / (u[k] - u[k - 1]);
        times[k - 1] + f * (times[k] - times[k - 1])
    })
}

/// The least-squares speed dz/dt through (arrival time, z) pairs: c = cov(t, z) / var(t).
pub fn fitted_speed(points: &[(f64, f64)]) -> Option<f64> {
    if points.len() < 2 {
        return None;
    }
    let n = points.len() as f64;
    let tm = points.iter().map(|p| p.0).sum::<f64>() / n;
    let zm = points.iter().map(|p| p.1).sum::<f64>() / n;
    let cov: f64 = points.iter().map(|p| (p.0 - tm) * (p.1 - zm)).sum();
    let var: f64 = points.iter().map(|p| (p.0 - tm).powi(2)).sum();
    (var > 0.0).then(|| cov / var)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A front u = U s((t − z/c)/τ), s a smooth step from 0 to 1, passing stations 1 cm apart:
    /// it reaches U/2 at t = z/c + τ/2, so the fitted speed is c.
    #[test]
    fn speed_of_a_travelling_front() {
        let (c, tau, amplitude) = (7.5, 2e-3, 3e-5);
        let step = |x: f64| {
            let x = x.clamp(0.0, 1.0);
            x * x * (3.0 - 2.0 * x)
        };
        let times: Vec<f64> = (0..400).map(|k| 5e-5 * k as f64).collect();
        let mut pairs = Vec::new();
        for k in 1..=9 {
            let z = 0.01 * k as f64;
            let u: Vec<f64> = times
                .iter()
                .map(|&t| amplitude * step((t - z / c) / tau))
                .collect();
            let t = arrival_time(&times, &u).unwrap();
            assert!((t - (z / c + tau / 2.0)).abs() < 2e-5, "station {z}: {t}");
            pairs.push((t, z));
        }
        let speed = fitted_speed(&pairs).unwrap();
        assert!((speed - c).abs() < 1e-3 * c, "speed {speed} against {c}");
        assert_eq!(arrival_time(&times, &vec![0.0; times.len()]), None);
    }
}
