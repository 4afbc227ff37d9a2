//! The geometry stage's sidecar (`geometry.json`): what later stages need to know about the
//! geometry that a mesh does not say — where the openings are, the centerlines, the apex, and
//! the planes of the sections the extraction samples. Coordinates in metres.
//!
//! The order of its openings (inlet first) is what names the mesh's surface tags: opening k is
//! the lumen's disk 100 + k and the wall's ring 200 + k ([`SurfaceTag`]), and
//! [`Sidecar::opening_tags`] and [`Sidecar::surfaces`] are the one place a name becomes a tag
//! and a tag a name.
//!
//! ```
//! use pipeline::mesh::SurfaceTag;
//! use pipeline::sidecar::Sidecar;
//! use std::path::Path;
//!
//! let file = Path::new("out/t/geometry.json");
//! let opening = |name: &str| format!(
//!     r#"{{"name": "{name}", "center": [0, 0, 0], "normal": [0, 0, 1],
//!         "lumen_radius": 1, "outer_radius": 2}}"#
//! );
//! let text = format!(
//!     r#"{{"kind": "tube", "reference_diameter": 0.01, "openings": [{}, {}],
//!         "centerlines": [], "apex": null, "sections": [], "refinements": [], "nominal": {{}}}}"#,
//!     opening("inlet"),
//!     opening("outlet"),
//! );
//! let sidecar = Sidecar::parse(&text, file).unwrap();
//! assert_eq!(sidecar.opening_tags("outlet", file), Ok((SurfaceTag::disk(1), SurfaceTag::ring(1))));
//! assert_eq!(sidecar.surface_name(SurfaceTag::ring(1)).as_deref(), Some("outlet_ring"));
//! let e = sidecar.opening_tags("lca", file).unwrap_err();
//! assert!(e.starts_with("out/t/geometry.json: openings: no opening 'lca'"), "{e}");
//! ```

use crate::mesh::SurfaceTag;
use serde::{Deserialize, Serialize};
use std::path::Path;

pub type Point = [f64; 3];

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Sidecar {
    /// `tube`, `carotid` or `surface`.
    pub kind: String,
    /// Diameter that mesh sizes are relative to (tube D or CCA D) \[m\].
    pub reference_diameter: f64,
    /// Inlet first, then the outlets; at most [`SurfaceTag::MAX_OPENINGS`]. The index of an
    /// opening here is its surface tags' ([`Sidecar::opening_tags`]).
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
    /// Name of the lumen's disk there (`inlet`, `outlet`, `outlet_ica`, or a user's own); its
    /// wall ring is `NAME_ring`.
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

    /// The surface tags of opening `name`: (the lumen's disk, the wall's ring), 100 + k and
    /// 200 + k for the opening k of [`Sidecar::openings`]. `file` is where this sidecar was
    /// read; an opening it does not have is one line naming the file, the field and the name.
    pub fn opening_tags(
        &self,
        name: &str,
        file: &Path,
    ) -> Result<(SurfaceTag, SurfaceTag), String> {
        match self.openings.iter().position(|o| o.name == name) {
            Some(k) if k < SurfaceTag::MAX_OPENINGS => {
                Ok((SurfaceTag::disk(k), SurfaceTag::ring(k)))
            }
            Some(k) => Err(format!(
                "{}: openings: '{}' is opening {}, expected at most {}",
                file.display(),
                name.escape_debug(),
                k + 1,
                SurfaceTag::MAX_OPENINGS
            )),
            None => Err(format!(
                "{}: openings: no opening '{}', expected one of {} (rerun the geometry stage \
                 if the case has changed)",
                file.display(),
                name.escape_debug(),
                self.openings
                    .iter()
                    .map(|o| o.name.escape_debug().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            )),
        }
    }

    /// The name of surface tag `tag`: `lumen`, `outer`, an opening's name for its disk, and
    /// `NAME_ring` for its ring; `None` for an opening this sidecar does not have.
    pub fn surface_name(&self, tag: SurfaceTag) -> Option<String> {
        match tag {
            SurfaceTag::LUMEN => Some("lumen".into()),
            SurfaceTag::OUTER => Some("outer".into()),
            _ => {
                let name = &self.openings.get(tag.opening()?)?.name;
                Some(if tag.is_ring() {
                    format!("{name}_ring")
                } else {
                    name.clone()
                })
            }
        }
    }

    /// Every surface tag of a mesh of this geometry with its name: `lumen`, `outer`, then each
    /// opening's disk and ring, in the order of [`Sidecar::openings`].
    pub fn surfaces(&self) -> Vec<(SurfaceTag, String)> {
        let k = self.openings.len().min(SurfaceTag::MAX_OPENINGS);
        [SurfaceTag::LUMEN, SurfaceTag::OUTER]
            .into_iter()
            .chain((0..k).flat_map(|k| [SurfaceTag::disk(k), SurfaceTag::ring(k)]))
            .map(|t| (t, self.surface_name(t).expect("a tag of this sidecar")))
            .collect()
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
        sidecar
            .check_openings()
            .map_err(|e| format!("{}: not a geometry sidecar: openings: {e}", path.display()))?;
        Ok(sidecar)
    }

    /// At most [`SurfaceTag::MAX_OPENINGS`] openings, and names that tell every surface apart:
    /// none empty, and the openings' names and their rings' `NAME_ring` all different and
    /// neither `lumen` nor `outer`.
    fn check_openings(&self) -> Result<(), String> {
        let n = self.openings.len();
        if n > SurfaceTag::MAX_OPENINGS {
            return Err(format!(
                "{n} openings, expected at most {} (the disks' tags are 100 + k, the rings' 200 + k)",
                SurfaceTag::MAX_OPENINGS
            ));
        }
        if self.openings.iter().any(|o| o.name.is_empty()) {
            return Err("an opening has an empty name, expected a name for each".into());
        }
        let mut seen = std::collections::BTreeSet::new();
        for name in self.surfaces().into_iter().map(|(_, name)| name) {
            if !seen.insert(name.clone()) {
                return Err(format!(
                    "'{}' names two surfaces, expected the openings' names and their \
                     NAME_ring all different and neither 'lumen' nor 'outer'",
                    name.escape_debug()
                ));
            }
        }
        Ok(())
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

    /// A sidecar whose openings are named `names`, in that order.
    fn with_openings(names: &[String]) -> String {
        let openings: Vec<String> = names
            .iter()
            .map(|n| {
                format!(
                    r#"{{"name": "{n}", "center": [0, 0, 0], "normal": [0, 0, 1],
                        "lumen_radius": 1, "outer_radius": 2}}"#
                )
            })
            .collect();
        format!(
            r#"{{"kind": "surface", "reference_diameter": 0.01, "openings": [{}],
                "centerlines": [], "apex": null, "sections": [], "refinements": [],
                "nominal": {{}}}}"#,
            openings.join(", ")
        )
    }

    /// The openings' order numbers their tags, and every surface has its own name: up to 100
    /// openings read (the last is tagged 199 and 299), 101 are refused, and so are names that
    /// would make two surfaces one (twice the same, `lumen`, `NAME_ring` of another, empty),
    /// each in one line naming the file and the field (a name's line break escaped).
    #[test]
    fn openings_number_the_tags_and_name_every_surface_once() {
        let path = Path::new("out/x/geometry.json");
        let names = |n: usize| -> Vec<String> {
            std::iter::once("inlet".to_string())
                .chain((1..n).map(|k| format!("branch_{k}")))
                .collect()
        };
        let hundred = Sidecar::parse(&with_openings(&names(100)), path).unwrap();
        assert_eq!(
            hundred.opening_tags("branch_99", path),
            Ok((SurfaceTag::disk(99), SurfaceTag::ring(99)))
        );
        assert_eq!(
            (SurfaceTag::disk(99).id(), SurfaceTag::ring(99).id()),
            (199, 299)
        );
        let surfaces = hundred.surfaces();
        assert_eq!(surfaces.len(), 202);
        let first: Vec<(i32, &str)> = surfaces[..6]
            .iter()
            .map(|(t, n)| (t.id(), n.as_str()))
            .collect();
        assert_eq!(
            first,
            [
                (1, "lumen"),
                (2, "outer"),
                (100, "inlet"),
                (200, "inlet_ring"),
                (101, "branch_1"),
                (201, "branch_1_ring")
            ]
        );
        for (tag, name) in &surfaces {
            assert_eq!(hundred.surface_name(*tag).as_ref(), Some(name));
        }
        assert_eq!(
            hundred
                .surface_name(SurfaceTag::from_id(150).unwrap())
                .as_deref(),
            Some("branch_50")
        );
        let three = Sidecar::parse(&with_openings(&names(3)), path).unwrap();
        assert_eq!(three.surface_name(SurfaceTag::disk(3)), None);

        let refused = |names: &[String]| Sidecar::parse(&with_openings(names), path).unwrap_err();
        assert_eq!(
            refused(&names(101)),
            "out/x/geometry.json: not a geometry sidecar: openings: 101 openings, expected at \
             most 100 (the disks' tags are 100 + k, the rings' 200 + k)"
        );
        let named = |extra: &str| {
            let mut n = names(3);
            n.push(extra.to_string());
            refused(&n)
        };
        for twice in ["branch_1", "lumen", "branch_1_ring"] {
            assert_eq!(
                named(twice),
                format!(
                    "out/x/geometry.json: not a geometry sidecar: openings: '{twice}' names two \
                     surfaces, expected the openings' names and their NAME_ring all different \
                     and neither 'lumen' nor 'outer'"
                )
            );
        }
        // A name with a line break (JSON's \n) is quoted with it escaped: still one line.
        let e = refused(&["inlet".into(), "a\\nb".into(), "a\\nb".into()]);
        assert!(
            !e.contains('\n') && e.contains(": openings: 'a\\nb' names two surfaces"),
            "{e}"
        );
        assert_eq!(
            named(""),
            "out/x/geometry.json: not a geometry sidecar: openings: an opening has an empty \
             name, expected a name for each"
        );
    }
}
