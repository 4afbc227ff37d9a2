//! The element sizes a mesh is made with: what the stage computes and the report records.

/// Element sizes in metres.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Sizes {
    pub size: f64,
    /// The size inside each of the sidecar's refinement zones, by name: the carotid's apex and
    /// sinus, a surface case's `refine` zones.
    pub zones: std::collections::BTreeMap<String, f64>,
    /// Tube only: on the lumen surface.
    pub lumen: Option<f64>,
    /// Where `lumen` came from when the case sizes it by the Stokes layer.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stokes: Option<StokesLumen>,
    /// Elements per 2π radians of surface curvature (gmsh's `MeshSizeFromCurvature`): the size
    /// follows the local vessel radius, so small branches and the fillet get enough elements
    /// around, and wall elements stay close to the wall's thickness in shape.
    pub per_turn: u32,
    /// Smooth the curved elements elastically (gmsh's `HighOrderOptimize = 3`): needed where a
    /// thin wall meets curved surfaces (the carotid); the tube's elements are valid without.
    pub smooth_high_order: bool,
}

impl Sizes {
    /// The smallest of the sizes \[m\].
    pub fn finest(&self) -> f64 {
        self.zones
            .values()
            .chain(&self.lumen)
            .fold(self.size, |a, &b| a.min(b))
    }
}

/// The lumen's size from the flow (`[mesh] stokes_layer`): h = δ_N / elements, with
/// δ_N = √(2ν/(N ω)) the Stokes layer of N, the highest harmonic of the simulation's flow
/// waveforms whose wall shear stress amplitude (Womersley flow at the reference radius) is at
/// least [`crate::SIGNIFICANT`] of the history's peak.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StokesLumen {
    /// N.
    pub harmonic: usize,
    /// The fundamental's Womersley number R √(ωρ/μ).
    pub womersley_number: f64,
    /// δ_N \[m\].
    pub layer: f64,
    /// δ_N / elements \[m\].
    pub size: f64,
}
