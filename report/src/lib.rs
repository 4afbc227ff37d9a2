//! The report stage: the study's figures, echoing the paper's, as PNG and SVG, and one HTML page
//! with them, the case parameters, the validation against analytic values and the run
//! statistics.
//!
//! It reads what the solve and extract stages wrote (by column name, [`table`]); a figure whose
//! input is missing is left out and the page says which file was missing, while a table that
//! lacks a column is an error. Figures are drawn by [`plot`]; the page is [`html`].

pub mod figures;
pub mod findings;
pub mod html;
pub mod plot;
pub mod surface;
pub mod table;
pub mod validation;

use pipeline::case::{Case, GeometryKind, Signal};
use pipeline::tables;
use std::path::{Path, PathBuf};
pub use table::ReportError;

/// One case of the study: its file and what it says.
pub struct StudyCase {
    pub file: PathBuf,
    pub case: Case,
}

/// What the report covers: the cases, where the stages wrote, which mesh profile.
pub struct Study {
    pub out: PathBuf,
    pub profile: String,
    pub cases: Vec<StudyCase>,
}

/// The names the report gives the paper's rigid and flexible pulsatile runs (Figs. 8–10), and
/// the Windkessel run beside them.
pub const RIGID: &str = "pulsatile-rigid";
pub const FLEXIBLE: &str = "pulsatile-flexible";
/// The flexible run driven by the inlet's flow with RCR (Windkessel) outlets.
pub const WINDKESSEL: &str = "pulsatile-windkessel";
/// The transient carotid runs the report compares, in the order of its columns and colours.
pub const TRANSIENT: [&str; 3] = [RIGID, FLEXIBLE, WINDKESSEL];

/// The tables the report reads, by their path in a simulation's folder (their columns:
/// `pipeline::tables`).
pub const TABLES: [&str; 12] = [
    tables::log::PATH,
    tables::profiles::PATH,
    tables::secondary::PATH,
    tables::wss_history::PATH,
    tables::sites::PATH,
    tables::midplane_pressure::PATH,
    tables::openings::PATH,
    tables::indices::PATH,
    tables::wall_radial::PATH,
    tables::wave_speed::PATH,
    tables::validation::PATH,
    tables::womersley_wss::PATH,
];

impl Study {
    /// Where the report goes: `out/report/<profile>/`.
    pub fn report_dir(&self) -> PathBuf {
        self.out.join("report").join(&self.profile)
    }

    pub fn case_dir(&self, case: &Case) -> PathBuf {
        self.out.join(&case.name)
    }

    pub fn mesh_dir(&self, case: &Case) -> PathBuf {
        self.case_dir(case).join(&self.profile)
    }

    pub fn simulation_dir(&self, case: &Case, simulation: &str) -> PathBuf {
        self.mesh_dir(case).join(simulation)
    }

    /// Every file the report may read, present or not: what its stamp hashes, so that a table
    /// appearing, changing or vanishing rebuilds the report.
    pub fn input_files(&self) -> Vec<PathBuf> {
        let mut v = Vec::new();
        for c in &self.cases {
            v.push(c.file.clone());
            v.extend(waveform_files(c));
            v.push(self.case_dir(&c.case).join("geometry.json"));
            v.push(self.mesh_dir(&c.case).join("mesh_report.json"));
            for name in c.case.simulation.keys() {
                let dir = self.simulation_dir(&c.case, name);
                v.extend(TABLES.iter().map(|f| dir.join(f)));
            }
        }
        v
    }
}

/// The waveform files a case's simulations read.
pub fn waveform_files(c: &StudyCase) -> Vec<PathBuf> {
    let dir = c.file.parent().unwrap_or(Path::new(""));
    let mut v: Vec<PathBuf> = c
        .case
        .simulation
        .values()
        .flat_map(|s| s.boundary.values())
        .flat_map(|bc| [bc.velocity.as_ref().map(|v| &v.flow), bc.pressure.as_ref()])
        .flatten()
        .filter_map(|s| match s {
            Signal::Waveform(w) => Some(dir.join(&w.waveform)),
            Signal::Constant(_) => None,
        })
        .collect();
    v.sort();
    v.dedup();
    v
}

/// One figure of the page.
pub struct FigureOut {
    pub name: String,
    pub title: String,
    pub caption: String,
    pub png: PathBuf,
    pub svg: PathBuf,
    /// The surface views in the PNG, (x, y, width, height) \[px\]: the page's script measures
    /// how much of each the artery covers.
    pub views: Vec<[u32; 4]>,
}

/// What the figures and tables of the page are made of.
#[derive(Default)]
pub struct Contents {
    pub figures: Vec<FigureOut>,
    /// One line per figure left out or drawn in part: which input was missing.
    pub missing: Vec<String>,
    pub wave_speeds: Vec<html::WaveSpeedRow>,
    pub validation: Vec<html::ValidationRow>,
    pub runs: Vec<html::RunRow>,
    pub findings: Vec<findings::Findings>,
}

/// What a build wrote.
pub struct Built {
    pub html: PathBuf,
    pub figures: Vec<FigureOut>,
    pub missing: Vec<String>,
}

/// Draw every figure whose inputs exist and write `index.html`.
pub fn build(study: &Study) -> Result<Built, ReportError> {
    let dir = study.report_dir();
    let figure_dir = dir.join("figures");
    let mut contents = Contents::default();
    figures::all(study, &figure_dir, &mut contents)?;
    html::run_statistics(study, &mut contents)?;
    findings::all(study, &mut contents)?;
    let page = html::page(study, &contents)?;
    let path = dir.join("index.html");
    pipeline::atomic::write(&path, page.as_bytes()).map_err(|e| ReportError::file(&path, e))?;
    Ok(Built {
        html: path,
        figures: contents.figures,
        missing: contents.missing,
    })
}

/// The tube's dimensions \[m\], if the case is the tube.
pub fn tube_dimensions(case: &Case) -> Option<(f64, f64, f64)> {
    match case.geometry_kind() {
        GeometryKind::Tube(t) => Some((t.diameter, t.wall_thickness, t.length)),
        GeometryKind::Carotid(_) => None,
    }
}
