//! `[geometry]`: the straight tube, the carotid bifurcation or a lumen surface of your own,
//! exactly one of them.

use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Exactly one of the geometry kinds.
#[derive(Debug, Clone, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    pub tube: Option<Tube>,
    pub carotid: Option<Carotid>,
    pub surface: Option<Surface>,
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

/// A lumen surface of your own (from segmentation), as STL (ASCII or binary) or VTK PolyData
/// (`.vtp`, legacy `.vtk`): open at its openings, or closed by flat caps (`caps`). Each opening
/// is named by a point near its centre; the wall is a layer extruded outward from the lumen.
/// Points are in the file's unit (docs/geometry.md, "A surface of your own").
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Surface {
    /// The surface file, relative to the case file.
    pub file: PathBuf,
    /// The file's length unit.
    #[serde(default)]
    pub unit: LengthUnit,
    /// A point near the inlet's centre.
    pub inlet: [f64; 3],
    /// Each outlet by its name (the boundary conditions' `boundary.NAME`), a point near its centre.
    pub outlets: BTreeMap<String, [f64; 3]>,
    /// A wall of constant thickness \[m\]; or give `wall_thickness_ratio`.
    pub wall_thickness: Option<f64>,
    /// A wall this fraction of the local lumen diameter thick.
    pub wall_thickness_ratio: Option<f64>,
    /// How far an opening's loop may leave its fitted plane, × its radius.
    #[serde(default = "Surface::default_planarity")]
    pub planarity: f64,
    /// How far a point may be from the centre of the opening it names, × that opening's radius.
    #[serde(default = "Surface::default_reach")]
    pub reach: f64,
    /// A closed surface's flat caps, to be removed so that its openings appear.
    pub caps: Option<Caps>,
    /// Straight extensions of the openings along their normals, in their diameters (VaMPy's
    /// flow extensions): the flow enters and leaves through developed profiles.
    #[serde(default)]
    pub flow_extensions: FlowExtensions,
    /// The planes the extraction samples, by name: each across the centreline to an outlet.
    #[serde(default)]
    pub sections: BTreeMap<String, SectionAt>,
    /// The lumen sites whose wall shear stress history is recorded, by name: a point near
    /// each, snapped to the lumen by the extraction.
    #[serde(default)]
    pub sites: BTreeMap<String, [f64; 3]>,
    /// Zones meshed finer, by name: a ball (`center`, `radius` in the file's unit) inside
    /// which the elements are `size` × the profile's, growing back outside it.
    #[serde(default)]
    pub refine: BTreeMap<String, Zone>,
    /// The openings' lumen diameters \[m\], inlet first, as the geometry stage measured them
    /// (its sidecar's); filled by [`crate::case::Case::measure`].
    #[serde(skip)]
    pub measured: Vec<(String, f64)>,
}

impl Surface {
    fn default_planarity() -> f64 {
        0.05
    }

    fn default_reach() -> f64 {
        1.0
    }
}

/// How the flat caps of a closed surface are told from its wall \[degrees\]: a cap's triangles
/// are within `flat` of one normal, and every neighbour across its rim is turned by at least `rim`.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Caps {
    #[serde(default = "Caps::default_flat")]
    pub flat: f64,
    #[serde(default = "Caps::default_rim")]
    pub rim: f64,
}

impl Caps {
    fn default_flat() -> f64 {
        5.0
    }

    fn default_rim() -> f64 {
        45.0
    }
}

/// A plane the extraction samples: across the centreline from the inlet to outlet
/// `centerline` at arc length `distance` along it from the inlet, normal to it; or through
/// `origin`, normal to `normal` (pointing downstream). Lengths in the file's unit. `in_plane`
/// is the direction of the first profile line (by default the coordinate axis least along the
/// normal, made normal to it); `radius` scales the profiles' s/R (by default the centreline's
/// radius there, or the nearest centreline point's).
#[derive(Debug, Clone, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct SectionAt {
    pub centerline: Option<String>,
    pub distance: Option<f64>,
    pub origin: Option<[f64; 3]>,
    pub normal: Option<[f64; 3]>,
    pub in_plane: Option<[f64; 3]>,
    pub radius: Option<f64>,
}

/// A ball of finer elements: `size` × the mesh profile's element size inside it.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Zone {
    pub center: [f64; 3],
    pub radius: f64,
    pub size: f64,
}

/// Flow extensions' lengths, × each opening's diameter; 0 for none.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct FlowExtensions {
    #[serde(default)]
    pub inlet: f64,
    #[serde(default)]
    pub outlets: f64,
}

/// The length unit of a surface file.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum LengthUnit {
    #[default]
    M,
    Cm,
    Mm,
}

impl LengthUnit {
    /// Metres per unit.
    pub fn metres(self) -> f64 {
        match self {
            LengthUnit::M => 1.0,
            LengthUnit::Cm => 1e-2,
            LengthUnit::Mm => 1e-3,
        }
    }
}

/// The geometry, resolved to one kind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GeometryKind<'a> {
    Tube(&'a Tube),
    Carotid(&'a Carotid),
    Surface(&'a Surface),
}
