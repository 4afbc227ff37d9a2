//! The mesh stage: gmsh meshes the geometry stage's CAD model headless into quadratic
//! tetrahedra (edge nodes on the curved surfaces); this crate turns them into the tagged mesh
//! ([`tagging`]), checks it, and writes `mesh.vtu`, `boundary.vtu`, the gmsh file and the mesh
//! report (JSON and Parquet).

pub mod layer;
pub mod msh;
pub mod report;
mod sizes;
pub mod tagging;

pub use sizes::{Sizes, StokesLumen};

use pipeline::case::{Case, GeometryKind, Profile};
use pipeline::{gmsh, Sidecar, TaggedMesh};
use report::MeshReport;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The share of the wall shear stress's peak below which a harmonic is not resolved.
pub const SIGNIFICANT: f64 = 0.01;

/// [`StokesLumen`] of a case whose `[mesh] stokes_layer` is set (None otherwise), reading the
/// named simulation's waveforms relative to `case_file_dir`: the thinnest layer over its
/// openings' flows.
pub fn stokes_lumen(case: &Case, case_file_dir: &Path) -> Result<Option<StokesLumen>, MeshError> {
    let Some(want) = &case.mesh.stokes_layer else {
        return Ok(None);
    };
    let (Some(sim), Some(fluid)) = (case.simulation.get(&want.simulation), &case.fluid) else {
        return Err(MeshError::Input(format!(
            "mesh.stokes_layer: no simulation '{}' with [fluid]",
            want.simulation
        )));
    };
    let radius = 0.5 * case.reference_diameter();
    let mut thinnest: Option<StokesLumen> = None;
    for (opening, condition) in &sim.boundary {
        let Some(velocity) = &condition.velocity else {
            continue;
        };
        let field = format!(
            "simulation.{}.boundary.{opening}.velocity.flow",
            want.simulation
        );
        let signal = pipeline::signal::TimeSignal::new(&velocity.flow, case_file_dir, &field)
            .map_err(|e| MeshError::Input(e.to_string()))?;
        let flow = analytic::womersley::Womersley::of_signal(
            &signal,
            radius,
            fluid.density,
            fluid.viscosity,
        )
        .map_err(|e| MeshError::Input(format!("{field}: {e}")))?;
        let Some(n) = flow.highest_significant_harmonic(SIGNIFICANT) else {
            continue;
        };
        let layer = flow.stokes_layer(n);
        if thinnest.is_none_or(|t| layer < t.layer) {
            thinnest = Some(StokesLumen {
                harmonic: n,
                womersley_number: flow.womersley_number(),
                layer,
                size: layer / want.elements,
            });
        }
    }
    thinnest.map(Some).ok_or_else(|| {
        MeshError::Input(format!(
            "mesh.stokes_layer: simulation '{}' has no pulsatile flow on an opening",
            want.simulation
        ))
    })
}

/// The sizes of a profile, × the reference diameter, with the case's overrides.
///
/// `paper` is tuned to the paper's element counts (tube: ~67,000 fluid and ~38,000 wall
/// tetrahedra; carotid: ~28,000 and ~8,000); `coarse` so that a whole study runs in minutes on
/// two cores. The benchmark (`cargo bench -p meshing`) prints what each gives.
/// `stokes` (from [`stokes_lumen`]) gives the lumen's size where the case asks for it;
/// `[mesh] refinement = r` divides every size by r and multiplies the elements per turn by r.
pub fn sizes(case: &Case, profile: Profile, stokes: Option<StokesLumen>) -> Sizes {
    let d = case.reference_diameter();
    let m = &case.mesh;
    let (size, apex, sinus, per_turn) = match (case.geometry_kind(), profile) {
        (GeometryKind::Tube(_), Profile::Coarse) => (0.15, None, None, 0),
        (GeometryKind::Tube(_), Profile::Paper) => (0.065, None, None, 0),
        (GeometryKind::Carotid(_), Profile::Coarse) => (0.25, Some(0.08), Some(0.18), 10),
        (GeometryKind::Carotid(_), Profile::Paper) => (0.15, Some(0.05), Some(0.12), 16),
        (GeometryKind::Surface(_), Profile::Coarse) => (0.25, None, None, 0),
        (GeometryKind::Surface(_), Profile::Paper) => (0.15, None, None, 0),
    };
    let r = m.refinement.unwrap_or(1.0);
    let global = d * m.size.unwrap_or(size) / r;
    let mut zones = std::collections::BTreeMap::new();
    if let Some(a) = apex {
        zones.insert("apex".to_string(), d * m.apex_size.unwrap_or(a) / r);
    }
    if let Some(s) = sinus {
        zones.insert("sinus".to_string(), d * m.sinus_size.unwrap_or(s) / r);
    }
    if let GeometryKind::Surface(s) = case.geometry_kind() {
        for (name, zone) in &s.refine {
            zones.insert(name.clone(), zone.size * global);
        }
    }
    Sizes {
        size: global,
        zones,
        lumen: m
            .lumen_size
            .map(|l| d * l)
            .or(stokes.map(|s| s.size))
            .map(|l| l / r),
        stokes,
        per_turn: (per_turn as f64 * r).round() as u32,
        smooth_high_order: matches!(case.geometry_kind(), GeometryKind::Carotid(_)),
    }
}

/// The gmsh script that meshes `brep`: global size, refinement fields, second order.
pub fn mesh_script(brep: &str, sidecar: &Sidecar, sizes: &Sizes) -> String {
    let g = |v: f64| format!("{v:e}");
    let mut s = String::new();
    s.push_str("// Written by the mesh stage.\n");
    s.push_str(&format!("Merge \"{brep}\";\n"));
    s.push_str(&format!("Mesh.MeshSizeMax = {};\n", g(sizes.size)));
    s.push_str(&format!(
        "Mesh.MeshSizeMin = {};\n",
        g(0.25 * sizes.finest())
    ));
    // Sizes come from the fields below, not from the CAD points' characteristic lengths.
    s.push_str("Mesh.MeshSizeFromPoints = 0;\nMesh.MeshSizeExtendFromBoundary = 0;\n");
    s.push_str("Mesh.Algorithm = 6;\nMesh.Algorithm3D = 1;\nMesh.Optimize = 1;\n");
    s.push_str(&format!(
        "Mesh.MeshSizeFromCurvature = {};\n",
        sizes.per_turn
    ));
    // Quadratic elements with edge nodes on the CAD surfaces. In the thin wall, curving the
    // boundary edges alone inverts slivers; gmsh's elastic smoothing (3) carries the curvature
    // into the interior nodes at twice the meshing time, and the tagging straightens what is
    // still inverted. Full optimisation (2) took minutes and still failed on the fillet.
    s.push_str(&format!(
        "Mesh.ElementOrder = 2;\nMesh.HighOrderOptimize = {};\n",
        if sizes.smooth_high_order { 3 } else { 0 }
    ));
    s.push_str("Mesh.SaveAll = 1;\nGeneral.NumThreads = 1;\n");
    s.push_str(&size_field(sidecar, sizes));
    s
}

/// The gmsh size fields of `sizes` and the background field their minimum: the global size,
/// each refinement zone's (h inside it, growing by 0.3 per unit distance outside, capped at
/// the global size), the tube's lumen size.
pub fn size_field(sidecar: &Sidecar, sizes: &Sizes) -> String {
    let g = |v: f64| format!("{v:e}");
    let mut s = String::new();
    let mut fields = Vec::new();
    for r in &sidecar.refinements {
        let Some(&h) = sizes.zones.get(&r.name) else {
            continue;
        };
        let id = fields.len() + 1;
        let c = r.center;
        s.push_str(&format!(
            "Field[{id}] = MathEval;\nField[{id}].F = \"min({}, max({}, {} + 0.3*(Sqrt((x-({}))^2+(y-({}))^2+(z-({}))^2) - {})))\";\n",
            g(sizes.size), g(h), g(h), g(c[0]), g(c[1]), g(c[2]), g(r.radius)
        ));
        fields.push(id);
    }
    if let (Some(h), Some(c)) = (sizes.lumen, sidecar.centerlines.first()) {
        // The tube's lumen is the cylinder of radius r about its centreline, along x.
        let (id, p, r) = (fields.len() + 1, c.points[0], c.radii[0]);
        s.push_str(&format!(
            "Field[{id}] = MathEval;\nField[{id}].F = \"min({}, {} + 0.3*Abs(Sqrt((y-({}))^2+(z-({}))^2) - {}))\";\n",
            g(sizes.size), g(h), g(p[1]), g(p[2]), g(r)
        ));
        fields.push(id);
    }
    let uniform = fields.len() + 1;
    s.push_str(&format!(
        "Field[{uniform}] = MathEval;\nField[{uniform}].F = \"{}\";\n",
        g(sizes.size)
    ));
    fields.push(uniform);
    let min = fields.len() + 1;
    let list: Vec<String> = fields.iter().map(|f| f.to_string()).collect();
    s.push_str(&format!(
        "Field[{min}] = Min;\nField[{min}].FieldsList = {{{}}};\nBackground Field = {min};\n",
        list.join(", ")
    ));
    s
}

/// The shells a surface case's volumes are meshed in, in the profile folder.
const SHELLS: &str = "shells.msh";

/// A surface case's lumen remeshed at `sizes` by gmsh (`surface.geo` → `surface.msh`, its log
/// `surface.log`) and the wall's shells built around it ([`layer::shells`]), written as
/// `dir/shells.msh`; with them, the geometry stage's lumen triangles (in `case_dir`), which the
/// meshed lumen's edge nodes are moved onto, and gmsh's time for the remeshing.
fn wall_shells(
    case: &Case,
    sidecar: &Sidecar,
    sizes: &Sizes,
    case_dir: &Path,
    dir: &Path,
) -> Result<(layer::Shells, layer::Facets, f64), MeshError> {
    let input = pipeline::GeometryFiles::in_dir(case_dir).surface;
    let text = std::fs::read_to_string(&input).map_err(io_err(&input))?;
    let (points, triangles) = gmsh::read_triangles(&text)
        .map_err(|e| MeshError::Input(format!("{}: {e}", input.display())))?;
    let lumen: layer::Facets = triangles
        .iter()
        .filter(|t| t.1 == 1)
        .map(|t| t.0.map(|i| nalgebra::Vector3::from(points[i as usize])))
        .collect();
    let script = dir.join("surface.geo");
    let remeshed = dir.join("surface.msh");
    let geometry = Path::new("..").join("geometry.msh");
    let log = dir.join("surface.log");
    std::fs::write(
        &script,
        layer::remesh_script(
            &geometry.to_string_lossy(),
            sizes,
            &size_field(sidecar, sizes),
        ),
    )
    .map_err(io_err(&script))?;
    let remesh = gmsh::run(
        Path::new("surface.geo"),
        &["-2", "-format", "msh22", "-o", "surface.msh"],
        dir,
        &log,
    )?;
    let text = std::fs::read_to_string(&remeshed).map_err(io_err(&remeshed))?;
    let (points, triangles) = gmsh::read_triangles(&text)
        .map_err(|e| MeshError::Input(format!("{}: {e}", remeshed.display())))?;
    let thickness = |d: f64| case.wall_thickness(d);
    let shells = layer::shells(&points, &triangles, sidecar, &thickness)
        .map_err(|e| MeshError::Input(format!("{}: {e}", remeshed.display())))?;
    let path = dir.join(SHELLS);
    gmsh::write_triangles(&path, &shells.points, &shells.patches()).map_err(io_err(&path))?;
    Ok((shells, lumen, remesh.seconds))
}

/// The files of the mesh stage in a profile folder.
pub struct MeshFiles {
    pub volume: PathBuf,
    pub boundary: PathBuf,
    pub msh: PathBuf,
    pub script: PathBuf,
    pub report_json: PathBuf,
    pub report_parquet: PathBuf,
    pub log: PathBuf,
}

impl MeshFiles {
    pub fn in_dir(dir: &Path) -> MeshFiles {
        MeshFiles {
            volume: dir.join("mesh.vtu"),
            boundary: dir.join("boundary.vtu"),
            msh: dir.join("mesh.msh"),
            script: dir.join("mesh.geo"),
            report_json: dir.join("mesh_report.json"),
            report_parquet: dir.join("mesh_report.parquet"),
            log: dir.join("mesh.log"),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    #[error("{0}")]
    Input(String),
    #[error(transparent)]
    Gmsh(#[from] gmsh::GmshError),
    #[error("{0}")]
    Tagging(#[from] tagging::TaggingError),
    #[error(transparent)]
    Vtu(#[from] pipeline::vtu::VtuError),
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> MeshError + '_ {
    move |source| MeshError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// Mesh a case whose geometry is in `case_dir`, writing into `case_dir/<profile>/`; the case's
/// own files (waveforms) are relative to `case_file_dir`.
pub fn run(
    case: &Case,
    case_file_dir: &Path,
    case_dir: &Path,
    profile: Profile,
) -> Result<(TaggedMesh, MeshReport), MeshError> {
    let start = Instant::now();
    let geo = pipeline::GeometryFiles::in_dir(case_dir);
    let surface = matches!(case.geometry_kind(), GeometryKind::Surface(_));
    let model = if surface { &geo.surface } else { &geo.brep };
    if !model.exists() {
        return Err(MeshError::Input(format!(
            "{}: no geometry; run the geometry stage first (just geometry {})",
            model.display(),
            case.name
        )));
    }
    let sidecar = Sidecar::read(&geo.sidecar).map_err(MeshError::Input)?;
    let mut case = case.clone();
    case.measure(&sidecar);
    let case = &case;
    let dir = case_dir.join(profile.name());
    std::fs::create_dir_all(&dir).map_err(io_err(&dir))?;
    let files = MeshFiles::in_dir(&dir);
    let sizes = sizes(case, profile, stokes_lumen(case, case_file_dir)?);
    let shells = if surface {
        Some(wall_shells(case, &sidecar, &sizes, case_dir, &dir)?)
    } else {
        None
    };
    let script = if surface {
        layer::volume_script(
            SHELLS,
            sidecar.openings.len(),
            &sizes,
            &size_field(&sidecar, &sizes),
        )
    } else {
        let brep_rel = Path::new("..").join("geometry.brep");
        mesh_script(&brep_rel.to_string_lossy(), &sidecar, &sizes)
    };
    let tmp_script = pipeline::atomic::temp_path(&files.script);
    let tmp_msh = pipeline::atomic::temp_path(&files.msh);
    let cleanup = || {
        let _ = std::fs::remove_file(&tmp_script);
        let _ = std::fs::remove_file(&tmp_msh);
    };
    std::fs::write(&tmp_script, &script).map_err(io_err(&tmp_script))?;
    let name = |p: &Path| p.file_name().expect("file").to_string_lossy().into_owned();
    let result = (|| {
        let run = gmsh::run(
            Path::new(&name(&tmp_script)),
            &["-3", "-format", "msh22", "-o", &name(&tmp_msh)],
            &dir,
            &files.log,
        )?;
        let mut msh = msh::read(&tmp_msh).map_err(MeshError::Input)?;
        if let Some((shells, input, _)) = &shells {
            layer::snap_lumen(&mut msh, shells, input, &sidecar);
        }
        let (mesh, stats) = tagging::tag(msh, &sidecar)?;
        let mut report = MeshReport::new(
            case,
            profile,
            &sizes,
            &sidecar,
            &mesh,
            &stats,
            &run,
            start.elapsed().as_secs_f64(),
        );
        // A surface's gmsh time is both runs': the remeshing and the volumes.
        report.gmsh_seconds += shells.as_ref().map_or(0.0, |s| s.2);
        mesh.write(&files.volume, &files.boundary)?;
        report
            .write(&files.report_json, &files.report_parquet)
            .map_err(io_err(&files.report_json))?;
        pipeline::atomic::commit(&tmp_msh, &files.msh).map_err(io_err(&files.msh))?;
        pipeline::atomic::commit(&tmp_script, &files.script).map_err(io_err(&files.script))?;
        Ok((mesh, report))
    })();
    if result.is_err() {
        cleanup();
    }
    result
}
