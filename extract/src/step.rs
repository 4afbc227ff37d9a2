//! What one output step contributes: the wall shear stress on the lumen, the rows of the
//! sampled tables, and the values the run's own tables are made of.

use crate::fields::{OutputStep, Snapshot};
use crate::openings;
use crate::plan::Placement;
use crate::sampling::Sampling;
use crate::table::{Table, Value};
use crate::ExtractError;
use nalgebra::Vector3;
use pipeline::tables;
use pipeline::vtu::Field;
use std::path::Path;
use Value::{B, F, S, U};

/// The tables every step adds rows to.
pub struct StepTables {
    pub profiles: Table,
    pub secondary: Table,
    pub midplane: Table,
    pub openings: Table,
    pub history: Table,
    /// The tube wall's radial displacement (empty unless the tube's wall moves).
    pub radial: Table,
}

impl StepTables {
    pub fn new() -> StepTables {
        StepTables {
            profiles: Table::new(tables::profiles::COLUMNS),
            secondary: Table::new(tables::secondary::COLUMNS),
            midplane: Table::new(tables::midplane_pressure::COLUMNS),
            openings: Table::new(tables::openings::COLUMNS),
            history: Table::new(tables::wss_history::COLUMNS),
            radial: Table::new(tables::wall_radial::COLUMNS),
        }
    }

    /// Another step's rows after these.
    pub fn append(&mut self, other: StepTables) {
        self.profiles.append(other.profiles);
        self.secondary.append(other.secondary);
        self.midplane.append(other.midplane);
        self.openings.append(other.openings);
        self.history.append(other.history);
        self.radial.append(other.radial);
    }

    /// Write each table under its file name in `dir`; the wall's only if `wall`.
    pub fn write(&self, dir: &Path, wall: bool) -> Result<(), ExtractError> {
        self.profiles.write(dir, tables::profiles::FILE)?;
        self.secondary.write(dir, tables::secondary::FILE)?;
        self.midplane.write(dir, tables::midplane_pressure::FILE)?;
        self.openings.write(dir, tables::openings::FILE)?;
        self.history.write(dir, tables::wss_history::FILE)?;
        if wall {
            self.radial.write(dir, tables::wall_radial::FILE)?;
        }
        Ok(())
    }
}

/// What one output step contributes.
pub struct StepOutput {
    pub step: usize,
    pub time: f64,
    /// τ_w at the lumen's nodes.
    pub wss: Vec<Vector3<f64>>,
    pub tables: StepTables,
    /// Radial displacement at the wave-speed stations.
    pub stations: Vec<f64>,
    /// (flow, mean pressure) per opening, in the case's order.
    pub opening_values: Vec<(f64, f64)>,
}

impl StepOutput {
    /// Step `s` of `sampling`: its fields read, the sample points placed in its geometry, and its WSS on
    /// the lumen written to `wall_shear/step_NNNNNN.vtu` in `dir`.
    pub fn extract(
        sampling: &Sampling,
        s: &OutputStep,
        dir: &Path,
    ) -> Result<StepOutput, ExtractError> {
        let snap = Snapshot::read(&sampling.mesh, s)?;
        let owned;
        let placed = match &sampling.fixed {
            Some(p) => p,
            None => {
                owned = sampling.plan.place(snap.current_mesh(&sampling.mesh));
                &owned
            }
        };
        let out = StepOutput::new(&snap, placed, sampling);
        let surface = sampling.recovery.lumen.grid(
            &snap.positions,
            vec![
                Field::real(
                    "wss",
                    3,
                    out.wss.iter().flat_map(|w| [w.x, w.y, w.z]).collect(),
                ),
                Field::real(
                    "wss_magnitude",
                    1,
                    out.wss.iter().map(|w| w.norm()).collect(),
                ),
            ],
        );
        let file = dir
            .join("wall_shear")
            .join(format!("step_{:06}.vtu", s.step));
        surface
            .write(&file)
            .map_err(|e| ExtractError::output(&file, e))?;
        Ok(out)
    }

    /// Everything step `snap` contributes, given where the sample points are in its geometry.
    pub fn new(snap: &Snapshot, placed: &Placement, sampling: &Sampling) -> StepOutput {
        let plan = &sampling.plan;
        let mesh = &placed.mesh;
        let (step, time) = (snap.step, snap.time);
        let wss = sampling
            .recovery
            .recover(mesh, &snap.velocity, sampling.viscosity);
        let (profile_inside, secondary_inside) = plan.masks(placed);
        let mut rows = StepTables::new();

        for (k, p) in plan.profiles.iter().enumerate() {
            let v = match (profile_inside[k], placed.profiles[k]) {
                (true, Some(l)) => l.p2(mesh, &snap.velocity),
                _ => Vector3::repeat(f64::NAN),
            };
            rows.profiles.push(&[
                S(&p.section),
                S(p.line),
                U(step as u64),
                F(time),
                F(p.a),
                F(p.a / p.frame.radius),
                F(p.point[0]),
                F(p.point[1]),
                F(p.point[2]),
                F(v.dot(&p.frame.normal)),
                B(profile_inside[k]),
            ]);
        }
        for (k, p) in plan.secondary.iter().enumerate() {
            let v = match (secondary_inside[k], placed.secondary[k]) {
                (true, Some(l)) => l.p2(mesh, &snap.velocity),
                _ => Vector3::repeat(f64::NAN),
            };
            rows.secondary.push(&[
                S(&p.section),
                U(step as u64),
                F(time),
                U(p.i as u64),
                U(p.j as u64),
                F(p.a),
                F(p.b),
                F(p.point[0]),
                F(p.point[1]),
                F(p.point[2]),
                F(v.dot(&p.frame.normal)),
                F(v.dot(&p.frame.a)),
                F(v.dot(&p.frame.b)),
                B(secondary_inside[k]),
            ]);
        }
        for (k, q) in plan.midplane.iter().enumerate() {
            let (i, j, a, b, p) = (q.i, q.j, q.a, q.b, q.point);
            let pressure = placed.midplane[k].map_or(f64::NAN, |l| l.p1(mesh, &snap.pressure));
            rows.midplane.push(&[
                U(step as u64),
                F(time),
                U(i as u64),
                U(j as u64),
                F(a),
                F(b),
                F(p[0]),
                F(p[1]),
                F(p[2]),
                F(pressure),
                B(placed.midplane[k].is_some()),
            ]);
        }
        let mut opening_values = Vec::new();
        for (name, tag) in &sampling.openings {
            let (q, p) = openings::opening_flow(mesh, *tag, &snap.velocity, &snap.pressure);
            rows.openings
                .push(&[U(step as u64), F(time), S(name), F(q), F(p)]);
            opening_values.push((q, p));
        }
        for s in &sampling.sites {
            let w = wss[s.surface_index];
            rows.history.push(&[
                S(&s.name),
                U(step as u64),
                F(time),
                F(w.norm()),
                F(w.dot(&s.axis)),
            ]);
        }
        let mut stations = Vec::new();
        if let (Some(tube), Some(d)) = (&sampling.tube, &snap.displacement) {
            let axis = &tube.axis;
            // Radial displacement u·r̂, with r̂ of the undeformed position (the mesh's).
            let radial_of = |n: u32| {
                let reference = Vector3::from(snap.positions[n as usize]) - d[n as usize];
                d[n as usize].dot(&axis.radial(reference.into()))
            };
            // The reference's sample nearest this step's time.
            let sample = tube.reference.as_ref().and_then(|r| {
                let k = r.time.partition_point(|&t| t < time).min(r.time.len() - 1);
                let k = if k > 0 && (r.time[k - 1] - time).abs() < (r.time[k] - time).abs() {
                    k - 1
                } else {
                    k
                };
                ((r.time[k] - time).abs() < 1e-9 + 1e-6 * time.abs()).then_some((r, k))
            });
            for (g, &(n, z)) in tube.generator.iter().enumerate() {
                let reference = sample.map_or(f64::NAN, |(r, k)| r.outer[g][k]);
                rows.radial
                    .push(&[U(step as u64), F(time), F(z), F(radial_of(n)), F(reference)]);
            }
            stations = tube.stations.iter().map(|&(_, n)| radial_of(n)).collect();
        }
        StepOutput {
            step,
            time,
            wss,
            tables: rows,
            stations,
            opening_values,
        }
    }
}
