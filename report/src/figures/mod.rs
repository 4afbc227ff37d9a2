//! The figures, in the paper's order: what each reads, which instant it shows, and how.
//!
//! A module per figure, by geometry (`tube`, `artery`: the carotid and a surface) or for all
//! (`waveforms`); each reads its tables into a small struct (`load`) and draws that (`draw`).
//! `select` picks the simulations and steps a figure shows; `validation` fills the page's
//! validation table.

mod artery;
pub(crate) mod select;
mod tube;
mod validation;
mod waveforms;

use crate::plot;
use crate::study::{Contents, FigureOut, Study, StudyCase};
use crate::table::{ReportError, Table};
use pipeline::case::GeometryKind;
use std::path::Path;

/// The instant of the tube's wall displacement (the paper's Fig. 3: t = 8.0 ms).
pub const TUBE_INSTANT: f64 = 8.0e-3;

const MM: f64 = 1e3;

fn kind(c: &StudyCase) -> &'static str {
    match c.case.geometry_kind() {
        GeometryKind::Tube(_) => "tube",
        GeometryKind::Carotid(_) => "carotid",
        GeometryKind::Surface(_) => "surface",
    }
}

/// Draw every figure whose inputs exist into `dir`, noting the missing ones.
pub fn all(study: &Study, dir: &Path, out: &mut Contents) -> Result<(), ReportError> {
    for c in &study.cases {
        match kind(c) {
            "tube" => {
                tube::wall::figure(study, c, dir, out)?;
                tube::wave_speed::figure(study, c, dir, out)?;
                tube::womersley::figure(study, c, dir, out)?;
            }
            "carotid" => {
                artery::profiles::figure(study, c, dir, out)?;
                artery::midplane::figure(study, c, dir, out)?;
            }
            // A surface's sections and sites are its case file's: the carotid's figures of
            // them, without the bifurcation plane and section A's phase of the paper.
            _ => artery::profiles::figure(study, c, dir, out)?,
        }
        waveforms::figure(c, dir, out)?;
        if kind(c) != "tube" {
            artery::wss::figure(study, c, dir, out)?;
            if kind(c) == "carotid" {
                artery::section_a::figure(study, c, dir, out)?;
            }
            artery::indices::figure(study, c, dir, out)?;
            artery::spectrum::figure(study, c, dir, out)?;
        }
        validation::table(study, c, out)?;
    }
    Ok(())
}

fn save(
    figure: &impl plot::Figure,
    dir: &Path,
    name: String,
    title: String,
    caption: String,
    out: &mut Contents,
) -> Result<(), ReportError> {
    let [png, svg] = plot::render(figure, dir, &name).map_err(|e| ReportError::file(dir, e))?;
    out.figures.push(FigureOut {
        name,
        title,
        caption,
        png,
        svg,
        views: Vec::new(),
    });
    Ok(())
}

/// The table `file` of simulation `name` (relative to its folder) with `columns`, or None when
/// it is missing, with figure `what` noted on the page as left out for that reason.
fn read_or_note(
    study: &Study,
    c: &StudyCase,
    name: &str,
    file: &str,
    columns: &[&str],
    what: &str,
    out: &mut Contents,
) -> Result<Option<Table>, ReportError> {
    let path = study.simulation_dir(&c.case, name).join(file);
    let table = Table::read(&path, columns)?;
    if table.is_none() {
        missing(out, &format!("{what}, {} {name}", c.case.name), &path);
    }
    Ok(table)
}

fn missing(out: &mut Contents, what: &str, path: &Path) {
    out.missing
        .push(format!("{what}: {} missing", path.display()));
}
