//! Validation: the arrival time of the pressure wave against position, with the analytic
//! speeds of the tube; its rows also go to the page's wave-speed and validation tables.

use crate::figures::select::flexible_simulations;
use crate::figures::{read_or_note, save, MM};
use crate::plot::{self, LinePanel, Lines, Series};
use crate::study::{tube_dimensions, Contents, Study, StudyCase, ValidationRow, WaveSpeedRow};
use crate::table::ReportError;
use crate::validation;
use pipeline::tables::wave_speed;
use std::path::Path;

/// The tube and wall the analytic speeds are of: D, h [m], E [Pa], ν, ρ [kg/m³].
struct Tube {
    d: f64,
    h: f64,
    e: f64,
    nu: f64,
    rho: f64,
}

/// A run's `wave_speed` table: one row per station, and the extract stage's least-squares fit
/// over all of them as the row "fit".
struct Arrivals {
    stations: Vec<String>,
    /// Station position [m].
    z: Vec<f64>,
    /// Half-peak arrival time [s], measured and of the axisymmetric reference.
    ta: Vec<f64>,
    ref_ta: Vec<f64>,
    /// Speed [m/s]: the fit's, on its row (NaN at the stations).
    speed: Vec<f64>,
    ref_speed: Vec<f64>,
    fit_row: Option<usize>,
}

impl Arrivals {
    /// The measured speed of the fit.
    fn fitted(&self) -> Option<f64> {
        self.fit_row
            .map(|i| self.speed[i])
            .filter(|v| v.is_finite())
    }

    /// The reference's speed of the fit.
    fn reference(&self) -> Option<f64> {
        self.fit_row
            .map(|i| self.ref_speed[i])
            .filter(|v| v.is_finite())
    }

    /// (z, a) at the stations (the fit row left out) where both are finite.
    fn at_stations(&self, a: &[f64]) -> Vec<(f64, f64)> {
        (0..self.z.len())
            .filter(|&i| Some(i) != self.fit_row && self.z[i].is_finite() && a[i].is_finite())
            .map(|i| (self.z[i], a[i]))
            .collect()
    }
}

/// Arrival time of the pressure wave against position, with the analytic speeds (validation).
pub fn figure(
    study: &Study,
    c: &StudyCase,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    let Some((d, h, _)) = tube_dimensions(&c.case) else {
        return Ok(());
    };
    let rho = c
        .case
        .fluid
        .map(|f| f.density)
        .unwrap_or(validation::PAPER_DENSITY);
    for name in flexible_simulations(c) {
        let wall = c.case.simulation[name].wall.elastic().expect("flexible");
        let (e, nu) = (wall.youngs_modulus, wall.poisson_ratio);
        let tube = Tube { d, h, e, nu, rho };
        let analytic = analytic::wave_speed::wave_speeds(d, h, e, nu, rho);
        let Some(arrivals) = load(study, c, name, out)? else {
            continue;
        };
        let source = format!("{} {name}", c.case.name);
        rows(&arrivals, &analytic, &source, out);
        draw(&arrivals, &analytic, &tube, c, name, dir, out)?;
    }
    Ok(())
}

/// A run's `wave_speed` table; None, noted, when it is missing.
fn load(
    study: &Study,
    c: &StudyCase,
    name: &str,
    out: &mut Contents,
) -> Result<Option<Arrivals>, ReportError> {
    let columns = [
        wave_speed::STATION,
        wave_speed::Z,
        wave_speed::ARRIVAL_TIME,
        wave_speed::SPEED,
        wave_speed::REFERENCE_ARRIVAL_TIME,
        wave_speed::REFERENCE_SPEED,
    ];
    let Some(t) = read_or_note(
        study,
        c,
        name,
        wave_speed::PATH,
        &columns,
        "wave speed",
        out,
    )?
    else {
        return Ok(None);
    };
    let (z, ta, speed) = (
        t.f64(wave_speed::Z)?,
        t.f64(wave_speed::ARRIVAL_TIME)?,
        t.f64(wave_speed::SPEED)?,
    );
    let (ref_ta, ref_speed) = (
        t.f64(wave_speed::REFERENCE_ARRIVAL_TIME)?,
        t.f64(wave_speed::REFERENCE_SPEED)?,
    );
    let stations = t
        .i64(wave_speed::STATION)
        .map(|s| s.iter().map(|v| v.to_string()).collect());
    let stations: Vec<String> = stations.or_else(|_| t.str(wave_speed::STATION))?;
    // The extract stage's least-squares fits are its row "fit".
    let fit_row = stations.iter().position(|s| s == wave_speed::FIT);
    Ok(Some(Arrivals {
        stations,
        z,
        ta,
        ref_ta,
        speed,
        ref_speed,
        fit_row,
    }))
}

/// Every row to the wave-speed table; the fit against the reference and each analytic speed
/// to the validation table, as `source`.
fn rows(
    arrivals: &Arrivals,
    analytic: &[analytic::wave_speed::WaveSpeed],
    source: &str,
    out: &mut Contents,
) {
    let a = arrivals;
    let (fitted, reference) = (a.fitted(), a.reference());
    for i in 0..a.z.len() {
        let fit = Some(i) == a.fit_row;
        out.wave_speeds.push(WaveSpeedRow {
            simulation: source.to_string(),
            station: if fit {
                "fit (all stations)".into()
            } else {
                a.stations[i].clone()
            },
            z: a.z[i],
            arrival_time: a.ta[i],
            reference_arrival_time: a.ref_ta[i],
            speed: a.speed[i],
            reference_speed: a.ref_speed[i],
        });
    }
    if let Some(r) = reference {
        out.validation.push(ValidationRow {
            source: source.to_string(),
            quantity: "wave front (half-peak) speed vs the axisymmetric linear solution of \
                       this tube, same stations [m/s]"
                .into(),
            measured: fitted.unwrap_or(f64::NAN),
            analytic: r,
            relative_error: fitted.map_or(f64::NAN, |m| (m - r) / r),
        });
    }
    out.validation
        .extend(analytic.iter().map(|a| ValidationRow {
            source: source.to_string(),
            quantity: format!("wave speed vs {} {} [m/s]", a.name, a.formula),
            measured: fitted.unwrap_or(f64::NAN),
            analytic: a.speed,
            relative_error: fitted.map_or(f64::NAN, |m| (m - a.speed) / a.speed),
        }));
}

/// Arrival time against z: the measured stations, the reference's, and a line of each
/// analytic slope through the stations' centroid.
fn draw(
    arrivals: &Arrivals,
    analytic: &[analytic::wave_speed::WaveSpeed],
    tube: &Tube,
    c: &StudyCase,
    name: &str,
    dir: &Path,
    out: &mut Contents,
) -> Result<(), ReportError> {
    let (fitted, reference) = (arrivals.fitted(), arrivals.reference());
    let (pts, ref_pts) = (
        arrivals.at_stations(&arrivals.ta),
        arrivals.at_stations(&arrivals.ref_ta),
    );
    // Lines through the stations' centroid with each analytic slope.
    let n = pts.len().max(1) as f64;
    let (zc, tc) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let (z0, z1) = plot::range(arrivals.z.iter().copied()).unwrap_or((0.0, 0.1));
    let mut series: Vec<Series> = analytic
        .iter()
        .enumerate()
        .map(|(k, a)| Series {
            label: format!("{} {:.2} m/s", a.name, a.speed),
            points: [z0, z1]
                .iter()
                .map(|&zz| (zz * MM, (tc + (zz - zc) / a.speed) * 1e3))
                .collect(),
            colour: k + 1,
            markers: false,
        })
        .collect();
    if !ref_pts.is_empty() {
        series.push(Series {
            label: match reference {
                Some(f) => format!("axisymmetric reference (fit {f:.2} m/s)"),
                None => "axisymmetric reference".into(),
            },
            points: ref_pts.iter().map(|p| (p.0 * MM, p.1 * 1e3)).collect(),
            colour: analytic.len() + 1,
            markers: true,
        });
    }
    series.push(Series {
        label: match fitted {
            Some(f) => format!("measured (fit {f:.2} m/s)"),
            None => "measured".into(),
        },
        points: pts.iter().map(|p| (p.0 * MM, p.1 * 1e3)).collect(),
        colour: 0,
        markers: true,
    });
    let fig = Lines {
        panels: vec![LinePanel {
            title: "Arrival of the pressure wave".into(),
            x_label: "z [mm]".into(),
            y_label: "arrival time [ms]".into(),
            series,
        }],
        columns: 1,
        panel_size: (900, 500),
    };
    let &Tube { d, h, e, nu, rho } = tube;
    save(
        &fig,
        dir,
        format!("validation_{}_{name}_wave_speed", c.case.name),
        format!("Validation — {} {name}: pulse wave speed", c.case.name),
        format!(
            "Arrival time of the pressure wave at each station against the analytic speeds \
             of a tube of D = {:.1} mm, h = {:.1} mm, E = {:.1} MPa, ν = {}, ρ = {rho} kg/m³ \
             (the wall's material is the paper's, Sec. 3).",
            d * MM,
            h * MM,
            e / 1e6,
            nu
        ),
        out,
    )
}
