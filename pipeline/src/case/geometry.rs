//! `[geometry]`: the straight tube or the carotid bifurcation, exactly one of them.

use serde::Deserialize;

/// Exactly one of the geometry kinds.
#[derive(Debug, Clone, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    pub tube: Option<Tube>,
    pub carotid: Option<Carotid>,
}

/// The straight flexible tube of the validation case (the paper's Sec. 3).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Tube {
    /// Lumen diameter \[m\].
    pub diameter: f64,
    /// Length \[m\].
    pub length: f64,
    /// Wall thickness \[m\].
    pub wall_thickness: f64,
}

impl Default for Tube {
    /// The paper's tube: D = 0.02 m, h = 0.002 m, L = 0.1 m.
    fn default() -> Self {
        Tube {
            diameter: 0.02,
            length: 0.1,
            wall_thickness: 0.002,
        }
    }
}

/// A Bharadvaj-style carotid bifurcation, in the plane z = 0, CCA along +x, ICA towards +y.
/// Lengths other than `cca_diameter` are multiples of the CCA diameter D.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Carotid {
    /// CCA diameter D \[m\].
    pub cca_diameter: f64,
    /// Distal ICA diameter, × D.
    pub ica_diameter: f64,
    /// ECA diameter, × D.
    pub eca_diameter: f64,
    /// Largest diameter of the carotid sinus (bulb), × D.
    pub sinus_diameter: f64,
    /// Where the sinus is widest: distance from the bifurcation point along the ICA axis, × D.
    pub sinus_position: f64,
    /// Length over which the sinus tapers to the ICA diameter, × D.
    pub sinus_taper: f64,
    /// Angle of the ICA axis from the CCA axis \[degrees\].
    pub ica_angle: f64,
    /// Angle of the ECA axis from the CCA axis, on the other side \[degrees\].
    pub eca_angle: f64,
    /// CCA length, inlet to bifurcation point, × D.
    pub cca_length: f64,
    /// ICA length, bifurcation point to outlet, × D.
    pub ica_length: f64,
    /// ECA length, bifurcation point to outlet, × D.
    pub eca_length: f64,
    /// Radius of the fillet rounding the flow divider (apex) and the ECA root, × D.
    pub apex_radius: f64,
    /// Radius of the arc that turns the CCA axis into the ICA axis, × D.
    pub bend_radius: f64,
    /// Wall thickness as a fraction of the local lumen diameter.
    pub wall_thickness_ratio: f64,
}

impl Default for Carotid {
    /// The commonly quoted Bharadvaj/Gijsen proportions; see `docs/geometry.md` for sources and
    /// for the choices the model leaves open.
    fn default() -> Self {
        Carotid {
            cca_diameter: 0.008,
            ica_diameter: 0.70,
            eca_diameter: 0.58,
            sinus_diameter: 1.10,
            sinus_position: 2.0,
            sinus_taper: 2.0,
            ica_angle: 25.0,
            eca_angle: 25.0,
            cca_length: 5.0,
            ica_length: 12.0,
            eca_length: 8.0,
            apex_radius: 0.15,
            bend_radius: 1.0,
            wall_thickness_ratio: 0.10,
        }
    }
}

/// The geometry, resolved to one kind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GeometryKind<'a> {
    Tube(&'a Tube),
    Carotid(&'a Carotid),
}
