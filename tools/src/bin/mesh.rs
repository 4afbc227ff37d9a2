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
}

fn main() {
    let args = Args::parse();
    let case = tools::load_case(&args.case);
    let dir = tools::case_dir(&case, args.out.as_deref());
    let profile = tools::profile(&case, args.profile.as_deref());
    let (_, report) = meshing::run(&case, &dir, profile).unwrap_or_else(|e| tools::fail(e));
    print!("mesh {}", report.summary());
}
