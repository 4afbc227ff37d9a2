//! The case file: one TOML file per study case, SI units throughout (metres, degrees for angles).
//!
//! Dimensions of the carotid are given relative to the common carotid diameter `D`, as the
//! Bharadvaj model is defined; the tube is given in metres. Unknown keys are errors, and every
//! error names the file and the field (`geometry.carotid.ica_diameter`) in one line.
//!
//! The schema is one module per table of the file (`geometry`, `mesh`, `fluid`, `simulation`
//! with its `wall`, `boundary` and `solver` tables), re-exported here; `validate` checks what
//! serde cannot, one function per table.

mod boundary;
mod derived;
mod error;
mod fluid;
mod geometry;
mod mesh;
mod rule;
mod simulation;
mod solver;
mod validate;
mod wall;

pub use boundary::{
    BoundaryCondition, Signal, VelocityCondition, VelocityProfile, WaveformSignal, Windkessel,
    WindkesselRule, WindkesselTune,
};
pub use error::CaseError;
pub use fluid::FluidProperties;
pub use geometry::{Caps, Carotid, Geometry, GeometryKind, LengthUnit, Surface, Tube};
pub use mesh::{MeshSettings, Profile, StokesLayer};
pub use rule::{Derived, Resistance, SupportStiffness};
pub use simulation::{
    AnalyticFlow, OutputSettings, Periodic, Simulation, Start, StartFrom, TimeSettings, WallStart,
};
pub use solver::{LinearMethod, SolverSettings, Stabilisation};
pub use wall::{ElasticWall, WallEnds, WallModel};

use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// A parsed and validated case.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Case name; defaults to the file stem. Names the output folder.
    #[serde(default)]
    pub name: String,
    pub geometry: Geometry,
    #[serde(default)]
    pub mesh: MeshSettings,
    /// Blood properties, shared by the case's simulations.
    pub fluid: Option<FluidProperties>,
    /// The flow simulations on this geometry, by name (`[simulation.steady]`): each is one run
    /// of the solve stage, written to `<case>/<profile>/<name>/`.
    #[serde(default)]
    pub simulation: BTreeMap<String, Simulation>,
}

impl Case {
    /// Read, parse and validate a case file.
    pub fn load(path: &Path) -> Result<Case, CaseError> {
        let text = std::fs::read_to_string(path).map_err(|e| CaseError {
            file: path.to_path_buf(),
            field: String::new(),
            message: format!("cannot read the case file: {e}"),
        })?;
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "case".into());
        Case::parse(&text, path, &stem)
    }

    /// Parse and validate case text; `file` is only used in messages, `stem` is the default name.
    ///
    /// ```
    /// use pipeline::case::Case;
    /// use std::path::Path;
    ///
    /// let file = Path::new("cases/t.toml");
    /// let case = Case::parse("[geometry.tube]\ndiameter = 0.02\nlength = 0.1\n", file, "t").unwrap();
    /// assert_eq!((case.name.as_str(), case.reference_diameter()), ("t", 0.02));
    /// assert_eq!(case.openings(), ["inlet", "outlet"]);
    ///
    /// // A value out of range is one line naming the file and the field.
    /// let e = Case::parse("[geometry.tube]\ndiameter = -1.0\n", file, "t").unwrap_err();
    /// let line = e.to_string();
    /// assert!(line.starts_with("cases/t.toml: geometry.tube.diameter"), "{line}");
    /// assert!(!line.contains('\n'));
    /// ```
    pub fn parse(text: &str, file: &Path, stem: &str) -> Result<Case, CaseError> {
        let de = toml::Deserializer::new(text);
        let mut case: Case = serde_path_to_error::deserialize(de).map_err(|e| {
            let field = e.path().to_string();
            let inner = e.into_inner();
            // toml's messages carry a source snippet over several lines; keep the first.
            let message = inner
                .message()
                .lines()
                .next()
                .unwrap_or("invalid value")
                .to_string();
            CaseError {
                file: file.to_path_buf(),
                field: if field == "." { String::new() } else { field },
                message,
            }
        })?;
        if case.name.is_empty() {
            case.name = stem.to_string();
        }
        validate::case(&case).map_err(|(field, message)| CaseError {
            file: file.to_path_buf(),
            field,
            message,
        })?;
        Ok(case)
    }

    /// The simulation `name`, or an error that lists the case's simulations.
    pub fn simulation_named(&self, name: &str) -> Result<&Simulation, String> {
        self.simulation.get(name).ok_or_else(|| {
            format!(
                "the case has no [simulation.{name}]; it has {}",
                self.simulation
                    .keys()
                    .cloned()
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })
    }

    /// The one geometry kind of this case.
    pub fn geometry_kind(&self) -> GeometryKind<'_> {
        match (
            &self.geometry.tube,
            &self.geometry.carotid,
            &self.geometry.surface,
        ) {
            (Some(t), None, None) => GeometryKind::Tube(t),
            (None, Some(c), None) => GeometryKind::Carotid(c),
            (None, None, Some(s)) => GeometryKind::Surface(s),
            _ => unreachable!("validated: exactly one geometry kind"),
        }
    }

    /// The reference diameter mesh sizes are relative to: the tube's, or the CCA's.
    pub fn reference_diameter(&self) -> f64 {
        match self.geometry_kind() {
            GeometryKind::Tube(t) => t.diameter,
            GeometryKind::Carotid(c) => c.cca_diameter,
            GeometryKind::Surface(_) => self
                .opening_diameter("inlet")
                .expect("a surface case is measured (Case::measure) before its diameters are used"),
        }
    }

    /// Take a surface's measures from its geometry sidecar: the openings' lumen diameters
    /// (nothing to take for the parametric kinds, whose diameters are the case's).
    pub fn measure(&mut self, sidecar: &crate::Sidecar) {
        if let Some(s) = &mut self.geometry.surface {
            s.measured = sidecar
                .openings
                .iter()
                .map(|o| (o.name.clone(), 2.0 * o.lumen_radius))
                .collect();
        }
    }

    /// The names of the openings of this case's geometry, inlet first: the order of the
    /// geometry sidecar's openings, which number their surface tags
    /// ([`crate::sidecar::Sidecar::opening_tags`]).
    pub fn openings(&self) -> Vec<String> {
        let names: Vec<&str> = match self.geometry_kind() {
            GeometryKind::Tube(_) => vec!["inlet", "outlet"],
            GeometryKind::Carotid(_) => vec!["inlet", "outlet_ica", "outlet_eca"],
            GeometryKind::Surface(s) => {
                let outlets = s.outlets.keys().map(String::as_str);
                std::iter::once("inlet").chain(outlets).collect()
            }
        };
        names.into_iter().map(String::from).collect()
    }
}

#[cfg(test)]
mod tests;
