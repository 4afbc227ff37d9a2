//! A boundary value in time, as a case file gives it: a constant, or a periodic waveform file
//! scaled and offset, s(t) = scale × w(t) + offset.

use crate::fluid::Fluid;
use crate::waveform::Waveform;
use crate::womersley::Womersley;
use nalgebra::Complex;
use pipeline::case::Signal;
use std::path::Path;

/// Harmonics kept when a waveform drives a Womersley profile: well past the content of a
/// cardiac waveform (the ICA flow's spectrum is below 1e-3 of its mean past ~25), and the
/// additive flux correction of the boundary profile absorbs the truncation.
const WOMERSLEY_HARMONICS: usize = 40;

#[derive(Clone, Debug)]
pub enum TimeSignal {
    Constant(f64),
    Waveform {
        waveform: Waveform,
        scale: f64,
        offset: f64,
    },
}

impl TimeSignal {
    /// Resolve a case's signal, reading its waveform file relative to `case_dir`; `field`
    /// names the case field in errors.
    pub fn new(signal: &Signal, case_dir: &Path, field: &str) -> Result<TimeSignal, String> {
        Ok(match signal {
            Signal::Constant(v) => TimeSignal::Constant(*v),
            Signal::Waveform(w) => TimeSignal::Waveform {
                waveform: Waveform::read(case_dir.join(&w.waveform))
                    .map_err(|e| format!("{field}.waveform: {e}"))?,
                scale: w.scale,
                offset: w.offset,
            },
        })
    }

    pub fn value(&self, t: f64) -> f64 {
        match self {
            TimeSignal::Constant(v) => *v,
            TimeSignal::Waveform {
                waveform,
                scale,
                offset,
            } => scale * waveform.value(t) + offset,
        }
    }

    /// The Womersley solution in a pipe of `radius` whose flow rate is this signal.
    pub fn womersley(&self, radius: f64, fluid: &Fluid) -> Result<Womersley, String> {
        let (period, coefficients) = match self {
            TimeSignal::Constant(q) => (1.0, vec![Complex::new(*q, 0.0)]),
            TimeSignal::Waveform {
                waveform,
                scale,
                offset,
            } => {
                let n = WOMERSLEY_HARMONICS.min(waveform.values().len() / 2 - 1);
                let mut c: Vec<Complex<f64>> =
                    waveform.fourier(n).iter().map(|c| c * *scale).collect();
                c[0] += offset;
                (waveform.period(), c)
            }
        };
        Womersley::new(
            radius,
            fluid.density,
            fluid.viscosity,
            period,
            &coefficients,
        )
        .map_err(|e| e.to_string())
    }
}
