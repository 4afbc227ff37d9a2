//! `parse_checkpoint` on arbitrary bytes. The first three bytes are the run's side of the check
//! (unknowns, velocity unknowns, flexible wall), the rest the file: no panic, no allocation
//! beyond the input's size, and an error is one line naming the file.
#![no_main]
use hemo_fuzz as _;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let [n_dofs, n_velocity, flexible, file @ ..] = data else {
        return;
    };
    let path = Path::new("checkpoint_000001.bin");
    let (n_dofs, n_velocity) = (*n_dofs as usize, *n_velocity as usize);
    match solver::parse_checkpoint(file, path, n_dofs, n_velocity, flexible & 1 == 1) {
        Err(m) => assert!(
            m.starts_with("checkpoint_000001.bin: ") && !m.contains(['\n', '\r']),
            "{m}"
        ),
        Ok(s) => {
            assert_eq!(s.solution.len(), n_dofs);
            assert_eq!(s.acceleration.len(), n_velocity);
        }
    }
});
