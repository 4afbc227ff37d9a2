//! The wall indices over the last cycle, TAWSS and OSI, projected on the bifurcation plane
//! from both sides.

use crate::figures::{missing, save, MM};
use crate::plot::{Field, FieldPanel, Mark, Scale};
use crate::table::{ReportError, Table};
use crate::{files, Contents, Study, StudyCase};
use std::path::Path;

/// The indices drawn, a figure each: column, label, colour scale.
const INDICES: [(&str, &str, Scale); 2] = [
    ("tawss", "TAWSS [Pa]", Scale::Sequential),
    ("osi", "OSI", Scale::Sequential),
];

/// A transient run's wall nodes (x, y, z) [m] with the value of each of [`INDICES`] there.
struct Indices {
    simulation: String,
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    values: [Vec<f64>; 2],
}

/// TAWSS and OSI on the wall, projected on the bifurcation plane from both sides.
pub fn figure(
    study: &Study,
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    let runs = load(study, c, out)?;
    if runs.is_empty() {
        return Ok(());
    }
    draw(&runs, c, dir, out)
}

/// The `indices` table of each transient run, noting the missing ones.
fn load(study: &Study, c: &StudyCase, out: &mut Contents) -> Result<Vec<Indices>, ReportError> {
    let names: Vec<&String> = c
        .case
        .simulation
        .iter()
        .filter(|(_, s)| s.time.is_some())
        .map(|(n, _)| n)
        .collect();
    let mut tables = Vec::new();
    for name in names {
        let path = study.simulation_dir(&c.case, name).join(files::INDICES);
        let cols = ["node", "x", "y", "z", "tawss", "osi", "rrt", "ecap"];
        match Table::read(&path, &cols)? {
            Some(t) => tables.push((name.clone(), t)),
            None => missing(
                out,
                &format!("TAWSS/OSI map, {} {name}", c.case.name),
                &path,
            ),
        }
    }
    tables
        .into_iter()
        .map(|(simulation, t)| {
            Ok(Indices {
                simulation,
                x: t.f64("x")?,
                y: t.f64("y")?,
                z: t.f64("z")?,
                values: [t.f64(INDICES[0].0)?, t.f64(INDICES[1].0)?],
            })
        })
        .collect()
}

/// A figure per index, two panels per run: the front half (z ≥ 0) and the back, mirrored.
fn draw(
    runs: &[Indices],
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    for (k, (column, label, scale)) in INDICES.into_iter().enumerate() {
        let mut panels = Vec::new();
        for run in runs {
            let (name, x, y, z) = (&run.simulation, &run.x, &run.y, &run.z);
            let v = &run.values[k];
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
        )?;
    }
    Ok(())
}
