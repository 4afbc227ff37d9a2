//! A segmented artery's model (`[geometry.surface]`): its lumen surface read, checked, its
//! openings found and named, extended and closed ([`crate::surface`]), its centrelines
//! ([`crate::centerline`]), sections and sites, and the sidecar the later stages read.

use crate::surface::{read, Opening, SurfaceError};
use crate::{Body, Model};
use nalgebra::Vector3;
use pipeline::case::Surface;
use pipeline::sidecar::{self, Sidecar};
use std::path::Path;

/// The model of a case's surface (`file` relative to `case_file_dir`): read in its unit,
/// opened where capped, checked, its openings found and named (inlet first, then the outlets
/// in the case's order), extended (`flow_extensions`, checked again) and closed by flat caps. The sidecar gives each opening's plane and
/// lumen radius, the centreline from the inlet to each outlet ([`crate::centerline`]), the
/// inlet's diameter as the reference, and the closed lumen's volume and
/// wall area as the nominal measures the mesh is checked against; `outer_radius` bounds the
/// wall's ring in the opening's plane (the lumen's farthest loop vertex plus twice the thickest
/// wall there can be).
pub fn model(s: &Surface, case_file_dir: &Path) -> Result<Model, SurfaceError> {
    let path = case_file_dir.join(&s.file);
    let fail = |fault: String| SurfaceError {
        file: path.display().to_string(),
        fault,
    };
    let mut surface = read(&path, s.unit.metres())?;
    if let Some(caps) = &s.caps {
        surface = surface
            .without_caps(caps.flat.to_radians(), caps.rim.to_radians())
            .map_err(fail)?;
    }
    surface.check().map_err(fail)?;
    let scale = s.unit.metres();
    let names: Vec<(String, [f64; 3])> = std::iter::once(("inlet".to_string(), s.inlet))
        .chain(s.outlets.iter().map(|(n, p)| (n.clone(), *p)))
        .map(|(n, p)| (n, p.map(|x| x * scale)))
        .collect();
    let found = surface
        .openings(&names, s.planarity, s.reach)
        .map_err(fail)?;
    // Inlet first, then the outlets in the case's order.
    let openings: Vec<Opening> = names
        .iter()
        .map(|(n, _)| found.iter().find(|o| &o.name == n).expect("named").clone())
        .collect();
    let lengths: Vec<f64> = openings
        .iter()
        .enumerate()
        .map(|(k, o)| {
            let factor = match k {
                0 => s.flow_extensions.inlet,
                _ => s.flow_extensions.outlets,
            };
            factor * 2.0 * o.radius
        })
        .collect();
    let (surface, openings) = surface.extended(&openings, &lengths);
    if lengths.iter().any(|&l| l > 0.0) {
        surface
            .check()
            .map_err(|e| fail(format!("with its flow extensions: {e}")))?;
    }
    let closed = surface.closed(&openings);
    let centerlines = crate::centerline::centerlines(&closed, &openings).map_err(fail)?;
    let sidecar = Sidecar {
        kind: "surface".into(),
        reference_diameter: 2.0 * openings[0].radius,
        openings: openings
            .iter()
            .map(|o| {
                let far = o
                    .loop_vertices
                    .iter()
                    .map(|&v| {
                        (Vector3::from(closed.points[v as usize]) - Vector3::from(o.centre)).norm()
                    })
                    .fold(0.0, f64::max);
                let thickest = s
                    .wall_thickness
                    .unwrap_or_else(|| s.wall_thickness_ratio.unwrap_or(0.0) * 4.0 * far);
                sidecar::Opening {
                    name: o.name.clone(),
                    center: o.centre,
                    normal: o.normal,
                    lumen_radius: o.radius,
                    outer_radius: far + 2.0 * thickest,
                }
            })
            .collect(),
        sections: s
            .sections
            .iter()
            .map(|(name, at)| {
                let mut section = match (&at.centerline, at.distance, at.origin, at.normal) {
                    (Some(to), Some(distance), _, _) => {
                        let line = centerlines
                            .iter()
                            .find(|c| &c.name == to)
                            .expect("validated: an outlet's");
                        crate::centerline::section(line, name, distance * scale).map_err(fail)?
                    }
                    (_, _, Some(origin), Some(normal)) => crate::centerline::plane_section(
                        &centerlines,
                        name,
                        origin.map(|x| x * scale),
                        normal,
                    ),
                    _ => unreachable!("validated: a centreline's or a plane's"),
                };
                if let Some(e) = at.in_plane {
                    let n = Vector3::from(section.normal);
                    let e = Vector3::from(e);
                    section.in_plane = (e - e.dot(&n) * n).normalize().into();
                }
                if let Some(r) = at.radius {
                    section.lumen_radius = r * scale;
                }
                Ok(section)
            })
            .collect::<Result<_, _>>()?,
        centerlines,
        apex: None,
        refinements: s
            .refine
            .iter()
            .map(|(name, z)| sidecar::Refinement {
                name: name.clone(),
                center: z.center.map(|x| x * scale),
                radius: z.radius * scale,
            })
            .collect(),
        sites: s
            .sites
            .iter()
            .map(|(name, p)| sidecar::NamedPoint {
                name: name.clone(),
                point: p.map(|x| x * scale),
            })
            .collect(),
        nominal: sidecar::Nominal {
            fluid_volume: Some(closed.volume()),
            wall_volume: None,
            lumen_area: Some(closed.lumen_area()),
        },
    };
    Ok(Model {
        body: Body::Surface(closed),
        sidecar,
    })
}
