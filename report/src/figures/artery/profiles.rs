//! Fig. 5: the steady flow's axial velocity across sections A and B, along both lines; for a
//! surface case, across each section its case file names.

use crate::figures::select::steady;
use crate::figures::{read_or_note, save};
use crate::plot::{LinePanel, Lines, Series};
use crate::study::distinct;
use crate::study::{Contents, Study, StudyCase};
use crate::table::ReportError;
use pipeline::case::GeometryKind;
use pipeline::tables::profiles;
use std::path::Path;

/// The lines across each section, as the extract stage names them.
const LINES: [&str; 2] = ["bifurcation", "perpendicular"];

/// A steady run's profiles at its last step, inside the lumen: per section in the table's
/// order, its name and (s/R, axial velocity [m/s]) along each of [`LINES`], sorted by s/R.
struct Profiles(Vec<(String, [Curve; 2])>);

/// (s/R, axial velocity [m/s]) along one line.
type Curve = Vec<(f64, f64)>;

/// Axial velocity across sections A and B of the steady case, both lines (Fig. 5).
pub fn figure(
    study: &Study,
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    for name in steady(c) {
        if let Some(profiles) = load(study, c, name, out)? {
            draw(profiles, c, name, dir, out)?;
        }
    }
    Ok(())
}

/// A run's `profiles` table at its last step; None, noted, when it is missing.
fn load(
    study: &Study,
    c: &StudyCase,
    name: &str,
    out: &mut Contents,
) -> Result<Option<Profiles>, ReportError> {
    let cols = [
        profiles::SECTION,
        profiles::LINE,
        profiles::STEP,
        profiles::TIME,
        profiles::S,
        profiles::S_OVER_R,
        profiles::AXIAL_VELOCITY,
        profiles::INSIDE,
    ];
    let Some(t) = read_or_note(study, c, name, profiles::PATH, &cols, "Fig. 5", out)? else {
        return Ok(None);
    };
    let (section, line, steps) = (
        t.str(profiles::SECTION)?,
        t.str(profiles::LINE)?,
        t.i64(profiles::STEP)?,
    );
    let (sr, u, inside) = (
        t.f64(profiles::S_OVER_R)?,
        t.f64(profiles::AXIAL_VELOCITY)?,
        t.flag(profiles::INSIDE)?,
    );
    let last = steps.iter().copied().max().unwrap_or(0);
    let profile = |sec: &str, ln: &str| -> Vec<(f64, f64)> {
        let mut points: Vec<(f64, f64)> = (0..t.len())
            .filter(|&i| section[i] == sec && line[i] == ln && steps[i] == last && inside[i])
            .map(|i| (sr[i], u[i]))
            .collect();
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        points
    };
    Ok(Some(Profiles(
        distinct(&section)
            .into_iter()
            .map(|sec| {
                let lines = LINES.map(|ln| profile(&sec, ln));
                (sec, lines)
            })
            .collect(),
    )))
}

/// A panel per section with points, a curve per line with points; nothing without any.
fn draw(
    profiles: Profiles,
    c: &StudyCase,
    name: &str,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    let mut panels = Vec::new();
    let names: Vec<String> = profiles.0.iter().map(|p| p.0.clone()).collect();
    let carotid = matches!(c.case.geometry_kind(), GeometryKind::Carotid(_));
    for (sec, lines) in profiles.0 {
        let mut series = Vec::new();
        for (k, (ln, points)) in LINES.iter().zip(lines).enumerate() {
            if !points.is_empty() {
                series.push(Series {
                    label: match (*ln, carotid) {
                        ("bifurcation", true) => "bifurcation plane (divider → non-divider)".into(),
                        ("bifurcation", false) => "first line".into(),
                        _ => "perpendicular".into(),
                    },
                    points,
                    colour: k,
                    markers: false,
                });
            }
        }
        if !series.is_empty() {
            panels.push(LinePanel {
                title: format!("Section {sec}"),
                x_label: "s / R".into(),
                y_label: "axial velocity [m/s]".into(),
                series,
            });
        }
    }
    if panels.is_empty() {
        return Ok(());
    }
    let (title, caption) = if carotid {
        (
            format!(
                "Fig. 5 — {} {name}: axial velocity at sections A and B",
                c.case.name
            ),
            "Axial velocity along the line in the bifurcation plane, from the divider wall \
             (s/R = −1) to the non-divider wall (s/R = 1), and along the perpendicular line, \
             at sections A and B (2 and 5 CCA radii downstream of the apex); the last step."
                .to_string(),
        )
    } else {
        (
            format!(
                "{} {name}: axial velocity at sections {}",
                c.case.name,
                names.join(", ")
            ),
            "Axial velocity along two perpendicular lines through each section's centre \
             (s/R = ±1 a radius from it, R the centreline's radius there); the last step."
                .to_string(),
        )
    };
    let columns = panels.len().min(2);
    save(
        &Lines {
            panels,
            columns,
            panel_size: (640, 460),
        },
        dir,
        format!("fig5_{}_{name}_profiles", c.case.name),
        title,
        caption,
        out,
    )
}
