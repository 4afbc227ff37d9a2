//! `[simulation.NAME.boundary.OPENING]`: conditions on openings the geometry has, keys that go
//! together, finite signals, and flow rates that balance where they fix every opening.

use super::{field, in_range, Fault};
use crate::case::{
    BoundaryCondition, Resistance, Signal, Simulation, VelocityProfile, WallModel, Windkessel,
};

/// Every opening's condition, then the balance of the flow rates (`p`: `simulation.NAME`).
pub(super) fn boundary(p: &str, sim: &Simulation, openings: &[&str]) -> Result<(), Fault> {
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
        if let Some((name, signal)) = condition(&f, bc, sim)? {
            finite(&name, signal, sim)?;
        }
        if let Some(v) = &bc.velocity {
            velocity_flows.push(v.flow.constant());
        }
    }
    balance(p, &velocity_flows, openings.len(), sim.wall)
}

/// One opening's keys: exactly one of velocity, pressure and windkessel, a resistance only
/// with pressure and profile, no Womersley profile where it cannot apply. The signal given,
/// and its field (none for a Windkessel).
fn condition<'a>(
    f: &str,
    bc: &'a BoundaryCondition,
    sim: &Simulation,
) -> Result<Option<(String, &'a Signal)>, Fault> {
    if let Some(w) = &bc.windkessel {
        windkessel(f, w, bc)?;
        return Ok(None);
    }
    if let Some(r) = bc.resistance {
        if bc.profile.is_none() || bc.pressure.is_none() {
            return Err(field(
                &format!("{f}.resistance"),
                "a resistance goes with pressure = ... and profile = ...".into(),
            ));
        }
        match r {
            Resistance::Given(r) => in_range(&format!("{f}.resistance"), r, 0.0, 1e15, "Pa·s/m³")?,
            Resistance::Characteristic if sim.wall.elastic().is_none() => {
                return Err(field(
                    &format!("{f}.resistance"),
                    "\"characteristic\" is the impedance of an elastic wall's vessel; this wall is rigid".into(),
                ))
            }
            Resistance::Characteristic => {}
        }
    }
    if bc.profile.is_some() && bc.pressure.is_none() {
        return Err(field(
            &format!("{f}.profile"),
            "a profile goes with pressure = ... or windkessel = ...; a velocity condition has its own velocity.profile"
                .into(),
        ));
    }
    match (&bc.velocity, &bc.pressure) {
        (Some(v), None) => {
            if v.profile == VelocityProfile::Womersley && sim.time.is_none() {
                return Err(field(
                    &format!("{f}.velocity.profile"),
                    "a Womersley profile needs [time]; a steady solve takes parabolic or plug"
                        .into(),
                ));
            }
            Ok(Some((format!("{f}.velocity.flow"), &v.flow)))
        }
        (None, Some(pr)) => {
            if bc.profile == Some(VelocityProfile::Womersley) {
                return Err(field(
                    &format!("{f}.profile"),
                    "a pressure-driven opening keeps a parabolic or plug profile; a Womersley profile needs the flow's history".into(),
                ));
            }
            Ok(Some((format!("{f}.pressure"), pr)))
        }
        _ => Err(field(
            f,
            "expected exactly one of velocity = { ... }, pressure = ... and windkessel = { ... }"
                .into(),
        )),
    }
}

/// A Windkessel stands alone with a parabolic or plug profile, and its elements are positive
/// (R_p may be 0) and finite.
fn windkessel(f: &str, w: &Windkessel, bc: &BoundaryCondition) -> Result<(), Fault> {
    if bc.velocity.is_some() || bc.pressure.is_some() || bc.resistance.is_some() {
        return Err(field(
            f,
            "expected exactly one of velocity = { ... }, pressure = ... and windkessel = { ... } (a Windkessel has its own proximal_resistance)".into(),
        ));
    }
    match bc.profile {
        Some(VelocityProfile::Parabolic | VelocityProfile::Plug) => {}
        _ => {
            return Err(field(
                &format!("{f}.profile"),
                "a windkessel outlet keeps profile = \"parabolic\" or \"plug\"".into(),
            ))
        }
    }
    let w_f = format!("{f}.windkessel");
    in_range(
        &format!("{w_f}.proximal_resistance"),
        w.proximal_resistance,
        0.0,
        1e15,
        "Pa·s/m³",
    )?;
    in_range(
        &format!("{w_f}.capacitance"),
        w.capacitance,
        1e-20,
        1e-3,
        "m³/Pa",
    )?;
    in_range(
        &format!("{w_f}.distal_resistance"),
        w.distal_resistance,
        1.0,
        1e15,
        "Pa·s/m³",
    )?;
    in_range(
        &format!("{w_f}.distal_pressure"),
        w.distal_pressure,
        -1e6,
        1e6,
        "Pa",
    )?;
    if let Some(p) = w.initial_pressure {
        in_range(&format!("{w_f}.initial_pressure"), p, -1e6, 1e6, "Pa")?;
    }
    Ok(())
}

/// A signal's numbers are finite, and a waveform has time to run in.
fn finite(name: &str, signal: &Signal, sim: &Simulation) -> Result<(), Fault> {
    match signal {
        Signal::Constant(v) if !v.is_finite() => {
            Err(field(name, format!("{v} is not a finite number")))
        }
        Signal::Waveform(w) if !(w.scale.is_finite() && w.offset.is_finite()) => {
            Err(field(name, "scale and offset must be finite".into()))
        }
        Signal::Waveform(_) if sim.time.is_none() => Err(field(
            name,
            "a waveform needs [time]; a steady solve takes a constant".into(),
        )),
        _ => Ok(()),
    }
}

/// With velocity on every opening of a rigid vessel, inflow = Σ outflows (to 1e-9 of Σ|Q|).
fn balance(
    p: &str,
    velocity_flows: &[Option<f64>],
    openings: usize,
    wall: WallModel,
) -> Result<(), Fault> {
    // With velocity on every opening the flow rates must balance (incompressible, rigid),
    // and nothing fixes the pressure level but the solver's own choice.
    if velocity_flows.len() == openings && wall == WallModel::Rigid {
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
    Ok(())
}
