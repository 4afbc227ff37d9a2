//! The extraction stage: from a simulation's field VTUs to the quantities a study reads —
//! wall shear stress on the lumen per output step, the time-averaged indices of the last
//! cycle, velocity profiles and secondary flow in the sidecar's sections, WSS histories at
//! named sites, the pressure on the bifurcation plane, flows and pressures at the openings, and
//! for the tube the wall's radial motion, the wave speed and the errors against analytic flows.
//! Outputs and columns: docs/extract.md.
//!
//! Everything is computed before anything is written, into a temporary folder renamed to
//! `extract/` at the end: a failed extraction leaves no partial output.

// Index loops over nodes and components read like the formulas; iterator chains would not.
#![allow(clippy::needless_range_loop)]

pub mod fields;
pub mod indices;
pub mod locate;
pub mod openings;
pub mod sample;
pub mod sites;
pub mod surface;
pub mod table;
pub mod tube;
pub mod wss;

use fields::{output_steps, OutputStep, Snapshot};
use locate::{Location, Locator};
use nalgebra::Vector3;
use pipeline::case::{AnalyticFlow, Case, GeometryKind, Signal};
use pipeline::mesh::{Point, Region, SurfaceTag, TaggedMesh};
use pipeline::sidecar::Sidecar;
use pipeline::tables;
use pipeline::vtu::Field;
use rayon::prelude::*;
use sample::Frame;
use analytic::womersley::Womersley;
use analytic::{poiseuille, tube_wave};
use pipeline::signal::TimeSignal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use surface::{Recovery, WallShearRecovery};
use table::{Table, Value};
use tube::TubeAxis;
use Value::{B, F, S, U};

/// A failure, as one line naming the file (and the field) at fault.
#[derive(Debug, thiserror::Error)]
pub enum ExtractError {
    #[error("{path}: {message}")]
    Input { path: String, message: String },
    #[error("{path}: cannot write: {message}")]
    Output { path: String, message: String },
    #[error("{0}")]
    Other(String),
}

impl ExtractError {
    pub fn input(path: &Path, message: impl Into<String>) -> ExtractError {
        ExtractError::Input {
            path: path.display().to_string(),
            message: message.into(),
        }
    }

    fn output(path: &Path, message: impl ToString) -> ExtractError {
        ExtractError::Output {
            path: path.display().to_string(),
            message: message.to_string(),
        }
    }
}

/// Where an extraction reads.
#[derive(Debug, Clone)]
pub struct ExtractPaths {
    /// The case file's folder (waveform files are relative to it).
    pub case_file_dir: PathBuf,
    /// The geometry stage's folder (`geometry.json`).
    pub geometry_dir: PathBuf,
    /// The mesh stage's folder (`mesh.vtu`, `boundary.vtu`).
    pub mesh_dir: PathBuf,
    /// The simulation's output folder; the extraction writes `extract/` in it.
    pub sim_dir: PathBuf,
}

#[derive(Debug, Clone, Copy, Default)]
pub struct Options {
    pub recovery: Recovery,
    /// No progress lines.
    pub quiet: bool,
}

/// What an extraction reports.
#[derive(Debug, Clone)]
pub struct Summary {
    pub steps: usize,
    /// Steps of the last cycle the indices average over.
    pub cycle_steps: usize,
    pub moving: bool,
    pub seconds: f64,
    pub out_dir: PathBuf,
}

/// Everything sampled that depends only on the geometry of a step: the mesh at the step's
/// positions and where each sample point is.
struct Placement {
    mesh: TaggedMesh,
    profiles: Vec<Option<Location>>,
    secondary: Vec<Option<Location>>,
    midplane: Vec<Option<Location>>,
}

/// A sample point of a section's line or grid.
struct SectionPoint {
    section: String,
    line: &'static str,
    i: usize,
    j: usize,
    a: f64,
    b: f64,
    frame: Frame,
    point: Point,
}

/// The points sampled at every step, fixed in space.
struct Plan {
    profiles: Vec<SectionPoint>,
    /// Per section line or grid: the range of its points and the index of its centre.
    profile_groups: Vec<(std::ops::Range<usize>, usize)>,
    secondary: Vec<SectionPoint>,
    secondary_groups: Vec<(std::ops::Range<usize>, usize)>,
    midplane: Vec<PlanePoint>,
}

/// A point of the bifurcation-plane grid: indices along a and b, coordinates, position.
struct PlanePoint {
    i: usize,
    j: usize,
    a: f64,
    b: f64,
    point: Point,
}

/// The tube's wall sampling: its axis, the generator line's (node, z), the wave-speed
/// stations' (z, node).
struct TubeSampling<'a> {
    axis: &'a TubeAxis,
    generator: &'a [(u32, f64)],
    stations: &'a [(f64, u32)],
    /// The reference's outer radial displacement at the generator's nodes (same order).
    reference: Option<&'a tube_wave::Response>,
}

impl Plan {
    fn new(frames: &[(String, Frame)], midplane: Vec<PlanePoint>) -> Plan {
        let mut plan = Plan {
            profiles: Vec::new(),
            profile_groups: Vec::new(),
            secondary: Vec::new(),
            secondary_groups: Vec::new(),
            midplane,
        };
        for (name, frame) in frames {
            for (line, dir) in sample::profile_lines(frame) {
                let start = plan.profiles.len();
                for (k, s) in sample::profile_s(frame).into_iter().enumerate() {
                    let p = frame.origin + dir * s;
                    plan.profiles.push(SectionPoint {
                        section: name.clone(),
                        line,
                        i: k,
                        j: 0,
                        a: s,
                        b: 0.0,
                        frame: *frame,
                        point: p.into(),
                    });
                }
                let end = plan.profiles.len();
                plan.profile_groups
                    .push((start..end, sample::PROFILE_POINTS / 2));
            }
            let start = plan.secondary.len();
            let c = sample::grid_coordinates(frame);
            for (i, &a) in c.iter().enumerate() {
                for (j, &b) in c.iter().enumerate() {
                    plan.secondary.push(SectionPoint {
                        section: name.clone(),
                        line: "",
                        i,
                        j,
                        a,
                        b,
                        frame: *frame,
                        point: frame.point(a, b),
                    });
                }
            }
            let n = sample::SECTION_GRID;
            plan.secondary_groups
                .push((start..plan.secondary.len(), (n / 2) * n + n / 2));
        }
        plan
    }

    fn place(&self, mesh: TaggedMesh) -> Placement {
        let locator = Locator::new(&mesh, &mesh.points);
        let locate = |points: Vec<Point>| -> Vec<Option<Location>> {
            points.par_iter().map(|&p| locator.locate(p)).collect()
        };
        let profiles = locate(self.profiles.iter().map(|p| p.point).collect());
        let secondary = locate(self.secondary.iter().map(|p| p.point).collect());
        let midplane = locate(self.midplane.iter().map(|p| p.point).collect());
        Placement {
            mesh,
            profiles,
            secondary,
            midplane,
        }
    }

    /// Which profile and grid points count as inside: located, connected to the centre, and
    /// (grids) within the section's disk.
    fn masks(&self, placed: &Placement) -> (Vec<bool>, Vec<bool>) {
        let mut profiles = vec![false; self.profiles.len()];
        for (range, centre) in &self.profile_groups {
            let located: Vec<bool> = placed.profiles[range.clone()]
                .iter()
                .map(Option::is_some)
                .collect();
            let inside = sample::connected_line(&located, *centre);
            profiles[range.clone()].copy_from_slice(&inside);
        }
        let mut secondary = vec![false; self.secondary.len()];
        let n = sample::SECTION_GRID;
        for (range, centre) in &self.secondary_groups {
            let located: Vec<bool> = range
                .clone()
                .map(|k| {
                    let p = &self.secondary[k];
                    let in_disk = p.a.hypot(p.b) <= sample::SECTION_EXTENT * p.frame.radius;
                    placed.secondary[k].is_some() && in_disk
                })
                .collect();
            let inside = sample::connected_grid(&located, n, n, *centre);
            secondary[range.clone()].copy_from_slice(&inside);
        }
        (profiles, secondary)
    }
}

/// What one output step contributes.
struct StepOutput {
    step: usize,
    time: f64,
    wss: Vec<Vector3<f64>>,
    profiles: Table,
    secondary: Table,
    midplane: Table,
    openings: Table,
    history: Table,
    radial: Table,
    /// Radial displacement at the wave-speed stations.
    stations: Vec<f64>,
    /// (flow, mean pressure) per opening, in the case's order.
    opening_values: Vec<(f64, f64)>,
}

/// The period of the simulation's first waveform-driven condition, if any.
fn waveform_period(
    case: &Case,
    name: &str,
    case_file_dir: &Path,
) -> Result<Option<f64>, ExtractError> {
    let sim = &case.simulation[name];
    for (opening, bc) in &sim.boundary {
        let signals = [bc.velocity.as_ref().map(|v| &v.flow), bc.pressure.as_ref()];
        for signal in signals.into_iter().flatten() {
            if let Signal::Waveform(_) = signal {
                let field = format!("simulation.{name}.boundary.{opening}");
                let resolved = TimeSignal::new(signal, case_file_dir, &field).map_err(|e| {
                    ExtractError::Other(format!("{}: {e}", case_file_dir.display()))
                })?;
                if let TimeSignal::Waveform { waveform, .. } = resolved {
                    return Ok(Some(waveform.period()));
                }
            }
        }
    }
    Ok(None)
}

/// Extract simulation `name` of `case` into `<sim_dir>/extract/`.
pub fn extract_simulation(
    case: &Case,
    name: &str,
    paths: &ExtractPaths,
    options: &Options,
) -> Result<Summary, ExtractError> {
    let start = std::time::Instant::now();
    let sim = case.simulation_named(name).map_err(ExtractError::Other)?;
    let viscosity = case
        .fluid
        .expect("validated: a case with simulations has [fluid]")
        .viscosity;
    let steps = output_steps(&paths.sim_dir)?;
    let (volume, boundary) = (
        paths.mesh_dir.join("mesh.vtu"),
        paths.mesh_dir.join("boundary.vtu"),
    );
    for f in [&volume, &boundary] {
        if !f.exists() {
            return Err(ExtractError::input(
                f,
                "no such file; run the mesh stage first",
            ));
        }
    }
    let mesh =
        TaggedMesh::read(&volume, &boundary).map_err(|e| ExtractError::Other(e.to_string()))?;
    let sidecar =
        Sidecar::read(&paths.geometry_dir.join("geometry.json")).map_err(ExtractError::Other)?;
    let sidecar_path = paths.geometry_dir.join("geometry.json");
    let is_tube = matches!(case.geometry_kind(), GeometryKind::Tube(_));
    let section_names: &[&str] = if is_tube { &["mid"] } else { &["A", "B"] };
    let frames = section_names
        .iter()
        .map(|&s| {
            sidecar
                .section(s)
                .map(|sec| (s.to_string(), Frame::of(sec)))
                .ok_or_else(|| {
                    ExtractError::input(&sidecar_path, format!("sections: no section '{s}'"))
                })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let recovery = WallShearRecovery::new(&mesh, options.recovery);
    let lumen = &recovery.lumen;
    let sites = sites::find_sites(&sidecar, &mesh, lumen)
        .map_err(|e| ExtractError::input(&sidecar_path, e))?;
    let plan = Plan::new(&frames, midplane_points(&sidecar, &mesh, &sidecar_path)?);
    let tube_axis = if is_tube {
        Some(TubeAxis::of(&sidecar).map_err(|e| ExtractError::input(&sidecar_path, e))?)
    } else {
        None
    };
    let generator = tube_axis
        .as_ref()
        .map(|a| tube::generator_nodes(&mesh, a))
        .unwrap_or_default();
    let stations: Vec<(f64, u32)> = tube_axis
        .as_ref()
        .filter(|_| !generator.is_empty())
        .map(|a| {
            tube::WAVE_STATIONS
                .iter()
                .map(|f| {
                    let z = f * a.length;
                    let &(node, zn) = generator
                        .iter()
                        .min_by(|p, q| (p.1 - z).abs().total_cmp(&(q.1 - z).abs()))
                        .expect("not empty");
                    (zn, node)
                })
                .collect()
        })
        .unwrap_or_default();
    let opening_tags: Vec<(&str, SurfaceTag)> = case
        .openings()
        .iter()
        .map(|&n| (n, SurfaceTag::from_name(n).expect("an opening tag")))
        .collect();

    // The axisymmetric linear solution of the same tube (`tube_wave`), where there is one, at the
    // generator's nodes (the wave's stations are among them): the wall's motion and the
    // front's arrival are compared with it (a step's front is not the long-wave speed).
    let reference = match (&tube_axis, tube::wave_reference(case, sim)) {
        (Some(_), Some((tube, pressure))) if !generator.is_empty() => {
            let field = format!("simulation.{name}.boundary.inlet.pressure");
            let p = TimeSignal::new(pressure, &paths.case_file_dir, &field)
                .map_err(|e| ExtractError::Other(e.to_string()))?;
            let zs: Vec<f64> = generator
                .iter()
                .map(|g| g.1.clamp(0.0, tube.length))
                .collect();
            let t_end = sim.time.as_ref().map_or(0.0, |t| t.end);
            let res = tube_wave::Resolution::DEFAULT;
            let r = tube_wave::response(&tube, &|t| p.value(t), &zs, t_end, 1, res)
                .map_err(|e| ExtractError::Other(format!("the tube-wave reference: {e}")))?;
            Some(r)
        }
        _ => None,
    };
    let first = Snapshot::read(&mesh, &steps[0])?;
    let moving = first.displacement.is_some();
    let fixed = (!moving).then(|| plan.place(first.current_mesh(&mesh)));
    drop(first);

    let out_dir = paths.sim_dir.join(tables::EXTRACT_DIR);
    let tmp = paths
        .sim_dir
        .join(format!(".extract.partial-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(tmp.join("wall_shear")).map_err(|e| ExtractError::output(&tmp, e))?;
    let result = (|| -> Result<Summary, ExtractError> {
        let done = AtomicUsize::new(0);
        let n_steps = steps.len();
        let process = |s: &OutputStep| -> Result<StepOutput, ExtractError> {
            let snap = Snapshot::read(&mesh, s)?;
            let owned;
            let placed = match &fixed {
                Some(p) => p,
                None => {
                    owned = plan.place(snap.current_mesh(&mesh));
                    &owned
                }
            };
            let out = step_output(
                &snap,
                placed,
                &plan,
                &recovery,
                viscosity,
                &sites,
                &opening_tags,
                tube_axis.as_ref().map(|axis| TubeSampling {
                    axis,
                    generator: &generator,
                    stations: &stations,
                    reference: reference.as_ref(),
                }),
            );
            let surface = recovery.lumen.grid(
                &snap.positions,
                vec![
                    Field::real(
                        "wss",
                        3,
                        out.wss.iter().flat_map(|w| [w.x, w.y, w.z]).collect(),
                    ),
                    Field::real(
                        "wss_magnitude",
                        1,
                        out.wss.iter().map(|w| w.norm()).collect(),
                    ),
                ],
            );
            let file = tmp
                .join("wall_shear")
                .join(format!("step_{:06}.vtu", s.step));
            surface
                .write(&file)
                .map_err(|e| ExtractError::output(&file, e))?;
            let k = done.fetch_add(1, Ordering::Relaxed) + 1;
            // About ten progress lines whatever the number of steps.
            if !options.quiet && (10 * k) / n_steps != (10 * (k - 1)) / n_steps {
                println!("extract {} {name}: {k}/{n_steps} steps", case.name);
            }
            Ok(out)
        };
        let outputs = steps
            .par_iter()
            .map(process)
            .collect::<Result<Vec<StepOutput>, ExtractError>>()?;

        let entries: Vec<(f64, String)> = outputs
            .iter()
            .map(|o| (o.time, format!("wall_shear/step_{:06}.vtu", o.step)))
            .collect();
        let pvd = tmp.join("wall_shear.pvd");
        pipeline::vtu::write_pvd(&pvd, &entries).map_err(|e| ExtractError::output(&pvd, e))?;

        // Indices over the last cycle.
        let times: Vec<f64> = outputs.iter().map(|o| o.time).collect();
        let period = if sim.time.is_some() {
            waveform_period(case, name, &paths.case_file_dir)?
        } else {
            None
        };
        let cycle = indices::last_cycle(&times, period);
        let wss_cycle: Vec<Vec<Vector3<f64>>> = outputs[cycle.clone()]
            .iter()
            .map(|o| o.wss.clone())
            .collect();
        let idx = indices::hemodynamic_indices(&times[cycle.clone()], &wss_cycle);
        let grid = lumen.grid(
            &mesh.points,
            vec![
                Field::real("tawss", 1, idx.tawss.clone()),
                Field::real("osi", 1, idx.osi.clone()),
                Field::real("rrt", 1, idx.rrt.clone()),
                Field::real("ecap", 1, idx.ecap.clone()),
            ],
        );
        let path = tmp.join("indices.vtu");
        grid.write(&path)
            .map_err(|e| ExtractError::output(&path, e))?;
        let mut t = Table::new(tables::indices::COLUMNS);
        for (k, &n) in lumen.nodes.iter().enumerate() {
            let p = mesh.points[n as usize];
            t.push(&[
                U(n as u64),
                F(p[0]),
                F(p[1]),
                F(p[2]),
                F(idx.tawss[k]),
                F(idx.osi[k]),
                F(idx.rrt[k]),
                F(idx.ecap[k]),
            ]);
        }
        write_table(&tmp, tables::indices::FILE, &t)?;

        let mut site_table = Table::new(tables::sites::COLUMNS);
        for s in &sites {
            site_table.push(&[
                S(&s.name),
                U(s.node as u64),
                F(s.position[0]),
                F(s.position[1]),
                F(s.position[2]),
            ]);
        }
        write_table(&tmp, tables::sites::FILE, &site_table)?;

        let mut tables = [
            (tables::profiles::FILE, Table::new(tables::profiles::COLUMNS)),
            (tables::secondary::FILE, Table::new(tables::secondary::COLUMNS)),
            (tables::midplane_pressure::FILE, Table::new(tables::midplane_pressure::COLUMNS)),
            (tables::openings::FILE, Table::new(tables::openings::COLUMNS)),
            (tables::wss_history::FILE, Table::new(tables::wss_history::COLUMNS)),
            (tables::wall_radial::FILE, Table::new(tables::wall_radial::COLUMNS)),
        ];
        let mut station_histories = vec![Vec::new(); stations.len()];
        for o in &outputs {
            for (h, &u) in station_histories.iter_mut().zip(&o.stations) {
                h.push(u);
            }
        }
        let opening_values: Vec<Vec<(f64, f64)>> =
            outputs.iter().map(|o| o.opening_values.clone()).collect();
        let all_wss: Vec<Vec<Vector3<f64>>> = outputs.iter().map(|o| o.wss.clone()).collect();
        for o in outputs {
            tables[0].1.append(o.profiles);
            tables[1].1.append(o.secondary);
            tables[2].1.append(o.midplane);
            tables[3].1.append(o.openings);
            tables[4].1.append(o.history);
            tables[5].1.append(o.radial);
        }
        for (file, t) in &tables {
            if *file == tables::wall_radial::FILE && !(is_tube && moving) {
                continue;
            }
            write_table(&tmp, file, t)?;
        }
        if is_tube && moving {
            let mut t = Table::new(tables::wave_speed::COLUMNS);
            let (mut pairs, mut reference_pairs) = (Vec::new(), Vec::new());
            for (k, ((z, node), u)) in stations.iter().zip(&station_histories).enumerate() {
                let arrival = tube_wave::half_peak_arrival(&times, u);
                if let Some(a) = arrival {
                    pairs.push((a, *z));
                }
                // A station is a generator node: the reference's history of that node.
                let reference_arrival = reference.as_ref().and_then(|r| {
                    let g = generator.iter().position(|(n, _)| n == node)?;
                    tube_wave::half_peak_arrival(&r.time, &r.outer[g])
                });
                if let Some(a) = reference_arrival {
                    reference_pairs.push((a, *z));
                }
                t.push(&[
                    S(&k.to_string()),
                    F(*z),
                    F(arrival.unwrap_or(f64::NAN)),
                    F(f64::NAN),
                    F(reference_arrival.unwrap_or(f64::NAN)),
                    F(f64::NAN),
                ]);
            }
            let speed = tube_wave::fitted_speed(&pairs).unwrap_or(f64::NAN);
            let reference_speed = tube_wave::fitted_speed(&reference_pairs).unwrap_or(f64::NAN);
            t.push(&[
                S(tables::wave_speed::FIT),
                F(f64::NAN),
                F(f64::NAN),
                F(speed),
                F(f64::NAN),
                F(reference_speed),
            ]);
            write_table(&tmp, tables::wave_speed::FILE, &t)?;
        }
        if let Some(axis) = &tube_axis {
            let validation = validation(
                case,
                name,
                paths,
                &mesh,
                axis,
                lumen,
                viscosity,
                &times,
                &all_wss,
                &opening_values,
            )?;
            if let Some((t, history)) = validation {
                write_table(&tmp, tables::validation::FILE, &t)?;
                if let Some(h) = history {
                    write_table(&tmp, tables::womersley_wss::FILE, &h)?;
                }
            }
        }
        Ok(Summary {
            steps: n_steps,
            cycle_steps: cycle.len(),
            moving,
            seconds: 0.0,
            out_dir: out_dir.clone(),
        })
    })();
    match result {
        Ok(mut summary) => {
            let _ = std::fs::remove_dir_all(&out_dir);
            std::fs::rename(&tmp, &out_dir).map_err(|e| ExtractError::output(&out_dir, e))?;
            summary.seconds = start.elapsed().as_secs_f64();
            Ok(summary)
        }
        Err(e) => {
            let _ = std::fs::remove_dir_all(&tmp);
            Err(e)
        }
    }
}

fn write_table(dir: &Path, file: &str, t: &Table) -> Result<(), ExtractError> {
    let path = dir.join(file);
    pipeline::table::write_parquet(&path, &mut t.frame())
        .map_err(|e| ExtractError::output(&path, e))
}

/// The bifurcation-plane grid over the fluid's extent in that plane: (i, j, a, b, point).
fn midplane_points(
    sidecar: &Sidecar,
    mesh: &TaggedMesh,
    sidecar_path: &Path,
) -> Result<Vec<PlanePoint>, ExtractError> {
    let plane =
        sample::bifurcation_plane(sidecar).map_err(|e| ExtractError::input(sidecar_path, e))?;
    let (origin, ea, eb) = (plane.origin, plane.a, plane.b);
    let h = sample::MIDPLANE_SPACING * sidecar.reference_diameter;
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for (t, tet) in mesh.tets.iter().enumerate() {
        if mesh.regions[t] != Region::Fluid {
            continue;
        }
        for &n in &tet[..4] {
            let d = Vector3::from(mesh.points[n as usize]) - origin;
            for (c, e) in [ea, eb].iter().enumerate() {
                lo[c] = lo[c].min(d.dot(e));
                hi[c] = hi[c].max(d.dot(e));
            }
        }
    }
    // Grid lines on multiples of h from the origin, so that the apex is a grid point.
    let first = |c: usize| (lo[c] / h).floor() as i64;
    let last = |c: usize| (hi[c] / h).ceil() as i64;
    let mut out = Vec::new();
    for (i, ka) in (first(0)..=last(0)).enumerate() {
        for (j, kb) in (first(1)..=last(1)).enumerate() {
            let (a, b) = (ka as f64 * h, kb as f64 * h);
            out.push(PlanePoint {
                i,
                j,
                a,
                b,
                point: (origin + ea * a + eb * b).into(),
            });
        }
    }
    Ok(out)
}

/// Everything one step contributes, given where the sample points are in its geometry.
#[allow(clippy::too_many_arguments)]
fn step_output(
    snap: &Snapshot,
    placed: &Placement,
    plan: &Plan,
    recovery: &WallShearRecovery,
    viscosity: f64,
    sites: &[sites::Site],
    openings: &[(&str, SurfaceTag)],
    tube: Option<TubeSampling>,
) -> StepOutput {
    let mesh = &placed.mesh;
    let (step, time) = (snap.step, snap.time);
    let wss = recovery.recover(mesh, &snap.velocity, viscosity);
    let (profile_inside, secondary_inside) = plan.masks(placed);

    let mut profiles = Table::new(tables::profiles::COLUMNS);
    for (k, p) in plan.profiles.iter().enumerate() {
        let v = match (profile_inside[k], placed.profiles[k]) {
            (true, Some(l)) => l.p2(mesh, &snap.velocity),
            _ => Vector3::repeat(f64::NAN),
        };
        profiles.push(&[
            S(&p.section),
            S(p.line),
            U(step as u64),
            F(time),
            F(p.a),
            F(p.a / p.frame.radius),
            F(p.point[0]),
            F(p.point[1]),
            F(p.point[2]),
            F(v.dot(&p.frame.normal)),
            B(profile_inside[k]),
        ]);
    }
    let mut secondary = Table::new(tables::secondary::COLUMNS);
    for (k, p) in plan.secondary.iter().enumerate() {
        let v = match (secondary_inside[k], placed.secondary[k]) {
            (true, Some(l)) => l.p2(mesh, &snap.velocity),
            _ => Vector3::repeat(f64::NAN),
        };
        secondary.push(&[
            S(&p.section),
            U(step as u64),
            F(time),
            U(p.i as u64),
            U(p.j as u64),
            F(p.a),
            F(p.b),
            F(p.point[0]),
            F(p.point[1]),
            F(p.point[2]),
            F(v.dot(&p.frame.normal)),
            F(v.dot(&p.frame.a)),
            F(v.dot(&p.frame.b)),
            B(secondary_inside[k]),
        ]);
    }
    let mut midplane = Table::new(tables::midplane_pressure::COLUMNS);
    for (k, q) in plan.midplane.iter().enumerate() {
        let (i, j, a, b, p) = (q.i, q.j, q.a, q.b, q.point);
        let pressure = placed.midplane[k].map_or(f64::NAN, |l| l.p1(mesh, &snap.pressure));
        midplane.push(&[
            U(step as u64),
            F(time),
            U(i as u64),
            U(j as u64),
            F(a),
            F(b),
            F(p[0]),
            F(p[1]),
            F(p[2]),
            F(pressure),
            B(placed.midplane[k].is_some()),
        ]);
    }
    let mut opening_table = Table::new(tables::openings::COLUMNS);
    let mut opening_values = Vec::new();
    for &(name, tag) in openings {
        let (q, p) = openings::opening_flow(mesh, tag, &snap.velocity, &snap.pressure);
        opening_table.push(&[U(step as u64), F(time), S(name), F(q), F(p)]);
        opening_values.push((q, p));
    }
    let mut history = Table::new(tables::wss_history::COLUMNS);
    for s in sites {
        let w = wss[s.surface_index];
        history.push(&[
            S(&s.name),
            U(step as u64),
            F(time),
            F(w.norm()),
            F(w.dot(&s.axis)),
        ]);
    }
    let mut radial = Table::new(tables::wall_radial::COLUMNS);
    let mut stations = Vec::new();
    if let (Some(tube), Some(d)) = (tube, &snap.displacement) {
        let axis = tube.axis;
        // Radial displacement u·r̂, with r̂ of the undeformed position (the mesh's).
        let radial_of = |n: u32| {
            let reference = Vector3::from(snap.positions[n as usize]) - d[n as usize];
            d[n as usize].dot(&axis.radial(reference.into()))
        };
        // The reference's sample nearest this step's time.
        let sample = tube.reference.and_then(|r| {
            let k = r.time.partition_point(|&t| t < time).min(r.time.len() - 1);
            let k = if k > 0 && (r.time[k - 1] - time).abs() < (r.time[k] - time).abs() {
                k - 1
            } else {
                k
            };
            ((r.time[k] - time).abs() < 1e-9 + 1e-6 * time.abs()).then_some((r, k))
        });
        for (g, &(n, z)) in tube.generator.iter().enumerate() {
            let reference = sample.map_or(f64::NAN, |(r, k)| r.outer[g][k]);
            radial.push(&[U(step as u64), F(time), F(z), F(radial_of(n)), F(reference)]);
        }
        stations = tube.stations.iter().map(|&(_, n)| radial_of(n)).collect();
    }
    StepOutput {
        step,
        time,
        wss,
        profiles,
        secondary,
        midplane,
        openings: opening_table,
        history,
        radial,
        stations,
        opening_values,
    }
}

/// Errors against the analytic flows of a tube whose inlet carries a Poiseuille (parabolic,
/// constant flow) or Womersley profile; `None` for other inlets.
///
/// Poiseuille, last step: the mean axial WSS over the middle third of the lumen (∫ τ_w·ẑ dA / A
/// of the recovered field) and the worst lumen node there (|τ_w − τ ẑ|), against
/// τ = 4μQ/(πR³); the pressure drop between the openings' mean pressures against 8μLQ/(πR⁴).
/// Womersley, last period: the worst error of the mean axial WSS over the middle third against
/// the analytic τ(t), relative to the analytic peak; and that history, a row per step
/// (`time`, `measured`, `analytic`).
#[allow(clippy::too_many_arguments)]
fn validation(
    case: &Case,
    name: &str,
    paths: &ExtractPaths,
    mesh: &TaggedMesh,
    axis: &TubeAxis,
    lumen: &surface::Lumen,
    viscosity: f64,
    times: &[f64],
    wss: &[Vec<Vector3<f64>>],
    openings: &[Vec<(f64, f64)>],
) -> Result<Option<(Table, Option<Table>)>, ExtractError> {
    let Some(flow) = case.simulation[name].analytic_flow() else {
        return Ok(None);
    };
    let fluid = case.fluid.expect("validated");
    let radius = match case.geometry_kind() {
        GeometryKind::Tube(t) => 0.5 * t.diameter,
        GeometryKind::Carotid(_) => unreachable!("tube only"),
    };
    let middle = |f: usize| {
        let x = mesh.face_nodes(f);
        let z = axis.z([
            (x[0][0] + x[1][0] + x[2][0]) / 3.0,
            (x[0][1] + x[1][1] + x[2][1]) / 3.0,
            (x[0][2] + x[1][2] + x[2][2]) / 3.0,
        ]);
        z > axis.length / 3.0 && z < 2.0 * axis.length / 3.0
    };
    let mean_axial = |w: &[Vector3<f64>]| {
        let axial: Vec<f64> = w.iter().map(|v| v.dot(&axis.direction)).collect();
        let (integral, area) = lumen.integrate(mesh, &axial, middle);
        integral / area
    };
    let mut t = Table::new(tables::validation::COLUMNS);
    let mut row = |q: &str, measured: f64, analytic: f64, error: f64| {
        t.push(&[S(q), F(measured), F(analytic), F(error)]);
    };
    let mut history = None;
    match flow {
        AnalyticFlow::Poiseuille(q) => {
            let last = wss.len() - 1;
            let tau = poiseuille::wall_shear_stress(viscosity, q, radius);
            let mean = mean_axial(&wss[last]);
            row(tables::validation::WSS_MEAN_MIDDLE_THIRD, mean, tau, (mean - tau).abs() / tau);
            let in_middle: std::collections::HashSet<u32> = lumen
                .faces
                .iter()
                .filter(|&&f| middle(f))
                .flat_map(|&f| mesh.faces[f])
                .collect();
            let (mut worst, mut at) = (0.0f64, f64::NAN);
            for (k, &n) in lumen.nodes.iter().enumerate() {
                if in_middle.contains(&n) {
                    let e = (wss[last][k] - axis.direction * tau).norm();
                    if e >= worst {
                        worst = e;
                        at = wss[last][k].dot(&axis.direction);
                    }
                }
            }
            row(tables::validation::WSS_WORST_NODE_MIDDLE_THIRD, at, tau, worst / tau);
            let dp = openings[last][0].1 - openings[last][1].1;
            let dp_exact = poiseuille::pressure_drop(viscosity, axis.length, q, radius);
            row(
                tables::validation::PRESSURE_DROP,
                dp,
                dp_exact,
                (dp - dp_exact).abs() / dp_exact,
            );
        }
        AnalyticFlow::Womersley(flow) => {
            let field = format!("simulation.{name}.boundary.inlet.velocity.flow");
            let exact = TimeSignal::new(flow, &paths.case_file_dir, &field)
                .map_err(|e| e.to_string())
                .and_then(|s| {
                    Womersley::of_signal(&s, radius, fluid.density, fluid.viscosity)
                        .map_err(|e| e.to_string())
                })
                .map_err(|e| {
                    ExtractError::Other(format!("{}: {e}", paths.case_file_dir.display()))
                })?;
            let cycle = indices::last_cycle(times, Some(exact.period()));
            let (mut worst, mut peak, mut peak_measured) = (0.0f64, 0.0f64, 0.0f64);
            let mut h = Table::new(tables::womersley_wss::COLUMNS);
            for k in cycle {
                let measured = mean_axial(&wss[k]);
                let analytic = exact.wall_shear_stress(times[k]);
                h.push(&[F(times[k]), F(measured), F(analytic)]);
                worst = worst.max((measured - analytic).abs());
                peak = peak.max(analytic.abs());
                peak_measured = peak_measured.max(measured.abs());
            }
            row(
                tables::validation::WSS_HISTORY_PEAK,
                peak_measured,
                peak,
                (peak_measured - peak).abs() / peak,
            );
            row(tables::validation::WSS_HISTORY_WORST_ERROR, worst, peak, worst / peak);
            history = Some(h);
        }
    }
    Ok(Some((t, history)))
}
