//! Periodic waveforms (inlet flow rate, pressure) read from two-column text files.
//!
//! # File format
//!
//! One sample a line: time \[s\] and value, separated by whitespace. Blank lines and lines whose
//! first non-blank character is `#` are ignored. Times must increase strictly and every number
//! must be finite; at least two samples are needed.
//!
//! # The period
//!
//! A file holds one cycle, sampled either *closed* (the last sample is at `t_0 + T` and repeats
//! the first) or *open* (the last sample is one spacing before `t_0 + T`). [`Waveform::read`]
//! decides which from the values, with `span = t_last − t_0` and `h = span / (n − 1)`:
//!
//! - closed, if the last value equals the first to 1e-9 of the largest |value|: `T = span`, and
//!   the last sample is dropped (it is the first one again);
//! - open, otherwise: `T = span + h`, the next sample would be the first one again.
//!
//! A waveform whose value happens to return to its start one spacing before the period would be
//! misread as closed; [`Waveform::read_with_period`] takes `T` instead of guessing. The shipped
//! ICA waveform (`cases/waveforms/ica_flow_normalized.txt`) is closed: 1000 samples from 0 to
//! 0.951 s, the last repeating the first, so `T = 0.951 s` with 999 distinct samples.
//!
//! # Between samples
//!
//! [`Waveform::value`] interpolates linearly between samples, periodically (the segment after the
//! last sample joins it to the first one at `t_0 + T`). [`Waveform::mean`] and
//! [`Waveform::fourier`] use the same samples with the trapezoid rule over one period, which for
//! uniformly spaced samples is exactly the discrete Fourier transform.

use std::f64::consts::PI;
use std::fmt;
use std::path::Path;

use nalgebra::Complex;

/// Relative tolerance (to the largest |value|) for "the last sample repeats the first".
const CLOSURE_TOL: f64 = 1e-9;

/// Why a waveform could not be read; every message is one line naming the file (and the line).
#[derive(Debug, thiserror::Error)]
pub enum WaveformError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: line {line}: expected two numbers \"time value\", found \"{found}\"")]
    Syntax {
        path: String,
        line: usize,
        found: String,
    },
    #[error("{path}: line {line}: expected finite numbers, found \"{found}\"")]
    NonFinite {
        path: String,
        line: usize,
        found: String,
    },
    #[error(
        "{path}: line {line}: time {time} is not after the previous sample's {previous} \
         (times must increase strictly)"
    )]
    NotIncreasing {
        path: String,
        line: usize,
        time: f64,
        previous: f64,
    },
    #[error(
        "{path}: line {line}: end of file after {samples} sample(s); a periodic waveform \
         needs at least 2 distinct samples"
    )]
    TooFewSamples {
        path: String,
        line: usize,
        samples: usize,
    },
    #[error("{path}: line {line}: {message}")]
    Period {
        path: String,
        line: usize,
        message: String,
    },
}

/// A periodic waveform: samples over one period `[t_0, t_0 + T)`, extended periodically.
#[derive(Clone, Debug)]
pub struct Waveform {
    /// Distinct sample times, strictly increasing, all in `[t_0, t_0 + period)`.
    times: Vec<f64>,
    values: Vec<f64>,
    period: f64,
}

/// Where a sample came from, so later checks can still name the line.
struct Sample {
    line: usize,
    time: f64,
    value: f64,
}

impl Waveform {
    /// Reads a waveform file, deciding the period from the samples (see the module docs).
    pub fn read(path: impl AsRef<Path>) -> Result<Self, WaveformError> {
        Self::read_impl(path.as_ref(), None)
    }

    /// Reads a waveform file whose period is `period` \[s\]. The samples must span less than one
    /// period, or exactly one if the last sample repeats the first (it is then dropped).
    pub fn read_with_period(path: impl AsRef<Path>, period: f64) -> Result<Self, WaveformError> {
        Self::read_impl(path.as_ref(), Some(period))
    }

    fn read_impl(path: &Path, period: Option<f64>) -> Result<Self, WaveformError> {
        let text = std::fs::read_to_string(path).map_err(|source| WaveformError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::parse(&text, &path.display().to_string(), period)
    }

    /// Parses waveform text; `name` stands for the file in error messages. `period` as in
    /// [`Waveform::read_with_period`], or `None` for the rule of [`Waveform::read`].
    pub fn parse(text: &str, name: &str, period: Option<f64>) -> Result<Self, WaveformError> {
        let path = || name.to_string();
        let mut samples: Vec<Sample> = Vec::new();
        let mut last_line = 0;
        for (index, raw) in text.lines().enumerate() {
            let line = index + 1;
            last_line = line;
            let trimmed = raw.trim();
            if trimmed.is_empty() || trimmed.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = trimmed.split_whitespace().collect();
            let numbers: Option<Vec<f64>> = if fields.len() == 2 {
                fields.iter().map(|f| f.parse::<f64>().ok()).collect()
            } else {
                None
            };
            let Some(numbers) = numbers else {
                return Err(WaveformError::Syntax {
                    path: path(),
                    line,
                    found: trimmed.escape_debug().to_string(),
                });
            };
            let (time, value) = (numbers[0], numbers[1]);
            if !time.is_finite() || !value.is_finite() {
                return Err(WaveformError::NonFinite {
                    path: path(),
                    line,
                    found: trimmed.escape_debug().to_string(),
                });
            }
            if let Some(previous) = samples.last() {
                if time <= previous.time {
                    return Err(WaveformError::NotIncreasing {
                        path: path(),
                        line,
                        time,
                        previous: previous.time,
                    });
                }
            }
            samples.push(Sample { line, time, value });
        }
        let too_few = |samples: usize| WaveformError::TooFewSamples {
            path: path(),
            line: last_line,
            samples,
        };
        if samples.len() < 2 {
            return Err(too_few(samples.len()));
        }

        let first = &samples[0];
        let last = &samples[samples.len() - 1];
        let span = last.time - first.time;
        let scale = samples.iter().fold(0.0_f64, |m, s| m.max(s.value.abs()));
        let closes = (last.value - first.value).abs() <= CLOSURE_TOL * scale;
        let period_error = |message: String| WaveformError::Period {
            path: path(),
            line: last.line,
            message,
        };
        let (period, drop_last) = match period {
            None => {
                let (period, drop_last) = if closes {
                    (span, true)
                } else {
                    (span + span / (samples.len() - 1) as f64, false)
                };
                // Finite times can be further apart than an f64 holds (-1e308 to 1e308), and
                // a period that rounds away leaves the last segment of zero length.
                if !period.is_finite() || (!drop_last && first.time + period <= last.time) {
                    return Err(period_error(format!(
                        "the samples from {:e} s to {:e} s do not give a finite period longer \
                         than their span",
                        first.time, last.time
                    )));
                }
                (period, drop_last)
            }
            Some(period) => {
                if !(period.is_finite() && period > 0.0) {
                    return Err(period_error(format!(
                        "the period must be a positive number of seconds, not {period}"
                    )));
                }
                // Times read from text carry rounding; a period equal to the span up to that
                // rounding means the file is closed.
                if (period - span).abs() <= 1e-9 * period {
                    if !closes {
                        return Err(period_error(format!(
                            "the last sample is at t_0 + period ({}) but its value {} differs \
                             from the first sample's {}",
                            last.time, last.value, first.value
                        )));
                    }
                    (period, true)
                } else if period > span {
                    (period, false)
                } else {
                    return Err(period_error(format!(
                        "the samples span {span} s, more than the period {period} s"
                    )));
                }
            }
        };
        // A subnormal period has no finite angular frequency 2π/T: the harmonics (and the mean,
        // its k = 0 term) were NaN (found by fuzzing).
        if !(2.0 * PI / period).is_finite() {
            return Err(period_error(format!(
                "the period {period:e} s is too short for a finite angular frequency"
            )));
        }
        if drop_last {
            samples.pop();
            if samples.len() < 2 {
                return Err(too_few(samples.len()));
            }
        }
        Ok(Self {
            times: samples.iter().map(|s| s.time).collect(),
            values: samples.iter().map(|s| s.value).collect(),
            period,
        })
    }

    /// The period T \[s\].
    pub fn period(&self) -> f64 {
        self.period
    }

    /// The distinct sample times, one period's worth (a closing duplicate is not included).
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The values at [`Waveform::times`].
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The value at time `t` \[s\], any real `t`: periodic linear interpolation of the samples
    /// (NaN if `t` is not finite, or so far from the first sample that `t - t_0` is not).
    pub fn value(&self, t: f64) -> f64 {
        let t0 = self.times[0];
        let tau = t0 + (t - t0).rem_euclid(self.period);
        if tau.is_nan() {
            // The search below would find no sample before it (found by fuzzing: a panic).
            return f64::NAN;
        }
        // First sample strictly after tau; tau >= t0, so j >= 1.
        let j = self.times.partition_point(|&ti| ti <= tau);
        let (ta, va) = (self.times[j - 1], self.values[j - 1]);
        let (tb, vb) = if j < self.times.len() {
            (self.times[j], self.values[j])
        } else {
            (t0 + self.period, self.values[0])
        };
        // A convex combination: (vb - va) * (tau - ta) overflowed for large finite values and
        // times (found by fuzzing), a weight in [0, 1] cannot.
        let w = (tau - ta) / (tb - ta);
        va * (1.0 - w) + vb * w
    }

    /// The mean over one period (exact for the linear interpolant of [`Waveform::value`]).
    pub fn mean(&self) -> f64 {
        self.fourier(0)[0].re
    }

    /// The same waveform with every value multiplied by `factor`, e.g. the mean flow rate that
    /// turns a normalised waveform into m³/s.
    pub fn scaled(&self, factor: f64) -> Self {
        Self {
            times: self.times.clone(),
            values: self.values.iter().map(|v| v * factor).collect(),
            period: self.period,
        }
    }

    /// The mean and the first `n_harmonics` harmonics, `c_0 ..= c_n`, in the convention
    ///
    /// `value(t) ≈ Re Σ_{k=0}^{n} c_k e^{i k ω t}`,  ω = 2π/T,
    ///
    /// with `c_0 = mean` (real) and `c_k = (2/T) ∫_T value(t) e^{−i k ω t} dt` for k ≥ 1,
    /// integrated by the trapezoid rule on the periodic samples (t absolute, not shifted by t_0).
    ///
    /// For N uniformly spaced samples this is the DFT, and with every harmonic up to ⌊(N−1)/2⌋
    /// the series reproduces the samples to rounding; harmonics above N/2 alias.
    pub fn fourier(&self, n_harmonics: usize) -> Vec<Complex<f64>> {
        let omega = 2.0 * PI / self.period;
        let n = self.times.len();
        let mut coefficients = Vec::with_capacity(n_harmonics + 1);
        for k in 0..=n_harmonics {
            let kw = k as f64 * omega;
            let sample = |j: usize| -> Complex<f64> {
                let t = self.times[j];
                Complex::from_polar(self.values[j], -kw * t)
            };
            // Trapezoid rule with a weight per sample: half of each neighbouring gap.
            let mut sum = Complex::new(0.0, 0.0);
            for j in 0..n {
                let before = if j == 0 {
                    self.times[0] + self.period - self.times[n - 1]
                } else {
                    self.times[j] - self.times[j - 1]
                };
                let after = if j + 1 < n {
                    self.times[j + 1] - self.times[j]
                } else {
                    self.times[0] + self.period - self.times[j]
                };
                // Weights relative to the period sum to one, so the sum stays within the
                // largest |value| instead of overflowing on large values and times.
                sum += sample(j) * (0.5 * (before + after) / self.period);
            }
            let factor = if k == 0 { 1.0 } else { 2.0 };
            let mut c = sum * factor;
            if k == 0 {
                c.im = 0.0;
            }
            coefficients.push(c);
        }
        coefficients
    }
}

impl fmt::Display for Waveform {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} samples over a period of {} s, mean {}",
            self.times.len(),
            self.period,
            self.mean()
        )
    }
}

/// Evaluates `Re Σ_k c_k e^{i k ω t}` for coefficients from [`Waveform::fourier`].
pub fn fourier_value(coefficients: &[Complex<f64>], period: f64, t: f64) -> f64 {
    let omega = 2.0 * PI / period;
    coefficients
        .iter()
        .enumerate()
        .map(|(k, c)| (c * Complex::from_polar(1.0, k as f64 * omega * t)).re)
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shipped() -> Waveform {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../cases/waveforms/ica_flow_normalized.txt"
        );
        Waveform::read(path).unwrap()
    }

    #[test]
    fn shipped_ica_waveform_reads_with_the_documented_period_mean_and_peak() {
        let w = shipped();
        assert_eq!(w.times().len(), 999, "the closing duplicate is dropped");
        assert!((w.period() - 0.951).abs() < 1e-12, "period {}", w.period());
        let mean = w.mean();
        println!("mean {mean:.16} (error {:.2e})", (mean - 1.0).abs());
        assert!((mean - 1.0).abs() < 1e-3);
        let (j, peak) = w
            .values()
            .iter()
            .enumerate()
            .fold((0, f64::MIN), |m, (j, &v)| if v > m.1 { (j, v) } else { m });
        let t_peak = w.times()[j];
        println!("peak {peak} at {t_peak} s");
        assert!((peak - 2.19).abs() < 5e-3, "peak {peak}");
        assert!((t_peak - 0.109).abs() < 2e-3, "peak at {t_peak}");
        let min = w.values().iter().cloned().fold(f64::MAX, f64::min);
        assert!((min - 0.40).abs() < 5e-3, "minimum {min}");
    }

    #[test]
    fn value_interpolates_and_repeats_every_period() {
        let w = shipped();
        let (t, v) = (w.times(), w.values());
        assert_eq!(w.value(t[10]), v[10]);
        let mid = w.value(0.5 * (t[10] + t[11]));
        assert!((mid - 0.5 * (v[10] + v[11])).abs() < 1e-14);
        for &s in &[0.0, 0.1234, 0.5, 0.9505] {
            for periods in [-3.0, -1.0, 1.0, 7.0] {
                let d = (w.value(s + periods * w.period()) - w.value(s)).abs();
                assert!(d < 1e-9, "t = {s} + {periods} T: differs by {d}");
            }
        }
        // The segment after the last sample closes onto the first.
        let end = w.value(t[998] + 0.5 * (w.period() - t[998]));
        assert!((end - 0.5 * (v[998] + v[0])).abs() < 1e-14);
    }

    #[test]
    fn scaled_multiplies_values_and_mean() {
        let w = shipped().scaled(4.5e-6);
        assert!((w.mean() - 4.5e-6 * shipped().mean()).abs() < 1e-20);
        assert!((w.value(0.3) - 4.5e-6 * shipped().value(0.3)).abs() < 1e-20);
    }

    /// The ICA file was itself generated from a short Fourier series: 20 harmonics reproduce it
    /// to rounding, 10 leave a few percent.
    #[test]
    fn fourier_series_reconstructs_the_samples() {
        let w = shipped();
        let max_error = |n: usize| {
            let c = w.fourier(n);
            w.times()
                .iter()
                .zip(w.values())
                .map(|(&t, &v)| (fourier_value(&c, w.period(), t) - v).abs())
                .fold(0.0, f64::max)
        };
        let (e10, e20, e40) = (max_error(10), max_error(20), max_error(40));
        println!("max |series − samples|: 10 harmonics {e10:.2e}, 20 {e20:.2e}, 40 {e40:.2e}");
        assert!(e20 < 1e-12, "20 harmonics: {e20}");
        assert!(e40 < 1e-12, "40 harmonics: {e40}");
        assert!(e10 > 1e-2, "10 harmonics should not be enough: {e10}");
        let c = w.fourier(20);
        assert_eq!(c[0].im, 0.0);
        assert!((c[0].re - w.mean()).abs() < 1e-15);
    }

    /// A known cosine, sampled open (no closing duplicate): the DFT must find c_1 exactly and the
    /// open-file period rule must add one mean spacing.
    #[test]
    fn fourier_of_a_sampled_cosine() {
        let period = 2.0;
        let n = 64;
        let mut text = String::from("# test\n\n");
        for j in 0..n {
            let t = period * j as f64 / n as f64;
            let v = 1.5 + 0.7 * (PI * t - 0.3).cos();
            text.push_str(&format!("{t:.17e} {v:.17e}\n"));
        }
        let w = Waveform::parse(&text, "cos.txt", None).unwrap();
        assert!((w.period() - period).abs() < 1e-14);
        let c = w.fourier(3);
        assert!((c[0].re - 1.5).abs() < 1e-14);
        assert!(
            (c[1] - Complex::from_polar(0.7, -0.3)).norm() < 1e-14,
            "{}",
            c[1]
        );
        assert!(c[2].norm() < 1e-14 && c[3].norm() < 1e-14);
    }

    #[test]
    fn explicit_period() {
        let closed = "0 1\n0.5 3\n1 1\n";
        let w = Waveform::parse(closed, "c.txt", Some(1.0)).unwrap();
        assert_eq!((w.times().len(), w.period()), (2, 1.0));
        assert!((w.mean() - 2.0).abs() < 1e-15);
        let w = Waveform::parse(closed, "c.txt", Some(1.5)).unwrap();
        assert_eq!((w.times().len(), w.period()), (3, 1.5));
        let e = Waveform::parse("0 1\n0.5 3\n1 2\n", "d.txt", Some(1.0)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "d.txt: line 3: the last sample is at t_0 + period (1) but its value 2 differs \
             from the first sample's 1"
        );
        let e = Waveform::parse(closed, "c.txt", Some(0.8)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "c.txt: line 3: the samples span 1 s, more than the period 0.8 s"
        );
    }

    fn message(text: &str) -> String {
        let e = Waveform::parse(text, "cases/x.txt", None).unwrap_err();
        let m = e.to_string();
        assert!(!m.contains('\n'), "one line: {m}");
        m
    }

    #[test]
    fn syntax_error_names_file_line_and_text() {
        assert_eq!(
            message("# t q\n0 1\n\n0.1 abc\n"),
            "cases/x.txt: line 4: expected two numbers \"time value\", found \"0.1 abc\""
        );
        assert_eq!(
            message("0 1\n0.1 2 3\n"),
            "cases/x.txt: line 2: expected two numbers \"time value\", found \"0.1 2 3\""
        );
        assert_eq!(
            message("0\n"),
            "cases/x.txt: line 1: expected two numbers \"time value\", found \"0\""
        );
    }

    #[test]
    fn non_finite_values_are_rejected() {
        assert_eq!(
            message("0 1\n0.1 NaN\n"),
            "cases/x.txt: line 2: expected finite numbers, found \"0.1 NaN\""
        );
        assert_eq!(
            message("0 1\ninf 2\n"),
            "cases/x.txt: line 2: expected finite numbers, found \"inf 2\""
        );
    }

    #[test]
    fn times_must_increase() {
        assert_eq!(
            message("0 1\n0.2 2\n0.2 3\n"),
            "cases/x.txt: line 3: time 0.2 is not after the previous sample's 0.2 \
             (times must increase strictly)"
        );
    }

    #[test]
    fn too_few_samples() {
        assert_eq!(
            message("# only one\n0 1\n"),
            "cases/x.txt: line 2: end of file after 1 sample(s); a periodic waveform needs at \
             least 2 distinct samples"
        );
        assert_eq!(
            message(""),
            "cases/x.txt: line 0: end of file after 0 sample(s); a periodic waveform needs at \
             least 2 distinct samples"
        );
        // Two samples with equal values close the period, leaving one.
        assert!(message("0 1\n1 1\n").contains("line 2: end of file after 1 sample(s)"));
    }

    /// Times so far apart that their span overflows: the period would be infinite and every
    /// value NaN.
    #[test]
    fn a_span_beyond_f64_is_refused() {
        assert_eq!(
            message("-1e308 0\n1e308 1\n"),
            "cases/x.txt: line 2: the samples from -1e308 s to 1e308 s do not give a finite \
             period longer than their span"
        );
    }

    /// Found by fuzzing, one after the other: values near 1e124 at times near 4e195 overflowed
    /// the interpolation to infinity, a time -inf made the segment search underflow, and a
    /// subnormal period gave NaN harmonics and mean.
    #[test]
    fn extreme_times_and_values_are_finite_or_refused() {
        let w = Waveform::parse("0 5\n4e195 1e124\n", "w.txt", None).unwrap();
        assert_eq!(w.period(), 8e195);
        let v = w.value(0.3 * w.period());
        assert!((v / 6e123 - 1.0).abs() < 1e-12, "{v}");
        let mean = w.mean();
        assert!((mean / 5e123 - 1.0).abs() < 1e-12, "{mean}");
        // Found by fuzzing: 2.5 periods before the first sample is -inf here, and the search
        // for the segment underflowed.
        let w = Waveform::parse("0 5\n4e307 1\n", "w.txt", None).unwrap();
        assert!(w.value(-2.5 * w.period()).is_nan());
        assert!(w.value(f64::NAN).is_nan());
        // Found by fuzzing: a subnormal period made ω infinite and the mean NaN.
        assert_eq!(
            message(".0 9\n6e-321 0\n"),
            "cases/x.txt: line 2: the period 1.1996e-320 s is too short for a finite angular \
             frequency"
        );
    }

    /// A carriage return inside a line is quoted escaped: the message stays one line.
    #[test]
    fn a_carriage_return_in_a_line_is_escaped() {
        assert_eq!(
            message("0 1\n0.1\r2 3\n"),
            "cases/x.txt: line 2: expected two numbers \"time value\", found \"0.1\\r2 3\""
        );
    }

    #[test]
    fn missing_file_names_the_file() {
        let e = Waveform::read("/nonexistent/flow.txt").unwrap_err();
        let m = e.to_string();
        assert!(m.starts_with("/nonexistent/flow.txt: "), "{m}");
        assert!(!m.contains('\n'));
    }
}
