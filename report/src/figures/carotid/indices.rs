//! The wall indices over the last cycle, TAWSS and OSI, projected on the bifurcation plane
//! from both sides.

use crate::figures::{missing, save, MM};
use crate::plot::{Field, FieldPanel, Mark, Scale};
use crate::table::{ReportError, Table};
use crate::{Contents, Study, StudyCase};
use pipeline::tables::indices;
use std::path::Path;

/// The indices drawn, a figure each: column, label, colour scale.
const INDICES: [(&str, &str, Scale); 2] = [
    ("tawss", "TAWSS [Pa]", Scale::Sequential),
    ("osi", "OSI", Scale::Sequential),
];

/// A transient run's wall nodes (x, y, z) [m] with an index's value there.
struct Index {
    simulation: String,
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    v: Vec<f64>,
}

/// TAWSS and OSI on the wall, projected on the bifurcation plane from both sides.
pub fn figure(
    study: &Study,
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    let tables = tables(study, c, out)?;
    if tables.is_empty() {
        return Ok(());
    }
    for (column, label, scale) in INDICES {
        let runs = load(&tables, column)?;
        draw(&runs, (column, label, scale), c, dir, out)?;
    }
    Ok(())
}

/// The `indices` table of each transient run, noting the missing ones.
fn tables(
    study: &Study,
    c: &StudyCase,
    out: &mut Contents,
) -> Result<Vec<(String, Table)>, ReportError> {
    let names: Vec<&String> = c
        .case
        .simulation
        .iter()
        .filter(|(_, s)| s.time.is_some())
        .map(|(n, _)| n)
        .collect();
    let mut tables = Vec::new();
    for name in names {
        let path = study.simulation_dir(&c.case, name).join(indices::PATH);
        let cols = [
            indices::NODE,
            indices::X,
            indices::Y,
            indices::Z,
            indices::TAWSS,
            indices::OSI,
            indices::RRT,
            indices::ECAP,
        ];
        match Table::read(&path, &cols)? {
            Some(t) => tables.push((name.clone(), t)),
            None => missing(
                out,
                &format!("TAWSS/OSI map, {} {name}", c.case.name),
                &path,
            ),
        }
    }
    Ok(tables)
}

/// Each run's nodes with the index `column`.
fn load(tables: &[(String, Table)], column: &str) -> Result<Vec<Index>, ReportError> {
    tables
        .iter()
        .map(|(name, t)| {
            Ok(Index {
                simulation: name.clone(),
                x: t.f64(indices::X)?,
                y: t.f64(indices::Y)?,
                z: t.f64(indices::Z)?,
                v: t.f64(column)?,
            })
        })
        .collect()
}

/// An index's figure, two panels per run: the front half (z ≥ 0) and the back, mirrored.
fn draw(
    runs: &[Index],
    (column, label, scale): (&str, &str, Scale),
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    let mut panels = Vec::new();
    for run in runs {
        let (name, x, y, z, v) = (&run.simulation, &run.x, &run.y, &run.z, &run.v);
        // Front (seen from +z): nearest drawn last. Back (seen from −z): mirrored in x so
        // that it reads as seen from behind.
        let mut front: Vec<usize> = (0..z.len()).filter(|&i| z[i] >= 0.0).collect();
        front.sort_by(|&p, &q| z[p].total_cmp(&z[q]));
        let mut back: Vec<usize> = (0..z.len()).filter(|&i| z[i] < 0.0).collect();
        back.sort_by(|&p, &q| z[q].total_cmp(&z[p]));
        panels.push(FieldPanel {
            title: format!("{name}, front (z ≥ 0)"),
            points: front
                .iter()
                .map(|&i| (x[i] * MM, y[i] * MM, v[i]))
                .collect(),
            arrows: vec![],
        });
        panels.push(FieldPanel {
            title: format!("{name}, back (z < 0, mirrored)"),
            points: back
                .iter()
                .map(|&i| (-x[i] * MM, y[i] * MM, v[i]))
                .collect(),
            arrows: vec![],
        });
    }
    save(
        &Field {
            panels,
            columns: 2,
            panel_size: (560, 480),
            x_label: "x [mm]".into(),
            y_label: "y [mm]".into(),
            value_label: label.into(),
            mark: Mark::Dot(2),
            scale,
        },
        dir,
        format!("indices_{}_{column}", c.case.name),
        format!(
            "{} — {}: {label} on the wall",
            column.to_uppercase(),
            c.case.name
        ),
        "The wall's nodes projected on the bifurcation plane (z = 0), front and back halves \
         side by side, coloured by the index over the last cycle."
            .into(),
        out,
    )
}
