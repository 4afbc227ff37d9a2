//! `[fluid]`: the blood's properties, shared by a case's simulations.

use serde::Deserialize;

/// A Newtonian fluid [kg/m³, Pa·s].
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FluidProperties {
    pub density: f64,
    pub viscosity: f64,
}
