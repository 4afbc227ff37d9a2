//! `[simulation.NAME]` and its tables: time stepping, start, wall, solver and output (the
//! openings' conditions are [`super::boundary`]'s).

use super::{boundary, field, in_range, Fault};
use crate::case::{
    Case, OutputSettings, Simulation, SolverSettings, Start, SupportStiffness, TimeSettings,
    WallStart,
};

/// One simulation: a name usable as a folder, then its tables in the file's order.
pub(super) fn simulation(case: &Case, name: &str, sim: &Simulation) -> Result<(), Fault> {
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
        time(&p, t)?;
        periodic(&p, sim, t)?;
    }
    start(case, name, sim)?;
    wall(&p, sim)?;
    boundary::boundary(&p, sim, &case.openings())?;
    solver(&p, &sim.solver)?;
    output(&p, &sim.output)
}

/// `time`: a step from 1 ns to 10 s, 1 to 10⁶ steps, ρ∞ ∈ [0, 1].
fn time(p: &str, t: &TimeSettings) -> Result<(), Fault> {
    in_range(&format!("{p}.time.dt"), t.dt, 1e-9, 10.0, "s")?;
    in_range(
        &format!("{p}.time.end"),
        t.end,
        t.dt,
        1e6 * t.dt,
        "s (1 to 10⁶ steps)",
    )?;
    in_range(&format!("{p}.time.rho_inf"), t.rho_inf, 0.0, 1.0, "")?;
    Ok(())
}

/// `time.periodic`: a tolerance in [1e-6, 0.5], 1 to 1000 cycles, and a waveform condition
/// to give the period.
fn periodic(p: &str, sim: &Simulation, t: &TimeSettings) -> Result<(), Fault> {
    let Some(periodic) = &t.periodic else {
        return Ok(());
    };
    let f = format!("{p}.time.periodic");
    in_range(&format!("{f}.tolerance"), periodic.tolerance, 1e-6, 0.5, "")?;
    if !(1..=1000).contains(&periodic.max_cycles) {
        return Err(field(
            &format!("{f}.max_cycles"),
            format!(
                "{} is out of range; expected 1 to 1000",
                periodic.max_cycles
            ),
        ));
    }
    let waveform = sim.boundary.values().any(|bc| {
        let signals = [bc.velocity.as_ref().map(|v| &v.flow), bc.pressure.as_ref()];
        signals
            .into_iter()
            .flatten()
            .any(|s| matches!(s, crate::case::Signal::Waveform(_)))
    });
    if !waveform {
        return Err(field(
            &f,
            "a periodic run needs a waveform condition to give its period; every condition here is constant".into(),
        ));
    }
    Ok(())
}

/// A start other than rest needs time stepping; one from another simulation needs that
/// simulation's checkpoint at the time, on this run's steps, and a wall it can carry.
fn start(case: &Case, name: &str, sim: &Simulation) -> Result<(), Fault> {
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
    if sim.start == Start::Steady && sim.boundary.values().any(|bc| bc.windkessel.is_some()) {
        return Err(field(
            &f,
            "a Windkessel outlet starts from its initial_pressure; start from rest or from another run".into(),
        ));
    }
    let Start::From(from) = &sim.start else {
        return Ok(());
    };
    let source = match case.simulation.get(&from.from) {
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
    if from.wall == WallStart::Loaded {
        let why = if sim.wall.elastic().is_none() {
            Some("a rigid wall has no load to start under")
        } else if source.wall.elastic().is_some() {
            Some("the source's wall is elastic: its own displacement carries over")
        } else if !sim.boundary.values().any(|bc| bc.windkessel.is_some()) {
            Some("the load is the Windkessels' root pressure; this run has no Windkessel outlet")
        } else {
            None
        };
        if let Some(why) = why {
            return Err(field(
                &format!("{f}.wall"),
                format!("\"loaded\": {why}; use \"rest\""),
            ));
        }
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

/// An elastic wall: E, ν and ρ_s in range, a finite external pressure, a support stiffness
/// ≥ 0, and time stepping (the wall moves with the flow).
fn wall(p: &str, sim: &Simulation) -> Result<(), Fault> {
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
        match w.support_stiffness {
            SupportStiffness::Given(k) if !(k.is_finite() && k >= 0.0) => {
                return Err(field(
                    &format!("{p}.wall.support_stiffness"),
                    format!("must be a finite stiffness ≥ 0 Pa/m, got {k}"),
                ));
            }
            SupportStiffness::FractionOfWall(f) => in_range(
                &format!("{p}.wall.support_stiffness.fraction_of_wall"),
                f,
                0.0,
                10.0,
                "of the wall's ring stiffness",
            )?,
            SupportStiffness::Given(_) => {}
        }
        if sim.time.is_none() {
            return Err(field(
                &format!("{p}.wall"),
                "an elastic wall needs [time]: the wall moves with the flow; march to a steady state under constant conditions".into(),
            ));
        }
    }
    Ok(())
}

/// `solver`: tolerances in range and at least one nonlinear iteration.
fn solver(p: &str, s: &SolverSettings) -> Result<(), Fault> {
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
    Ok(())
}

/// `output`: fields written every one step or more.
fn output(p: &str, o: &OutputSettings) -> Result<(), Fault> {
    if o.every == 0 {
        return Err(field(
            &format!("{p}.output.every"),
            "must be at least 1".into(),
        ));
    }
    Ok(())
}
