//! `mesh CASE.toml`: the tagged, conforming fluid/wall mesh of a case's geometry.
//!
//! Reads the geometry stage's files from the case folder and writes into `<case folder>/<profile>/`
//! `mesh.vtu` (quadratic tetrahedra, cell array `region`: 1 fluid, 2 wall), `boundary.vtu`
//! (quadratic triangles, cell arrays `tag` and `cell`), `mesh.msh` (gmsh's own file) and
//! `mesh_report.json` / `mesh_report.parquet`.

use clap::Parser;
use std::path::PathBuf;

#[derive(Parser)]
#[command(about = "Mesh a case's geometry with gmsh into tagged quadratic tetrahedra")]
struct Args {
    /// The case file (TOML).
    case: PathBuf,
    /// Case output folder (default: out/<case name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Mesh profile: coarse or paper (default: the case file's).
    #[arg(long)]
    profile: Option<String>,
    /// Remesh even if the geometry and the mesh settings are unchanged since the last mesh.
    #[arg(long)]
    force: bool,
}

fn main() {
    let args = Args::parse();
    let case = tools::load_case(&args.case);
    let dir = tools::case_dir(&case, args.out.as_deref());
    let profile = tools::profile(&case, args.profile.as_deref());
    let mesh_dir = dir.join(profile.name());
    let case_file_dir = tools::case_file_dir(&args.case);
    let inputs = tools::stage_inputs("mesh", |i| {
        let mut i = i
            .value("profile", profile.name())
            .case_tables(&args.case, &["name", "geometry", "mesh"])?
            .file(&dir.join("geometry.brep"))?
            .file(&dir.join("geometry.json"))?;
        // A lumen sized from a simulation's flow: that simulation and its waveforms too.
        if let Some(s) = &case.mesh.stokes_layer {
            i = i.case_tables(
                &args.case,
                &["fluid", &format!("simulation.{}", s.simulation)],
            )?;
            if let Some(sim) = case.simulation.get(&s.simulation) {
                for file in sim.waveform_files() {
                    i = i.file(&case_file_dir.join(file))?;
                }
            }
        }
        Ok(i)
    });
    tools::verify_inputs(
        &inputs,
        &dir,
        "geometry",
        &["geometry.brep", "geometry.json"].map(|f| dir.join(f)),
    );
    let what = format!("mesh {} {}", case.name, profile.name());
    let _lock = tools::lock_folder(&mesh_dir, &what);
    if tools::up_to_date(&what, &mesh_dir, &inputs, args.force) {
        return;
    }
    let (_, report) =
        meshing::run(&case, &case_file_dir, &dir, profile).unwrap_or_else(|e| tools::fail(e));
    print!("mesh {}", report.summary());
    let files = meshing::MeshFiles::in_dir(&mesh_dir);
    let outputs = [files.volume, files.boundary, files.msh, files.report_json];
    tools::record_stamp(&mesh_dir, &inputs, &outputs);
}
