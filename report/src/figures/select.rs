//! Which simulations of a case a figure shows, and which of their steps.

use crate::study::StudyCase;
use std::path::Path;

/// The step whose time is nearest `target` (the last step if `target` is None).
pub(crate) fn step_near(steps: &[i64], times: &[f64], target: Option<f64>) -> Option<(i64, f64)> {
    let pairs = steps.iter().copied().zip(times.iter().copied());
    match target {
        None => pairs.max_by_key(|p| p.0),
        Some(t) => pairs.min_by(|a, b| (a.1 - t).abs().total_cmp(&(b.1 - t).abs())),
    }
}

/// The period of a simulation's waveforms: the longest, or None for constant conditions.
pub(crate) fn period(c: &StudyCase, simulation: &str) -> Option<f64> {
    let sim = c.case.simulation.get(simulation)?;
    sim.period(c.file.parent().unwrap_or(Path::new("")))
        .ok()
        .flatten()
}

/// The simulations of a case whose wall moves (those a wave can be measured in).
pub(super) fn flexible_simulations(c: &StudyCase) -> impl Iterator<Item = &str> {
    c.case
        .simulation
        .iter()
        .filter(|(_, s)| s.wall.elastic().is_some())
        .map(|(n, _)| n.as_str())
}

/// The steady simulations of a case (no [time]), by name.
pub(crate) fn steady(c: &StudyCase) -> Vec<&String> {
    c.case
        .simulation
        .iter()
        .filter(|(_, s)| s.time.is_none())
        .map(|(n, _)| n)
        .collect()
}

/// The transient runs the report compares: the case's simulations whose conditions are
/// periodic, the rigid ones first, each group in the case's order.
pub(crate) fn compared(c: &StudyCase) -> Vec<&str> {
    let mut names: Vec<&str> = c
        .case
        .simulation
        .iter()
        .filter(|(n, s)| s.time.is_some() && period(c, n).is_some())
        .map(|(n, _)| n.as_str())
        .collect();
    names.sort_by_key(|n| c.case.simulation[*n].wall.elastic().is_some());
    names
}
