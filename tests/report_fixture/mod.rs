//! A synthetic study for the report: case files and every table the solve and extract stages
//! write, with their documented columns and plausible values (a wave travelling at 10 m/s
//! along the tube, skewed profiles at sections A and B, a pulsatile WSS), so the report can be
//! built and looked at without running the study.

#![allow(dead_code)]

mod surface;

use polars::prelude::*;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// The period of the carotid's waveform (cases/waveforms/ica_flow_normalized.txt) and the
/// pulsatile runs' step: two cycles of 100 steps.
pub const PERIOD: f64 = 0.951;
pub const DT: f64 = 0.00951;

/// The transient carotid runs of the fixture: name, whether the wall moves, the linear solver
/// its log says it ran on.
pub const TRANSIENT: [(&str, bool, &str); 3] = [
    ("pulsatile-rigid", false, "iterative"),
    ("pulsatile-flexible", true, "frozen-lu"),
    ("pulsatile-windkessel", true, "split"),
];

/// The rigid runs' lumen volume [m³], constant as a rigid run logs it.
pub const RIGID_VOLUME: f64 = 6.1414e-6;

pub struct Fixture {
    pub cases: PathBuf,
    pub out: PathBuf,
}

fn col_f(name: &str, v: Vec<f64>) -> Column {
    Column::new(name.into(), v)
}
fn col_i(name: &str, v: Vec<i64>) -> Column {
    Column::new(name.into(), v)
}
fn col_s(name: &str, v: Vec<String>) -> Column {
    Column::new(name.into(), v)
}
fn col_b(name: &str, v: Vec<bool>) -> Column {
    Column::new(name.into(), v)
}

pub fn write(path: &Path, columns: Vec<Column>) {
    let mut df = DataFrame::new(columns).unwrap();
    pipeline::table::write_parquet(path, &mut df).unwrap();
}

/// Write the study under `root`: `root/cases/{tube,carotid}.toml` (+ waveforms) and `root/out`.
pub fn study(root: &Path, repo: &Path) -> Fixture {
    let cases = root.join("cases");
    let out = root.join("out");
    std::fs::create_dir_all(cases.join("waveforms")).unwrap();
    for waveform in ["ica_flow_normalized.txt", "four_harmonics.txt"] {
        std::fs::copy(
            repo.join("cases/waveforms").join(waveform),
            cases.join("waveforms").join(waveform),
        )
        .unwrap();
    }
    // The study's own case files: the tube's `wave`, the rigid tube's analytic flows and the
    // carotid's rigid and flexible runs.
    for case in ["tube", "tube-flow", "carotid"] {
        std::fs::copy(
            repo.join(format!("cases/{case}.toml")),
            cases.join(format!("{case}.toml")),
        )
        .unwrap();
    }

    let p = "coarse";
    tube_tables(&out.join("tube").join(p).join("wave"));
    tube_flow_tables(&out.join("tube-flow").join(p));
    let carotid_dir = out.join("carotid").join(p);
    log(&carotid_dir.join("steady/log.parquet"), 1, 0.0, false);
    log(
        &carotid_dir.join("steady-flexible/log.parquet"),
        10,
        0.05,
        true,
    );
    indices(
        &carotid_dir.join("steady-flexible/extract/indices.parquet"),
        true,
    );
    for steady in ["steady", "steady-flexible"] {
        let d = carotid_dir.join(steady).join("extract");
        profiles(&d.join("profiles.parquet"));
        midplane(&d.join("midplane_pressure.parquet"));
    }
    for (k, (name, flexible, solver)) in TRANSIENT.into_iter().enumerate() {
        let d = carotid_dir.join(name);
        let volume = if flexible {
            Volume::Pulsing
        } else {
            Volume::Constant(RIGID_VOLUME)
        };
        log_with(&d.join("log.parquet"), 200, DT, volume, solver);
        wss(&d.join("extract/wss_history.parquet"), flexible);
        secondary(&d.join("extract/secondary.parquet"), flexible);
        indices(&d.join("extract/indices.parquet"), flexible);
        transient_profiles(&d.join("extract/profiles.parquet"), k);
        openings(&d.join("extract/openings.parquet"), k);
        surface::files(&d.join("extract"), k);
    }
    std::fs::write(
        carotid_dir.join("mesh_report.json"),
        r#"{"nodes": 52000, "regions": [{"name": "fluid", "tets": 21000}, {"name": "wall", "tets": 9000}]}"#,
    )
    .unwrap();
    Fixture { cases, out }
}

/// The lumen volume a log holds.
#[derive(Clone, Copy)]
pub enum Volume {
    Constant(f64),
    /// 6.10e-6 to 6.20e-6 m³ with the cycle.
    Pulsing,
}

/// A log with every column the solver writes (docs/solve.md): a rigid run's constant lumen
/// volume or a flexible one's pulsing, and the linear solver `direct`.
pub fn log(path: &Path, steps: usize, dt: f64, flexible: bool) {
    let volume = if flexible {
        Volume::Pulsing
    } else {
        Volume::Constant(RIGID_VOLUME)
    };
    log_with(path, steps, dt, volume, "direct");
}

/// A log whose lumen volume is `volume` and whose steps ran on `solver`.
pub fn log_with(path: &Path, steps: usize, dt: f64, volume: Volume, solver: &str) {
    let n = steps as i64;
    let step: Vec<i64> = (1..=n).collect();
    let time: Vec<f64> = step.iter().map(|&s| s as f64 * dt).collect();
    let f = |v: f64| vec![v; steps];
    let inflow = |time: &[f64]| -> Vec<f64> {
        time.iter()
            .map(|&t| 3.49e-6 * (1.0 + 0.5 * inflow_shape(t)))
            .collect()
    };
    let mut cols = vec![
        col_i("step", step),
        col_f("time", time.clone()),
        col_i("nonlinear_iterations", vec![4; steps]),
        col_i("linear_iterations", vec![60; steps]),
        col_f("first_residual", f(1e-3)),
        col_f("residual", f(1e-10)),
        col_f("assembly_seconds", f(0.4)),
        col_f("solve_seconds", f(1.1)),
        col_f("inflow", inflow(&time)),
        col_f("net_outflow", f(1e-21)),
    ];
    let pulsing = matches!(volume, Volume::Pulsing);
    cols.push(col_f("min_jacobian", f(if pulsing { 0.42 } else { 1.0 })));
    cols.push(col_i("min_jacobian_cell", vec![7; steps]));
    cols.push(col_f(
        "lumen_volume",
        time.iter()
            .map(|&t| match volume {
                Volume::Constant(v) => v,
                Volume::Pulsing => 6.15e-6 + 0.05e-6 * (2.0 * PI * t / PERIOD).sin(),
            })
            .collect(),
    ));
    cols.push(col_i(
        "interface_iterations",
        vec![if pulsing { 3 } else { 0 }; steps],
    ));
    cols.push(col_i("mesh_linear_iterations", vec![0; steps]));
    cols.push(col_s("linear_solver", vec![solver.to_string(); steps]));
    write(path, cols);
}

/// The shape of the fixture's inflow over a cycle: a systolic peak at t/T = 0.2.
pub fn inflow_shape(t: f64) -> f64 {
    let phase = (t / PERIOD).fract();
    (-((phase - 0.2) / 0.08).powi(2)).exp() - 0.2
}

/// Section A's and B's profiles at two steps of each cycle (t/T ≈ 0.03 and 0.5), peak axial
/// velocity 0.30 + 0.02 k m/s at the first for the run numbered k.
fn transient_profiles(path: &Path, k: usize) {
    let steps = [3i64, 50, 103, 150, 200];
    let (mut section, mut line, mut step, mut time, mut s_over_r, mut axial, mut inside) =
        (vec![], vec![], vec![], vec![], vec![], vec![], vec![]);
    for &n in &steps {
        let peak = if n % 100 == 3 {
            0.30 + 0.02 * k as f64
        } else {
            0.1
        };
        for sec in ["A", "B"] {
            for m in 0..=20 {
                let s = -1.0 + 2.0 * m as f64 / 20.0;
                section.push(sec.to_string());
                line.push("bifurcation".to_string());
                step.push(n);
                time.push(n as f64 * DT);
                s_over_r.push(s);
                // Peak at s = −0.5: 1 − ((s + 0.5)/1.5)² is 1 there.
                axial.push(peak * (1.0 - ((s + 0.5) / 1.5).powi(2)));
                inside.push(true);
            }
        }
    }
    let n = step.len();
    write(
        path,
        vec![
            col_s("section", section),
            col_s("line", line),
            col_i("step", step),
            col_f("time", time),
            col_f("s", s_over_r.iter().map(|s| s * 0.004).collect()),
            col_f("s_over_r", s_over_r),
            col_f("x", vec![0.0; n]),
            col_f("y", vec![0.0; n]),
            col_f("z", vec![0.0; n]),
            col_f("axial_velocity", axial),
            col_b("inside", inside),
        ],
    );
}

/// Flow and mean pressure at the three openings, every step of two cycles: the fixture's
/// inflow split 55/45, the pressure following the flow; the run numbered k damps it by 10% k.
fn openings(path: &Path, k: usize) {
    let (mut step, mut time, mut opening, mut flow, mut pressure) =
        (vec![], vec![], vec![], vec![], vec![]);
    for n in 1..=200i64 {
        let t = n as f64 * DT;
        let q = 3.49e-6 * (1.0 + 0.5 * (1.0 - 0.1 * k as f64) * inflow_shape(t));
        for (name, share, p0) in [
            ("inlet", 1.0, 1.2e4),
            ("outlet_ica", 0.55, 1.1e4),
            ("outlet_eca", 0.45, 1.1e4),
        ] {
            step.push(n);
            time.push(t);
            opening.push(name.to_string());
            flow.push(share * q);
            pressure.push(p0 * q / 3.49e-6);
        }
    }
    write(
        path,
        vec![
            col_i("step", step),
            col_f("time", time),
            col_s("opening", opening),
            col_f("flow", flow),
            col_f("mean_pressure", pressure),
        ],
    );
}

fn tube_tables(dir: &Path) {
    log(&dir.join("log.parquet"), 100, 1e-4, true);
    // A pressure step entering at z = 0 and travelling at c: a front with a ringing tail.
    let c = 9.8;
    let (mut step, mut time, mut z, mut u) = (vec![], vec![], vec![], vec![]);
    for s in 0..=100i64 {
        let t = s as f64 * 1e-4;
        for k in 0..=80 {
            let zz = 0.1 * k as f64 / 80.0;
            let front = c * t - zz;
            let v = if front > 0.0 {
                2e-5 * (1.0 + 0.3 * (-front / 0.01).exp() * (front / 0.004).sin())
            } else {
                2e-5 * (front / 0.003).exp()
            };
            step.push(s);
            time.push(t);
            z.push(zz);
            u.push(v);
        }
    }
    write(
        &dir.join("extract/wall_radial.parquet"),
        vec![
            col_i("step", step),
            col_f("time", time),
            col_f("z", z),
            col_f("radial_displacement", u.clone()),
            // The reference: the same front 5% lower.
            col_f(
                "reference_radial_displacement",
                u.iter().map(|v| 0.95 * v).collect(),
            ),
        ],
    );
    // As the extract stage writes it: five stations, then the row "fit" with the fitted
    // speeds; the reference's front 5% slower.
    let zs: Vec<f64> = (0..5).map(|s| 0.01 + 0.02 * s as f64).collect();
    let nan = f64::NAN;
    let column = |at: &dyn Fn(f64) -> f64, fit: f64| -> Vec<f64> {
        zs.iter().map(|&z| at(z)).chain([fit]).collect()
    };
    let mut names: Vec<String> = (0..5).map(|s: i64| s.to_string()).collect();
    names.push("fit".into());
    write(
        &dir.join("extract/wave_speed.parquet"),
        vec![
            col_s("station", names),
            col_f("z", column(&|z| z, nan)),
            col_f("arrival_time", column(&|z| z / c, nan)),
            col_f("speed", column(&|_| nan, c)),
            col_f("reference_arrival_time", column(&|z| z / (0.95 * c), nan)),
            col_f("reference_speed", column(&|_| nan, 0.95 * c)),
        ],
    );
}

/// The rigid tube's Poiseuille and Womersley runs: their logs, validation rows and the
/// Womersley WSS history over a period.
fn tube_flow_tables(dir: &Path) {
    log(&dir.join("poiseuille/log.parquet"), 1, 0.0, false);
    log(&dir.join("womersley/log.parquet"), 150, 0.196, false);
    let rows = |quantities: &[&str], measured: Vec<f64>, analytic: Vec<f64>| {
        let error = measured
            .iter()
            .zip(&analytic)
            .map(|(m, a)| ((m - a) / a).abs())
            .collect();
        vec![
            col_s(
                "quantity",
                quantities.iter().map(|q| q.to_string()).collect(),
            ),
            col_f("measured", measured),
            col_f("analytic", analytic),
            col_f("relative_error", error),
        ]
    };
    write(
        &dir.join("poiseuille/extract/validation.parquet"),
        rows(
            &["wss_mean_middle_third", "pressure_drop"],
            vec![0.15994, 0.63994],
            vec![0.16, 0.64],
        ),
    );
    write(
        &dir.join("womersley/extract/validation.parquet"),
        rows(
            &["wss_history_peak", "wss_history_worst_error"],
            vec![0.1002, 0.0014],
            vec![0.1, 0.1],
        ),
    );
    let time: Vec<f64> = (100..=150).map(|k| 0.196 * k as f64).collect();
    let analytic: Vec<f64> = time
        .iter()
        .map(|t| 0.05 + 0.05 * (0.64 * t).cos())
        .collect();
    let measured = analytic.iter().map(|v| v * 1.01).collect();
    write(
        &dir.join("womersley/extract/womersley_wss.parquet"),
        vec![
            col_f("time", time),
            col_f("measured", measured),
            col_f("analytic", analytic),
        ],
    );
}

fn profiles(path: &Path) {
    let (mut section, mut line, mut sr, mut u, mut inside) =
        (vec![], vec![], vec![], vec![], vec![]);
    for sec in ["A", "B"] {
        for ln in ["bifurcation", "perpendicular"] {
            for k in 0..=40 {
                let s = -1.1 + 2.2 * k as f64 / 40.0;
                let skew = if ln == "bifurcation" && sec == "A" {
                    -0.5
                } else {
                    -0.2
                };
                let inn = s.abs() <= 1.0;
                let v = if inn {
                    0.11 * (1.0 - s * s) * (1.0 + skew * s)
                } else {
                    f64::NAN
                };
                section.push(sec.to_string());
                line.push(ln.to_string());
                sr.push(s);
                u.push(v);
                inside.push(inn);
            }
        }
    }
    let n = sr.len();
    let r = 0.0035;
    write(
        path,
        vec![
            col_s("section", section),
            col_s("line", line),
            col_i("step", vec![1; n]),
            col_f("time", vec![0.0; n]),
            col_f("s", sr.iter().map(|s| s * r).collect()),
            col_f("s_over_r", sr.clone()),
            col_f("x", vec![0.0; n]),
            col_f("y", vec![0.0; n]),
            col_f("z", vec![0.0; n]),
            col_f("axial_velocity", u),
            col_b("inside", inside),
        ],
    );
}

/// A Y-shaped lumen on the mid-plane, pressure falling along it.
fn midplane(path: &Path) {
    let (mut i_, mut j_, mut a_, mut b_, mut p_, mut inside) =
        (vec![], vec![], vec![], vec![], vec![], vec![]);
    let (ni, nj) = (60i64, 40i64);
    for i in 0..ni {
        for j in 0..nj {
            let a = -0.04 + 0.12 * i as f64 / (ni - 1) as f64;
            let b = -0.02 + 0.04 * j as f64 / (nj - 1) as f64;
            let trunk = a < 0.0 && b.abs() < 0.004;
            let branch =
                a >= 0.0 && ((b - 0.45 * a).abs() < 0.0035 || (b + 0.45 * a).abs() < 0.003);
            let inn = trunk || branch;
            i_.push(i);
            j_.push(j);
            a_.push(a);
            b_.push(b);
            p_.push(if inn {
                12.0 - 100.0 * a + 200.0 * b * b
            } else {
                f64::NAN
            });
            inside.push(inn);
        }
    }
    let n = a_.len();
    write(
        path,
        vec![
            col_i("step", vec![1; n]),
            col_f("time", vec![0.0; n]),
            col_i("i", i_),
            col_i("j", j_),
            col_f("a", a_.clone()),
            col_f("b", b_.clone()),
            col_f("x", a_),
            col_f("y", b_),
            col_f("z", vec![0.0; n]),
            col_f("pressure", p_),
            col_b("inside", inside),
        ],
    );
}

fn wss(path: &Path, flexible: bool) {
    let sites = ["ica_outer_A", "ica_inner_A", "sinus_center", "apex", "cca"];
    let (mut site, mut step, mut time, mut mag, mut axial) =
        (vec![], vec![], vec![], vec![], vec![]);
    let damp = if flexible { 0.8 } else { 1.0 };
    for (k, s) in sites.iter().enumerate() {
        for n in 1..=200i64 {
            let t = n as f64 * DT;
            let phase = 2.0 * PI * t / PERIOD;
            let base = 1.5 + k as f64 * 0.5;
            let w = damp * (base * (0.6 + 0.4 * phase.sin()) - if k == 0 { 1.2 } else { 0.0 });
            site.push(s.to_string());
            step.push(n);
            time.push(t);
            mag.push(w.abs());
            axial.push(w);
        }
    }
    write(
        path,
        vec![
            col_s("site", site),
            col_i("step", step),
            col_f("time", time),
            col_f("wss_magnitude", mag),
            col_f("wss_axial", axial),
        ],
    );
}

/// Section A on a 21 × 21 grid: axial velocity skewed to the divider wall, reversed near the
/// other, and a pair of Dean vortices; section B on a grid of its own (15 × 15, narrower), as
/// the extract stage writes it, whose values interleave with A's.
fn secondary(path: &Path, flexible: bool) {
    let mut c: Vec<Vec<f64>> = vec![vec![]; 9];
    let (mut sec, mut step, mut ii, mut jj, mut inside) = (vec![], vec![], vec![], vec![], vec![]);
    for (name, r, n_grid) in [("A", 0.004, 21i64), ("B", 0.0035, 15)] {
        for n in [100i64, 103, 200, 203] {
            for i in 0..n_grid {
                for j in 0..n_grid {
                    let a = -r + 2.0 * r * i as f64 / (n_grid - 1) as f64;
                    let b = -r + 2.0 * r * j as f64 / (n_grid - 1) as f64;
                    let (x, y) = (a / r, b / r);
                    let inn = x * x + y * y <= 1.0;
                    let scale = if flexible { 0.9 } else { 1.0 };
                    let u = scale * 0.3 * (1.0 - x * x - y * y) * (1.0 - 1.2 * x);
                    let (va, vb) = (0.03 * (1.0 - y * y) * (1.0 - x * x), -0.03 * x * y * 2.0);
                    let t = n as f64 * DT;
                    for (k, v) in [t, a, b, a, b, 0.0, u, va, vb].into_iter().enumerate() {
                        c[k].push(if inn || k < 6 { v } else { f64::NAN });
                    }
                    sec.push(name.to_string());
                    step.push(n);
                    ii.push(i);
                    jj.push(j);
                    inside.push(inn);
                }
            }
        }
    }
    let mut c = c.into_iter();
    let mut next = || c.next().unwrap();
    write(
        path,
        vec![
            col_s("section", sec),
            col_i("step", step),
            col_f("time", next()),
            col_i("i", ii),
            col_i("j", jj),
            col_f("a", next()),
            col_f("b", next()),
            col_f("x", next()),
            col_f("y", next()),
            col_f("z", next()),
            col_f("axial_velocity", next()),
            col_f("secondary_a", next()),
            col_f("secondary_b", next()),
            col_b("inside", inside),
        ],
    );
}

/// Points on a Y of cylinders, low TAWSS and high OSI in the bulb.
fn indices(path: &Path, flexible: bool) {
    let mut cols: Vec<Vec<f64>> = vec![vec![]; 7];
    let mut node = vec![];
    let mut id = 0i64;
    for (ax, ay, len, rad) in [
        (-1.0, 0.0, 0.04, 0.004),
        (0.9, 0.42, 0.05, 0.0035),
        (0.9, -0.42, 0.04, 0.0025),
    ] {
        let norm = f64::hypot(ax, ay);
        let (ux, uy) = (ax / norm, ay / norm);
        for k in 0..60 {
            let s = len * k as f64 / 59.0;
            for m in 0..24 {
                let th = 2.0 * PI * m as f64 / 24.0;
                let (px, py) = (s * ux - rad * th.cos() * uy, s * uy + rad * th.cos() * ux);
                let pz = rad * th.sin();
                let bulb = (-((px - 0.01).powi(2) + (py - 0.006).powi(2)) / 4e-5).exp();
                let tawss = (if flexible { 0.85 } else { 1.0 }) * (1.5 - 1.3 * bulb);
                let osi = 0.02 + 0.4 * bulb;
                for (c, v) in cols.iter_mut().zip([
                    px,
                    py,
                    pz,
                    tawss,
                    osi,
                    1.0 / ((1.0 - 2.0 * osi) * tawss),
                    osi / tawss,
                ]) {
                    c.push(v);
                }
                node.push(id);
                id += 1;
            }
        }
    }
    let mut c = cols.into_iter();
    let mut next = || c.next().unwrap();
    write(
        path,
        vec![
            col_i("node", node),
            col_f("x", next()),
            col_f("y", next()),
            col_f("z", next()),
            col_f("tawss", next()),
            col_f("osi", next()),
            col_f("rrt", next()),
            col_f("ecap", next()),
        ],
    );
}
