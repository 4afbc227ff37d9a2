//! The report stage on a synthetic study (tests/report_fixture): every figure is drawn and is
//! a decodable, non-blank PNG and a well-formed SVG; headless Chromium loads the page and every
//! image in it decodes; a missing table leaves its figure out and says so; a table without a
//! column it needs fails in one line naming the file and the column.

mod common;
mod report_fixture;

use common::*;
use std::path::{Path, PathBuf};
use std::process::Command;

const REPORT: &str = env!("CARGO_BIN_EXE_report");

/// The figures the fixture's study must produce: every figure of the paper the report echoes.
const FIGURES: [&str; 12] = [
    "validation_tube_wave_wave_speed",
    "validation_tube-flow_womersley_womersley_wss",
    "fig3_tube_wall_displacement",
    "fig5_carotid_steady_profiles",
    "fig6_carotid_steady_midplane_pressure",
    "fig7_carotid_waveforms",
    "fig7_tube-flow_waveforms",
    "fig8_carotid_wss_histories",
    "fig9_carotid_wss_sinus",
    "fig10_carotid_section_A",
    "indices_carotid_tawss",
    "indices_carotid_osi",
];

fn build(name: &str) -> (PathBuf, report_fixture::Fixture, Stage) {
    let root = scratch(name);
    let fx = report_fixture::study(&root, &repo());
    let stage = run_report(&fx, &[]);
    (root, fx, stage)
}

fn run_report(fx: &report_fixture::Fixture, extra: &[&str]) -> Stage {
    let (out, cases) = (fx.out.display().to_string(), fx.cases.display().to_string());
    let mut args = vec![
        "--out",
        &out,
        "--profile",
        "coarse",
        "--cases-dir",
        &cases,
        "--cases",
        "tube",
        "tube-flow",
        "carotid",
    ];
    args.extend_from_slice(extra);
    run(REPORT, &args)
}

fn report_dir(fx: &report_fixture::Fixture) -> PathBuf {
    fx.out.join("report/coarse")
}

/// Decode a PNG whole (every chunk's CRC, the zlib stream) and return its size and the share
/// of pixels that are not white: a figure with nothing drawn is blank.
fn decode_png(path: &Path) -> (u32, u32, f64) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap_or_else(|e| panic!("{}: not a PNG: {e}", path.display()));
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader
        .next_frame(&mut buf)
        .unwrap_or_else(|e| panic!("{}: PNG does not decode: {e}", path.display()));
    let channels = info.color_type.samples();
    let pixels = &buf[..info.buffer_size()];
    let inked = pixels
        .chunks(channels)
        .filter(|p| p.iter().take(3).any(|&v| v < 250))
        .count();
    (
        info.width,
        info.height,
        inked as f64 / (pixels.len() / channels) as f64,
    )
}

#[test]
fn report_builds_every_figure_as_png_and_svg() {
    let (_root, fx, stage) = build("report-builds");
    assert_eq!(stage.status, 0, "{}{}", stage.stdout, stage.stderr);
    let dir = report_dir(&fx);
    for name in FIGURES {
        let png = dir.join(format!("figures/{name}.png"));
        let (w, h, inked) = decode_png(&png);
        assert!(w >= 400 && h >= 300, "{name}: {w}×{h}");
        assert!(
            inked > 0.02,
            "{name}: only {:.1}% of pixels drawn",
            100.0 * inked
        );
        // Fig. 10's cells cover its two discs: cells sized from both sections' interleaved
        // grids were too small to see.
        if name.starts_with("fig10") {
            assert!(
                inked > 0.2,
                "{name}: only {:.1}% of pixels drawn",
                100.0 * inked
            );
        }
        let svg = std::fs::read_to_string(dir.join(format!("figures/{name}.svg"))).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{name}.svg is not a whole SVG document"
        );
        assert!(svg.contains("<text"), "{name}.svg has no labels");
    }
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    for expected in [
        "ICA angle",                           // case parameters
        "Poiseuille mean WSS",                 // validation.parquet
        "Womersley worst WSS error",           // its labelled rows
        "Moens–Korteweg",                      // analytic wave speeds
        "axisymmetric linear solution",        // the tube wave's reference
        "pulsatile-flexible",                  // run statistics
        "min Jacobian",                        // the flexible run's extra columns
        "data:image/png;base64,",              // embedded figures
        "figures/fig10_carotid_section_A.svg", // linked vector version
    ] {
        assert!(html.contains(expected), "index.html lacks '{expected}'");
    }
    assert_eq!(
        html.matches("<img ").count(),
        FIGURES.len(),
        "one <img> per figure"
    );
    assert!(
        !html.contains("Left out"),
        "nothing is missing from the fixture"
    );
}

fn chromium() -> &'static str {
    for exe in ["chromium", "chromium-browser"] {
        if Command::new(exe).arg("--version").output().is_ok() {
            return exe;
        }
    }
    panic!("chromium is not installed: run tools/setup.sh");
}

/// Load `html` in headless Chromium and return the `data-images` mark its script leaves:
/// "decoded/total".
fn images_decoded(html: &Path) -> String {
    let url = format!("file://{}", html.canonicalize().unwrap().display());
    let out = Command::new(chromium())
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--virtual-time-budget=20000",
            "--dump-dom",
            &url,
        ])
        .output()
        .expect("chromium runs");
    let dom = String::from_utf8_lossy(&out.stdout);
    let key = "data-images=\"";
    let start = dom.find(key).unwrap_or_else(|| {
        panic!(
            "the page's image check did not run: {}",
            String::from_utf8_lossy(&out.stderr)
        )
    }) + key.len();
    dom[start..start + dom[start..].find('"').unwrap()].to_string()
}

#[test]
fn headless_chromium_loads_the_page_with_every_image_decoded() {
    let (root, fx, stage) = build("report-chromium");
    assert_eq!(stage.status, 0, "{}{}", stage.stdout, stage.stderr);
    let html = report_dir(&fx).join("index.html");
    let n = FIGURES.len();
    assert_eq!(images_decoded(&html), format!("{n}/{n}"));

    // The check can fail: the same page with one figure's data corrupted reports it.
    let text = std::fs::read_to_string(&html).unwrap();
    let broken = text.replacen(
        "data:image/png;base64,iVBOR",
        "data:image/png;base64,AAAA",
        1,
    );
    assert_ne!(broken, text);
    let broken_path = report_dir(&fx).join("broken.html");
    std::fs::write(&broken_path, broken).unwrap();
    assert_eq!(images_decoded(&broken_path), format!("{}/{n}", n - 1));

    let shot = root.join("screenshot.png");
    let status = Command::new(chromium())
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--virtual-time-budget=20000",
            "--window-size=1280,6000",
            &format!("--screenshot={}", shot.display()),
            &format!("file://{}", html.canonicalize().unwrap().display()),
        ])
        .output()
        .expect("chromium runs");
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let (w, h, inked) = decode_png(&shot);
    assert_eq!((w, h), (1280, 6000));
    assert!(inked > 0.05, "the screenshot is nearly blank ({inked})");
}

#[test]
fn a_missing_table_leaves_its_figure_out_and_the_page_says_which() {
    let root = scratch("report-missing");
    let fx = report_fixture::study(&root, &repo());
    let sim = fx.out.join("carotid/coarse/pulsatile-flexible/extract");
    std::fs::remove_file(sim.join("secondary.parquet")).unwrap();
    std::fs::remove_file(
        fx.out
            .join("carotid/coarse/steady/extract/midplane_pressure.parquet"),
    )
    .unwrap();
    let stage = run_report(&fx, &[]);
    assert_eq!(stage.status, 0, "{}{}", stage.stdout, stage.stderr);
    let dir = report_dir(&fx);
    assert!(!dir
        .join("figures/fig6_carotid_steady_midplane_pressure.png")
        .exists());
    // Fig. 10 is drawn with the rigid run alone.
    assert!(dir.join("figures/fig10_carotid_section_A.png").exists());
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    for gone in [
        "pulsatile-flexible/extract/secondary.parquet missing",
        "steady/extract/midplane_pressure.parquet missing",
    ] {
        assert!(html.contains(gone), "the page does not say '{gone}'");
        assert!(stage.stdout.contains(gone), "the log does not say '{gone}'");
    }
}

#[test]
fn a_table_without_a_needed_column_is_one_line_naming_file_and_column() {
    let root = scratch("report-malformed");
    let fx = report_fixture::study(&root, &repo());
    let path = fx
        .out
        .join("carotid/coarse/pulsatile-rigid/extract/wss_history.parquet");
    report_fixture::write(
        &path,
        vec![
            polars::prelude::Column::new("site".into(), ["apex"]),
            polars::prelude::Column::new("step".into(), [1i64]),
            polars::prelude::Column::new("time".into(), [0.1f64]),
            polars::prelude::Column::new("wss_magnitude".into(), [1.0f64]),
        ],
    );
    let stage = run_report(&fx, &[]);
    assert_eq!(stage.status, 1, "{}{}", stage.stdout, stage.stderr);
    let err = stage.stderr.trim();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("wss_history.parquet") && err.contains("'wss_axial'"),
        "{err}"
    );
}

#[test]
fn an_unchanged_report_is_skipped_and_a_changed_table_rebuilds_it() {
    let (_root, fx, first) = build("report-skip");
    assert_eq!(first.status, 0, "{}{}", first.stdout, first.stderr);
    let again = run_report(&fx, &[]);
    assert!(
        again.stdout.contains("report coarse: up to date"),
        "{}",
        again.stdout
    );
    report_fixture::log(
        &fx.out.join("carotid/coarse/steady/log.parquet"),
        2,
        0.0,
        false,
    );
    let changed = run_report(&fx, &[]);
    assert!(
        changed.stdout.contains("steady/log.parquet changed"),
        "{}",
        changed.stdout
    );
    let forced = run_report(&fx, &["--force"]);
    assert!(
        forced.stdout.contains("running (--force)"),
        "{}",
        forced.stdout
    );
}
