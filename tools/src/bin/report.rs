//! `report --out out --profile coarse [--cases tube carotid]`: the study's figures and its HTML
//! page, from what the solve and extract stages wrote.
//!
//! Writes `out/report/<profile>/index.html` (figures embedded) and `figures/*.png`, `*.svg`. A
//! figure whose input table is missing is left out and named on the page; a table without a
//! column the report needs is an error.

use clap::Parser;
use pipeline::case::Case;
use report::{Study, StudyCase};
use std::path::PathBuf;

#[derive(Parser)]
#[command(about = "Draw the study's figures and write its HTML report")]
struct Args {
    /// The study's output folder (the stages' `--out` parent: out/<case>/...).
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Mesh profile of the outputs to report: coarse or paper.
    #[arg(long, default_value = "coarse")]
    profile: String,
    /// Cases to report, by name (default: every cases/*.toml).
    #[arg(long, num_args = 1..)]
    cases: Vec<String>,
    /// Folder of the case files.
    #[arg(long, default_value = "cases")]
    cases_dir: PathBuf,
    /// Rebuild even if no input changed since the last report.
    #[arg(long)]
    force: bool,
}

fn main() {
    let args = Args::parse();
    if pipeline::case::Profile::parse(&args.profile).is_none() {
        tools::fail(format!(
            "--profile: '{}' is not a profile; expected coarse or paper",
            args.profile
        ));
    }
    let names = if args.cases.is_empty() {
        let mut v: Vec<String> = std::fs::read_dir(&args.cases_dir)
            .unwrap_or_else(|e| tools::fail(format!("{}: {e}", args.cases_dir.display())))
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
            .collect();
        v.sort();
        v
    } else {
        args.cases.clone()
    };
    let cases: Vec<StudyCase> = names
        .iter()
        .map(|n| {
            let file = args.cases_dir.join(format!("{n}.toml"));
            let case = Case::load(&file).unwrap_or_else(|e| tools::fail(e));
            let dir = args.out.join(&case.name);
            let case = tools::measured(case, &dir);
            StudyCase { file, case }
        })
        .collect();
    let study = Study {
        out: args.out.clone(),
        profile: args.profile.clone(),
        cases,
    };
    let dir = study.report_dir();
    let inputs = tools::stage_inputs("report", |mut i| {
        i = i.value("cases", &names.join(" "));
        for f in study.input_files() {
            i = i.file(&f)?;
        }
        Ok(i)
    });
    let what = format!("report {}", args.profile);
    let _lock = tools::lock_folder(&dir, &what);
    if tools::up_to_date(&what, &dir, &inputs, args.force) {
        return;
    }
    let start = std::time::Instant::now();
    let built = report::build(&study).unwrap_or_else(|e| tools::fail(e));
    for m in &built.missing {
        println!("report: left out: {m}");
    }
    println!(
        "report {}: {} figures in {:.1} s -> {}",
        args.profile,
        built.figures.len(),
        start.elapsed().as_secs_f64(),
        built.html.display()
    );
    let mut outputs = vec![built.html.clone()];
    for f in &built.figures {
        outputs.push(f.png.clone());
        outputs.push(f.svg.clone());
    }
    tools::record_stamp(&dir, &inputs, &outputs);
}
