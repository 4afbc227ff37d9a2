//! Surface views of the wall's shear: the WSS magnitude at peak systole, TAWSS and OSI over the
//! last cycle, each a figure with a row per transient run and the bifurcation seen from both
//! sides of its plane, zoomed on the bulb (crate::surface renders them).

use crate::figures::select::{compared, period};
use crate::figures::{missing, save};
use crate::format::extremes;
use crate::plot::{ViewImage, Views};
use crate::study::{Contents, Study, StudyCase};
use crate::surface::{percentile, principal_axes, render, Surface, View};
use crate::table::{ReportError, Table};
use pipeline::tables::{log, sites};
use pipeline::vtu::Grid;
use std::path::{Path, PathBuf};

/// Each view's image \[px\].
const VIEW_SIZE: (u32, u32) = (540, 400);
/// The colour scale's limits of WSS and TAWSS: these percentiles of the values in view, so one
/// bright spot (the apex) does not leave the rest of the wall in one dark colour.
const CLIP: (f64, f64) = (0.02, 0.98);
/// OSI's scale, fixed over its whole range.
const OSI_LIMITS: (f64, f64) = (0.0, 0.5);

/// A field of the figures: its name in the files, its label with units, fixed limits if any.
struct Quantity {
    name: &'static str,
    label: &'static str,
    title: &'static str,
    limits: Option<(f64, f64)>,
}

const QUANTITIES: [Quantity; 3] = [
    Quantity {
        name: "wss_peak",
        label: "|WSS| [Pa]",
        title: "WSS magnitude at peak systole",
        limits: None,
    },
    Quantity {
        name: "tawss",
        label: "TAWSS [Pa]",
        title: "TAWSS over the last cycle",
        limits: None,
    },
    Quantity {
        name: "osi",
        label: "OSI [–]",
        title: "OSI over the last cycle",
        limits: Some(OSI_LIMITS),
    },
];

/// A run's lumen surface with a field on it.
struct Run {
    simulation: String,
    surface: Surface,
    /// What the row's title adds (the step drawn).
    note: String,
}

/// The three surface figures of a carotid case: a row per transient run with its tables.
pub fn figure(
    study: &Study,
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    for q in &QUANTITIES {
        let mut runs = Vec::new();
        let mut site_positions = None;
        for name in compared(c) {
            let extract = study.simulation_dir(&c.case, name).join("extract");
            let Some(run) = load(study, c, name, q, &extract, out)? else {
                continue;
            };
            if site_positions.is_none() {
                site_positions = read_sites(&extract.join(sites::FILE))?;
            }
            runs.push(run);
        }
        if runs.is_empty() {
            continue;
        }
        draw(&runs, q, site_positions.as_deref(), c, dir, out)?;
    }
    Ok(())
}

/// A run's surface with quantity `q`: `indices.vtu` for TAWSS and OSI; for the peak WSS the
/// `wall_shear` step nearest the largest inflow of the last cycle (`log.parquet`). None, noted,
/// when a file is missing.
fn load(
    study: &Study,
    c: &StudyCase,
    name: &str,
    q: &Quantity,
    extract: &Path,
    out: &mut Contents,
) -> Result<Option<Run>, ReportError> {
    let what = format!("surface view of {}, {} {name}", q.title, c.case.name);
    let (path, field, note) = if q.name == "wss_peak" {
        let log_path = study.simulation_dir(&c.case, name).join(log::PATH);
        let Some(t) = Table::read(&log_path, &[log::TIME, log::INFLOW])? else {
            missing(out, &what, &log_path);
            return Ok(None);
        };
        let Some(peak) =
            peak_inflow_time(&t.f64(log::TIME)?, &t.f64(log::INFLOW)?, period(c, name))
        else {
            return Ok(None);
        };
        let pvd = extract.join("wall_shear.pvd");
        let Some((time, file)) = nearest_entry(&pvd, peak) else {
            missing(out, &what, &pvd);
            return Ok(None);
        };
        (
            extract.join(file),
            "wss_magnitude",
            format!(", t = {time:.3} s (inflow peak {peak:.3} s)"),
        )
    } else {
        (extract.join("indices.vtu"), q.name, String::new())
    };
    if !path.exists() {
        missing(out, &what, &path);
        return Ok(None);
    }
    let grid = Grid::read(&path).map_err(|e| ReportError::file(&path, e))?;
    let Some(values) = grid.point_field(field) else {
        return Err(ReportError::file(
            &path,
            format!("no point array '{field}'"),
        ));
    };
    let values = values.values.clone();
    Ok(Some(Run {
        simulation: name.to_string(),
        surface: Surface::from_tri6(grid.points, &grid.connectivity, values),
        note,
    }))
}

/// The time of the largest inflow in the last cycle (the whole run without a period).
fn peak_inflow_time(time: &[f64], inflow: &[f64], period: Option<f64>) -> Option<f64> {
    let end = time.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let start = period.map_or(f64::NEG_INFINITY, |p| end - p);
    (0..time.len())
        .filter(|&i| time[i] >= start - 1e-12 && inflow[i].is_finite())
        .max_by(|&i, &j| inflow[i].total_cmp(&inflow[j]))
        .map(|i| time[i])
}

/// The entry of a PVD collection nearest time `t`: (its time, its file relative to the PVD's
/// folder); None when the file is missing, malformed or lists nothing.
fn nearest_entry(pvd: &Path, t: f64) -> Option<(f64, PathBuf)> {
    pipeline::vtu::read_pvd(pvd)
        .ok()?
        .into_iter()
        .map(|(time, file)| (time, PathBuf::from(file)))
        .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
}

/// A named site and its position \[m\].
type NamedPoint = (String, [f64; 3]);

/// The named sites' positions from the `sites` table, None when it is missing.
fn read_sites(path: &Path) -> Result<Option<Vec<NamedPoint>>, ReportError> {
    let Some(t) = Table::read(path, &[sites::SITE, sites::X, sites::Y, sites::Z])? else {
        return Ok(None);
    };
    let (name, x, y, z) = (
        t.str(sites::SITE)?,
        t.f64(sites::X)?,
        t.f64(sites::Y)?,
        t.f64(sites::Z)?,
    );
    Ok(Some(
        (0..name.len())
            .map(|i| (name[i].clone(), [x[i], y[i], z[i]]))
            .collect(),
    ))
}

/// The front view of the bifurcation: the plane's normal (the points' smallest principal
/// axis) towards the viewer, the CCA's axis (the largest) to the right with the flow, the ICA
/// up; the window around the bulb (see [`bulb_window`]), or the whole surface without sites.
fn front_view(points: &[[f64; 3]], sites: Option<&[(String, [f64; 3])]>) -> View {
    let [mut right, _, mut normal] = principal_axes(points);
    let site = |n: &str| sites.and_then(|s| s.iter().find(|x| x.0 == n)).map(|x| x.1);
    let d = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let neg = |a: [f64; 3]| [-a[0], -a[1], -a[2]];
    if let (Some(cca), Some(apex)) = (site("cca"), site("apex")) {
        if dot(d(apex, cca), right) < 0.0 {
            right = neg(right);
        }
    }
    let up_of = |r: [f64; 3], n: [f64; 3]| {
        [
            n[1] * r[2] - n[2] * r[1],
            n[2] * r[0] - n[0] * r[2],
            n[0] * r[1] - n[1] * r[0],
        ]
    };
    let mut up = up_of(right, normal);
    if let (Some(sinus), Some(apex)) = (site("sinus_center"), site("apex")) {
        if dot(d(sinus, apex), up) < 0.0 {
            normal = neg(normal);
            up = up_of(right, normal);
        }
    }
    let mut view = View {
        right,
        up,
        centre: [0.0, 0.0],
        extent: [1.0, 1.0],
    };
    let screen = |p: [f64; 3]| [dot(p, right), dot(p, up)];
    let window = match sites {
        Some(s) => bulb_window(s, &screen),
        None => None,
    };
    let (lo, hi) = window.unwrap_or_else(|| {
        let xs: Vec<f64> = points.iter().map(|&p| screen(p)[0]).collect();
        let ys: Vec<f64> = points.iter().map(|&p| screen(p)[1]).collect();
        let (x, y) = (
            extremes(&xs).unwrap_or((0.0, 1.0)),
            extremes(&ys).unwrap_or((0.0, 1.0)),
        );
        ([x.0, y.0], [x.1, y.1])
    });
    // The window widened to the image's aspect ratio, so that the scale is equal in x and y.
    let aspect = VIEW_SIZE.0 as f64 / VIEW_SIZE.1 as f64;
    let (mut w, mut h) = (hi[0] - lo[0], hi[1] - lo[1]);
    if w / h < aspect {
        w = h * aspect;
    } else {
        h = w / aspect;
    }
    view.centre = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
    view.extent = [w, h];
    view
}

/// The bulb's window on the screen: the box around the apex, the centre of the sinus, section
/// A's two sites and the point halfway from the CCA's site to the apex, widened by section A's
/// diameter (the distance between its sites) on every side. None without those sites.
fn bulb_window(
    sites: &[(String, [f64; 3])],
    screen: &dyn Fn([f64; 3]) -> [f64; 2],
) -> Option<([f64; 2], [f64; 2])> {
    let site = |n: &str| sites.iter().find(|x| x.0 == n).map(|x| screen(x.1));
    let (apex, sinus, outer, inner, cca) = (
        site("apex")?,
        site("sinus_center")?,
        site("ica_outer_A")?,
        site("ica_inner_A")?,
        site("cca")?,
    );
    let mid = [0.5 * (cca[0] + apex[0]), 0.5 * (cca[1] + apex[1])];
    let pad = f64::hypot(outer[0] - inner[0], outer[1] - inner[1]);
    let pts = [apex, sinus, outer, inner, mid];
    let (x, y) = (extremes(&pts.map(|p| p[0]))?, extremes(&pts.map(|p| p[1]))?);
    Some(([x.0 - pad, y.0 - pad], [x.1 + pad, y.1 + pad]))
}

/// The figure of quantity `q`: a row per run, its front and back views.
fn draw(
    runs: &[Run],
    q: &Quantity,
    sites: Option<&[(String, [f64; 3])]>,
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    let front = front_view(&runs[0].surface.points, sites);
    let back = front.behind();
    // The clipped scale over every run's values in the window: the runs compare on one scale.
    let limits = q.limits.unwrap_or_else(|| {
        let shown: Vec<f64> = runs
            .iter()
            .flat_map(|r| {
                let s = &r.surface;
                (0..s.points.len())
                    .filter(|&i| front.shows(s.points[i]))
                    .map(|i| s.values[i])
            })
            .collect();
        match (percentile(&shown, CLIP.0), percentile(&shown, CLIP.1)) {
            (Some(lo), Some(hi)) if hi > lo => (lo, hi),
            _ => (0.0, 1.0),
        }
    });
    let mut images = Vec::new();
    for run in runs {
        for (view, side) in [(&front, "front"), (&back, "back")] {
            images.push(ViewImage {
                title: format!("{}, {side}{}", run.simulation, run.note),
                pixels: render(&run.surface, view, limits, VIEW_SIZE),
            });
        }
    }
    let figure = Views {
        images,
        size: VIEW_SIZE,
        value_label: q.label.into(),
        limits,
        scale_bar: 0.005 * VIEW_SIZE.0 as f64 / front.extent[0],
    };
    let limits_text = match q.limits {
        Some((lo, hi)) => format!("colour scale fixed at {lo}–{hi}"),
        None => format!(
            "colour scale from the {:.0}th to the {:.0}th percentile of the values in view \
             ({:.3}–{:.3} Pa; values beyond take the end colours)",
            100.0 * CLIP.0,
            100.0 * CLIP.1,
            limits.0,
            limits.1
        ),
    };
    save(
        &figure,
        dir,
        format!("surface_{}_{}", c.case.name, q.name),
        format!("{} — {}: {}", q.title, c.case.name, q.label),
        format!(
            "The lumen around the bulb, orthographic views from both sides of the bifurcation \
             plane (front: the ICA up, the flow to the right; back: the same seen from \
             behind), shaded; the bar at the lower left is 5 mm; {limits_text}."
        ),
        out,
    )?;
    if let Some(f) = out.figures.last_mut() {
        f.views = figure.rects();
    }
    Ok(())
}
