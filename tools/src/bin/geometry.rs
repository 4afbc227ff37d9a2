//! `geometry CASE.toml`: the artery of a case, as gmsh will mesh it.
//!
//! For the parametric kinds, writes into the case folder `geometry.geo` (the OpenCASCADE
//! script, openable in gmsh), `geometry.brep` (the CAD model: lumen and wall volumes sharing
//! the lumen surface) and `geometry.json` (the sidecar: openings, centerlines, apex, section
//! planes). For a surface of your own, `geometry.msh` (the checked lumen closed by flat caps
//! over its named openings) and the sidecar.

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
    let case_file_dir = tools::case_file_dir(&args.case);
    let inputs = tools::stage_inputs("geometry", |i| {
        let i = i.case_tables(&args.case, &["name", "geometry"])?;
        match &case.geometry.surface {
            Some(s) => i.file(&case_file_dir.join(&s.file)),
            None => Ok(i),
        }
    });
    let what = format!("geometry {}", case.name);
    let _lock = tools::lock_folder(&dir, &what);
    if tools::up_to_date(&what, &dir, &inputs, args.force) {
        return;
    }
    let model = geometry::model(&case, &case_file_dir).unwrap_or_else(|e| tools::fail(e));
    let seconds = model.build(&dir).unwrap_or_else(|e| tools::fail(e));
    tools::record_stamp(&dir, &inputs, &model.outputs(&dir));
    println!(
        "geometry {}: {} in {:.1} s -> {}",
        case.name,
        model.sidecar.kind,
        seconds,
        dir.display()
    );
}
