//! The page's validation table: the checks the extract stage measured against analytic values
//! (the wave speed's rows come with its figure, [`super::tube::wave_speed`]).

use crate::figures::{kind, missing};
use crate::study::{Contents, Study, StudyCase, ValidationRow};
use crate::table::{ReportError, Table};
use crate::validation;
use pipeline::tables::validation as validation_table;

/// Poiseuille, Womersley and other checks the extract stage measured against analytic values.
pub fn table(study: &Study, c: &StudyCase, out: &mut Contents) -> Result<(), ReportError> {
    for name in c.case.simulation.keys() {
        let path = study
            .simulation_dir(&c.case, name)
            .join(validation_table::PATH);
        let cols = [
            validation_table::QUANTITY,
            validation_table::MEASURED,
            validation_table::ANALYTIC,
            validation_table::RELATIVE_ERROR,
        ];
        let Some(t) = Table::read(&path, &cols)? else {
            if kind(c) == "tube" && c.case.simulation[name].analytic_flow().is_some() {
                missing(out, &format!("validation, {} {name}", c.case.name), &path);
            }
            continue;
        };
        let (q, m, a, e) = (
            t.str(validation_table::QUANTITY)?,
            t.f64(validation_table::MEASURED)?,
            t.f64(validation_table::ANALYTIC)?,
            t.f64(validation_table::RELATIVE_ERROR)?,
        );
        for i in 0..t.len() {
            out.validation.push(ValidationRow {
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
