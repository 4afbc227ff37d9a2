//! The report stage: the study's figures, echoing the paper's, as PNG and SVG, and one HTML page
//! with them, the case parameters, the validation against analytic values and the run
//! statistics.
//!
//! It reads what the solve and extract stages wrote (by column name, [`table`]); a figure whose
//! input is missing is left out and the page says which file was missing, while a table that
//! lacks a column is an error. Figures are drawn by [`plot`]; the page is [`html`].
//!
//! The modules import one way, from the page down: [`html`] (the page) uses
//! [`convergence`] (a convergence study's table) and [`findings`], which uses [`figures`]'
//! choice of runs and steps; the figures use [`plot`] and [`surface`];
//! all of them use the leaves: [`study`] (the study, the shared row types and site names),
//! [`format`](mod@format) (the page's formatting helpers), [`table`] (reading the tables) and
//! [`validation`].

pub mod convergence;
pub mod figures;
pub mod findings;
pub mod format;
pub mod gci;
pub mod html;
pub mod plot;
pub mod study;
pub mod surface;
pub mod table;
pub mod validation;

use std::path::PathBuf;
pub use study::{tube_dimensions, waveform_files, Contents, FigureOut, Study, StudyCase, TABLES};
pub use table::ReportError;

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
