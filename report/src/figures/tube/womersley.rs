//! Validation: the mean WSS over the tube's middle third against the Womersley solution.

use crate::figures::{missing, save};
use crate::plot::{LinePanel, Lines, Series};
use crate::study::{Contents, Study, StudyCase};
use crate::table::{ReportError, Table};
use pipeline::case::AnalyticFlow;
use pipeline::tables::womersley_wss;
use std::path::Path;

/// A run's mean axial WSS [Pa] over the middle third at each step of the last period, computed
/// and analytic, against the time from the period's start `t0` [s].
struct Wss {
    t0: f64,
    measured: Vec<(f64, f64)>,
    analytic: Vec<(f64, f64)>,
    /// max |analytic| and max |measured − analytic| [Pa].
    peak: f64,
    worst: f64,
}

/// The mean WSS over the tube's middle third against the Womersley solution over the last
/// period, for each simulation with a Womersley inlet (validation).
pub fn figure(
    study: &Study,
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    for (name, sim) in &c.case.simulation {
        let Some(AnalyticFlow::Womersley(_)) = sim.analytic_flow() else {
            continue;
        };
        if let Some(wss) = load(study, c, name, out)? {
            draw(wss, c, name, dir, out)?;
        }
    }
    Ok(())
}

/// A run's `womersley_wss` table; None when it is empty, or missing (noted).
fn load(
    study: &Study,
    c: &StudyCase,
    name: &str,
    out: &mut Contents,
) -> Result<Option<Wss>, ReportError> {
    let path = study
        .simulation_dir(&c.case, name)
        .join(womersley_wss::PATH);
    let Some(t) = Table::read(
        &path,
        &[
            womersley_wss::TIME,
            womersley_wss::MEASURED,
            womersley_wss::ANALYTIC,
        ],
    )?
    else {
        missing(
            out,
            &format!("Womersley WSS, {} {name}", c.case.name),
            &path,
        );
        return Ok(None);
    };
    let (time, measured, analytic) = (
        t.f64(womersley_wss::TIME)?,
        t.f64(womersley_wss::MEASURED)?,
        t.f64(womersley_wss::ANALYTIC)?,
    );
    let Some(&t0) = time.first() else {
        return Ok(None);
    };
    let curve =
        |v: &[f64]| -> Vec<(f64, f64)> { time.iter().zip(v).map(|(t, v)| (t - t0, *v)).collect() };
    let peak = analytic.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let worst = measured
        .iter()
        .zip(&analytic)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    Ok(Some(Wss {
        t0,
        measured: curve(&measured),
        analytic: curve(&analytic),
        peak,
        worst,
    }))
}

/// One panel, the analytic curve and the computed points; the worst error in the caption.
fn draw(
    wss: Wss,
    c: &StudyCase,
    name: &str,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    let Wss {
        t0,
        measured,
        analytic,
        peak,
        worst,
    } = wss;
    let fig = Lines {
        panels: vec![LinePanel {
            title: "Mean axial WSS over the middle third".into(),
            x_label: format!("time into the last period, from t = {t0:.3} s [s]"),
            y_label: "WSS [Pa]".into(),
            series: vec![
                Series {
                    label: "Womersley (Bessel functions)".into(),
                    points: analytic,
                    colour: 1,
                    markers: false,
                },
                Series {
                    label: "computed".into(),
                    points: measured,
                    colour: 0,
                    markers: true,
                },
            ],
        }],
        columns: 1,
        panel_size: (900, 500),
    };
    save(
        &fig,
        dir,
        format!("validation_{}_{name}_womersley_wss", c.case.name),
        format!(
            "Validation — {} {name}: Womersley wall shear stress",
            c.case.name
        ),
        format!(
            "Axial wall shear stress averaged over the middle third of the lumen at each step \
             of the last period, against the Womersley solution of the inlet's flow rate; \
             worst difference {:.2}% of the analytic peak {:.4} Pa.",
            100.0 * worst / peak,
            peak
        ),
        out,
    )
}
