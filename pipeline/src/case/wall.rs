//! `[simulation.NAME] wall`: rigid, or a linear elastic wall and what holds its ends.

use super::SupportStiffness;
use serde::Deserialize;
use std::fmt;

/// The artery wall: `wall = "rigid"` (the default) or an elastic wall,
/// `wall = { youngs_modulus = 3e5, poisson_ratio = 0.49, density = 1000.0, ends = "clamped" }`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum WallModel {
    /// No wall region: the lumen is a no-slip surface.
    #[default]
    Rigid,
    /// The wall region is a linear elastic solid sharing the fluid's velocity on the lumen.
    Elastic(ElasticWall),
}

/// A linear elastic wall (small strain), integrated in time with the fluid.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ElasticWall {
    /// E \[Pa\].
    pub youngs_modulus: f64,
    /// ν, below ½.
    pub poisson_ratio: f64,
    /// ρ_s [kg/m³].
    pub density: f64,
    #[serde(default)]
    pub ends: WallEnds,
    /// Pressure on the wall's `outer` surface \[Pa\], relative to the state of the mesh.
    #[serde(default)]
    pub external_pressure: f64,
    /// Stiffness of the tissue around the artery [Pa/m]: `outer` is held to its reference
    /// position by a distributed spring, traction −k_s u (Moireau et al. 2012). 0: free; or
    /// `{ fraction_of_wall = f }` ([`Case::support_stiffness`](super::Case::support_stiffness)).
    #[serde(default)]
    pub support_stiffness: SupportStiffness,
}

/// What holds the wall's end rings (the wall's faces at the openings).
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum WallEnds {
    /// At rest: v = 0 on the rings.
    #[default]
    Clamped,
    /// Free in the ring's plane, held along the opening's normal (which must lie along a
    /// coordinate axis).
    Sliding,
}

impl<'de> Deserialize<'de> for WallModel {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = WallModel;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("\"rigid\" or { youngs_modulus, poisson_ratio, density, ends }")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<WallModel, E> {
                match v {
                    "rigid" => Ok(WallModel::Rigid),
                    _ => Err(E::custom(format!(
                        "unknown wall '{v}'; expected \"rigid\" or an elastic wall table {{ youngs_modulus, poisson_ratio, density }}"
                    ))),
                }
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                map: A,
            ) -> Result<WallModel, A::Error> {
                ElasticWall::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                    .map(WallModel::Elastic)
            }
        }
        d.deserialize_any(Visitor)
    }
}

impl WallModel {
    pub fn elastic(&self) -> Option<&ElasticWall> {
        match self {
            WallModel::Rigid => None,
            WallModel::Elastic(w) => Some(w),
        }
    }
}
