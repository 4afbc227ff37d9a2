//! `Grid::parse` on arbitrary bytes: no panic, no allocation beyond the input's size, and an
//! error is one line naming the file; an accepted grid's connectivity indexes its points.
#![no_main]
use hemo_fuzz as _;
use libfuzzer_sys::fuzz_target;
use pipeline::vtu::Grid;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    match Grid::parse(data, Path::new("fuzz.vtu")) {
        Err(e) => {
            let m = e.to_string();
            assert!(
                m.starts_with("fuzz.vtu: ") && !m.contains(['\n', '\r']),
                "{m}"
            );
        }
        Ok(g) => {
            assert!(g
                .connectivity
                .iter()
                .all(|&i| (i as usize) < g.points.len()));
            assert_eq!(g.connectivity.len(), g.num_cells() * g.nodes_per_cell);
        }
    }
});
