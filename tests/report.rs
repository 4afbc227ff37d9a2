//! The report stage on a synthetic study (tests/report_fixture): every figure is drawn and is
//! a decodable, non-blank PNG and a well-formed SVG; the page opens with the findings (the three
//! transient runs' numbers at the sites, section A, periodicity) and ends with the parameters
//! and run statistics, whose cells are each run's own log's; headless Chromium loads the page,
//! every image in it decodes and each surface view is mostly artery; a missing table leaves its
//! figure out and says so; a table without a column it needs fails in one line naming the file
//! and the column.

mod common;
mod report_fixture;

use common::*;
use std::path::{Path, PathBuf};
use std::process::Command;

const REPORT: &str = env!("CARGO_BIN_EXE_report");

/// The figures the fixture's study must produce: every figure of the paper the report echoes.
const FIGURES: [&str; 16] = [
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
    "surface_carotid_wss_peak",
    "surface_carotid_tawss",
    "surface_carotid_osi",
    "spectrum_carotid_pulsatile-rigid",
    "spectrum_carotid_pulsatile-flexible",
    "spectrum_carotid_pulsatile-windkessel",
];

/// The surface figures: a row per transient run (three in the fixture), two views a row.
const SURFACES: [&str; 3] = [
    "surface_carotid_wss_peak",
    "surface_carotid_tawss",
    "surface_carotid_osi",
];

/// The share of each surface view's image the artery must cover. The fixture's bifurcation,
/// zoomed on the bulb, covers 0.357 of each view (the test prints them); a view of the whole
/// carotid at the same size, or one missing its branches, falls below this.
const MIN_COVERAGE: f64 = 0.25;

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

/// The DOM of `html` after headless Chromium ran its scripts.
fn dump_dom(html: &Path) -> String {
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
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The `data-coverage` shares the page's script wrote on figure `id`.
fn coverage(dom: &str, id: &str) -> Vec<f64> {
    let tag = format!("<figure id=\"{id}\"");
    let start = dom.find(&tag).unwrap_or_else(|| panic!("no figure {id}")) + tag.len();
    let head = &dom[start..start + dom[start..].find('>').unwrap()];
    let key = "data-coverage=\"";
    let at = head
        .find(key)
        .unwrap_or_else(|| panic!("{id}: the coverage script left no mark: {head}"))
        + key.len();
    head[at..at + head[at..].find('"').unwrap()]
        .split_whitespace()
        .map(|v| v.parse().unwrap_or_else(|_| panic!("{id}: coverage '{v}'")))
        .collect()
}

/// Load `html` in headless Chromium and return the `data-images` mark its script leaves:
/// "decoded/total".
fn images_decoded(html: &Path) -> String {
    let dom = dump_dom(html);
    let key = "data-images=\"";
    let start = dom
        .find(key)
        .unwrap_or_else(|| panic!("the page's image check did not run: {dom}"))
        + key.len();
    dom[start..start + dom[start..].find('"').unwrap()].to_string()
}

#[test]
fn headless_chromium_loads_the_page_with_every_image_decoded() {
    let (root, fx, stage) = build("report-chromium");
    assert_eq!(stage.status, 0, "{}{}", stage.stdout, stage.stderr);
    let html = report_dir(&fx).join("index.html");
    let n = FIGURES.len();
    assert_eq!(images_decoded(&html), format!("{n}/{n}"));
    let dom = dump_dom(&html);
    for name in SURFACES {
        let shares = coverage(&dom, name);
        println!("{name}: artery coverage of each view {shares:?}");
        assert_eq!(shares.len(), 6, "{name}: three runs, two views each");
        for (k, c) in shares.iter().enumerate() {
            assert!(
                *c >= MIN_COVERAGE,
                "{name}: view {k} covers {:.1}% of its image with the artery",
                100.0 * c
            );
        }
    }
    // The measure can fail: a view rectangle on the figure's blank corner covers nothing.
    let text = std::fs::read_to_string(&html).unwrap();
    let key = "data-views=\"";
    let at = text.find(key).unwrap() + key.len();
    let end = at + text[at..].find('"').unwrap();
    let blank = format!("{}0,0,8,8{}", &text[..at], &text[end..]);
    let blank_path = report_dir(&fx).join("blank.html");
    std::fs::write(&blank_path, blank).unwrap();
    let first = SURFACES[0];
    assert_eq!(coverage(&dump_dom(&blank_path), first), vec![0.0]);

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

/// The cells of the table row whose first cell is `first`, in the part of `html` after
/// `section` (an element id).
fn row(html: &str, section: &str, first: &str) -> Vec<String> {
    let from = html
        .find(&format!("id=\"{section}\""))
        .unwrap_or_else(|| panic!("no section {section}"));
    let cell = format!("<td>{first}</td>");
    let start = from
        + html[from..]
            .find(&cell)
            .unwrap_or_else(|| panic!("{section}: no row '{first}'"));
    let end = start + html[start..].find("</tr>").unwrap();
    html[start..end]
        .split("<td")
        .skip(1)
        .map(|c| {
            let c = &c[c.find('>').unwrap() + 1..];
            c[..c.find("</td>").unwrap()].to_string()
        })
        .collect()
}

#[test]
fn the_page_leads_with_the_findings_and_ends_with_parameters_and_run_statistics() {
    let (_root, fx, stage) = build("report-order");
    assert_eq!(stage.status, 0, "{}{}", stage.stdout, stage.stderr);
    let html = std::fs::read_to_string(report_dir(&fx).join("index.html")).unwrap();
    let at = |s: &str| html.find(s).unwrap_or_else(|| panic!("no '{s}'"));
    let order = [
        at("id=\"findings\""),
        at("<h2>Figures</h2>"),
        at("<h2>Validation</h2>"),
        at("id=\"parameters\""),
        at("id=\"run-statistics\""),
    ];
    assert!(order.windows(2).all(|w| w[0] < w[1]), "{order:?}");
    // The findings: a column per transient run, measured numbers from the fixture's tables.
    let head = row(&html, "findings", "cycles covered");
    assert_eq!(head, ["cycles covered", "2.00", "2.00", "2.00"]);
    // τ = c (−0.3 + 0.6 sin φ) at the outer wall: negative while sin φ < 1/2, 2/3 of the cycle.
    let negative = row(
        &html,
        "findings",
        "ICA outer (non-divider) wall, section A: share of the cycle with negative axial WSS",
    );
    for cell in &negative[1..] {
        let v: f64 = cell.trim_end_matches('%').parse().unwrap();
        assert!((v - 66.7).abs() < 0.5, "{negative:?}");
    }
    // The fixture's histories repeat exactly, cycle to cycle.
    let periodic = row(
        &html,
        "findings",
        "periodicity: max over sites of |last − previous cycle| / site's peak",
    );
    assert!(
        periodic[1..].iter().all(|c| c.starts_with("0.0%")),
        "{periodic:?}"
    );
    let section_a = row(
        &html,
        "findings",
        "section A: peak axial velocity at t/T ≈ 0.03 [m/s]",
    );
    assert_eq!(section_a[1..], ["0.300", "0.320", "0.340"]);
    let volume = row(&html, "findings", "lumen volume, over the run");
    assert_eq!(volume[1], "6.1414e-6 m³ (constant)");
    assert!(
        html.contains("negative for 67% in pulsatile-rigid, 67% in pulsatile-flexible, 67% in pulsatile-windkessel of the last cycle"),
        "the sentence drawn from the shares"
    );
    // The findings name their mesh (the fixture's mesh report) and say no GCI is measured.
    assert!(
        html.contains("the coarse profile (52000 nodes, fluid 21000 tets, wall 9000 tets): none carries a mesh-convergence error (GCI)"),
        "the findings' mesh"
    );
    // Rigid against flexible at the sinus centre: the fixture's τ = d·2.5 (0.6 + 0.4 sin φ),
    // d = 1 rigid and 0.8 flexible, so a mean of 1.5 → 1.2 and a peak of 2.5 → 2.0, −20% each.
    for (run, set_up) in [
        (
            "pulsatile-flexible",
            "the paper's (Sec. 4.2): pressure at the inlet, the outlets' flows held",
        ),
        (
            "pulsatile-windkessel",
            "the inflow imposed at the inlet, RCR outlets",
        ),
    ] {
        let r = row(&html, "rigid-flexible", run);
        assert_eq!(r[1], set_up, "{r:?}");
        assert_eq!(
            r[2..6],
            ["1.500 → 1.200", "-20%", "2.500 → 2.000", "-20%"],
            "{r:?}"
        );
        assert!(
            r[6].contains(&format!(
                "mesh: pulsatile-rigid not in a mesh study; {run} not in a mesh study"
            )),
            "{r:?}"
        );
    }
    assert!(
        html.contains("pulsatile-flexible follows the paper's set-up"),
        "which run is the paper's"
    );
    assert!(
        html.contains("in pulsatile-flexible it fills through the inlet"),
        "why the set-ups differ"
    );
}

/// The report compares whatever transient simulations a case names: renamed runs keep their
/// columns, rigid first, and their place in the rigid-against-flexible table.
#[test]
fn the_findings_compare_the_simulations_a_case_names() {
    let root = scratch("report-names");
    let fx = report_fixture::study(&root, &repo());
    let file = fx.cases.join("carotid.toml");
    let text = std::fs::read_to_string(&file).unwrap();
    let renamed = [
        ("pulsatile-rigid", "rigid-run"),
        ("pulsatile-flexible", "paper-fsi"),
        ("pulsatile-windkessel", "rcr-fsi"),
    ];
    let mut text = text;
    for (old, new) in renamed {
        text = text.replace(old, new);
        let dir = fx.out.join("carotid/coarse");
        std::fs::rename(dir.join(old), dir.join(new)).unwrap();
    }
    std::fs::write(&file, text).unwrap();
    let stage = run_report(&fx, &[]);
    assert_eq!(stage.status, 0, "{}{}", stage.stdout, stage.stderr);
    let html = std::fs::read_to_string(report_dir(&fx).join("index.html")).unwrap();
    let findings = &html[html.find("id=\"findings-table\"").unwrap()..];
    let head = &findings[..findings.find("</tr>").unwrap()];
    let at = |s: &str| {
        head.find(&format!("<th>{s}</th>"))
            .unwrap_or_else(|| panic!("no column {s}: {head}"))
    };
    assert!(
        at("rigid-run") < at("paper-fsi") && at("paper-fsi") < at("rcr-fsi"),
        "{head}"
    );
    assert_eq!(row(&html, "rigid-flexible", "paper-fsi")[3], "-20%");
    assert_eq!(row(&html, "rigid-flexible", "rcr-fsi")[5], "-20%");
    assert!(html.contains("paper-fsi follows the paper's set-up"));
    assert!(
        !html.contains("pulsatile-"),
        "no fixed name is left on the page"
    );
}

#[test]
fn run_statistics_are_each_runs_own_log() {
    let root = scratch("report-run-statistics");
    let fx = report_fixture::study(&root, &repo());
    // The rigid run's log: one constant lumen volume, and a solver other than the case's
    // `iterative` (as a run-time override would leave it).
    report_fixture::log_with(
        &fx.out.join("carotid/coarse/pulsatile-rigid/log.parquet"),
        200,
        report_fixture::DT,
        report_fixture::Volume::Constant(report_fixture::RIGID_VOLUME),
        "direct",
    );
    let stage = run_report(&fx, &[]);
    assert_eq!(stage.status, 0, "{}{}", stage.stdout, stage.stderr);
    let html = std::fs::read_to_string(report_dir(&fx).join("index.html")).unwrap();
    let rigid = row(&html, "run-statistics", "carotid pulsatile-rigid");
    assert_eq!(rigid[2], "direct", "{rigid:?}");
    assert_eq!(rigid[3], "6.1414e-6 m³ (constant)", "{rigid:?}");
    assert_eq!(
        rigid[4], "—",
        "a rigid run has no wall statistics: {rigid:?}"
    );
    let flexible = row(&html, "run-statistics", "carotid pulsatile-flexible");
    assert_eq!(flexible[2], "frozen-lu", "{flexible:?}");
    assert!(
        flexible[3].starts_with("6.1000e-6–6.2000e-6 m³"),
        "{flexible:?}"
    );
    assert!(
        flexible[4].starts_with("min Jacobian 0.420"),
        "{flexible:?}"
    );
    // The parameters say what the run ran on beside the case's setting.
    let solver = row(&html, "parameters", "simulation pulsatile-rigid: solver");
    assert!(
        solver[1].starts_with("ran on direct (case setting: iterative)"),
        "{solver:?}"
    );
    let solver = row(&html, "parameters", "simulation pulsatile-flexible: solver");
    assert!(
        solver[1].starts_with("ran on frozen-lu (case setting: iterative)"),
        "{solver:?}"
    );
}

/// A convergence study's table on the page: each quantity's observed order, Richardson's
/// extrapolation and the fine level's GCI, from three levels with a known limit.
#[test]
fn the_convergence_table_gives_each_quantitys_order_and_gci() {
    use polars::prelude::Column;
    let root = scratch("report-convergence");
    let fx = report_fixture::study(&root, &repo());
    // f(h) = 1 + 0.3 h² at h = 1, 1/r, 1/r² (r = 1.3): p = 2, the limit 1, and a GCI of 1.25
    // times the fine level's true error 0.3/r⁴/f₁ = 9.505%: 11.88%. The peak is
    // g(h) = 2 + 0.2 h², its limit 2. A third row diverges.
    let r: f64 = 1.3;
    let f = |h: f64| 1.0 + 0.3 * h * h;
    let g = |h: f64| 2.0 + 0.2 * h * h;
    let text = |v: [&str; 3]| v.iter().map(|s| s.to_string()).collect::<Vec<String>>();
    let dir = fx.out.join("convergence/carotid/coarse");
    report_fixture::write(
        &dir.join("convergence.parquet"),
        vec![
            Column::new("study".into(), text(["mesh", "mesh", "time"])),
            Column::new(
                "simulation".into(),
                text(["pulsatile-rigid", "pulsatile-rigid", "pulsatile-rigid"]),
            ),
            Column::new(
                "quantity".into(),
                text([
                    "sinus_center: cycle-mean axial WSS [Pa]",
                    "sinus_center: peak axial WSS [Pa]",
                    "section A: peak axial velocity at t/T = 0.03 [m/s]",
                ]),
            ),
            Column::new("coarse".into(), vec![f(1.0), g(1.0), 1.0]),
            Column::new("medium".into(), vec![f(1.0 / r), g(1.0 / r), 1.01]),
            Column::new("fine".into(), vec![f(1.0 / (r * r)), g(1.0 / (r * r)), 1.1]),
            Column::new("ratio".into(), vec![r, r, 2.0]),
        ],
    );
    let stage = run_report(&fx, &[]);
    assert_eq!(stage.status, 0, "{}{}", stage.stdout, stage.stderr);
    let html = std::fs::read_to_string(report_dir(&fx).join("index.html")).unwrap();
    let findings = html.find("id=\"findings\"").unwrap();
    let convergence = html
        .find("id=\"convergence\"")
        .expect("a convergence section");
    assert!(findings < convergence && convergence < html.find("<h2>Figures</h2>").unwrap());
    let mesh = row(&html, "convergence-table", "mesh");
    assert_eq!(mesh[2], "Centre of the sinus: cycle-mean axial WSS [Pa]");
    assert_eq!(mesh[7..], ["2.00", "1.0000", "11.88%"], "{mesh:?}");
    let time = row(&html, "convergence-table", "time");
    assert_eq!(time[9], "not converging", "{time:?}");
    // The findings take the rigid run's distance from the extrapolation: the coarse level
    // f(1) = 1.3 is 30% off the limit 1, g(1) = 2.2 10% off 2.
    assert!(html.contains("the mesh study below (its coarse level this mesh) gives the GCI of pulsatile-rigid's numbers"));
    let r = row(&html, "rigid-flexible", "pulsatile-flexible");
    assert!(
        r[6].contains("mesh: pulsatile-rigid 30% (mean) and 10% (peak) off the mesh study's extrapolation, whose finest level has a GCI of 11.9% and"),
        "{r:?}"
    );
    assert!(
        r[6].ends_with("pulsatile-flexible not in a mesh study"),
        "{r:?}"
    );
}
