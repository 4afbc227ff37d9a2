//! Fig. 3: the tube's radial wall displacement along its length at t = 8 ms.

use crate::figures::select::{flexible_simulations, step_near};
use crate::figures::{read_or_note, save, MM, TUBE_INSTANT};
use crate::plot::{LinePanel, Lines, Series};
use crate::study::{Contents, Study, StudyCase};
use crate::table::ReportError;
use pipeline::tables::wall_radial;
use std::path::Path;

/// One flexible run's outer wall at its step nearest [`TUBE_INSTANT`]: (z [mm], u_r [µm]).
struct Wall {
    simulation: String,
    /// Time of the step [s].
    time: f64,
    measured: Vec<(f64, f64)>,
    /// The axisymmetric linear solution at the same points; empty where the run has none.
    reference: Vec<(f64, f64)>,
}

/// The tube's radial wall displacement along its length at t = 8 ms (Fig. 3).
pub fn figure(
    study: &Study,
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    let mut walls = Vec::new();
    for name in flexible_simulations(c) {
        walls.extend(load(study, c, name, out)?);
    }
    draw(walls, c, dir, out)
}

/// A run's `wall_radial` table at the step nearest t = 8 ms; None, noted, when it is missing.
fn load(
    study: &Study,
    c: &StudyCase,
    name: &str,
    out: &mut Contents,
) -> Result<Option<Wall>, ReportError> {
    let cols = [
        wall_radial::STEP,
        wall_radial::TIME,
        wall_radial::Z,
        wall_radial::RADIAL_DISPLACEMENT,
        wall_radial::REFERENCE_RADIAL_DISPLACEMENT,
    ];
    let Some(t) = read_or_note(study, c, name, wall_radial::PATH, &cols, "Fig. 3", out)? else {
        return Ok(None);
    };
    let (steps, times) = (t.i64(wall_radial::STEP)?, t.f64(wall_radial::TIME)?);
    let Some((step, time)) = step_near(&steps, &times, Some(TUBE_INSTANT)) else {
        return Ok(None);
    };
    let z = t.f64(wall_radial::Z)?;
    let curve = |u: &[f64]| -> Vec<(f64, f64)> {
        let mut points: Vec<(f64, f64)> = (0..t.len())
            .filter(|&i| steps[i] == step && u[i].is_finite())
            .map(|i| (z[i] * MM, u[i] * 1e6))
            .collect();
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        points
    };
    let measured = curve(&t.f64(wall_radial::RADIAL_DISPLACEMENT)?);
    let reference = curve(&t.f64(wall_radial::REFERENCE_RADIAL_DISPLACEMENT)?);
    Ok(Some(Wall {
        simulation: name.to_string(),
        time,
        measured,
        reference,
    }))
}

/// One panel, each run's curve and its reference; nothing without a run.
fn draw(
    walls: Vec<Wall>,
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    let mut series = Vec::new();
    for w in walls {
        let name = w.simulation;
        series.push(Series {
            label: format!("{name}, t = {:.2} ms", w.time * 1e3),
            points: w.measured,
            colour: series.len(),
            markers: false,
        });
        if !w.reference.is_empty() {
            series.push(Series {
                label: format!("{name}: axisymmetric linear reference"),
                points: w.reference,
                colour: series.len(),
                markers: false,
            });
        }
    }
    if series.is_empty() {
        return Ok(());
    }
    let fig = Lines {
        panels: vec![LinePanel {
            title: "Radial displacement of the outer wall".into(),
            x_label: "z [mm]".into(),
            y_label: "radial displacement [µm]".into(),
            series,
        }],
        columns: 1,
        panel_size: (900, 500),
    };
    save(
        &fig,
        dir,
        format!("fig3_{}_wall_displacement", c.case.name),
        format!("Fig. 3 — {}: radial wall displacement", c.case.name),
        format!(
            "Radial displacement of the outer wall along the tube at the step nearest t = {} ms \
             after the pressure step at the inlet (the paper's Fig. 3), with the axisymmetric \
             linear solution of the same tube where the run has one (tubewave: the wall as \
             linear elastodynamics, the fluid as potential flow).",
            TUBE_INSTANT * 1e3
        ),
        out,
    )
}
