//! The harmonics of a transient run's last cycle at the openings (flow and mean pressure)
//! beside the input waveform's: what the wall and the outlets' conditions did to the pulse.

use crate::figures::select::{compared, period};
use crate::figures::{read_or_note, save};
use crate::plot::{LinePanel, Lines, Series};
use crate::study::{Contents, Study, StudyCase};
use crate::table::ReportError;
use pipeline::signal::TimeSignal;
use pipeline::tables::openings;
use std::f64::consts::PI;
use std::path::Path;

/// The highest harmonic shown.
pub const HARMONICS: usize = 30;
/// The floor of the log scale, relative to the fundamental: smaller amplitudes are drawn there.
const FLOOR: f64 = 1e-6;

/// |c_k| for k = 0…n of samples (t_j, v_j) spanning one period T uniformly (the closing
/// sample, at t_0 + T, left out): c_0 = mean, c_k = (2/N) Σ_j v_j e^{−i k ω t_j}, ω = 2π/T, as
/// `pipeline::waveform::Waveform::fourier` (for uniform samples its trapezoid rule is this
/// sum). Harmonics from N/2 up alias and are left out.
pub fn amplitudes(samples: &[(f64, f64)], period: f64, n: usize) -> Vec<f64> {
    let m = samples.len();
    let omega = 2.0 * PI / period;
    (0..=n.min(m.saturating_sub(1) / 2))
        .map(|k| {
            let (mut re, mut im) = (0.0, 0.0);
            for &(t, v) in samples {
                re += v * (k as f64 * omega * t).cos();
                im -= v * (k as f64 * omega * t).sin();
            }
            let f = if k == 0 { 1.0 } else { 2.0 } / m as f64;
            f * re.hypot(im)
        })
        .collect()
}

/// (k, log₁₀(|c_k| / |c_1|)) of amplitudes, floored at [`FLOOR`]; empty without a fundamental.
fn normalised(a: &[f64]) -> Vec<(f64, f64)> {
    let Some(&c1) = a.get(1).filter(|c| **c > 0.0) else {
        return Vec::new();
    };
    a.iter()
        .enumerate()
        .map(|(k, c)| (k as f64, (c / c1).max(FLOOR).log10()))
        .collect()
}

/// A spectrum figure per transient run with an `openings` table.
pub fn figure(
    study: &Study,
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    for name in compared(c) {
        let Some(p) = period(c, name) else { continue };
        let cols = [
            openings::STEP,
            openings::TIME,
            openings::OPENING,
            openings::FLOW,
            openings::MEAN_PRESSURE,
        ];
        let what = format!("spectrum of {name}");
        let Some(t) = read_or_note(study, c, name, openings::PATH, &cols, &what, out)? else {
            continue;
        };
        let (time, opening, flow, pressure) = (
            t.f64(openings::TIME)?,
            t.str(openings::OPENING)?,
            t.f64(openings::FLOW)?,
            t.f64(openings::MEAN_PRESSURE)?,
        );
        let end = time.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if end < p {
            continue;
        }
        // The last cycle's samples, the one at its start left out: N samples over one period.
        let start = end - p;
        let mut names: Vec<&String> = opening.iter().collect();
        names.sort();
        names.dedup();
        let input = input_spectrum(c, name);
        let mut panels = Vec::new();
        let mut samples_per_cycle = 0;
        for (quantity, values, unit) in [("flow", &flow, "Q"), ("mean pressure", &pressure, "p")] {
            let mut series = Vec::new();
            for (k, o) in names.iter().enumerate() {
                let mut s: Vec<(f64, f64)> = (0..time.len())
                    .filter(|&i| &opening[i] == *o && time[i] > start + 1e-9 * p)
                    .map(|i| (time[i], values[i]))
                    .collect();
                s.sort_by(|a, b| a.0.total_cmp(&b.0));
                samples_per_cycle = samples_per_cycle.max(s.len());
                let points = normalised(&amplitudes(&s, p, HARMONICS));
                if !points.is_empty() {
                    series.push(Series {
                        label: o.to_string(),
                        points,
                        colour: k,
                        markers: false,
                    });
                }
            }
            if !input.is_empty() {
                series.push(Series {
                    label: "input waveform".into(),
                    points: input.clone(),
                    colour: 5,
                    markers: true,
                });
            }
            panels.push(LinePanel {
                title: format!("{name}: {quantity} at the openings, last cycle"),
                x_label: "harmonic k".into(),
                y_label: format!("log₁₀ |{unit}_k| / |{unit}_1|"),
                series,
            });
        }
        if panels.iter().all(|p| p.series.is_empty()) {
            continue;
        }
        save(
            &Lines {
                panels,
                columns: 2,
                panel_size: (640, 420),
            },
            dir,
            format!("spectrum_{}_{name}", c.case.name),
            format!(
                "Harmonics — {} {name}: flow and mean pressure at the openings",
                c.case.name
            ),
            format!(
                "Amplitudes |c_k| of the Fourier series over the last cycle (k = 0…{HARMONICS}, \
                 up to half the cycle's {samples_per_cycle} samples), divided by the \
                 fundamental's, log scale (floored at {FLOOR:e}); markers: the input \
                 waveform's harmonics, as its file gives them. An opening whose quantity has no \
                 fundamental (a constant pressure) is left out."
            ),
            out,
        )?;
    }
    Ok(())
}

/// The normalised harmonics of the run's first waveform-driven condition, empty without one.
fn input_spectrum(c: &StudyCase, name: &str) -> Vec<(f64, f64)> {
    let Some(sim) = c.case.simulation.get(name) else {
        return Vec::new();
    };
    let dir = c.file.parent().unwrap_or(Path::new(""));
    let waveform = sim
        .boundary
        .values()
        .flat_map(|bc| [bc.velocity.as_ref().map(|v| &v.flow), bc.pressure.as_ref()])
        .flatten()
        .find_map(|s| match TimeSignal::new(s, dir, "") {
            Ok(TimeSignal::Waveform { waveform, .. }) => Some(waveform),
            _ => None,
        });
    waveform.map_or_else(Vec::new, |w| {
        let a: Vec<f64> = w.fourier(HARMONICS).iter().map(|c| c.norm()).collect();
        normalised(&a)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_two_harmonic_signal_has_exactly_its_amplitudes() {
        let period = 0.8;
        let n = 64;
        let s: Vec<(f64, f64)> = (1..=n)
            .map(|j| {
                let t = 1.3 + period * j as f64 / n as f64;
                let w = 2.0 * PI / period;
                (
                    t,
                    2.0 + 1.5 * (w * t + 0.3).cos() + 0.25 * (3.0 * w * t).sin(),
                )
            })
            .collect();
        let a = amplitudes(&s, period, 30);
        assert_eq!(a.len(), 31, "k up to the 30 asked, below (N − 1)/2 = 31");
        for (k, want) in [(0, 2.0), (1, 1.5), (2, 0.0), (3, 0.25)] {
            assert!((a[k] - want).abs() < 1e-12, "c_{k} = {}", a[k]);
        }
        let p = normalised(&a);
        assert!((p[3].1 - (0.25f64 / 1.5).log10()).abs() < 1e-12);
        assert_eq!(p[2].1, FLOOR.log10());
    }
}
