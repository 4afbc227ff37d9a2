//! `parse_checkpoint` on bytes that are not a checkpoint of the run: one-line errors naming the
//! file, and nothing allocated for counts the bytes cannot hold.

use solver::parse_checkpoint;
use std::path::Path;

/// A checkpoint's header and first count, as `write_checkpoint` lays them out.
fn header(count: u64) -> Vec<u8> {
    let mut b = b"HEMOCK03".to_vec();
    b.extend(7u64.to_le_bytes());
    b.extend(0.07f64.to_le_bytes());
    b.extend(count.to_le_bytes());
    b
}

/// A count the run expects (10^12 unknowns) but the file cannot hold is refused before the
/// 8 TB it would take are reserved (that reservation aborted the process).
#[test]
fn a_count_beyond_the_file_is_truncated_not_allocated() {
    let path = Path::new("out/x/checkpoints/checkpoint_000007.bin");
    let e = parse_checkpoint(
        &header(1_000_000_000_000),
        path,
        1_000_000_000_000,
        0,
        false,
    )
    .unwrap_err();
    assert_eq!(
        e,
        "out/x/checkpoints/checkpoint_000007.bin: not a checkpoint of this run: truncated"
    );
}

#[test]
fn errors_are_one_line_and_name_the_file() {
    let path = Path::new("c.bin");
    for (bytes, n_dofs, expected) in [
        (
            b"HEMOCK0".to_vec(),
            0,
            "c.bin: not a checkpoint of this run: wrong header",
        ),
        (
            header(3),
            2,
            "c.bin: not a checkpoint of this run: 3 values where the mesh has 2",
        ),
        (
            header(0)[..30].to_vec(),
            0,
            "c.bin: not a checkpoint of this run: truncated",
        ),
    ] {
        assert_eq!(
            parse_checkpoint(&bytes, path, n_dofs, 0, false).unwrap_err(),
            expected
        );
    }
}
