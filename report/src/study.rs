//! What the report is about and what its page is made of: the study and its cases, the names
//! of the runs and tables it reads, the sites it shows, and the rows the figures, the findings
//! and the run statistics fill in for the page. A leaf: it uses no other module of the crate.

use pipeline::case::{Case, GeometryKind, Signal};
use pipeline::tables;
use std::path::{Path, PathBuf};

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
    pub wave_speeds: Vec<WaveSpeedRow>,
    pub validation: Vec<ValidationRow>,
    pub runs: Vec<RunRow>,
    pub findings: Vec<Findings>,
}

pub struct WaveSpeedRow {
    pub simulation: String,
    pub station: String,
    pub z: f64,
    pub arrival_time: f64,
    /// The axisymmetric reference's arrival at the same station (`analytic::tube_wave`), NaN if
    /// none.
    pub reference_arrival_time: f64,
    pub speed: f64,
    pub reference_speed: f64,
}

pub struct ValidationRow {
    pub source: String,
    pub quantity: String,
    pub measured: f64,
    pub analytic: f64,
    pub relative_error: f64,
}

pub struct RunRow {
    pub case: String,
    pub name: String,
    pub simulation: String,
    pub mesh: String,
    pub steps: usize,
    pub end_time: f64,
    pub nonlinear_iterations: f64,
    pub linear_iterations: f64,
    pub assembly_seconds: f64,
    pub solve_seconds: f64,
    /// max |net outflow| / max |inflow| over the steps: how well mass is conserved.
    pub mass_defect: f64,
    /// The linear solvers the log says the steps ran on (`linear_solver`), in first-use order;
    /// empty for a log without the column.
    pub linear_solvers: Vec<String>,
    /// The lumen volume's smallest and largest value over the steps \[m³\], if logged.
    pub lumen_volume: Option<(f64, f64)>,
    /// Flexible runs: smallest element Jacobian, interface iterations.
    pub flexible: Option<String>,
}

/// A runs-by-quantities table of one case, with the sentences drawn from it, and its flexible
/// runs against the rigid one at the sinus.
pub struct Findings {
    pub case: String,
    /// What the runs are: the transient ones, or all of them.
    pub heading: String,
    /// The mesh the runs share: its profile and what the mesh report counts.
    pub mesh: String,
    /// The runs a mesh-convergence study of the case covers.
    pub mesh_study: Vec<String>,
    /// The compared runs with a `wss_history` table or a log, in `figures::select::compared`'s order.
    pub runs: Vec<String>,
    /// (quantity, a cell per run).
    pub rows: Vec<(String, Vec<String>)>,
    pub sentences: Vec<String>,
    /// A row per flexible run: its set-up, the sinus centre's cycle-mean and peak axial WSS
    /// against the rigid run's with the differences, and their uncertainty.
    pub rigid_flexible: Vec<Vec<String>>,
    /// Which run follows the paper's set-up, and why the set-ups differ.
    pub set_ups: Vec<String>,
}

/// The phase of the cycle of the section-A velocity field (the paper's Fig. 10: t/T = 0.03).
pub const SECTION_A_PHASE: f64 = 0.03;
/// WSS sites of the carotid, in the order the panels show them (the extract stage's names).
pub const CAROTID_SITES: [&str; 5] = ["ica_outer_A", "ica_inner_A", "sinus_center", "apex", "cca"];

/// A site's name on the page and in the panels' titles: the carotid's by what they are, a
/// surface case's as its case file names it.
pub fn site_title(s: &str) -> String {
    match s {
        "ica_outer_A" => "ICA outer (non-divider) wall, section A",
        "ica_inner_A" => "ICA inner (divider) wall, section A",
        "sinus_center" => "Centre of the sinus",
        "apex" => "Apex",
        "cca" => "CCA",
        _ => s,
    }
    .to_string()
}

/// The distinct names of `names` (a table's column), the carotid's sites first in
/// [`CAROTID_SITES`]' order, then the others as first seen.
pub fn ordered_sites(names: &[String]) -> Vec<String> {
    let mut out: Vec<String> = CAROTID_SITES
        .iter()
        .filter(|s| names.iter().any(|n| n == *s))
        .map(|s| s.to_string())
        .collect();
    for n in distinct(names) {
        if !out.contains(&n) {
            out.push(n);
        }
    }
    out
}

/// The distinct names of `names` (a table's column), as first seen.
pub fn distinct(names: &[String]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for n in names {
        if out.last() != Some(n) && !out.contains(n) {
            out.push(n.clone());
        }
    }
    out
}

/// The tube's dimensions \[m\], if the case is the tube.
pub fn tube_dimensions(case: &Case) -> Option<(f64, f64, f64)> {
    match case.geometry_kind() {
        GeometryKind::Tube(t) => Some((t.diameter, t.wall_thickness, t.length)),
        GeometryKind::Carotid(_) | GeometryKind::Surface(_) => None,
    }
}
