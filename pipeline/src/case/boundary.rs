//! `[simulation.NAME.boundary.OPENING]`: what is imposed on each opening, and the signals in
//! time that carry it.

use super::Resistance;
use serde::Deserialize;
use std::path::PathBuf;

/// What is imposed on one opening: a velocity profile carrying a flow rate, a traction −p n
/// (a pressure), or a Windkessel downstream whose pressure follows the flow.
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
    /// characteristic impedance (`"characteristic"` computes it), absorbs the pressure waves
    /// that reach the opening instead of reflecting them back.
    pub resistance: Option<Resistance>,
    /// With `profile`: the opening's pressure is a three-element Windkessel's (RCR) under the
    /// flow out through it (method.md eq. 29), its elements given or tuned in the 0D model.
    pub windkessel: Option<WindkesselRule>,
}

/// `windkessel = { proximal_resistance = …, capacitance = …, distal_resistance = … }`, or
/// `windkessel = { tune = { pressure_mmhg = [80, 120], share = 0.55 } }`: the elements the 0D
/// model of the outlets in parallel gives for that diastolic and systolic pressure under the
/// inlet's flow waveform (`analytic::windkessel::case_outlets`).
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(try_from = "WindkesselFields")]
pub enum WindkesselRule {
    Given(Windkessel),
    Tune(WindkesselTune),
}

/// The 0D tuning of a simulation's Windkessel outlets (every outlet of the simulation takes
/// one, with the same pressures): R_p is the branch's characteristic impedance ρc/A, R_p + R_d
/// = P̄/(share Q̄) with Q̄ the inlet's mean flow, one time constant R_dC for all, and P̄ and
/// R_dC such that the pressure at the outlets' root runs from `pressure_mmhg[0]` to
/// `pressure_mmhg[1]`. The mesh is the artery at the diastolic pressure, so the solve's
/// pressures are relative to it: P_d is minus the diastolic pressure, and each capacitor
/// starts at its periodic value at the run's start time.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WindkesselTune {
    /// Diastolic and systolic pressure \[mmHg\].
    pub pressure_mmhg: [f64; 2],
    /// The outlet's share of the mean inflow.
    pub share: f64,
}

/// The keys a `windkessel = { ... }` table may hold, before they are one rule or the other.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct WindkesselFields {
    proximal_resistance: Option<f64>,
    capacitance: Option<f64>,
    distal_resistance: Option<f64>,
    distal_pressure: Option<f64>,
    initial_pressure: Option<f64>,
    tune: Option<WindkesselTune>,
}

impl TryFrom<WindkesselFields> for WindkesselRule {
    type Error = String;
    fn try_from(f: WindkesselFields) -> Result<Self, String> {
        let elements = [f.proximal_resistance, f.capacitance, f.distal_resistance];
        let any_given = elements.iter().any(Option::is_some)
            || f.distal_pressure.is_some()
            || f.initial_pressure.is_some();
        match (f.tune, any_given) {
            (Some(_), true) => Err(
                "either tune = { ... } or the elements (proximal_resistance, capacitance, distal_resistance, distal_pressure, initial_pressure), not both"
                    .into(),
            ),
            (Some(t), false) => Ok(WindkesselRule::Tune(t)),
            (None, _) => match elements {
                [Some(proximal_resistance), Some(capacitance), Some(distal_resistance)] => {
                    Ok(WindkesselRule::Given(Windkessel {
                        proximal_resistance,
                        capacitance,
                        distal_resistance,
                        distal_pressure: f.distal_pressure.unwrap_or(0.0),
                        initial_pressure: f.initial_pressure,
                    }))
                }
                _ => Err(
                    "expected proximal_resistance, capacitance and distal_resistance, or tune = { pressure_mmhg = [diastolic, systolic], share = ... }"
                        .into(),
                ),
            },
        }
    }
}

/// A three-element Windkessel: a proximal resistance R_p in series with a capacitor C that
/// drains through a distal resistance R_d to the distal pressure P_d, so the opening sees
/// p = R_p Q + P_c with C dP_c/dt = Q − (P_c − P_d)/R_d (svMultiPhysics' RCR, same names).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Windkessel {
    /// R_p [Pa·s/m³].
    pub proximal_resistance: f64,
    /// C [m³/Pa].
    pub capacitance: f64,
    /// R_d [Pa·s/m³].
    pub distal_resistance: f64,
    /// P_d \[Pa\], default 0.
    pub distal_pressure: f64,
    /// P_c at the start of a fresh run \[Pa\] (default: P_d); a restart takes the checkpoint's.
    pub initial_pressure: Option<f64>,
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

impl Signal {
    /// The constant, if this is one.
    pub fn constant(&self) -> Option<f64> {
        match self {
            Signal::Constant(v) => Some(*v),
            Signal::Waveform(_) => None,
        }
    }
}
