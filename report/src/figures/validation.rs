//! The page's validation table: the checks the extract stage measured against analytic values
//! (the wave speed's rows come with its figure, [`super::tube::wave_speed`]).

use crate::figures::{kind, missing};
use crate::table::{ReportError, Table};
use crate::validation;
use crate::{files, html, Contents, Study, StudyCase};

/// Poiseuille, Womersley and other checks the extract stage measured against analytic values.
pub fn table(study: &Study, c: &StudyCase, out: &mut Contents) -> Result<(), ReportError> {
    for name in c.case.simulation.keys() {
        let path = study.simulation_dir(&c.case, name).join(files::VALIDATION);
        let cols = ["quantity", "measured", "analytic", "relative_error"];
        let Some(t) = Table::read(&path, &cols)? else {
            if kind(c) == "tube" && c.case.simulation[name].analytic_flow().is_some() {
                missing(out, &format!("validation, {} {name}", c.case.name), &path);
            }
            continue;
        };
        let (q, m, a, e) = (
            t.str("quantity")?,
            t.f64("measured")?,
            t.f64("analytic")?,
            t.f64("relative_error")?,
        );
        for i in 0..t.len() {
            out.validation.push(html::ValidationRow {
                source: format!("{} {name}", c.case.name),
                quantity: validation::label(&q[i]).to_string(),
                measured: m[i],
                analytic: a[i],
                relative_error: e[i],
            });
        }
    }
    Ok(())
}
