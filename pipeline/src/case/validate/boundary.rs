//! `[simulation.NAME.boundary.OPENING]`: conditions on openings the geometry has, keys that go
//! together, finite signals, and flow rates that balance where they fix every opening.

use super::{field, in_range, Fault};
use crate::case::{
    BoundaryCondition, Resistance, Signal, Simulation, VelocityProfile, WallModel, Windkessel,
    WindkesselRule, WindkesselTune,
};

/// Every opening's condition, then the balance of the flow rates (`p`: `simulation.NAME`).
pub(super) fn boundary(p: &str, sim: &Simulation, openings: &[String]) -> Result<(), Fault> {
    let mut velocity_flows = Vec::new();
    for (opening, bc) in &sim.boundary {
        let f = format!("{p}.boundary.{opening}");
        if !openings.contains(opening) {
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
    tuned(p, sim)?;
    balance(p, &velocity_flows, openings.len(), sim.wall)
}

/// Tuned Windkessels: every outlet takes one, with the same pressures and shares that sum to
/// one, under an elastic wall (R_p = ρc/A) and the inlet's flow waveform.
fn tuned(p: &str, sim: &Simulation) -> Result<(), Fault> {
    let tunes: Vec<(&String, &WindkesselTune)> = sim
        .boundary
        .iter()
        .filter_map(|(o, bc)| match bc.windkessel {
            Some(WindkesselRule::Tune(ref t)) => Some((o, t)),
            _ => None,
        })
        .collect();
    let Some(&(first, t0)) = tunes.first() else {
        return Ok(());
    };
    let f = format!("{p}.boundary.{first}.windkessel.tune");
    if sim.wall.elastic().is_none() {
        return Err(field(
            &f,
            "the tuning takes R_p as the branch's characteristic impedance, which needs an elastic wall; this wall is rigid".into(),
        ));
    }
    let inflow = sim
        .boundary
        .get("inlet")
        .and_then(|bc| bc.velocity.as_ref());
    if !matches!(inflow, Some(v) if matches!(v.flow, Signal::Waveform(_))) {
        return Err(field(
            &f,
            "the tuning runs the 0D model under the inlet's flow; expected boundary.inlet = { velocity = { flow = { waveform = ... } } }".into(),
        ));
    }
    for (opening, bc) in &sim.boundary {
        if opening != "inlet" && !matches!(bc.windkessel, Some(WindkesselRule::Tune(_))) {
            return Err(field(
                &format!("{p}.boundary.{opening}"),
                format!("the outlets share one 0D tuning ({first}'s); expected windkessel = {{ tune = {{ ... }} }} here too"),
            ));
        }
    }
    for (opening, t) in &tunes {
        let g = format!("{p}.boundary.{opening}.windkessel.tune");
        in_range(
            &format!("{g}.share"),
            t.share,
            1e-6,
            1.0,
            "of the mean inflow",
        )?;
        let [diastolic, systolic] = t.pressure_mmhg;
        in_range(&format!("{g}.pressure_mmhg"), diastolic, 1.0, 300.0, "mmHg")?;
        if !(systolic.is_finite() && systolic > diastolic && systolic <= 400.0) {
            return Err(field(
                &format!("{g}.pressure_mmhg"),
                format!("[{diastolic}, {systolic}]: expected [diastolic, systolic] with diastolic < systolic ≤ 400 mmHg"),
            ));
        }
        if t.pressure_mmhg != t0.pressure_mmhg {
            return Err(field(
                &format!("{g}.pressure_mmhg"),
                format!(
                    "{:?} where {first} has {:?}: the outlets' root has one pressure",
                    t.pressure_mmhg, t0.pressure_mmhg
                ),
            ));
        }
    }
    let total: f64 = tunes.iter().map(|(_, t)| t.share).sum();
    if (total - 1.0).abs() > 1e-9 {
        return Err(field(
            &format!("{p}.boundary"),
            format!("the tuned outlets' shares of the mean inflow sum to {total}; expected 1"),
        ));
    }
    Ok(())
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

/// A Windkessel stands alone with a parabolic or plug profile, its elements given or tuned.
fn windkessel(f: &str, w: &WindkesselRule, bc: &BoundaryCondition) -> Result<(), Fault> {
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
    match w {
        WindkesselRule::Given(w) => elements(&format!("{f}.windkessel"), w),
        // Checked with the simulation's other outlets (`tuned`).
        WindkesselRule::Tune(_) => Ok(()),
    }
}

/// A given RCR's elements are positive (R_p may be 0) and finite.
fn elements(w_f: &str, w: &Windkessel) -> Result<(), Fault> {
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
