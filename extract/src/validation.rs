//! The tube's errors against the analytic flows its inlet may carry, Poiseuille's and
//! Womersley's.

use crate::indices;
use crate::surface::Lumen;
use crate::table::{Table, Value};
use crate::tube::TubeAxis;
use crate::{ExtractError, ExtractPaths};
use analytic::poiseuille;
use analytic::womersley::Womersley;
use nalgebra::Vector3;
use pipeline::case::{AnalyticFlow, Case, GeometryKind};
use pipeline::mesh::TaggedMesh;
use pipeline::signal::TimeSignal;
use pipeline::tables;
use Value::{F, S};

/// Errors against the analytic flows of a tube whose inlet carries a Poiseuille (parabolic,
/// constant flow) or Womersley profile; `None` for other inlets.
///
/// Poiseuille, last step: the mean axial WSS over the middle third of the lumen (∫ τ_w·ẑ dA / A
/// of the recovered field) and the worst lumen node there (|τ_w − τ ẑ|), against
/// τ = 4μQ/(πR³); the pressure drop between the openings' mean pressures against 8μLQ/(πR⁴).
/// Womersley, last period: the worst error of the mean axial WSS over the middle third against
/// the analytic τ(t), relative to the analytic peak; and that history, a row per step
/// (`time`, `measured`, `analytic`).
#[allow(clippy::too_many_arguments)]
pub fn validation(
    case: &Case,
    name: &str,
    paths: &ExtractPaths,
    mesh: &TaggedMesh,
    axis: &TubeAxis,
    lumen: &Lumen,
    viscosity: f64,
    times: &[f64],
    wss: &[Vec<Vector3<f64>>],
    openings: &[Vec<(f64, f64)>],
) -> Result<Option<(Table, Option<Table>)>, ExtractError> {
    let Some(flow) = case.simulation[name].analytic_flow() else {
        return Ok(None);
    };
    let fluid = case.fluid.expect("validated");
    let radius = match case.geometry_kind() {
        GeometryKind::Tube(t) => 0.5 * t.diameter,
        GeometryKind::Carotid(_) | GeometryKind::Surface(_) => unreachable!("tube only"),
    };
    let middle = |f: usize| {
        let x = mesh.face_nodes(f);
        let z = axis.z([
            (x[0][0] + x[1][0] + x[2][0]) / 3.0,
            (x[0][1] + x[1][1] + x[2][1]) / 3.0,
            (x[0][2] + x[1][2] + x[2][2]) / 3.0,
        ]);
        z > axis.length / 3.0 && z < 2.0 * axis.length / 3.0
    };
    let mean_axial = |w: &[Vector3<f64>]| {
        let axial: Vec<f64> = w.iter().map(|v| v.dot(&axis.direction)).collect();
        let (integral, area) = lumen.integrate(mesh, &axial, middle);
        integral / area
    };
    let mut t = Table::new(tables::validation::COLUMNS);
    let mut row = |q: &str, measured: f64, analytic: f64, error: f64| {
        t.push(&[S(q), F(measured), F(analytic), F(error)]);
    };
    let mut history = None;
    match flow {
        AnalyticFlow::Poiseuille(q) => {
            let last = wss.len() - 1;
            let tau = poiseuille::wall_shear_stress(viscosity, q, radius);
            let mean = mean_axial(&wss[last]);
            row(
                tables::validation::WSS_MEAN_MIDDLE_THIRD,
                mean,
                tau,
                (mean - tau).abs() / tau,
            );
            let in_middle: std::collections::HashSet<u32> = lumen
                .faces
                .iter()
                .filter(|&&f| middle(f))
                .flat_map(|&f| mesh.faces[f])
                .collect();
            let (mut worst, mut at) = (0.0f64, f64::NAN);
            for (k, &n) in lumen.nodes.iter().enumerate() {
                if in_middle.contains(&n) {
                    let e = (wss[last][k] - axis.direction * tau).norm();
                    if e >= worst {
                        worst = e;
                        at = wss[last][k].dot(&axis.direction);
                    }
                }
            }
            row(
                tables::validation::WSS_WORST_NODE_MIDDLE_THIRD,
                at,
                tau,
                worst / tau,
            );
            let dp = openings[last][0].1 - openings[last][1].1;
            let dp_exact = poiseuille::pressure_drop(viscosity, axis.length, q, radius);
            row(
                tables::validation::PRESSURE_DROP,
                dp,
                dp_exact,
                (dp - dp_exact).abs() / dp_exact,
            );
        }
        AnalyticFlow::Womersley(flow) => {
            let field = format!("simulation.{name}.boundary.inlet.velocity.flow");
            let exact = TimeSignal::new(flow, &paths.case_file_dir, &field)
                .map_err(|e| e.to_string())
                .and_then(|s| {
                    Womersley::of_signal(&s, radius, fluid.density, fluid.viscosity)
                        .map_err(|e| e.to_string())
                })
                .map_err(|e| {
                    ExtractError::Other(format!("{}: {e}", paths.case_file_dir.display()))
                })?;
            let cycle = indices::last_cycle(times, Some(exact.period()));
            let (mut worst, mut peak, mut peak_measured) = (0.0f64, 0.0f64, 0.0f64);
            let mut h = Table::new(tables::womersley_wss::COLUMNS);
            for k in cycle {
                let measured = mean_axial(&wss[k]);
                let analytic = exact.wall_shear_stress(times[k]);
                h.push(&[F(times[k]), F(measured), F(analytic)]);
                worst = worst.max((measured - analytic).abs());
                peak = peak.max(analytic.abs());
                peak_measured = peak_measured.max(measured.abs());
            }
            row(
                tables::validation::WSS_HISTORY_PEAK,
                peak_measured,
                peak,
                (peak_measured - peak).abs() / peak,
            );
            row(
                tables::validation::WSS_HISTORY_WORST_ERROR,
                worst,
                peak,
                worst / peak,
            );
            history = Some(h);
        }
    }
    Ok(Some((t, history)))
}
