//! A `time.periodic` run through the binaries, on a short rigid tube with a pulsatile inflow:
//! the solve stage checks each cycle against the one before as it goes and writes what it
//! measured to `periodicity.parquet`. Its site's WSS change must be what the extraction's
//! `wss_history`, read afterwards from the same field files by another path, gives; its inflow
//! change what the log gives; and the run must stop at the first cycle within the tolerance,
//! or at its last cycle. The expected changes are computed here by a second implementation
//! (the sample one period back by its index: ten steps a period), not by
//! `pipeline::periodicity` again.

mod common;

use common::{run, scratch};
use pipeline::tables::{log, periodicity, wss_history};

const GEOMETRY: &str = env!("CARGO_BIN_EXE_geometry");
const MESH: &str = env!("CARGO_BIN_EXE_mesh");
const SOLVE: &str = env!("CARGO_BIN_EXE_solve");
const EXTRACT: &str = env!("CARGO_BIN_EXE_extract");

/// Period 0.02 s (10 steps of 2 ms); at least two cycles, at most four.
const CASE: &str = "[geometry.tube]\ndiameter = 0.02\nlength = 0.03\nwall_thickness = 0.002\n\
    [fluid]\ndensity = 1000.0\nviscosity = 4e-3\n\
    [simulation.pulse]\n\
    time = { dt = 2e-3, end = 0.04, periodic = { tolerance = 0.05, max_cycles = 4 } }\n\
    solver = { linear = \"direct\" }\n\
    boundary.inlet = { velocity = { profile = \"womersley\", flow = { waveform = \"pulse.txt\", scale = 3e-5 } } }\n\
    boundary.outlet = { pressure = 0.0 }\n";

/// Steps a period: T = 0.02 s at Δt = 2 ms.
const STEPS_PER_PERIOD: usize = 10;

/// max |τ_k − τ_{k−m}| / max |τ_k| over the last period's samples k (m samples a period, the
/// samples at every step from the first): the measure `time.periodic` documents, by index.
fn change_by_index(points: &[(f64, f64)], period: f64) -> f64 {
    let m = STEPS_PER_PERIOD;
    let n = points.len();
    let end = points[n - 1].0;
    let last: Vec<usize> = (0..n)
        .filter(|&k| points[k].0 >= end - period - 1e-12)
        .collect();
    let peak = last.iter().map(|&k| points[k].1.abs()).fold(0.0, f64::max);
    let change = last
        .iter()
        .filter(|&&k| k >= m)
        .map(|&k| {
            assert!((points[k].0 - points[k - m].0 - period).abs() < 1e-12);
            (points[k].1 - points[k - m].1).abs()
        })
        .fold(0.0, f64::max);
    change / peak
}

fn column(df: &polars::prelude::DataFrame, name: &str) -> Vec<f64> {
    df.column(name)
        .unwrap()
        .f64()
        .unwrap()
        .into_no_null_iter()
        .collect()
}

fn strings(df: &polars::prelude::DataFrame, name: &str) -> Vec<String> {
    df.column(name)
        .unwrap()
        .str()
        .unwrap()
        .into_no_null_iter()
        .map(String::from)
        .collect()
}

#[test]
fn the_solve_stage_measures_each_cycle_against_the_one_before() {
    let dir = scratch("periodic_run");
    let case = dir.join("tube.toml");
    std::fs::write(&case, CASE).unwrap();
    std::fs::write(dir.join("pulse.txt"), "0 0.2\n0.01 1.0\n0.02 0.2\n").unwrap();
    let out = dir.join("out");
    let (case_s, out_s) = (case.to_str().unwrap(), out.to_str().unwrap());
    for exe in [GEOMETRY, MESH, SOLVE, EXTRACT] {
        let r = run(exe, &[case_s, "--out", out_s]);
        assert_eq!(r.status, 0, "{exe}: {}{}", r.stdout, r.stderr);
        if exe == SOLVE {
            println!(
                "{}",
                r.stdout
                    .lines()
                    .filter(|l| l.starts_with("periodicity") || l.starts_with("not periodic"))
                    .collect::<Vec<_>>()
                    .join("\n")
            );
        }
    }
    let sim = out.join("coarse").join("pulse");
    let read = |path: &str| pipeline::table::read_parquet(&sim.join(path)).unwrap();
    let checks = read(periodicity::PATH);
    let cycle: Vec<u64> = checks
        .column(periodicity::CYCLE)
        .unwrap()
        .u64()
        .unwrap()
        .into_no_null_iter()
        .collect();
    let (quantity, relative, time) = (
        strings(&checks, periodicity::QUANTITY),
        column(&checks, periodicity::RELATIVE),
        column(&checks, periodicity::TIME),
    );
    let last = *cycle.iter().max().unwrap();
    assert!(
        cycle.iter().min() == Some(&2),
        "the first check is of cycle 2: {cycle:?}"
    );
    let worst_of = |c: u64| {
        (0..cycle.len())
            .filter(|&i| cycle[i] == c)
            .map(|i| relative[i])
            .fold(0.0f64, f64::max)
    };
    // It stops at the first cycle within the tolerance, or at its fourth.
    for c in 2..last {
        assert!(
            worst_of(c) >= 0.05,
            "cycle {c} was within the tolerance but the run went on"
        );
    }
    assert!(last == 4 || worst_of(last) < 0.05);
    let steps = read(log::PATH).height();
    assert_eq!(
        steps,
        10 * last as usize,
        "the log ends with the last cycle checked"
    );

    // The site's change, from the extraction's history of the same fields.
    let history = read(wss_history::PATH);
    let (t, w) = (
        column(&history, wss_history::TIME),
        column(&history, wss_history::WSS_AXIAL),
    );
    let site = strings(&history, wss_history::SITE);
    let mut points: Vec<(f64, f64)> = (0..t.len())
        .filter(|&i| site[i] == "mid")
        .map(|i| (t[i], w[i]))
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    let logged = read(log::PATH);
    let inflow: Vec<(f64, f64)> = column(&logged, log::TIME)
        .into_iter()
        .zip(column(&logged, log::INFLOW))
        .collect();
    for c in 2..=last {
        let end = 0.02 * c as f64;
        let upto = |p: &[(f64, f64)]| {
            p.iter()
                .copied()
                .filter(|q| q.0 <= end + 1e-9)
                .collect::<Vec<_>>()
        };
        let row = |q: &str| {
            (0..cycle.len())
                .find(|&i| cycle[i] == c && quantity[i] == q)
                .unwrap_or_else(|| panic!("no row for {q} at cycle {c}"))
        };
        let i = row("mid");
        assert!((time[i] - end).abs() < 1e-9);
        let want = change_by_index(&upto(&points), 0.02);
        let j = row("inflow");
        let want_inflow = change_by_index(&upto(&inflow), 0.02);
        println!(
            "cycle {c}: mid {:.4}% (by index from the extraction {:.4}%), inflow {:.4}% (by index {:.4}%)",
            100.0 * relative[i],
            100.0 * want,
            100.0 * relative[j],
            100.0 * want_inflow
        );
        assert!((relative[i] - want).abs() < 1e-9 * (1.0 + relative[i]));
        assert!((relative[j] - want_inflow).abs() < 1e-12);
        // A rigid wall's lumen volume is not watched.
        assert!(!(0..cycle.len()).any(|k| quantity[k] == periodicity::LUMEN_VOLUME));
    }
}
