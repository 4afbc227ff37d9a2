//! The figures, in the paper's order: what each reads, which instant it shows, and how.

use crate::plot::{self, Field, FieldPanel, LinePanel, Lines, Mark, Scale, Series};
use crate::table::{ReportError, Table};
use crate::{html, validation, Contents, FigureOut, Study, StudyCase, FLEXIBLE, RIGID};
use pipeline::case::{AnalyticFlow, GeometryKind};
use pipeline::signal::TimeSignal;
use std::collections::BTreeMap;
use std::path::Path;

/// The instant of the tube's wall displacement (the paper's Fig. 3: t = 8.0 ms).
pub const TUBE_INSTANT: f64 = 8.0e-3;
/// The phase of the cycle of the section-A velocity field (the paper's Fig. 10: t/T = 0.03).
pub const SECTION_A_PHASE: f64 = 0.03;
/// WSS sites of the carotid, in the order the panels show them (the extract stage's names).
pub const CAROTID_SITES: [&str; 5] = ["ica_outer_A", "ica_inner_A", "sinus_center", "apex", "cca"];

const MM: f64 = 1e3;

fn kind(c: &StudyCase) -> &'static str {
    match c.case.geometry_kind() {
        GeometryKind::Tube(_) => "tube",
        GeometryKind::Carotid(_) => "carotid",
    }
}

/// Draw every figure whose inputs exist into `dir`, noting the missing ones.
pub fn all(study: &Study, dir: &Path, out: &mut Contents) -> Result<(), ReportError> {
    for c in &study.cases {
        match kind(c) {
            "tube" => {
                tube_wall(study, c, dir, out)?;
                wave_speed(study, c, dir, out)?;
                womersley_wss(study, c, dir, out)?;
            }
            _ => {
                steady_profiles(study, c, dir, out)?;
                midplane_pressure(study, c, dir, out)?;
            }
        }
        waveforms(c, dir, out)?;
        if kind(c) == "carotid" {
            wss_histories(study, c, dir, out)?;
            section_a(study, c, dir, out)?;
            indices(study, c, dir, out)?;
        }
        validation_table(study, c, out)?;
    }
    Ok(())
}

fn save(
    figure: &impl plot::Figure,
    dir: &Path,
    name: String,
    title: String,
    caption: String,
    out: &mut Contents,
) -> Result<(), ReportError> {
    let [png, svg] = plot::render(figure, dir, &name).map_err(|e| ReportError::file(dir, e))?;
    out.figures.push(FigureOut {
        name,
        title,
        caption,
        png,
        svg,
    });
    Ok(())
}

/// The row indices of each distinct value of `key`, in first-seen order.
fn group<K: Ord + Clone>(keys: &[K]) -> BTreeMap<K, Vec<usize>> {
    let mut m: BTreeMap<K, Vec<usize>> = BTreeMap::new();
    for (i, k) in keys.iter().enumerate() {
        m.entry(k.clone()).or_default().push(i);
    }
    m
}

/// The step whose time is nearest `target` (the last step if `target` is None).
fn step_near(steps: &[i64], times: &[f64], target: Option<f64>) -> Option<(i64, f64)> {
    let pairs = steps.iter().copied().zip(times.iter().copied());
    match target {
        None => pairs.max_by_key(|p| p.0),
        Some(t) => pairs.min_by(|a, b| (a.1 - t).abs().total_cmp(&(b.1 - t).abs())),
    }
}

fn missing(out: &mut Contents, what: &str, path: &Path) {
    out.missing
        .push(format!("{what}: {} missing", path.display()));
}

/// The period of a simulation's waveforms: the longest, or None for constant conditions.
fn period(c: &StudyCase, simulation: &str) -> Option<f64> {
    let sim = c.case.simulation.get(simulation)?;
    let dir = c.file.parent().unwrap_or(Path::new(""));
    sim.boundary
        .values()
        .flat_map(|bc| [bc.velocity.as_ref().map(|v| &v.flow), bc.pressure.as_ref()])
        .flatten()
        .filter_map(|s| match TimeSignal::new(s, dir, "") {
            Ok(TimeSignal::Waveform { waveform, .. }) => Some(waveform.period()),
            _ => None,
        })
        .reduce(f64::max)
}

/// The simulations of a case whose wall moves (those a wave can be measured in).
fn flexible_simulations(c: &StudyCase) -> impl Iterator<Item = &str> {
    c.case
        .simulation
        .iter()
        .filter(|(_, s)| s.wall.elastic().is_some())
        .map(|(n, _)| n.as_str())
}

/// The tube's radial wall displacement along its length at t = 8 ms (Fig. 3).
fn tube_wall(
    study: &Study,
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    use pipeline::tables::wall_radial;
    let mut series = Vec::new();
    for name in flexible_simulations(c) {
        let path = study.simulation_dir(&c.case, name).join(wall_radial::PATH);
        let cols = [
            wall_radial::STEP,
            wall_radial::TIME,
            wall_radial::Z,
            wall_radial::RADIAL_DISPLACEMENT,
            wall_radial::REFERENCE_RADIAL_DISPLACEMENT,
        ];
        let Some(t) = Table::read(&path, &cols)? else {
            missing(out, &format!("Fig. 3, {} {name}", c.case.name), &path);
            continue;
        };
        let (steps, times) = (t.i64(wall_radial::STEP)?, t.f64(wall_radial::TIME)?);
        let Some((step, time)) = step_near(&steps, &times, Some(TUBE_INSTANT)) else {
            continue;
        };
        let z = t.f64(wall_radial::Z)?;
        let curve = |u: &[f64]| -> Vec<(f64, f64)> {
            let mut points: Vec<(f64, f64)> = (0..t.len())
                .filter(|&i| steps[i] == step && u[i].is_finite())
                .map(|i| (z[i] * MM, u[i] * 1e6))
                .collect();
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            points
        };
        let measured = curve(&t.f64(wall_radial::RADIAL_DISPLACEMENT)?);
        let reference = curve(&t.f64(wall_radial::REFERENCE_RADIAL_DISPLACEMENT)?);
        series.push(Series {
            label: format!("{name}, t = {:.2} ms", time * 1e3),
            points: measured,
            colour: series.len(),
            markers: false,
        });
        if !reference.is_empty() {
            series.push(Series {
                label: format!("{name}: axisymmetric linear reference"),
                points: reference,
                colour: series.len(),
                markers: false,
            });
        }
    }
    if series.is_empty() {
        return Ok(());
    }
    let fig = Lines {
        panels: vec![LinePanel {
            title: "Radial displacement of the outer wall".into(),
            x_label: "z [mm]".into(),
            y_label: "radial displacement [µm]".into(),
            series,
        }],
        columns: 1,
        panel_size: (900, 500),
    };
    save(
        &fig,
        dir,
        format!("fig3_{}_wall_displacement", c.case.name),
        format!("Fig. 3 — {}: radial wall displacement", c.case.name),
        format!(
            "Radial displacement of the outer wall along the tube at the step nearest t = {} ms \
             after the pressure step at the inlet (the paper's Fig. 3), with the axisymmetric \
             linear solution of the same tube where the run has one (tubewave: the wall as \
             linear elastodynamics, the fluid as potential flow).",
            TUBE_INSTANT * 1e3
        ),
        out,
    )
}

/// Arrival time of the pressure wave against position, with the analytic speeds (validation).
fn wave_speed(
    study: &Study,
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    use pipeline::tables::wave_speed;
    let Some((d, h, _)) = crate::tube_dimensions(&c.case) else {
        return Ok(());
    };
    let rho = c
        .case
        .fluid
        .map(|f| f.density)
        .unwrap_or(validation::PAPER_DENSITY);
    for name in flexible_simulations(c) {
        let wall = c.case.simulation[name].wall.elastic().expect("flexible");
        let (e, nu) = (wall.youngs_modulus, wall.poisson_ratio);
        let analytic = analytic::wave_speed::wave_speeds(d, h, e, nu, rho);
        let path = study.simulation_dir(&c.case, name).join(wave_speed::PATH);
        let columns = [
            wave_speed::STATION,
            wave_speed::Z,
            wave_speed::ARRIVAL_TIME,
            wave_speed::SPEED,
            wave_speed::REFERENCE_ARRIVAL_TIME,
            wave_speed::REFERENCE_SPEED,
        ];
        let Some(t) = Table::read(&path, &columns)? else {
            missing(out, &format!("wave speed, {} {name}", c.case.name), &path);
            continue;
        };
        let (z, ta, speed) = (
            t.f64(wave_speed::Z)?,
            t.f64(wave_speed::ARRIVAL_TIME)?,
            t.f64(wave_speed::SPEED)?,
        );
        let (ref_ta, ref_speed) = (
            t.f64(wave_speed::REFERENCE_ARRIVAL_TIME)?,
            t.f64(wave_speed::REFERENCE_SPEED)?,
        );
        let stations = t
            .i64(wave_speed::STATION)
            .map(|s| s.iter().map(|v| v.to_string()).collect());
        let stations: Vec<String> = stations.or_else(|_| t.str(wave_speed::STATION))?;
        // The extract stage's least-squares fits are its row "fit".
        let fit_row = stations.iter().position(|s| s == wave_speed::FIT);
        let fitted = fit_row.map(|i| speed[i]).filter(|v| v.is_finite());
        let reference = fit_row.map(|i| ref_speed[i]).filter(|v| v.is_finite());
        let at_stations = |a: &[f64]| -> Vec<(f64, f64)> {
            (0..t.len())
                .filter(|&i| Some(i) != fit_row && z[i].is_finite() && a[i].is_finite())
                .map(|i| (z[i], a[i]))
                .collect()
        };
        let (pts, ref_pts) = (at_stations(&ta), at_stations(&ref_ta));
        for i in 0..t.len() {
            let fit = Some(i) == fit_row;
            out.wave_speeds.push(html::WaveSpeedRow {
                simulation: format!("{} {name}", c.case.name),
                station: if fit {
                    "fit (all stations)".into()
                } else {
                    stations[i].clone()
                },
                z: z[i],
                arrival_time: ta[i],
                reference_arrival_time: ref_ta[i],
                speed: speed[i],
                reference_speed: ref_speed[i],
            });
        }
        if let Some(r) = reference {
            out.validation.push(html::ValidationRow {
                source: format!("{} {name}", c.case.name),
                quantity: "wave front (half-peak) speed vs the axisymmetric linear solution of \
                           this tube, same stations [m/s]"
                    .into(),
                measured: fitted.unwrap_or(f64::NAN),
                analytic: r,
                relative_error: fitted.map_or(f64::NAN, |m| (m - r) / r),
            });
        }
        out.validation
            .extend(analytic.iter().map(|a| html::ValidationRow {
                source: format!("{} {name}", c.case.name),
                quantity: format!("wave speed vs {} {} [m/s]", a.name, a.formula),
                measured: fitted.unwrap_or(f64::NAN),
                analytic: a.speed,
                relative_error: fitted.map_or(f64::NAN, |m| (m - a.speed) / a.speed),
            }));
        // Lines through the stations' centroid with each analytic slope.
        let n = pts.len().max(1) as f64;
        let (zc, tc) = (
            pts.iter().map(|p| p.0).sum::<f64>() / n,
            pts.iter().map(|p| p.1).sum::<f64>() / n,
        );
        let (z0, z1) = plot::range(z.iter().copied()).unwrap_or((0.0, 0.1));
        let mut series: Vec<Series> = analytic
            .iter()
            .enumerate()
            .map(|(k, a)| Series {
                label: format!("{} {:.2} m/s", a.name, a.speed),
                points: [z0, z1]
                    .iter()
                    .map(|&zz| (zz * MM, (tc + (zz - zc) / a.speed) * 1e3))
                    .collect(),
                colour: k + 1,
                markers: false,
            })
            .collect();
        if !ref_pts.is_empty() {
            series.push(Series {
                label: match reference {
                    Some(f) => format!("axisymmetric reference (fit {f:.2} m/s)"),
                    None => "axisymmetric reference".into(),
                },
                points: ref_pts.iter().map(|p| (p.0 * MM, p.1 * 1e3)).collect(),
                colour: analytic.len() + 1,
                markers: true,
            });
        }
        series.push(Series {
            label: match fitted {
                Some(f) => format!("measured (fit {f:.2} m/s)"),
                None => "measured".into(),
            },
            points: pts.iter().map(|p| (p.0 * MM, p.1 * 1e3)).collect(),
            colour: 0,
            markers: true,
        });
        let fig = Lines {
            panels: vec![LinePanel {
                title: "Arrival of the pressure wave".into(),
                x_label: "z [mm]".into(),
                y_label: "arrival time [ms]".into(),
                series,
            }],
            columns: 1,
            panel_size: (900, 500),
        };
        save(
            &fig,
            dir,
            format!("validation_{}_{name}_wave_speed", c.case.name),
            format!("Validation — {} {name}: pulse wave speed", c.case.name),
            format!(
                "Arrival time of the pressure wave at each station against the analytic speeds \
                 of a tube of D = {:.1} mm, h = {:.1} mm, E = {:.1} MPa, ν = {}, ρ = {rho} kg/m³ \
                 (the wall's material is the paper's, Sec. 3).",
                d * MM,
                h * MM,
                e / 1e6,
                nu
            ),
            out,
        )?;
    }
    Ok(())
}

/// The steady simulations of a case (no [time]), by name.
fn steady(c: &StudyCase) -> Vec<&String> {
    c.case
        .simulation
        .iter()
        .filter(|(_, s)| s.time.is_none())
        .map(|(n, _)| n)
        .collect()
}

/// Axial velocity across sections A and B of the steady case, both lines (Fig. 5).
fn steady_profiles(
    study: &Study,
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    use pipeline::tables::profiles;
    for name in steady(c) {
        let path = study.simulation_dir(&c.case, name).join(profiles::PATH);
        let cols = [
            profiles::SECTION,
            profiles::LINE,
            profiles::STEP,
            profiles::TIME,
            profiles::S,
            profiles::S_OVER_R,
            profiles::AXIAL_VELOCITY,
            profiles::INSIDE,
        ];
        let Some(t) = Table::read(&path, &cols)? else {
            missing(out, &format!("Fig. 5, {} {name}", c.case.name), &path);
            continue;
        };
        let (section, line, steps) = (
            t.str(profiles::SECTION)?,
            t.str(profiles::LINE)?,
            t.i64(profiles::STEP)?,
        );
        let (sr, u, inside) = (
            t.f64(profiles::S_OVER_R)?,
            t.f64(profiles::AXIAL_VELOCITY)?,
            t.flag(profiles::INSIDE)?,
        );
        let last = steps.iter().copied().max().unwrap_or(0);
        let mut panels = Vec::new();
        for sec in ["A", "B"] {
            let mut series = Vec::new();
            for (k, ln) in ["bifurcation", "perpendicular"].iter().enumerate() {
                let mut points: Vec<(f64, f64)> = (0..t.len())
                    .filter(|&i| {
                        section[i] == sec && line[i] == *ln && steps[i] == last && inside[i]
                    })
                    .map(|i| (sr[i], u[i]))
                    .collect();
                points.sort_by(|a, b| a.0.total_cmp(&b.0));
                if !points.is_empty() {
                    series.push(Series {
                        label: match *ln {
                            "bifurcation" => "bifurcation plane (divider → non-divider)".into(),
                            _ => "perpendicular".into(),
                        },
                        points,
                        colour: k,
                        markers: false,
                    });
                }
            }
            if !series.is_empty() {
                panels.push(LinePanel {
                    title: format!("Section {sec}"),
                    x_label: "s / R".into(),
                    y_label: "axial velocity [m/s]".into(),
                    series,
                });
            }
        }
        if panels.is_empty() {
            continue;
        }
        save(
            &Lines {
                panels,
                columns: 2,
                panel_size: (640, 460),
            },
            dir,
            format!("fig5_{}_{name}_profiles", c.case.name),
            format!(
                "Fig. 5 — {} {name}: axial velocity at sections A and B",
                c.case.name
            ),
            "Axial velocity along the line in the bifurcation plane, from the divider wall \
             (s/R = −1) to the non-divider wall (s/R = 1), and along the perpendicular line, \
             at sections A and B (2 and 5 CCA radii downstream of the apex); the last step."
                .into(),
            out,
        )?;
    }
    Ok(())
}

/// The spacing of a regular grid's coordinate over `rows` (one grid: sections A and B each
/// have their own, whose values interleave): the smallest gap between distinct values.
fn spacing(values: &[f64], rows: &[usize]) -> f64 {
    let mut v: Vec<f64> = rows
        .iter()
        .map(|&i| values[i])
        .filter(|x| x.is_finite())
        .collect();
    v.sort_by(f64::total_cmp);
    let extent = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let gap = v
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| *d > 1e-9 * extent)
        .fold(f64::INFINITY, f64::min);
    if gap.is_finite() {
        gap
    } else {
        // A single row or column of samples: a cell a tenth of the extent stays visible.
        0.1 * extent.max(1e-3)
    }
}

/// Pressure on the bifurcation's mid-plane, steady flow (Fig. 6).
fn midplane_pressure(
    study: &Study,
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    use pipeline::tables::midplane_pressure;
    for name in steady(c) {
        let path = study
            .simulation_dir(&c.case, name)
            .join(midplane_pressure::PATH);
        let cols = [
            midplane_pressure::STEP,
            midplane_pressure::TIME,
            midplane_pressure::I,
            midplane_pressure::J,
            midplane_pressure::A,
            midplane_pressure::B,
            midplane_pressure::PRESSURE,
            midplane_pressure::INSIDE,
        ];
        let Some(t) = Table::read(&path, &cols)? else {
            missing(out, &format!("Fig. 6, {} {name}", c.case.name), &path);
            continue;
        };
        let steps = t.i64(midplane_pressure::STEP)?;
        let (a, b, p, inside) = (
            t.f64(midplane_pressure::A)?,
            t.f64(midplane_pressure::B)?,
            t.f64(midplane_pressure::PRESSURE)?,
            t.flag(midplane_pressure::INSIDE)?,
        );
        let last = steps.iter().copied().max().unwrap_or(0);
        let rows: Vec<usize> = (0..t.len())
            .filter(|&i| steps[i] == last && inside[i] && p[i].is_finite())
            .collect();
        if rows.is_empty() {
            continue;
        }
        let grid: Vec<usize> = (0..t.len()).filter(|&i| steps[i] == last).collect();
        let (da, db) = (spacing(&a, &grid) * MM, spacing(&b, &grid) * MM);
        let fig = Field {
            panels: vec![FieldPanel {
                title: format!("{name}: pressure on the mid-plane"),
                points: rows.iter().map(|&i| (a[i] * MM, b[i] * MM, p[i])).collect(),
                arrows: vec![],
            }],
            columns: 1,
            panel_size: (900, 620),
            x_label: "a [mm]".into(),
            y_label: "b [mm]".into(),
            value_label: "pressure [Pa]".into(),
            mark: Mark::Cell(da, db),
            scale: Scale::Sequential,
        };
        save(
            &fig,
            dir,
            format!("fig6_{}_{name}_midplane_pressure", c.case.name),
            format!("Fig. 6 — {} {name}: mid-plane pressure", c.case.name),
            "Pressure on the plane of the bifurcation (z = 0), sampled on a grid; cells outside \
             the lumen are blank. The adverse gradient into the widening sinus is what slows the \
             flow near the non-divider wall."
                .into(),
            out,
        )?;
    }
    Ok(())
}

/// The imposed waveforms over one period (Fig. 7), from the case files as the solver reads
/// them: pressures in one panel, flow rates in the other.
fn waveforms(c: &StudyCase, dir: &Path, out: &mut Contents) -> Result<(), ReportError> {
    let case_dir = c.file.parent().unwrap_or(Path::new(""));
    // One curve per distinct condition: the rigid and flexible runs share theirs.
    let mut pressure: BTreeMap<String, (String, TimeSignal)> = BTreeMap::new();
    let mut flow: BTreeMap<String, (String, TimeSignal)> = BTreeMap::new();
    let mut t_end: f64 = 0.0;
    for (name, sim) in &c.case.simulation {
        if sim.time.is_none() {
            continue;
        }
        let mut any_waveform = false;
        let mut here = Vec::new();
        for (opening, bc) in &sim.boundary {
            let (signal, is_pressure) = match (&bc.velocity, &bc.pressure) {
                (Some(v), _) => (&v.flow, false),
                (None, Some(p)) => (p, true),
                _ => continue,
            };
            let field = format!("simulation.{name}.boundary.{opening}");
            let ts = TimeSignal::new(signal, case_dir, &field)
                .map_err(|e| ReportError::file(&c.file, e))?;
            if let TimeSignal::Waveform { waveform, .. } = &ts {
                any_waveform = true;
                t_end = t_end.max(waveform.period());
            }
            here.push((opening.clone(), is_pressure, format!("{signal:?}"), ts));
        }
        if !any_waveform {
            continue;
        }
        for (opening, is_pressure, key, ts) in here {
            let map = if is_pressure {
                &mut pressure
            } else {
                &mut flow
            };
            map.entry(format!("{opening} {key}"))
                .or_insert((opening, ts));
        }
    }
    if t_end == 0.0 {
        return Ok(());
    }
    let n = 400;
    let curve = |ts: &TimeSignal, scale: f64| -> Vec<(f64, f64)> {
        (0..=n)
            .map(|k| {
                let t = t_end * k as f64 / n as f64;
                (t, scale * ts.value(t))
            })
            .collect()
    };
    let mut panels = Vec::new();
    for (title, y_label, map, scale) in [
        ("Pressure", "pressure [Pa]", &pressure, 1.0),
        ("Flow rate", "flow rate [mL/s]", &flow, 1e6),
    ] {
        if map.is_empty() {
            continue;
        }
        panels.push(LinePanel {
            title: title.into(),
            x_label: "t [s]".into(),
            y_label: y_label.into(),
            series: map
                .values()
                .enumerate()
                .map(|(k, (opening, ts))| Series {
                    label: opening.clone(),
                    points: curve(ts, scale),
                    colour: k,
                    markers: false,
                })
                .collect(),
        });
    }
    save(
        &Lines {
            panels,
            columns: 2,
            panel_size: (640, 460),
        },
        dir,
        format!("fig7_{}_waveforms", c.case.name),
        format!("Fig. 7 — {}: imposed waveforms", c.case.name),
        "The pressure and flow rates imposed on the openings over one period, s·w(t) + o as the \
         case file gives them (flow rates positive downstream)."
            .into(),
        out,
    )
}

/// A simulation's time axis over its last cycle as t/T, or its times when it has no period.
fn cycle_axis(times: &[f64], period: Option<f64>) -> (Vec<f64>, f64, String) {
    let end = times.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    match period {
        Some(p) if end >= p => {
            let start = end - p;
            (
                times.iter().map(|t| (t - start) / p).collect(),
                start,
                "t / T (last cycle)".into(),
            )
        }
        _ => (times.to_vec(), 0.0, "t [s]".into()),
    }
}

/// The pulsatile runs the paper compares: rigid and flexible, whichever exist in the case.
fn compared(c: &StudyCase) -> Vec<&'static str> {
    [RIGID, FLEXIBLE]
        .into_iter()
        .filter(|n| c.case.simulation.contains_key(*n))
        .collect()
}

/// " Mean over the cycle: rigid 0.410 Pa, flexible 0.360 Pa (-12%)." for the series of one
/// panel (the trapezoidal mean of each), empty without points.
fn cycle_means(series: &[Series]) -> String {
    let means: Vec<(&str, f64)> = series
        .iter()
        .filter(|s| s.points.len() > 1)
        .map(|s| {
            let (t0, t1) = (s.points[0].0, s.points[s.points.len() - 1].0);
            let area: f64 = s
                .points
                .windows(2)
                .map(|w| 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0))
                .sum();
            (s.label.as_str(), area / (t1 - t0))
        })
        .filter(|(_, m)| m.is_finite())
        .collect();
    if means.is_empty() {
        return String::new();
    }
    let listed: Vec<String> = means
        .iter()
        .map(|(l, m)| format!("{l} {m:.3} Pa"))
        .collect();
    let change = match means.as_slice() {
        [(_, a), (_, b)] if *a != 0.0 => format!(" ({:+.0}%)", 100.0 * (b - a) / a.abs()),
        _ => String::new(),
    };
    format!(" Mean over the cycle: {}{change}.", listed.join(", "))
}

/// WSS histories at the sinus sites, rigid beside flexible (Figs. 8 and 9).
fn wss_histories(
    study: &Study,
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    use pipeline::tables::wss_history;
    let mut per_site: BTreeMap<&str, Vec<Series>> = BTreeMap::new();
    let mut x_label = String::from("t [s]");
    for (k, name) in compared(c).into_iter().enumerate() {
        let path = study.simulation_dir(&c.case, name).join(wss_history::PATH);
        let cols = [
            wss_history::SITE,
            wss_history::STEP,
            wss_history::TIME,
            wss_history::WSS_MAGNITUDE,
            wss_history::WSS_AXIAL,
        ];
        let Some(t) = Table::read(&path, &cols)? else {
            missing(out, &format!("Figs. 8–9, {} {name}", c.case.name), &path);
            continue;
        };
        let (site, time, wss) = (
            t.str(wss_history::SITE)?,
            t.f64(wss_history::TIME)?,
            t.f64(wss_history::WSS_AXIAL)?,
        );
        let (x, start, label) = cycle_axis(&time, period(c, name));
        x_label = label;
        let groups = group(&site);
        for s in CAROTID_SITES {
            let Some(rows) = groups.get(s) else { continue };
            let mut points: Vec<(f64, f64)> = rows
                .iter()
                .filter(|&&i| time[i] >= start - 1e-12)
                .map(|&i| (x[i], wss[i]))
                .collect();
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            per_site.entry(s).or_default().push(Series {
                label: name.into(),
                points,
                colour: k,
                markers: false,
            });
        }
    }
    if per_site.is_empty() {
        return Ok(());
    }
    let title = |s: &str| match s {
        "ica_outer_A" => "ICA outer (non-divider) wall, section A",
        "ica_inner_A" => "ICA inner (divider) wall, section A",
        "sinus_center" => "Centre of the sinus",
        "apex" => "Apex",
        "cca" => "CCA",
        _ => "",
    };
    let y_label = "axial WSS [Pa]";
    let panels: Vec<LinePanel> = CAROTID_SITES
        .iter()
        .filter_map(|s| {
            per_site.remove(s).map(|series| LinePanel {
                title: title(s).into(),
                x_label: x_label.clone(),
                y_label: y_label.into(),
                series,
            })
        })
        .collect();
    let sinus = panels.iter().position(|p| p.title == title("sinus_center"));
    let caption = "Axial component of the wall shear stress (along the vessel, negative where the \
                   near-wall flow reverses) at the named sites over the last cycle.";
    if let Some(i) = sinus {
        let p = &panels[i];
        let single = LinePanel {
            title: p.title.clone(),
            x_label: p.x_label.clone(),
            y_label: p.y_label.clone(),
            series: p
                .series
                .iter()
                .map(|s| Series {
                    label: s.label.clone(),
                    points: s.points.clone(),
                    colour: s.colour,
                    markers: false,
                })
                .collect(),
        };
        save(
            &Lines {
                panels: vec![single],
                columns: 1,
                panel_size: (900, 500),
            },
            dir,
            format!("fig9_{}_wss_sinus", c.case.name),
            format!("Fig. 9 — {}: WSS at the centre of the sinus", c.case.name),
            format!("{caption}{}", cycle_means(&p.series)),
            out,
        )?;
    }
    save(
        &Lines {
            panels,
            columns: 2,
            panel_size: (640, 400),
        },
        dir,
        format!("fig8_{}_wss_histories", c.case.name),
        format!("Fig. 8 — {}: WSS histories at the sinus sites", c.case.name),
        caption.into(),
        out,
    )
}

/// Axial velocity with secondary-velocity arrows at section A, at one instant, rigid beside
/// flexible (Fig. 10).
fn section_a(
    study: &Study,
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    use pipeline::tables::secondary;
    let mut panels = Vec::new();
    let mut cell = (0.0, 0.0);
    let mut phase_text = String::new();
    for name in compared(c) {
        let path = study.simulation_dir(&c.case, name).join(secondary::PATH);
        let cols = [
            secondary::SECTION,
            secondary::STEP,
            secondary::TIME,
            secondary::I,
            secondary::J,
            secondary::A,
            secondary::B,
            secondary::AXIAL_VELOCITY,
            secondary::SECONDARY_A,
            secondary::SECONDARY_B,
            secondary::INSIDE,
        ];
        let Some(t) = Table::read(&path, &cols)? else {
            missing(out, &format!("Fig. 10, {} {name}", c.case.name), &path);
            continue;
        };
        let (section, steps, time) = (
            t.str(secondary::SECTION)?,
            t.i64(secondary::STEP)?,
            t.f64(secondary::TIME)?,
        );
        let (i_idx, j_idx) = (t.i64(secondary::I)?, t.i64(secondary::J)?);
        let (a, b) = (t.f64(secondary::A)?, t.f64(secondary::B)?);
        let (u, va, vb, inside) = (
            t.f64(secondary::AXIAL_VELOCITY)?,
            t.f64(secondary::SECONDARY_A)?,
            t.f64(secondary::SECONDARY_B)?,
            t.flag(secondary::INSIDE)?,
        );
        let rows: Vec<usize> = (0..t.len()).filter(|&i| section[i] == "A").collect();
        if rows.is_empty() {
            continue;
        }
        // Each run at the same phase, t/T = 0.03 into its own last cycle: the runs may cover
        // different cycles (the flexible one starts where the rigid one ends).
        let ts: Vec<f64> = rows.iter().map(|&i| time[i]).collect();
        let end = ts.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let instant = Some(match period(c, name) {
            Some(p) if end >= p => {
                phase_text = format!("t/T = {SECTION_A_PHASE} of each run's last cycle");
                end - p + SECTION_A_PHASE * p
            }
            _ => {
                phase_text = "the last step".into();
                end
            }
        });
        let rs: Vec<i64> = rows.iter().map(|&i| steps[i]).collect();
        let Some((step, at)) = step_near(&rs, &ts, instant) else {
            continue;
        };
        let chosen: Vec<usize> = rows
            .iter()
            .copied()
            .filter(|&i| steps[i] == step && inside[i])
            .collect();
        let grid: Vec<usize> = rows.iter().copied().filter(|&i| steps[i] == step).collect();
        cell = (spacing(&a, &grid) * MM, spacing(&b, &grid) * MM);
        // Every other grid point carries an arrow on a fine grid, so arrows stay readable.
        let n_i = chosen.iter().map(|&i| i_idx[i]).max().unwrap_or(0) + 1;
        let stride = if n_i > 24 { 2 } else { 1 };
        let vmax = chosen
            .iter()
            .map(|&i| va[i].hypot(vb[i]))
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        let arrow_scale = if vmax > 0.0 {
            1.8 * stride as f64 * cell.0.min(cell.1) / vmax
        } else {
            0.0
        };
        panels.push(FieldPanel {
            title: format!("{name}, t = {at:.3} s"),
            points: chosen
                .iter()
                .map(|&i| (a[i] * MM, b[i] * MM, u[i]))
                .collect(),
            arrows: chosen
                .iter()
                .filter(|&&i| i_idx[i] % stride == 0 && j_idx[i] % stride == 0)
                .filter(|&&i| va[i].is_finite() && vb[i].is_finite())
                .map(|&i| {
                    (
                        a[i] * MM,
                        b[i] * MM,
                        va[i] * arrow_scale,
                        vb[i] * arrow_scale,
                    )
                })
                .collect(),
        });
    }
    if panels.is_empty() {
        return Ok(());
    }
    let columns = panels.len();
    save(
        &Field {
            panels,
            columns,
            panel_size: (560, 560),
            x_label: "a [mm] (divider → non-divider)".into(),
            y_label: "b [mm]".into(),
            value_label: "axial velocity [m/s]".into(),
            mark: Mark::Cell(cell.0, cell.1),
            scale: Scale::Diverging,
        },
        dir,
        format!("fig10_{}_section_A", c.case.name),
        format!(
            "Fig. 10 — {}: axial and secondary velocity at section A",
            c.case.name
        ),
        format!(
            "Axial velocity (colour; blue is reversed flow) and the in-plane secondary velocity \
             (arrows, scaled to each panel's largest) at section A, at {phase_text}."
        ),
        out,
    )
}

/// TAWSS and OSI on the wall, projected on the bifurcation plane from both sides.
fn indices(
    study: &Study,
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    use pipeline::tables::indices;
    let names: Vec<&String> = c
        .case
        .simulation
        .iter()
        .filter(|(_, s)| s.time.is_some())
        .map(|(n, _)| n)
        .collect();
    let mut tables = Vec::new();
    for name in names {
        let path = study.simulation_dir(&c.case, name).join(indices::PATH);
        let cols = [
            indices::NODE,
            indices::X,
            indices::Y,
            indices::Z,
            indices::TAWSS,
            indices::OSI,
            indices::RRT,
            indices::ECAP,
        ];
        match Table::read(&path, &cols)? {
            Some(t) => tables.push((name.clone(), t)),
            None => missing(
                out,
                &format!("TAWSS/OSI map, {} {name}", c.case.name),
                &path,
            ),
        }
    }
    if tables.is_empty() {
        return Ok(());
    }
    for (column, label, scale) in [
        (indices::TAWSS, "TAWSS [Pa]", Scale::Sequential),
        (indices::OSI, "OSI", Scale::Sequential),
    ] {
        let mut panels = Vec::new();
        for (name, t) in &tables {
            let (x, y, z, v) = (
                t.f64(indices::X)?,
                t.f64(indices::Y)?,
                t.f64(indices::Z)?,
                t.f64(column)?,
            );
            // Front (seen from +z): nearest drawn last. Back (seen from −z): mirrored in x so
            // that it reads as seen from behind.
            let mut front: Vec<usize> = (0..t.len()).filter(|&i| z[i] >= 0.0).collect();
            front.sort_by(|&p, &q| z[p].total_cmp(&z[q]));
            let mut back: Vec<usize> = (0..t.len()).filter(|&i| z[i] < 0.0).collect();
            back.sort_by(|&p, &q| z[q].total_cmp(&z[p]));
            panels.push(FieldPanel {
                title: format!("{name}, front (z ≥ 0)"),
                points: front
                    .iter()
                    .map(|&i| (x[i] * MM, y[i] * MM, v[i]))
                    .collect(),
                arrows: vec![],
            });
            panels.push(FieldPanel {
                title: format!("{name}, back (z < 0, mirrored)"),
                points: back
                    .iter()
                    .map(|&i| (-x[i] * MM, y[i] * MM, v[i]))
                    .collect(),
                arrows: vec![],
            });
        }
        save(
            &Field {
                panels,
                columns: 2,
                panel_size: (560, 480),
                x_label: "x [mm]".into(),
                y_label: "y [mm]".into(),
                value_label: label.into(),
                mark: Mark::Dot(2),
                scale,
            },
            dir,
            format!("indices_{}_{column}", c.case.name),
            format!(
                "{} — {}: {label} on the wall",
                column.to_uppercase(),
                c.case.name
            ),
            "The wall's nodes projected on the bifurcation plane (z = 0), front and back halves \
             side by side, coloured by the index over the last cycle."
                .into(),
            out,
        )?;
    }
    Ok(())
}

/// The mean WSS over the tube's middle third against the Womersley solution over the last
/// period, for each simulation with a Womersley inlet (validation).
fn womersley_wss(
    study: &Study,
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    use pipeline::tables::womersley_wss;
    for (name, sim) in &c.case.simulation {
        let Some(AnalyticFlow::Womersley(_)) = sim.analytic_flow() else {
            continue;
        };
        let path = study
            .simulation_dir(&c.case, name)
            .join(womersley_wss::PATH);
        let Some(t) = Table::read(
            &path,
            &[
                womersley_wss::TIME,
                womersley_wss::MEASURED,
                womersley_wss::ANALYTIC,
            ],
        )?
        else {
            missing(
                out,
                &format!("Womersley WSS, {} {name}", c.case.name),
                &path,
            );
            continue;
        };
        let (time, measured, analytic) = (
            t.f64(womersley_wss::TIME)?,
            t.f64(womersley_wss::MEASURED)?,
            t.f64(womersley_wss::ANALYTIC)?,
        );
        let Some(&t0) = time.first() else {
            continue;
        };
        let curve = |v: &[f64]| -> Vec<(f64, f64)> {
            time.iter().zip(v).map(|(t, v)| (t - t0, *v)).collect()
        };
        let peak = analytic.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = measured
            .iter()
            .zip(&analytic)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        let fig = Lines {
            panels: vec![LinePanel {
                title: "Mean axial WSS over the middle third".into(),
                x_label: format!("time into the last period, from t = {t0:.3} s [s]"),
                y_label: "WSS [Pa]".into(),
                series: vec![
                    Series {
                        label: "Womersley (Bessel functions)".into(),
                        points: curve(&analytic),
                        colour: 1,
                        markers: false,
                    },
                    Series {
                        label: "computed".into(),
                        points: curve(&measured),
                        colour: 0,
                        markers: true,
                    },
                ],
            }],
            columns: 1,
            panel_size: (900, 500),
        };
        save(
            &fig,
            dir,
            format!("validation_{}_{name}_womersley_wss", c.case.name),
            format!(
                "Validation — {} {name}: Womersley wall shear stress",
                c.case.name
            ),
            format!(
                "Axial wall shear stress averaged over the middle third of the lumen at each step \
                 of the last period, against the Womersley solution of the inlet's flow rate; \
                 worst difference {:.2}% of the analytic peak {:.4} Pa.",
                100.0 * worst / peak,
                peak
            ),
            out,
        )?;
    }
    Ok(())
}

/// Poiseuille, Womersley and other checks the extract stage measured against analytic values.
fn validation_table(study: &Study, c: &StudyCase, out: &mut Contents) -> Result<(), ReportError> {
    use pipeline::tables::validation as validation_table;
    for name in c.case.simulation.keys() {
        let path = study
            .simulation_dir(&c.case, name)
            .join(validation_table::PATH);
        let cols = [
            validation_table::QUANTITY,
            validation_table::MEASURED,
            validation_table::ANALYTIC,
            validation_table::RELATIVE_ERROR,
        ];
        let Some(t) = Table::read(&path, &cols)? else {
            if kind(c) == "tube" && c.case.simulation[name].analytic_flow().is_some() {
                missing(out, &format!("validation, {} {name}", c.case.name), &path);
            }
            continue;
        };
        let (q, m, a, e) = (
            t.str(validation_table::QUANTITY)?,
            t.f64(validation_table::MEASURED)?,
            t.f64(validation_table::ANALYTIC)?,
            t.f64(validation_table::RELATIVE_ERROR)?,
        );
        for i in 0..t.len() {
            out.validation.push(html::ValidationRow {
                source: format!("{} {name}", c.case.name),
                quantity: validation::label(&q[i]).to_string(),
                measured: m[i],
                analytic: a[i],
                relative_error: e[i],
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cycle_means_are_trapezoidal_over_unequal_steps() {
        let series = |label: &str, points: Vec<(f64, f64)>| Series {
            label: label.into(),
            points,
            colour: 0,
            markers: false,
        };
        // The rule is exact for a ramp (0 → 2 averages 1) and a constant on uneven steps.
        let rigid = series("rigid", vec![(0.0, 0.0), (0.5, 1.0), (1.0, 2.0)]);
        let flexible = series("flexible", vec![(0.0, 0.5), (0.2, 0.5), (1.0, 0.5)]);
        assert_eq!(
            cycle_means(&[rigid, flexible]),
            " Mean over the cycle: rigid 1.000 Pa, flexible 0.500 Pa (-50%)."
        );
        assert_eq!(cycle_means(&[]), "");
    }

    #[test]
    fn the_last_cycle_is_read_as_a_phase() {
        let (x, start, _) = cycle_axis(&[0.0, 0.5, 1.0, 1.5, 2.0], Some(1.0));
        assert_eq!(start, 1.0);
        assert_eq!(x, vec![-1.0, -0.5, 0.0, 0.5, 1.0]);
    }
}
