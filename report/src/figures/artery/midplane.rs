//! Fig. 6: the steady flow's pressure on the bifurcation's mid-plane.

use crate::figures::artery::spacing;
use crate::figures::select::steady;
use crate::figures::{read_or_note, save, MM};
use crate::plot::{Field, FieldPanel, Mark, Scale};
use crate::study::{Contents, Study, StudyCase};
use crate::table::ReportError;
use pipeline::tables::midplane_pressure;
use std::path::Path;

/// A steady run's mid-plane at its last step: (a, b [mm], p [Pa]) inside the lumen, and the
/// grid's cell (da, db) [mm].
struct Midplane {
    points: Vec<(f64, f64, f64)>,
    cell: (f64, f64),
}

/// Pressure on the bifurcation's mid-plane, steady flow (Fig. 6).
pub fn figure(
    study: &Study,
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    for name in steady(c) {
        if let Some(plane) = load(study, c, name, out)? {
            draw(plane, c, name, dir, out)?;
        }
    }
    Ok(())
}

/// A run's `midplane_pressure` table at its last step; None without a point inside the lumen,
/// or when it is missing (noted).
fn load(
    study: &Study,
    c: &StudyCase,
    name: &str,
    out: &mut Contents,
) -> Result<Option<Midplane>, ReportError> {
    let cols = [
        midplane_pressure::STEP,
        midplane_pressure::TIME,
        midplane_pressure::I,
        midplane_pressure::J,
        midplane_pressure::A,
        midplane_pressure::B,
        midplane_pressure::PRESSURE,
        midplane_pressure::INSIDE,
    ];
    let Some(t) = read_or_note(
        study,
        c,
        name,
        midplane_pressure::PATH,
        &cols,
        "Fig. 6",
        out,
    )?
    else {
        return Ok(None);
    };
    let steps = t.i64(midplane_pressure::STEP)?;
    let (a, b, p, inside) = (
        t.f64(midplane_pressure::A)?,
        t.f64(midplane_pressure::B)?,
        t.f64(midplane_pressure::PRESSURE)?,
        t.flag(midplane_pressure::INSIDE)?,
    );
    let last = steps.iter().copied().max().unwrap_or(0);
    let rows: Vec<usize> = (0..t.len())
        .filter(|&i| steps[i] == last && inside[i] && p[i].is_finite())
        .collect();
    if rows.is_empty() {
        return Ok(None);
    }
    let grid: Vec<usize> = (0..t.len()).filter(|&i| steps[i] == last).collect();
    let (da, db) = (spacing(&a, &grid) * MM, spacing(&b, &grid) * MM);
    Ok(Some(Midplane {
        points: rows.iter().map(|&i| (a[i] * MM, b[i] * MM, p[i])).collect(),
        cell: (da, db),
    }))
}

/// One panel of grid cells coloured by pressure.
fn draw(
    plane: Midplane,
    c: &StudyCase,
    name: &str,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    let fig = Field {
        panels: vec![FieldPanel {
            title: format!("{name}: pressure on the mid-plane"),
            points: plane.points,
            arrows: vec![],
        }],
        columns: 1,
        panel_size: (900, 620),
        x_label: "a [mm]".into(),
        y_label: "b [mm]".into(),
        value_label: "pressure [Pa]".into(),
        mark: Mark::Cell(plane.cell.0, plane.cell.1),
        scale: Scale::Sequential,
    };
    save(
        &fig,
        dir,
        format!("fig6_{}_{name}_midplane_pressure", c.case.name),
        format!("Fig. 6 — {} {name}: mid-plane pressure", c.case.name),
        "Pressure on the plane of the bifurcation (z = 0), sampled on a grid; cells outside \
         the lumen are blank. The adverse gradient into the widening sinus is what slows the \
         flow near the non-divider wall."
            .into(),
        out,
    )
}
