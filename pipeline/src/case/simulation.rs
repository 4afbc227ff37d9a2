//! `[simulation.NAME]`: one run of the solver, its time stepping, its start and its output.
//! The wall, the openings' conditions and the solver settings are tables of their own.

use super::{BoundaryCondition, Signal, SolverSettings, VelocityProfile, WallModel};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt;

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
    /// Conditions on the openings by name ([`crate::case::Case::openings`]: `inlet`, `outlet`
    /// for the tube, `inlet`, `outlet_ica`, `outlet_eca` for the carotid); an opening not
    /// listed is traction-free.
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
    /// The waveform files its conditions read (paths relative to the case file), in opening
    /// order, velocity before pressure.
    pub fn waveform_files(&self) -> Vec<&std::path::Path> {
        self.boundary
            .values()
            .flat_map(|bc| [bc.velocity.as_ref().map(|v| &v.flow), bc.pressure.as_ref()])
            .flatten()
            .filter_map(|signal| match signal {
                Signal::Waveform(w) => Some(w.waveform.as_path()),
                Signal::Constant(_) => None,
            })
            .collect()
    }

    /// The period of the waveforms its conditions read (the longest, if they differ), `None`
    /// if it reads none; an error names a waveform file that cannot be read.
    pub fn period(&self, case_file_dir: &std::path::Path) -> Result<Option<f64>, String> {
        let mut period: Option<f64> = None;
        for (opening, bc) in &self.boundary {
            let signals = [bc.velocity.as_ref().map(|v| &v.flow), bc.pressure.as_ref()];
            for signal in signals.into_iter().flatten() {
                if let Signal::Waveform(_) = signal {
                    let field = format!("boundary.{opening}");
                    let resolved = crate::signal::TimeSignal::new(signal, case_file_dir, &field)
                        .map_err(|e| e.to_string())?;
                    if let crate::signal::TimeSignal::Waveform { waveform, .. } = resolved {
                        period =
                            Some(period.map_or(waveform.period(), |p| p.max(waveform.period())));
                    }
                }
            }
        }
        Ok(period)
    }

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
    /// Run on past `end`, a period at a time, until the cycle repeats the one before.
    pub periodic: Option<Periodic>,
}

/// `time.periodic = { tolerance, max_cycles }`: past `end`, the run takes one more period T of
/// its waveforms at a time until the last cycle differs from the one before by less than
/// `tolerance` of each watched quantity's peak over the last cycle (the solve stage watches
/// the axial WSS at the named sites, the inflow and a moving wall's lumen volume), or it has
/// run `max_cycles` periods from its start.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Periodic {
    /// The largest change from one cycle to the next accepted, a fraction of the peak.
    #[serde(default = "default_periodic_tolerance")]
    pub tolerance: f64,
    /// The most periods the run takes from its start.
    pub max_cycles: usize,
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
    /// a flexible wall starting from a rigid one starts as its `wall` says.
    From(StartFrom),
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StartFrom {
    /// The simulation whose state is taken.
    pub from: String,
    /// Its time \[s\], where it wrote a checkpoint; this run's steps start there.
    pub time: f64,
    /// How a flexible wall new to the run starts (default: at rest).
    #[serde(default)]
    pub wall: WallStart,
}

/// How a flexible wall starts from a rigid run's state: `wall = "rest"` or `"loaded"`.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum WallStart {
    /// Undeformed, at rest: the mesh's state, at the reference (diastolic) pressure.
    #[default]
    Rest,
    /// At rest, displaced by a uniform lumen pressure: the Windkessels' root pressure at the
    /// start in the 0D model with the artery's compliance, the capacitors at their values
    /// there (docs/windkessel.md, "A loaded start").
    Loaded,
}

impl Start {
    /// When the run's steps start \[s\]: the source's time for a start from another
    /// simulation, 0 otherwise.
    pub fn time(&self) -> f64 {
        match self {
            Start::From(from) => from.time,
            Start::Rest | Start::Steady => 0.0,
        }
    }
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

fn default_periodic_tolerance() -> f64 {
    0.01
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
