//! The case file: one TOML file per study case, SI units throughout (metres, degrees for angles).
//!
//! Dimensions of the carotid are given relative to the common carotid diameter `D`, as the
//! Bharadvaj model is defined; the tube is given in metres. Unknown keys are errors, and every
//! error names the file and the field (`geometry.carotid.ica_diameter`) in one line.

use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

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

/// A Newtonian fluid [kg/m³, Pa·s].
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FluidProperties {
    pub density: f64,
    pub viscosity: f64,
}

/// One run of the solver: wall model, time stepping, boundary conditions, solver settings.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Simulation {
    #[serde(default)]
    pub wall: WallModel,
    /// Time stepping; absent for a steady solve.
    pub time: Option<TimeSettings>,
    /// The state the time stepping starts from.
    #[serde(default)]
    pub start: Start,
    /// Conditions on the openings by name (`inlet`, `outlet`, `outlet_ica`, `outlet_eca`); an
    /// opening not listed is traction-free.
    #[serde(default)]
    pub boundary: BTreeMap<String, BoundaryCondition>,
    #[serde(default)]
    pub solver: SolverSettings,
    #[serde(default)]
    pub output: OutputSettings,
}

/// A flow with a closed-form solution in a straight rigid tube, from the inlet's condition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnalyticFlow<'a> {
    /// A parabolic inlet with a constant flow rate Q [m³/s]: Poiseuille flow.
    Poiseuille(f64),
    /// A Womersley inlet with this flow rate: Womersley flow.
    Womersley(&'a Signal),
}

impl Simulation {
    /// The analytic flow this simulation reproduces in a straight tube, if any: a rigid wall
    /// and an inlet that prescribes a Poiseuille (constant flow) or Womersley profile.
    pub fn analytic_flow(&self) -> Option<AnalyticFlow<'_>> {
        if self.wall.elastic().is_some() {
            return None;
        }
        let inlet = self.boundary.get("inlet")?.velocity.as_ref()?;
        match (inlet.profile, &inlet.flow) {
            (VelocityProfile::Parabolic, Signal::Constant(q)) => Some(AnalyticFlow::Poiseuille(*q)),
            (VelocityProfile::Womersley, flow) => Some(AnalyticFlow::Womersley(flow)),
            _ => None,
        }
    }
}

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
    /// position by a distributed spring, traction −k_s u (Moireau et al. 2012). 0: free.
    #[serde(default)]
    pub support_stiffness: f64,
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

/// Generalized-α time stepping from t = 0.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TimeSettings {
    /// Step \[s\].
    pub dt: f64,
    /// Final time \[s\]; the run takes ⌈end/dt⌉ steps.
    pub end: f64,
    /// Spectral radius at infinite step, ρ∞ ∈ [0, 1].
    #[serde(default = "default_rho_inf")]
    pub rho_inf: f64,
}

/// The state a transient run starts from: `start = "rest"` (the default), `"steady"`, or
/// `{ from = "SIMULATION", time = T }`.
#[derive(Debug, Clone, Default, PartialEq)]
pub enum Start {
    /// At t = 0, at rest: no flow, the wall undeformed. The openings' conditions at the first
    /// step then start the flow impulsively.
    #[default]
    Rest,
    /// At t = 0, the steady flow under the conditions at t = 0, the wall held undeformed (a
    /// flexible wall starts at rest under it): no impulsive start, but the flow is not yet the
    /// periodic one.
    Steady,
    /// At t = T, the state of another simulation of the case at T, read from its checkpoint;
    /// a flexible wall starting from a rigid one starts at rest.
    From(StartFrom),
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StartFrom {
    /// The simulation whose state is taken.
    pub from: String,
    /// Its time \[s\], where it wrote a checkpoint; this run's steps start there.
    pub time: f64,
}

impl<'de> Deserialize<'de> for Start {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = Start;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("\"rest\", \"steady\" or { from = SIMULATION, time = T }")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Start, E> {
                match v {
                    "rest" => Ok(Start::Rest),
                    "steady" => Ok(Start::Steady),
                    _ => Err(E::custom(format!(
                        "unknown start '{v}'; expected \"rest\", \"steady\" or {{ from = SIMULATION, time = T }}"
                    ))),
                }
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<Start, A::Error> {
                StartFrom::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                    .map(Start::From)
            }
        }
        d.deserialize_any(Visitor)
    }
}

fn default_rho_inf() -> f64 {
    0.5
}

/// What is imposed on one opening: a velocity profile carrying a flow rate, or a traction
/// −p n (a pressure).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoundaryCondition {
    pub velocity: Option<VelocityCondition>,
    /// Pressure \[Pa\] applied as the traction −p n.
    pub pressure: Option<Signal>,
    /// With `pressure`: the opening's velocity keeps this shape, normal to it, and carries
    /// whatever flow the pressure drives (the pressure is then imposed as the profile's mean,
    /// weakly). Parabolic or plug; none: the velocity there is free.
    pub profile: Option<VelocityProfile>,
    /// With `pressure` and `profile`: a resistance R [Pa·s/m³] in series, so the opening sees
    /// p + R Q, Q the flow out through it (at an inlet, p − R Q_in). R = ρc/A, the vessel's
    /// characteristic impedance, absorbs the pressure waves that reach the opening instead of
    /// reflecting them back.
    pub resistance: Option<f64>,
}

/// A velocity profile normal to the opening, scaled to carry `flow`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct VelocityCondition {
    #[serde(default)]
    pub profile: VelocityProfile,
    /// Flow rate [m³/s], positive downstream: into the domain at the inlet, out of it at an
    /// outlet.
    pub flow: Signal,
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum VelocityProfile {
    /// 2U(1 − r²/R²), fully developed steady flow.
    #[default]
    Parabolic,
    /// Fully developed pulsatile flow of the flow-rate waveform's harmonics (Womersley).
    Womersley,
    /// Uniform.
    Plug,
}

/// A value in time: a constant, or a periodic waveform file scaled and offset.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Signal {
    Constant(f64),
    Waveform(WaveformSignal),
}

/// `scale × w(t) + offset` for the periodic waveform w in `file` (two columns, time \[s\] and
/// value; path relative to the case file).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WaveformSignal {
    pub waveform: PathBuf,
    #[serde(default = "one")]
    pub scale: f64,
    #[serde(default)]
    pub offset: f64,
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum LinearMethod {
    /// FGMRES with the block preconditioner on rigid walls (for any size), with the frozen LU
    /// with a wall: the default.
    #[default]
    Iterative,
    /// FGMRES preconditioned by the LU factors of an earlier matrix of the run, refactored when
    /// they stop paying: what `iterative` does with a wall; on a rigid wall it is faster where
    /// the factors fit in memory (the coarse carotid: 2× per step, 0.56 GB).
    FrozenLu,
    /// Sparse LU: the reference, for small problems.
    Direct,
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SolverSettings {
    /// Stop a step's nonlinear iterations when the residual falls below this fraction of the
    /// step's first residual.
    pub nonlinear_tolerance: f64,
    /// Nonlinear iterations allowed per step before the run stops as diverged.
    pub max_nonlinear: usize,
    /// Newton iterations once the residual is below 1e-1 of the step's first (Picard before
    /// and throughout when false).
    pub newton: bool,
    pub linear: LinearMethod,
    /// Relative residual of the linear solves.
    pub linear_tolerance: f64,
    /// Streamline upwinding (the paper's eq. 5).
    pub upwind: bool,
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings {
            nonlinear_tolerance: 1e-6,
            max_nonlinear: 30,
            newton: true,
            linear: LinearMethod::Iterative,
            linear_tolerance: 1e-8,
            upwind: true,
        }
    }
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSettings {
    /// Write the fields every this many steps (and at the last).
    pub every: usize,
    /// Write a restart checkpoint every this many steps (0: never).
    pub checkpoint_every: usize,
}

impl Default for OutputSettings {
    fn default() -> Self {
        OutputSettings {
            every: 1,
            checkpoint_every: 50,
        }
    }
}

impl Signal {
    /// The constant, if this is one.
    pub fn constant(&self) -> Option<f64> {
        match self {
            Signal::Constant(v) => Some(*v),
            Signal::Waveform(_) => None,
        }
    }
}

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

/// The geometry, resolved to one kind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GeometryKind<'a> {
    Tube(&'a Tube),
    Carotid(&'a Carotid),
}

/// A bad case file: which file, which field, what was expected. Displays as one line.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseError {
    pub file: PathBuf,
    /// Dotted path of the field, empty when the file as a whole is at fault.
    pub field: String,
    pub message: String,
}

impl fmt::Display for CaseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.field.is_empty() {
            write!(f, "{}: {}", self.file.display(), self.message)
        } else {
            write!(
                f,
                "{}: {}: {}",
                self.file.display(),
                self.field,
                self.message
            )
        }
    }
}

impl std::error::Error for CaseError {}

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
        case.validate().map_err(|(field, message)| CaseError {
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
        match (&self.geometry.tube, &self.geometry.carotid) {
            (Some(t), None) => GeometryKind::Tube(t),
            (None, Some(c)) => GeometryKind::Carotid(c),
            _ => unreachable!("validated: exactly one geometry kind"),
        }
    }

    /// The reference diameter mesh sizes are relative to: the tube's, or the CCA's.
    pub fn reference_diameter(&self) -> f64 {
        match self.geometry_kind() {
            GeometryKind::Tube(t) => t.diameter,
            GeometryKind::Carotid(c) => c.cca_diameter,
        }
    }

    fn validate(&self) -> Result<(), (String, String)> {
        if !self
            .name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err(field(
                "name",
                format!("'{}' must use only letters, digits, '-' and '_'", self.name),
            ));
        }
        match (&self.geometry.tube, &self.geometry.carotid) {
            (Some(t), None) => validate_tube(t)?,
            (None, Some(c)) => validate_carotid(c)?,
            (None, None) => {
                return Err(field(
                    "geometry",
                    "expected one of [geometry.tube] or [geometry.carotid]".into(),
                ))
            }
            (Some(_), Some(_)) => {
                return Err(field(
                    "geometry",
                    "expected one geometry, found both [geometry.tube] and [geometry.carotid]"
                        .into(),
                ))
            }
        }
        let m = &self.mesh;
        for (name, v) in [
            ("mesh.size", m.size),
            ("mesh.apex_size", m.apex_size),
            ("mesh.sinus_size", m.sinus_size),
            ("mesh.lumen_size", m.lumen_size),
        ] {
            if let Some(v) = v {
                in_range(name, v, 0.01, 2.0, "× the reference diameter")?;
            }
        }
        if self.geometry.tube.is_some() && (m.apex_size.is_some() || m.sinus_size.is_some()) {
            return Err(field(
                "mesh.apex_size",
                "apex and sinus sizes apply to the carotid only".into(),
            ));
        }
        if self.geometry.carotid.is_some() && m.lumen_size.is_some() {
            return Err(field(
                "mesh.lumen_size",
                "a lumen size applies to the tube only".into(),
            ));
        }
        if !self.simulation.is_empty() {
            let Some(fluid) = &self.fluid else {
                return Err(field(
                    "fluid",
                    "a case with simulations needs [fluid] density and viscosity".into(),
                ));
            };
            in_range("fluid.density", fluid.density, 1.0, 1e5, "kg/m³")?;
            in_range("fluid.viscosity", fluid.viscosity, 1e-6, 1e3, "Pa·s")?;
        }
        for (name, sim) in &self.simulation {
            self.validate_simulation(name, sim)?;
        }
        Ok(())
    }

    /// The openings of this case's geometry, inlet first.
    pub fn openings(&self) -> &'static [&'static str] {
        match self.geometry_kind() {
            GeometryKind::Tube(_) => &["inlet", "outlet"],
            GeometryKind::Carotid(_) => &["inlet", "outlet_ica", "outlet_eca"],
        }
    }

    /// A start other than rest needs time stepping; one from another simulation needs that
    /// simulation's checkpoint at the time, on this run's steps, and a wall it can carry.
    fn validate_start(&self, name: &str, sim: &Simulation) -> Result<(), (String, String)> {
        let f = format!("simulation.{name}.start");
        let Some(t) = &sim.time else {
            return match sim.start {
                Start::Rest => Ok(()),
                _ => Err(field(
                    &f,
                    "a start needs [time]; a steady solve has none".into(),
                )),
            };
        };
        let Start::From(from) = &sim.start else {
            return Ok(());
        };
        let source = match self.simulation.get(&from.from) {
            Some(s) if from.from != name => s,
            _ => {
                return Err(field(
                    &format!("{f}.from"),
                    format!("'{}' is not another simulation of this case", from.from),
                ))
            }
        };
        let Some(ts) = &source.time else {
            return Err(field(
                &format!("{f}.from"),
                format!(
                    "'{}' is steady; a start needs a transient run's state",
                    from.from
                ),
            ));
        };
        if matches!(source.start, Start::From(_)) {
            return Err(field(
                &format!("{f}.from"),
                format!(
                    "'{}' starts from another simulation itself; start from the first of the chain",
                    from.from
                ),
            ));
        }
        if source.wall.elastic().is_some() && sim.wall.elastic().is_none() {
            return Err(field(
                &format!("{f}.from"),
                format!(
                    "'{}' has an elastic wall; a rigid wall cannot start from its deformed state",
                    from.from
                ),
            ));
        }
        let on_steps = |dt: f64| (from.time / dt - (from.time / dt).round()).abs() < 1e-6;
        let step = (from.time / ts.dt).round() as usize;
        let every = source.output.checkpoint_every;
        let checkpointed = from.time > 0.0
            && from.time <= ts.end
            && from.time < t.end
            && on_steps(ts.dt)
            && on_steps(t.dt)
            && every > 0
            && step.is_multiple_of(every);
        if !checkpointed {
            return Err(field(
                &format!("{f}.time"),
                format!(
                    "{} s is not a checkpoint of '{}' on this run's steps; expected a multiple of its {} s × {every} steps (checkpoint_every), at most its end ({} s) and before this run's ({} s), and a multiple of this run's dt ({} s)",
                    from.time, from.from, ts.dt, ts.end, t.end, t.dt
                ),
            ));
        }
        Ok(())
    }

    fn validate_simulation(&self, name: &str, sim: &Simulation) -> Result<(), (String, String)> {
        let p = format!("simulation.{name}");
        if !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err(field(
                &p,
                format!("'{name}' must use only letters, digits, '-' and '_'"),
            ));
        }
        if let Some(t) = &sim.time {
            in_range(&format!("{p}.time.dt"), t.dt, 1e-9, 10.0, "s")?;
            in_range(
                &format!("{p}.time.end"),
                t.end,
                t.dt,
                1e6 * t.dt,
                "s (1 to 10⁶ steps)",
            )?;
            in_range(&format!("{p}.time.rho_inf"), t.rho_inf, 0.0, 1.0, "")?;
        }
        self.validate_start(name, sim)?;
        if let Some(w) = sim.wall.elastic() {
            in_range(
                &format!("{p}.wall.youngs_modulus"),
                w.youngs_modulus,
                1.0,
                1e13,
                "Pa",
            )?;
            in_range(
                &format!("{p}.wall.poisson_ratio"),
                w.poisson_ratio,
                -0.99,
                0.4999,
                "",
            )?;
            in_range(&format!("{p}.wall.density"), w.density, 1.0, 1e5, "kg/m³")?;
            if !w.external_pressure.is_finite() {
                return Err(field(
                    &format!("{p}.wall.external_pressure"),
                    "must be a finite number".into(),
                ));
            }
            if !(w.support_stiffness.is_finite() && w.support_stiffness >= 0.0) {
                return Err(field(
                    &format!("{p}.wall.support_stiffness"),
                    format!(
                        "must be a finite stiffness ≥ 0 Pa/m, got {}",
                        w.support_stiffness
                    ),
                ));
            }
            if sim.time.is_none() {
                return Err(field(
                    &format!("{p}.wall"),
                    "an elastic wall needs [time]: the wall moves with the flow; march to a steady state under constant conditions".into(),
                ));
            }
        }
        let openings = self.openings();
        let mut velocity_flows = Vec::new();
        for (opening, bc) in &sim.boundary {
            let f = format!("{p}.boundary.{opening}");
            if !openings.contains(&opening.as_str()) {
                return Err(field(
                    &f,
                    format!(
                        "no opening '{opening}'; this geometry has {}",
                        openings.join(", ")
                    ),
                ));
            }
            if let Some(r) = bc.resistance {
                if bc.profile.is_none() || bc.pressure.is_none() {
                    return Err(field(
                        &format!("{f}.resistance"),
                        "a resistance goes with pressure = ... and profile = ...".into(),
                    ));
                }
                in_range(&format!("{f}.resistance"), r, 0.0, 1e15, "Pa·s/m³")?;
            }
            if bc.profile.is_some() && bc.pressure.is_none() {
                return Err(field(
                    &format!("{f}.profile"),
                    "a profile goes with pressure = ...; a velocity condition has its own velocity.profile".into(),
                ));
            }
            let signal = match (&bc.velocity, &bc.pressure) {
                (Some(v), None) => {
                    if v.profile == VelocityProfile::Womersley && sim.time.is_none() {
                        return Err(field(
                            &format!("{f}.velocity.profile"),
                            "a Womersley profile needs [time]; a steady solve takes parabolic or plug".into(),
                        ));
                    }
                    velocity_flows.push(v.flow.constant());
                    (format!("{f}.velocity.flow"), &v.flow)
                }
                (None, Some(pr)) => {
                    if bc.profile == Some(VelocityProfile::Womersley) {
                        return Err(field(
                            &format!("{f}.profile"),
                            "a pressure-driven opening keeps a parabolic or plug profile; a Womersley profile needs the flow's history".into(),
                        ));
                    }
                    (format!("{f}.pressure"), pr)
                }
                _ => {
                    return Err(field(
                        &f,
                        "expected exactly one of velocity = { ... } or pressure = ...".into(),
                    ))
                }
            };
            match signal.1 {
                Signal::Constant(v) if !v.is_finite() => {
                    return Err(field(&signal.0, format!("{v} is not a finite number")))
                }
                Signal::Waveform(w) if !(w.scale.is_finite() && w.offset.is_finite()) => {
                    return Err(field(&signal.0, "scale and offset must be finite".into()))
                }
                Signal::Waveform(_) if sim.time.is_none() => {
                    return Err(field(
                        &signal.0,
                        "a waveform needs [time]; a steady solve takes a constant".into(),
                    ))
                }
                _ => {}
            }
        }
        // With velocity on every opening the flow rates must balance (incompressible, rigid),
        // and nothing fixes the pressure level but the solver's own choice.
        if velocity_flows.len() == openings.len() && sim.wall == WallModel::Rigid {
            if let Some(q) = velocity_flows.iter().copied().collect::<Option<Vec<f64>>>() {
                let net = q[0] - q[1..].iter().sum::<f64>();
                let scale: f64 = q.iter().map(|v| v.abs()).sum();
                if net.abs() > 1e-9 * scale {
                    return Err(field(
                        &format!("{p}.boundary"),
                        format!("inflow {} m³/s and outflows {} m³/s do not balance (net {net:e}); a rigid vessel with velocity on every opening conserves volume", q[0], q[1..].iter().sum::<f64>()),
                    ));
                }
            }
        }
        let s = &sim.solver;
        in_range(
            &format!("{p}.solver.nonlinear_tolerance"),
            s.nonlinear_tolerance,
            1e-14,
            0.5,
            "",
        )?;
        in_range(
            &format!("{p}.solver.linear_tolerance"),
            s.linear_tolerance,
            1e-14,
            0.1,
            "",
        )?;
        if s.max_nonlinear == 0 {
            return Err(field(
                &format!("{p}.solver.max_nonlinear"),
                "must be at least 1".into(),
            ));
        }
        if sim.output.every == 0 {
            return Err(field(
                &format!("{p}.output.every"),
                "must be at least 1".into(),
            ));
        }
        Ok(())
    }
}

fn field(name: &str, message: String) -> (String, String) {
    (name.to_string(), message)
}

fn in_range(name: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<(), (String, String)> {
    if !v.is_finite() || v < lo || v > hi {
        return Err(field(
            name,
            format!("{v} is out of range; expected {lo} to {hi} {unit}"),
        ));
    }
    Ok(())
}

fn validate_tube(t: &Tube) -> Result<(), (String, String)> {
    in_range("geometry.tube.diameter", t.diameter, 1e-4, 1.0, "m")?;
    in_range(
        "geometry.tube.length",
        t.length,
        t.diameter,
        100.0 * t.diameter,
        "m (1 to 100 diameters)",
    )?;
    if t.wall_thickness.is_nan() || t.wall_thickness <= 0.0 {
        return Err(field(
            "geometry.tube.wall_thickness",
            format!("{} must be positive", t.wall_thickness),
        ));
    }
    if t.wall_thickness >= 0.5 * t.diameter {
        return Err(field(
            "geometry.tube.wall_thickness",
            format!(
                "{} m is not less than the lumen radius {} m",
                t.wall_thickness,
                0.5 * t.diameter
            ),
        ));
    }
    Ok(())
}

fn validate_carotid(c: &Carotid) -> Result<(), (String, String)> {
    let p = "geometry.carotid.";
    let f = |n: &str| format!("{p}{n}");
    in_range(&f("cca_diameter"), c.cca_diameter, 1e-4, 0.1, "m")?;
    for (n, v) in [
        ("ica_diameter", c.ica_diameter),
        ("eca_diameter", c.eca_diameter),
    ] {
        if v.is_nan() || v <= 0.0 {
            return Err(field(&f(n), format!("{v} must be positive (× D)")));
        }
        if v >= 1.0 {
            return Err(field(
                &f(n),
                format!("{v} × D is not narrower than the CCA; expected a branch below 1.0 × D"),
            ));
        }
        in_range(&f(n), v, 0.2, 1.0, "× D")?;
    }
    if c.sinus_diameter < c.ica_diameter || c.sinus_diameter > 1.5 {
        return Err(field(
            &f("sinus_diameter"),
            format!(
                "{} × D is out of range; expected from the ICA diameter ({}) to 1.5 × D",
                c.sinus_diameter, c.ica_diameter
            ),
        ));
    }
    in_range(&f("sinus_position"), c.sinus_position, 0.5, 4.0, "× D")?;
    in_range(&f("sinus_taper"), c.sinus_taper, 0.5, 6.0, "× D")?;
    for (n, v) in [("ica_angle", c.ica_angle), ("eca_angle", c.eca_angle)] {
        in_range(&f(n), v, 10.0, 60.0, "degrees from the CCA axis")?;
    }
    in_range(&f("cca_length"), c.cca_length, 2.0, 50.0, "× D")?;
    let ica_min = c.sinus_position + c.sinus_taper + 1.0;
    in_range(
        &f("ica_length"),
        c.ica_length,
        ica_min,
        100.0,
        "× D (past the end of the sinus)",
    )?;
    in_range(&f("eca_length"), c.eca_length, 3.0, 100.0, "× D")?;
    in_range(&f("apex_radius"), c.apex_radius, 0.02, 0.4, "× D")?;
    in_range(&f("bend_radius"), c.bend_radius, 0.2, 5.0, "× D")?;
    let t = c.wall_thickness_ratio;
    if t.is_nan() || t <= 0.0 {
        return Err(field(
            &f("wall_thickness_ratio"),
            format!("{t} must be positive"),
        ));
    }
    if t >= 0.5 {
        return Err(field(
            &f("wall_thickness_ratio"),
            format!("{t} × the local diameter is not less than the radius; expected below 0.5"),
        ));
    }
    in_range(
        &f("wall_thickness_ratio"),
        t,
        0.01,
        0.5,
        "× the local lumen diameter",
    )?;
    // The loft's sections are normal to the axis: on the bend's inner side they cross once the
    // wall's outer radius exceeds the bend's (gmsh was seen to hang on such a body). The outer
    // radius at the end of the arc, with the sinus's smoothstep swelling already begun there.
    let half = c.bend_radius * (0.5 * c.ica_angle.to_radians()).tan();
    let u = (half / c.sinus_position).clamp(0.0, 1.0);
    let swell = u * u * (3.0 - 2.0 * u);
    let outer = (1.0 + 2.0 * t) * 0.5 * (1.0 + (c.sinus_diameter - 1.0) * swell);
    if c.bend_radius <= outer {
        return Err(field(
            &f("bend_radius"),
            format!(
                "{} × D is not wider than the wall's outer radius there ({outer:.3} × D): the \
                 sections would cross on the bend's inner side; expected above {outer:.3} × D",
                c.bend_radius
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Case, CaseError> {
        Case::parse(text, Path::new("cases/x.toml"), "x")
    }

    #[test]
    fn defaults_fill_the_carotid() {
        let c = parse("[geometry.carotid]\n").unwrap();
        assert_eq!(c.name, "x");
        assert_eq!(c.geometry.carotid, Some(Carotid::default()));
        assert_eq!(c.mesh.profile, Profile::Coarse);
    }

    #[test]
    fn errors_name_the_field_in_one_line() {
        let cases = [
            (
                "[geometry.carotid]\nica_diameter = 1.2\n",
                "geometry.carotid.ica_diameter",
            ),
            (
                "[geometry.carotid]\n[mesh]\nlumen_size = 0.05\n",
                "mesh.lumen_size",
            ),
            (
                "[geometry.carotid]\nwall_thickness_ratio = 0.5\n",
                "geometry.carotid.wall_thickness_ratio",
            ),
            (
                "[geometry.carotid]\nica_angle = 80.0\n",
                "geometry.carotid.ica_angle",
            ),
            (
                "[geometry.carotid]\nica_diamter = 0.7\n",
                "geometry.carotid",
            ),
            (
                "[geometry.tube]\nwall_thickness = 0.01\n",
                "geometry.tube.wall_thickness",
            ),
            (
                "[geometry.tube]\ndiameter = \"big\"\n",
                "geometry.tube.diameter",
            ),
            ("[geometry]\n", "geometry"),
            (
                "[geometry.tube]\n[mesh]\nprofile = \"fine\"\n",
                "mesh.profile",
            ),
        ];
        for (text, expected) in cases {
            let e = parse(text).unwrap_err();
            let line = e.to_string();
            assert!(line.starts_with("cases/x.toml: "), "{line}");
            assert!(line.contains(expected), "{line} should name {expected}");
            assert!(!line.contains('\n'), "{line:?} is not one line");
        }
    }

    const TUBE_FLOW: &str = "[geometry.tube]\n[fluid]\ndensity = 1000.0\nviscosity = 4e-3\n";

    #[test]
    fn a_simulation_parses() {
        let c = parse(&format!(
            "{TUBE_FLOW}[simulation.pulse.time]\ndt = 1e-3\nend = 0.1\n\
             [simulation.pulse.boundary.inlet]\nvelocity = {{ profile = \"womersley\", flow = {{ waveform = \"w.txt\", scale = 2e-6 }} }}\n\
             [simulation.pulse.boundary.outlet]\npressure = 0.0\n"
        ))
        .unwrap();
        let s = &c.simulation["pulse"];
        assert_eq!(s.time.unwrap().rho_inf, 0.5);
        assert_eq!(s.start, Start::Rest);
        let v = s.boundary["inlet"].velocity.as_ref().unwrap();
        assert_eq!(v.profile, VelocityProfile::Womersley);
        assert!(matches!(&v.flow, Signal::Waveform(w) if w.scale == 2e-6 && w.offset == 0.0));
        assert_eq!(s.boundary["outlet"].pressure, Some(Signal::Constant(0.0)));
    }

    /// Simulation `a` checkpoints every 0.1 s to 0.2 s; `s` steps to 0.3 s (its start last).
    const STARTED: &str =
        "[simulation.a]\ntime = { dt = 0.01, end = 0.2 }\noutput = { checkpoint_every = 10 }\n\
        [simulation.s]\ntime = { dt = 0.01, end = 0.3 }\n";

    #[test]
    fn a_start_from_a_checkpoint_parses() {
        let c = parse(&format!(
            "{TUBE_FLOW}{STARTED}start = {{ from = \"a\", time = 0.1 }}\n"
        ))
        .unwrap();
        assert_eq!(
            c.simulation["s"].start,
            Start::From(StartFrom {
                from: "a".into(),
                time: 0.1
            })
        );
    }

    #[test]
    fn simulation_errors_name_the_field() {
        let v = |q: f64| format!("velocity = {{ flow = {q} }}");
        let cases = [
            (
                format!("{TUBE_FLOW}[simulation.s.boundary.outlet_ica]\n{}\n", v(1.0)),
                "simulation.s.boundary.outlet_ica",
            ),
            (
                format!("{TUBE_FLOW}[simulation.s.boundary.inlet]\n{}\npressure = 1.0\n", v(1.0)),
                "simulation.s.boundary.inlet",
            ),
            (
                format!(
                    "{TUBE_FLOW}[simulation.s.boundary.inlet]\n{}\n[simulation.s.boundary.outlet]\n{}\n",
                    v(1.0),
                    v(0.9)
                ),
                "simulation.s.boundary",
            ),
            (
                format!("{TUBE_FLOW}[simulation.s.time]\ndt = 0.0\nend = 1.0\n"),
                "simulation.s.time.dt",
            ),
            (
                format!("{TUBE_FLOW}[simulation.s.boundary.inlet]\nvelocity = {{ profile = \"womersley\", flow = 1.0 }}\n"),
                "simulation.s.boundary.inlet.velocity.profile",
            ),
            (
                format!("{TUBE_FLOW}[simulation.s.boundary.inlet]\n{}\nprofile = \"plug\"\n", v(1.0)),
                "simulation.s.boundary.inlet.profile",
            ),
            (
                format!("{TUBE_FLOW}[simulation.s.boundary.inlet]\npressure = 1.0\nprofile = \"womersley\"\n"),
                "simulation.s.boundary.inlet.profile",
            ),
            (
                "[geometry.tube]\n[simulation.s]\n".to_string(),
                "fluid",
            ),
            (
                format!("{TUBE_FLOW}[simulation.s]\nwall = \"soft\"\n"),
                "simulation.s.wall",
            ),
            (
                format!("{TUBE_FLOW}[simulation.s]\nwall = {{ youngs_modulus = 1e6, poisson_ratio = 0.3 }}\n"),
                "simulation.s.wall",
            ),
            (
                format!("{TUBE_FLOW}[simulation.s]\ntime = {{ dt = 1e-3, end = 1e-2 }}\nwall = {{ youngs_modulus = 1e6, poisson_ratio = 0.5, density = 1e3 }}\n"),
                "simulation.s.wall.poisson_ratio",
            ),
            (
                format!("{TUBE_FLOW}[simulation.s]\nwall = {{ youngs_modulus = 1e6, poisson_ratio = 0.3, density = 1e3 }}\n"),
                "simulation.s.wall",
            ),
            (
                format!("{TUBE_FLOW}[simulation.s.boundary.inlet]\npressure = 1.0\nresistance = 1e8\n"),
                "simulation.s.boundary.inlet.resistance",
            ),
            (
                format!("{TUBE_FLOW}[simulation.s.boundary.inlet]\npressure = 1.0\nprofile = \"plug\"\nresistance = -1.0\n"),
                "simulation.s.boundary.inlet.resistance",
            ),
            (
                format!("{TUBE_FLOW}[simulation.s]\nstart = \"steady\"\n"),
                "simulation.s.start",
            ),
            (
                format!("{TUBE_FLOW}[simulation.s]\nstart = \"later\"\n"),
                "simulation.s.start",
            ),
            (
                format!("{TUBE_FLOW}{}{}", STARTED, "start = { from = \"b\", time = 0.1 }\n"),
                "simulation.s.start.from",
            ),
            (
                format!("{TUBE_FLOW}{}{}", STARTED, "start = { from = \"a\", time = 0.15 }\n"),
                "simulation.s.start.time",
            ),
            (
                format!("{TUBE_FLOW}{}{}", STARTED, "start = { from = \"a\", time = 0.005 }\n"),
                "simulation.s.start.time",
            ),
        ];
        for (text, expected) in cases {
            let e = parse(&text).unwrap_err();
            let line = e.to_string();
            assert!(line.contains(expected), "{line} should name {expected}");
            assert!(!line.contains('\n'), "{line:?} is not one line");
        }
    }

    #[test]
    fn elastic_wall_parses() {
        let c = parse(&format!(
            "{TUBE_FLOW}[simulation.s]\ntime = {{ dt = 1e-4, end = 1e-2 }}\nwall = {{ youngs_modulus = 1e6, poisson_ratio = 0.3, density = 1e3, ends = \"sliding\" }}\n"
        ))
        .unwrap();
        let w = c.simulation["s"].wall.elastic().copied().unwrap();
        assert_eq!(
            (w.youngs_modulus, w.poisson_ratio, w.density),
            (1e6, 0.3, 1e3)
        );
        assert_eq!(w.ends, WallEnds::Sliding);
        assert_eq!(w.external_pressure, 0.0);
        let rigid = parse(&format!("{TUBE_FLOW}[simulation.s]\nwall = \"rigid\"\n")).unwrap();
        assert_eq!(rigid.simulation["s"].wall, WallModel::Rigid);
    }

    #[test]
    fn unknown_key_is_named() {
        let e = parse("[geometry.carotid]\nica_diamter = 0.7\n").unwrap_err();
        assert!(e.to_string().contains("ica_diamter"), "{e}");
    }
}
