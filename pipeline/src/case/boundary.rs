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
    /// flow out through it (method.md eq. 29).
    pub windkessel: Option<Windkessel>,
}

/// A three-element Windkessel: a proximal resistance R_p in series with a capacitor C that
/// drains through a distal resistance R_d to the distal pressure P_d, so the opening sees
/// p = R_p Q + P_c with C dP_c/dt = Q − (P_c − P_d)/R_d (svMultiPhysics' RCR, same names).
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Windkessel {
    /// R_p [Pa·s/m³].
    pub proximal_resistance: f64,
    /// C [m³/Pa].
    pub capacitance: f64,
    /// R_d [Pa·s/m³].
    pub distal_resistance: f64,
    /// P_d \[Pa\], default 0.
    #[serde(default)]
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
