//! The geometry stage's sidecar (`geometry.json`): what later stages need to know about the
//! geometry that a mesh does not say — where the openings are, the centerlines, the apex, and
//! the planes of the sections the extraction samples. Coordinates in metres.

use serde::{Deserialize, Serialize};
use std::path::Path;

pub type Point = [f64; 3];

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Sidecar {
    /// `tube`, `carotid` or `surface`.
    pub kind: String,
    /// Diameter that mesh sizes are relative to (tube D or CCA D) \[m\].
    pub reference_diameter: f64,
    /// Inlet first, then the outlets.
    pub openings: Vec<Opening>,
    pub centerlines: Vec<Centerline>,
    /// The tip of the flow divider (carotid only).
    pub apex: Option<Point>,
    /// Sampling planes: for the carotid `A`, `B` (2 and 5 CCA radii downstream of the apex,
    /// normal to the ICA axis) and `sinus_max` (the widest section of the bulb).
    pub sections: Vec<Section>,
    /// Regions the mesher refines.
    pub refinements: Vec<Refinement>,
    /// Named points near the lumen whose wall shear stress the extraction records (a surface
    /// case's `sites`; the parametric kinds' sites follow from their sections).
    #[serde(default)]
    pub sites: Vec<NamedPoint>,
    /// Exact measures of the geometry where they are known in closed form (the tube), for checks.
    pub nominal: Nominal,
}

/// A planar opening of the lumen with its wall's end ring.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Opening {
    /// Surface tag name of the lumen disk: `inlet`, `outlet`, `outlet_ica`, `outlet_eca`.
    pub name: String,
    pub center: Point,
    /// Unit normal pointing out of the domain.
    pub normal: Point,
    pub lumen_radius: f64,
    pub outer_radius: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Centerline {
    /// `cca`, `ica`, `eca`, or `tube`.
    pub name: String,
    pub points: Vec<Point>,
    /// Lumen radius at each point.
    pub radii: Vec<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Section {
    pub name: String,
    /// Where the plane meets the vessel's centerline.
    pub origin: Point,
    /// Unit normal, along the vessel axis (downstream).
    pub normal: Point,
    /// Unit vector in the plane and in the bifurcation plane, pointing from the divider wall to
    /// the non-divider wall; with `normal` it fixes the in-plane axes of the section.
    pub in_plane: Point,
    /// Lumen radius of the construction at this section.
    pub lumen_radius: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct NamedPoint {
    pub name: String,
    pub point: Point,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Refinement {
    pub name: String,
    pub center: Point,
    pub radius: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
pub struct Nominal {
    pub fluid_volume: Option<f64>,
    pub wall_volume: Option<f64>,
    pub lumen_area: Option<f64>,
}

impl Sidecar {
    pub fn opening(&self, name: &str) -> Option<&Opening> {
        self.openings.iter().find(|o| o.name == name)
    }

    pub fn section(&self, name: &str) -> Option<&Section> {
        self.sections.iter().find(|s| s.name == name)
    }

    /// Read a sidecar file; see [`Sidecar::parse`].
    pub fn read(path: &Path) -> Result<Sidecar, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("{}: cannot read the geometry sidecar: {e}", path.display()))?;
        Sidecar::parse(&text, path)
    }

    /// Parse sidecar JSON; `path` names the file in the error, which is one line.
    pub fn parse(text: &str, path: &Path) -> Result<Sidecar, String> {
        let sidecar: Sidecar = serde_json::from_str(text).map_err(|e| {
            format!(
                "{}: not a geometry sidecar (line {}, column {}): {}",
                path.display(),
                e.line(),
                e.column(),
                e
            )
        })?;
        // The mesh stage and the extraction index a centerline's first point and radius.
        for c in &sidecar.centerlines {
            if c.points.is_empty() || c.radii.len() != c.points.len() {
                return Err(format!(
                    "{}: not a geometry sidecar: centerline {:?} has {} points and {} radii, \
                     expected at least one point and a radius for each",
                    path.display(),
                    c.name,
                    c.points.len(),
                    c.radii.len()
                ));
            }
        }
        Ok(sidecar)
    }

    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(self).expect("sidecar serialises");
        crate::atomic::write(path, text.as_bytes())
    }
}

/// The files the geometry stage writes into a case folder: its gmsh script and the CAD model
/// (parametric kinds) or the closed lumen surface (a surface of your own), and this sidecar.
pub struct GeometryFiles {
    pub script: std::path::PathBuf,
    pub brep: std::path::PathBuf,
    pub surface: std::path::PathBuf,
    pub sidecar: std::path::PathBuf,
}

impl GeometryFiles {
    pub fn in_dir(dir: &std::path::Path) -> GeometryFiles {
        GeometryFiles {
            script: dir.join("geometry.geo"),
            brep: dir.join("geometry.brep"),
            surface: dir.join("geometry.msh"),
            sidecar: dir.join("geometry.json"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The study's sidecars parse; a centerline without points, or with a radius missing, is
    /// refused in one line (the mesh stage would index its first point).
    #[test]
    fn centerlines_need_points_and_a_radius_for_each() {
        let path = Path::new("out/x/geometry.json");
        let good = r#"{"kind": "tube", "reference_diameter": 0.01, "openings": [],
            "centerlines": [{"name": "tube", "points": [[0, 0, 0], [0, 0, 1]], "radii": [1, 1]}],
            "apex": null, "sections": [], "refinements": [], "nominal": {}}"#;
        assert_eq!(
            Sidecar::parse(good, path).unwrap().centerlines[0].radii,
            [1.0, 1.0]
        );
        let e =
            Sidecar::parse(&good.replace("\"radii\": [1, 1]", "\"radii\": [1]"), path).unwrap_err();
        assert_eq!(
            e,
            "out/x/geometry.json: not a geometry sidecar: centerline \"tube\" has 2 points and 1 \
             radii, expected at least one point and a radius for each"
        );
        let e = Sidecar::parse("{\"kind\": 1}", path).unwrap_err();
        assert!(
            e.starts_with("out/x/geometry.json: not a geometry sidecar (line 1, column 10)"),
            "{e}"
        );
        assert!(!e.contains('\n'));
    }
}
