//! `Waveform::parse` on arbitrary text, with the period guessed and given: no panic, an error
//! is one line naming the file, and an accepted waveform has a finite positive period, finite
//! values at finite distances from its first sample, and a finite mean.
#![no_main]
use hemo_fuzz as _;
use libfuzzer_sys::fuzz_target;
use pipeline::waveform::Waveform;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for period in [None, Some(1.0)] {
        match Waveform::parse(text, "fuzz.txt", period) {
            Err(e) => {
                let m = e.to_string();
                assert!(
                    m.starts_with("fuzz.txt: ") && !m.contains(['\n', '\r']),
                    "{m}"
                );
            }
            Ok(w) => {
                let t = w.period();
                assert!(t.is_finite() && t > 0.0, "period {t}");
                let t0 = w.times()[0];
                for s in [t0, t0 + 0.3 * t, t0 - 2.5 * t] {
                    // Finite wherever the time from the first sample is finite; NaN otherwise.
                    let v = w.value(s);
                    assert!(v.is_finite() == (s - t0).is_finite(), "value at {s}: {v}");
                }
                assert!(w.mean().is_finite(), "mean {}", w.mean());
                let _ = w.fourier(2);
            }
        }
    }
});
