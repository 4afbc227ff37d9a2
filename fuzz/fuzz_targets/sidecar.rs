//! `Sidecar::parse` on arbitrary text: no panic, and an error is one line naming the file.
#![no_main]
use hemo_fuzz as _;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Err(m) = pipeline::sidecar::Sidecar::parse(text, Path::new("geometry.json")) {
        assert!(
            m.starts_with("geometry.json: ") && !m.contains(['\n', '\r']),
            "{m}"
        );
    }
});
