//! Stage skipping on the tube (geometry ~0.2 s, mesh ~1 s): a stage whose inputs are unchanged
//! is skipped, an edit to a case reruns that case's stages and no other case's, and `--force`
//! reruns regardless.

mod common;

use common::*;
use std::path::Path;

const GEOMETRY: &str = env!("CARGO_BIN_EXE_geometry");
const MESH: &str = env!("CARGO_BIN_EXE_mesh");

fn stage(exe: &str, case: &Path, out: &Path, extra: &[&str]) -> Stage {
    let (case, out) = (case.display().to_string(), out.display().to_string());
    let mut args = vec![case.as_str(), "--out", out.as_str()];
    args.extend_from_slice(extra);
    let s = run(exe, &args);
    assert_eq!(s.status, 0, "{}{}", s.stdout, s.stderr);
    s
}

fn skipped(s: &Stage) -> bool {
    s.stdout.contains(": up to date")
}

#[test]
fn an_edited_case_reruns_its_own_stages_only() {
    let dir = scratch("stage-skip");
    let tube = std::fs::read_to_string(repo().join("cases/tube.toml")).unwrap();
    let (a, b) = (dir.join("tube.toml"), dir.join("other.toml"));
    std::fs::write(&a, &tube).unwrap();
    std::fs::write(&b, &tube).unwrap();
    let (out_a, out_b) = (dir.join("out/tube"), dir.join("out/other"));

    for (case, out) in [(&a, &out_a), (&b, &out_b)] {
        assert!(
            !skipped(&stage(GEOMETRY, case, out, &[])),
            "first run builds"
        );
    }
    assert!(
        skipped(&stage(GEOMETRY, &a, &out_a, &[])),
        "unchanged: skipped"
    );
    let mesh = |extra: &[&str]| {
        stage(
            MESH,
            &a,
            &out_a,
            &[&["--profile", "coarse"], extra].concat(),
        )
    };
    assert!(!skipped(&mesh(&[])));
    assert!(skipped(&mesh(&[])), "unchanged mesh: skipped");

    // A comment is not an input.
    std::fs::write(&a, format!("# edited only here\n{tube}")).unwrap();
    assert!(skipped(&stage(GEOMETRY, &a, &out_a, &[])));

    // A new diameter reruns the tube's geometry and then its mesh; the other case stays.
    std::fs::write(&a, tube.replace("diameter = 0.02 ", "diameter = 0.021 ")).unwrap();
    let g = stage(GEOMETRY, &a, &out_a, &[]);
    assert!(
        g.stdout.contains("running (case geometry changed)"),
        "{}",
        g.stdout
    );
    let m = mesh(&[]);
    assert!(
        !skipped(&m),
        "the geometry changed under the mesh: {}",
        m.stdout
    );
    assert!(
        skipped(&stage(GEOMETRY, &b, &out_b, &[])),
        "the other case is unaffected"
    );

    // An output removed by hand is rebuilt; --force reruns an up-to-date stage.
    std::fs::remove_file(out_a.join("geometry.json")).unwrap();
    let g = stage(GEOMETRY, &a, &out_a, &[]);
    assert!(g.stdout.contains("geometry.json missing"), "{}", g.stdout);
    assert!(skipped(&stage(GEOMETRY, &a, &out_a, &[])));
    let g = stage(GEOMETRY, &a, &out_a, &["--force"]);
    assert!(g.stdout.contains("running (--force)"), "{}", g.stdout);
}
