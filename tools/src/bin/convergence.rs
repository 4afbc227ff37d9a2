//! `convergence plan CASE.toml [SIMULATION ...]`: write a convergence study's case variants
//! (three meshes refined by `--ratio` at the case's Δt, three Δt divided by 2 on its mesh)
//! into `<out>/convergence/<case>/cases/` with the plan, and print `FILE SIMULATION` per run
//! in the order the stages take them.
//!
//! `convergence table <out>/convergence/<case>`: read every variant's extract tables and
//! write `<profile>/convergence.parquet`, which the report prints with each quantity's
//! observed order and GCI (docs/convergence.md).

use clap::{Parser, Subcommand};
use pipeline::convergence::{variant_text, Plan, Variant};
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(about = "A mesh and time-step convergence study: its case variants, then its table")]
struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Write the variants and the plan; print the runs.
    Plan {
        /// The case file (TOML).
        case: PathBuf,
        /// Periodic simulations to study (default: every one of the case); the ones they start
        /// from are added.
        simulations: Vec<String>,
        /// The output root (default: out).
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Mesh refinement between levels: every size ÷ ratio (`[mesh] refinement`).
        #[arg(long, default_value_t = 1.3)]
        ratio: f64,
    },
    /// Read the variants' runs and write the table.
    Table {
        /// The study's folder, `<out>/convergence/<case>`.
        dir: PathBuf,
        /// Mesh profile the variants ran on (default: the case file's).
        #[arg(long)]
        profile: Option<String>,
    },
}

/// Δt of time level L is the case's ÷ TIME_RATIO^L.
const TIME_RATIO: u32 = 2;

fn main() {
    match Args::parse().command {
        Command::Plan {
            case,
            simulations,
            out,
            ratio,
        } => plan(&case, &simulations, &out, ratio),
        Command::Table { dir, profile } => table(&dir, profile.as_deref()),
    }
}

fn plan(file: &Path, named: &[String], out: &Path, ratio: f64) {
    if !(ratio.is_finite() && ratio > 1.0 && ratio <= 2.0) {
        tools::fail(format!(
            "--ratio: {ratio}; expected a refinement above 1, at most 2"
        ));
    }
    let case = tools::load_case(file);
    let case_file_dir = tools::case_file_dir(file);
    let periodic: Vec<String> = case
        .simulation
        .iter()
        .filter(|(_, s)| s.time.is_some() && s.period(&case_file_dir).ok().flatten().is_some())
        .map(|(n, _)| n.clone())
        .collect();
    let wanted = if named.is_empty() {
        periodic.clone()
    } else {
        named.to_vec()
    };
    let mut simulations: Vec<String> = Vec::new();
    for name in &wanted {
        if !periodic.contains(name) {
            tools::fail(format!(
                "{}: '{name}' is not a periodic simulation of the case; expected one of {}",
                file.display(),
                periodic.join(", ")
            ));
        }
        // The runs it starts from, first.
        let mut chain = vec![name.clone()];
        while let pipeline::case::Start::From(f) = &case.simulation[chain.last().unwrap()].start {
            if chain.contains(&f.from) {
                tools::fail(format!(
                    "{}: the starts of {} run in a circle",
                    file.display(),
                    chain.join(", ")
                ));
            }
            chain.push(f.from.clone());
        }
        for s in chain.into_iter().rev() {
            if !simulations.contains(&s) {
                simulations.push(s);
            }
        }
    }
    let root = out.join("convergence").join(&case.name);
    let cases = root.join("cases");
    std::fs::create_dir_all(&cases)
        .unwrap_or_else(|e| tools::fail(format!("{}: {e}", cases.display())));
    let text = std::fs::read_to_string(file)
        .unwrap_or_else(|e| tools::fail(format!("{}: {e}", file.display())));
    let levels = [(0, 0), (1, 0), (2, 0), (0, 1), (0, 2)];
    let mut variants = Vec::new();
    for (m, t) in levels {
        let name = Plan::variant_name(&case.name, m, t);
        let v = variant_text(
            &text,
            &case_file_dir,
            ratio.powi(m as i32),
            TIME_RATIO.pow(t),
        )
        .unwrap_or_else(|e| tools::fail(format!("{}: {e}", file.display())));
        let path = cases.join(format!("{name}.toml"));
        pipeline::atomic::write(&path, v.as_bytes())
            .unwrap_or_else(|e| tools::fail(format!("{}: {e}", path.display())));
        for s in &simulations {
            println!("{} {s}", path.display());
        }
        variants.push(Variant {
            name,
            mesh_level: m,
            time_level: t,
        });
    }
    let plan = Plan {
        case: case.name.clone(),
        // Absolute, so that the table is made from any folder.
        case_file: file
            .canonicalize()
            .unwrap_or_else(|_| file.to_path_buf())
            .display()
            .to_string(),
        mesh_ratio: ratio,
        time_ratio: TIME_RATIO,
        simulations,
        variants,
    };
    let path = root.join("plan.json");
    let json = serde_json::to_string_pretty(&plan).expect("a plan serialises");
    pipeline::atomic::write(&path, json.as_bytes())
        .unwrap_or_else(|e| tools::fail(format!("{}: {e}", path.display())));
}

fn table(dir: &Path, profile: Option<&str>) {
    let path = dir.join("plan.json");
    let plan: Plan = std::fs::read_to_string(&path)
        .map_err(|e| e.to_string())
        .and_then(|t| serde_json::from_str(&t).map_err(|e| e.to_string()))
        .unwrap_or_else(|e| {
            tools::fail(format!(
                "{}: {e}; run `convergence plan` first",
                path.display()
            ))
        });
    let file = PathBuf::from(&plan.case_file);
    let case = tools::load_case(&file);
    let profile = tools::profile(&case, profile);
    let (levels, missing) = report::convergence::levels(
        &plan,
        &case,
        &tools::case_file_dir(&file),
        dir,
        profile.name(),
    )
    .unwrap_or_else(|e| tools::fail(e));
    for m in &missing {
        eprintln!("convergence {}: not yet run: {m}", plan.case);
    }
    let out = dir
        .join(profile.name())
        .join(pipeline::tables::convergence::PATH);
    report::convergence::write(&out, &levels).unwrap_or_else(|e| tools::fail(e));
    println!(
        "convergence {}: {} rows -> {}",
        plan.case,
        levels.len(),
        out.display()
    );
}
