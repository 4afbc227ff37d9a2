//! `meshing::msh::parse` on arbitrary text: no panic, an error is one line, and accepted
//! tetrahedra index the nodes.
#![no_main]
use hemo_fuzz as _;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match meshing::msh::parse(text) {
        Err(m) => assert!(!m.contains(['\n', '\r']), "{m}"),
        Ok(m) => {
            assert_eq!(m.tets.len(), m.volumes.len());
            assert!(m
                .tets
                .iter()
                .flatten()
                .all(|&i| (i as usize) < m.points.len()));
        }
    }
});
