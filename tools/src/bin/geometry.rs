//! `geometry CASE.toml`: the parametric artery of a case, as a CAD model gmsh can mesh.
//!
//! Writes into the case folder `geometry.geo` (the OpenCASCADE script, openable in gmsh),
//! `geometry.brep` (the CAD model: lumen and wall volumes sharing the lumen surface) and
//! `geometry.json` (the sidecar: openings, centerlines, apex, section planes).

use clap::Parser;
use std::path::PathBuf;

#[derive(Parser)]
#[command(about = "Build the artery geometry of a case (lumen and wall) with gmsh/OpenCASCADE")]
struct Args {
    /// The case file (TOML).
    case: PathBuf,
    /// Case output folder (default: out/<case name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Rebuild even if the case's geometry is unchanged since the last build.
    #[arg(long)]
    force: bool,
}

fn main() {
    let args = Args::parse();
    let case = tools::load_case(&args.case);
    let dir = tools::case_dir(&case, args.out.as_deref());
    let inputs = tools::stage_inputs("geometry", |i| {
        i.case_tables(&args.case, &["name", "geometry"])
    });
    let what = format!("geometry {}", case.name);
    let _lock = tools::lock_folder(&dir, &what);
    if tools::up_to_date(&what, &dir, &inputs, args.force) {
        return;
    }
    let model = geometry::model(&case);
    let seconds = model.build(&dir).unwrap_or_else(|e| tools::fail(e));
    let outputs = ["geometry.geo", "geometry.brep", "geometry.json"].map(|f| dir.join(f));
    tools::record_stamp(&dir, &inputs, &outputs);
    println!(
        "geometry {}: {} in {:.1} s -> {}",
        case.name,
        model.sidecar.kind,
        seconds,
        dir.display()
    );
}
