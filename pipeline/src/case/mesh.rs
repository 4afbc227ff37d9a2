//! `[mesh]`: the mesh resolution, a named profile and sizes that override it.

use serde::Deserialize;

/// Mesh resolution. A named profile gives the sizes; any size given here overrides it.
#[derive(Debug, Clone, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct MeshSettings {
    #[serde(default)]
    pub profile: Profile,
    /// Global element size, × the reference diameter (tube D, carotid CCA D).
    pub size: Option<f64>,
    /// Element size at the apex, × D (carotid only).
    pub apex_size: Option<f64>,
    /// Element size in the sinus, × D (carotid only).
    pub sinus_size: Option<f64>,
    /// Element size on the lumen surface, × D, growing by 0.3 per unit distance from it on
    /// both sides (tube only): resolves the Stokes layers that wall shear stress is read from.
    pub lumen_size: Option<f64>,
    /// The lumen's size from the flow instead (tube only): `elements` across the Stokes layer
    /// of the highest harmonic of `simulation`'s flow waveforms that carries 1% of the wall
    /// shear stress's peak (docs/mesh.md).
    pub stokes_layer: Option<StokesLayer>,
    /// Every size above ÷ this factor and the elements per turn of curvature × it (default
    /// 1): the levels of a mesh-convergence study, each the one before refined by the same
    /// ratio (`convergence plan`).
    pub refinement: Option<f64>,
}

/// `stokes_layer = { simulation = "womersley", elements = 2.5 }`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StokesLayer {
    pub simulation: String,
    pub elements: f64,
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum Profile {
    /// A whole study runs in minutes on two cores.
    #[default]
    Coarse,
    /// About the paper's element counts.
    Paper,
}

impl Profile {
    pub fn name(self) -> &'static str {
        match self {
            Profile::Coarse => "coarse",
            Profile::Paper => "paper",
        }
    }

    pub fn parse(s: &str) -> Option<Profile> {
        match s {
            "coarse" => Some(Profile::Coarse),
            "paper" => Some(Profile::Paper),
            _ => None,
        }
    }
}
