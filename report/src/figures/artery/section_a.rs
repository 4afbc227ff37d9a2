//! Fig. 10: the axial velocity and the secondary-velocity arrows at section A, at one phase of
//! the last cycle, rigid beside flexible.

use crate::figures::artery::spacing;
use crate::figures::select::{compared, period, step_near};
use crate::figures::{read_or_note, save, MM};
use crate::plot::{Field, FieldPanel, Mark, Scale};
use crate::study::{Contents, Study, StudyCase, SECTION_A_PHASE};
use crate::table::ReportError;
use pipeline::tables::secondary;
use std::path::Path;

/// A point of section A's grid inside the lumen: its grid indices (i, j), its position (a, b)
/// [m], the axial velocity u and the secondary velocity (va, vb) [m/s].
struct Sample {
    i: i64,
    j: i64,
    a: f64,
    b: f64,
    u: f64,
    va: f64,
    vb: f64,
}

/// A run's section A at the drawn step.
struct Section {
    simulation: String,
    /// Time of the step [s].
    at: f64,
    /// Which step that is, for the caption.
    phase: String,
    /// The grid's cell (da, db) [mm].
    cell: (f64, f64),
    samples: Vec<Sample>,
}

/// Axial velocity with secondary-velocity arrows at section A, at one instant, rigid beside
/// flexible (Fig. 10).
pub fn figure(
    study: &Study,
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    let mut sections = Vec::new();
    for name in compared(c) {
        sections.extend(load(study, c, name, out)?);
    }
    draw(&sections, c, dir, out)
}

/// A run's `secondary` table, section A, at the step nearest t/T = [`SECTION_A_PHASE`] into its
/// last cycle (its last step without a period); None without section A, or when the table is
/// missing (noted).
fn load(
    study: &Study,
    c: &StudyCase,
    name: &str,
    out: &mut Contents,
) -> Result<Option<Section>, ReportError> {
    let cols = [
        secondary::SECTION,
        secondary::STEP,
        secondary::TIME,
        secondary::I,
        secondary::J,
        secondary::A,
        secondary::B,
        secondary::AXIAL_VELOCITY,
        secondary::SECONDARY_A,
        secondary::SECONDARY_B,
        secondary::INSIDE,
    ];
    let Some(t) = read_or_note(study, c, name, secondary::PATH, &cols, "Fig. 10", out)? else {
        return Ok(None);
    };
    let (section, steps, time) = (
        t.str(secondary::SECTION)?,
        t.i64(secondary::STEP)?,
        t.f64(secondary::TIME)?,
    );
    let (i_idx, j_idx) = (t.i64(secondary::I)?, t.i64(secondary::J)?);
    let (a, b) = (t.f64(secondary::A)?, t.f64(secondary::B)?);
    let (u, va, vb, inside) = (
        t.f64(secondary::AXIAL_VELOCITY)?,
        t.f64(secondary::SECONDARY_A)?,
        t.f64(secondary::SECONDARY_B)?,
        t.flag(secondary::INSIDE)?,
    );
    let rows: Vec<usize> = (0..t.len()).filter(|&i| section[i] == "A").collect();
    if rows.is_empty() {
        return Ok(None);
    }
    // Each run at the same phase, t/T = 0.03 into its own last cycle: the runs may cover
    // different cycles (the flexible one starts where the rigid one ends).
    let ts: Vec<f64> = rows.iter().map(|&i| time[i]).collect();
    let end = ts.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (instant, phase) = match period(c, name) {
        Some(p) if end >= p => (
            end - p + SECTION_A_PHASE * p,
            format!("t/T = {SECTION_A_PHASE} of each run's last cycle"),
        ),
        _ => (end, "the last step".into()),
    };
    let rs: Vec<i64> = rows.iter().map(|&i| steps[i]).collect();
    let Some((step, at)) = step_near(&rs, &ts, Some(instant)) else {
        return Ok(None);
    };
    let grid: Vec<usize> = rows.iter().copied().filter(|&i| steps[i] == step).collect();
    let cell = (spacing(&a, &grid) * MM, spacing(&b, &grid) * MM);
    let samples = rows
        .iter()
        .copied()
        .filter(|&i| steps[i] == step && inside[i])
        .map(|i| Sample {
            i: i_idx[i],
            j: j_idx[i],
            a: a[i],
            b: b[i],
            u: u[i],
            va: va[i],
            vb: vb[i],
        })
        .collect();
    Ok(Some(Section {
        simulation: name.to_string(),
        at,
        phase,
        cell,
        samples,
    }))
}

/// A panel per run, side by side, cells coloured by the axial velocity under the arrows;
/// nothing without a run. The caption and the cells' size are the last run's.
fn draw(
    sections: &[Section],
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    let Some(last) = sections.last() else {
        return Ok(());
    };
    let panels: Vec<FieldPanel> = sections.iter().map(panel).collect();
    let columns = panels.len();
    let (cell, phase_text) = (last.cell, &last.phase);
    save(
        &Field {
            panels,
            columns,
            panel_size: (560, 560),
            x_label: "a [mm] (divider → non-divider)".into(),
            y_label: "b [mm]".into(),
            value_label: "axial velocity [m/s]".into(),
            mark: Mark::Cell(cell.0, cell.1),
            scale: Scale::Diverging,
        },
        dir,
        format!("fig10_{}_section_A", c.case.name),
        format!(
            "Fig. 10 — {}: axial and secondary velocity at section A",
            c.case.name
        ),
        format!(
            "Axial velocity (colour; blue is reversed flow) and the in-plane secondary velocity \
             (arrows, scaled to each panel's largest) at section A, at {phase_text}."
        ),
        out,
    )
}

/// One run's panel [mm]: the largest arrow 1.8 cells (of the arrows' grid) long.
fn panel(s: &Section) -> FieldPanel {
    let (cell, chosen) = (s.cell, &s.samples);
    // Every other grid point carries an arrow on a fine grid, so arrows stay readable.
    let n_i = chosen.iter().map(|p| p.i).max().unwrap_or(0) + 1;
    let stride = if n_i > 24 { 2 } else { 1 };
    let vmax = chosen
        .iter()
        .map(|p| p.va.hypot(p.vb))
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    let arrow_scale = if vmax > 0.0 {
        1.8 * stride as f64 * cell.0.min(cell.1) / vmax
    } else {
        0.0
    };
    FieldPanel {
        title: format!("{}, t = {:.3} s", s.simulation, s.at),
        points: chosen.iter().map(|p| (p.a * MM, p.b * MM, p.u)).collect(),
        arrows: chosen
            .iter()
            .filter(|p| p.i % stride == 0 && p.j % stride == 0)
            .filter(|p| p.va.is_finite() && p.vb.is_finite())
            .map(|p| (p.a * MM, p.b * MM, p.va * arrow_scale, p.vb * arrow_scale))
            .collect(),
    }
}
