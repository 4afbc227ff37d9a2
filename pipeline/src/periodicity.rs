//! How far a run is from periodic: a sampled history's last cycle against the one before.

/// max_t |τ(t) − τ(t − T)| / max_t |τ(t)| over the last cycle's samples t (`points` sorted by
/// time, covering two cycles or more; τ(t − T) interpolated linearly): how far the run is from
/// periodic. None when the samples do not reach back a full cycle.
///
/// ```
/// use pipeline::periodicity::cycle_difference;
///
/// // Two cycles of 1 + sin(2πt) repeat; a drift of 0.1 a cycle shows as 0.1 against the last
/// // cycle's peak (2.125 at t = 1.25).
/// let samples = |f: &dyn Fn(f64) -> f64| -> Vec<(f64, f64)> {
///     (0..=200).map(|k| (k as f64 / 100.0, f(k as f64 / 100.0))).collect()
/// };
/// let w = std::f64::consts::TAU;
/// assert!(cycle_difference(&samples(&|t| 1.0 + (w * t).sin()), 1.0).unwrap() < 1e-12);
/// let d = cycle_difference(&samples(&|t| 1.0 + (w * t).sin() + 0.1 * t), 1.0).unwrap();
/// assert!((d - 0.1 / 2.125).abs() < 1e-4, "{d}");
/// ```
pub fn cycle_difference(points: &[(f64, f64)], period: f64) -> Option<f64> {
    let c = cycle_change(points, period)?;
    (c.peak > 0.0).then_some(c.change / c.peak)
}

/// The last cycle of a history against the one before: the largest change, and the last
/// cycle's peak and swing it may be measured against.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleChange {
    /// max_t |τ(t) − τ(t − T)| over the last cycle.
    pub change: f64,
    /// max_t |τ(t)| over the last cycle.
    pub peak: f64,
    /// max_t τ(t) − min_t τ(t) over the last cycle.
    pub swing: f64,
}

/// [`CycleChange`] of `points` (sorted by time, covering two cycles or more; τ(t − T)
/// interpolated linearly). None when the samples do not reach back a full cycle.
pub fn cycle_change(points: &[(f64, f64)], period: f64) -> Option<CycleChange> {
    let (t0, end) = (points.first()?.0, points.last()?.0);
    let start = end - period;
    // A step of slack: the first sample sits at t = Δt, not at the run's start.
    let dt = points.get(1).map_or(0.0, |p| p.0 - t0);
    if start - period < t0 - dt * (1.0 + 1e-9) {
        return None;
    }
    let at = |t: f64| -> f64 {
        let k = points
            .partition_point(|p| p.0 < t)
            .clamp(1, points.len() - 1);
        let ((ta, a), (tb, b)) = (points[k - 1], points[k]);
        if tb > ta {
            a + (b - a) * ((t - ta) / (tb - ta)).clamp(0.0, 1.0)
        } else {
            b
        }
    };
    let last: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|p| p.0 >= start - 1e-12)
        .collect();
    let peak = last.iter().map(|p| p.1.abs()).fold(0.0f64, f64::max);
    let (lo, hi) = last
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.1), hi.max(p.1))
        });
    // The samples whose instant a cycle earlier was sampled.
    let diff = last
        .iter()
        .filter(|p| p.0 - period >= t0 - 1e-9 * period)
        .map(|&(t, v)| (v - at(t - period)).abs())
        .fold(0.0f64, f64::max);
    Some(CycleChange {
        change: diff,
        peak,
        swing: hi - lo,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_periodic_signal_repeats_and_a_growing_one_does_not() {
        let samples = |f: &dyn Fn(f64) -> f64| -> Vec<(f64, f64)> {
            (1..=200)
                .map(|k| (k as f64 * 0.01, f(k as f64 * 0.01)))
                .collect()
        };
        let w = std::f64::consts::TAU;
        let periodic = samples(&|t| 1.0 + (w * t).sin());
        assert!(cycle_difference(&periodic, 1.0).unwrap() < 1e-9);
        // Growing by 0.2 a cycle, its last cycle's peak 2.25 (t ≈ 1.25).
        let growing = samples(&|t| 1.0 + (w * t).sin() + 0.2 * t);
        let d = cycle_difference(&growing, 1.0).unwrap();
        assert!((d - 0.2 / 2.25).abs() < 0.002, "{d}");
        // One cycle only: nothing to compare with.
        assert_eq!(cycle_difference(&periodic[100..], 1.0), None);
        // The swing of 1 + sin over the last cycle is 2, its peak 2.
        let c = cycle_change(&periodic, 1.0).unwrap();
        assert!(
            (c.swing - 2.0).abs() < 1e-3 && (c.peak - 2.0).abs() < 1e-3,
            "{c:?}"
        );
    }
}
