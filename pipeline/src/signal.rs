//! A boundary value in time, as a case file gives it: a constant, or a periodic waveform file
//! scaled and offset, s(t) = scale × w(t) + offset.

use crate::case::Signal;
use crate::waveform::{Waveform, WaveformError};
use std::path::Path;

/// Why a case's signal could not be resolved: its waveform file, under the case field's name.
#[derive(Debug, thiserror::Error)]
#[error("{field}.waveform: {source}")]
pub struct SignalError {
    pub field: String,
    pub source: WaveformError,
}

/// For the callers whose errors are still one line of text (the solver's boundary conditions).
impl From<SignalError> for String {
    fn from(e: SignalError) -> String {
        e.to_string()
    }
}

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
    pub fn new(signal: &Signal, case_dir: &Path, field: &str) -> Result<TimeSignal, SignalError> {
        Ok(match signal {
            Signal::Constant(v) => TimeSignal::Constant(*v),
            Signal::Waveform(w) => TimeSignal::Waveform {
                waveform: Waveform::read(case_dir.join(&w.waveform)).map_err(|source| {
                    SignalError {
                        field: field.to_string(),
                        source,
                    }
                })?,
                scale: w.scale,
                offset: w.offset,
            },
        })
    }

    /// s(t).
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
}
