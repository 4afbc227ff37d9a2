//! The axial wall shear stress at the named sites, read from a run's field files as it goes:
//! what the solve stage watches to tell whether a pulsatile run's cycle repeats the one before
//! (`time.periodic`). The same sites, recovery and sign as the extraction's `wss_history`.

use crate::fields::{output_steps, Snapshot};
use crate::sites::{self, Site};
use crate::surface::WallShearRecovery;
use crate::ExtractError;
use pipeline::mesh::TaggedMesh;
use pipeline::sidecar::Sidecar;
use pipeline::tables;
use std::collections::BTreeMap;
use std::path::Path;

/// The sites of a mesh and the WSS recovery on its lumen, with the values of the steps read.
pub struct SiteWatch {
    mesh: TaggedMesh,
    recovery: WallShearRecovery,
    sites: Vec<Site>,
    viscosity: f64,
    /// Axial τ_w at each site, by step.
    read: BTreeMap<usize, (f64, Vec<f64>)>,
}

impl SiteWatch {
    /// The sites of the mesh in `mesh_dir` (`mesh.vtu`, `boundary.vtu`) and the geometry's
    /// sidecar in `geometry_dir`, for a fluid of `viscosity`.
    pub fn new(
        mesh_dir: &Path,
        geometry_dir: &Path,
        viscosity: f64,
    ) -> Result<SiteWatch, ExtractError> {
        let mesh = TaggedMesh::read(&mesh_dir.join("mesh.vtu"), &mesh_dir.join("boundary.vtu"))
            .map_err(|e| ExtractError::Other(e.to_string()))?;
        let sidecar_path = geometry_dir.join("geometry.json");
        let sidecar = Sidecar::read(&sidecar_path).map_err(ExtractError::Other)?;
        let recovery = WallShearRecovery::new(&mesh, Default::default());
        let sites = sites::find_sites(&sidecar, &mesh, &recovery.lumen)
            .map_err(|e| ExtractError::input(&sidecar_path, e))?;
        Ok(SiteWatch {
            mesh,
            recovery,
            sites,
            viscosity,
            read: BTreeMap::new(),
        })
    }

    /// The sites' names, in the order of their values.
    pub fn names(&self) -> Vec<&str> {
        self.sites.iter().map(|s| s.name.as_str()).collect()
    }

    /// The axial τ_w at each site (along the local vessel axis; negative: reverse flow) at
    /// every output step of `sim_dir`'s `flow.pvd` from time `from` on: (time, a value per
    /// site). A step read once is not read again.
    pub fn histories(
        &mut self,
        sim_dir: &Path,
        from: f64,
    ) -> Result<Vec<(f64, Vec<f64>)>, ExtractError> {
        let steps = output_steps(sim_dir)?;
        for s in steps.iter().filter(|s| s.time >= from) {
            if self.read.contains_key(&s.step) {
                continue;
            }
            let snap = Snapshot::read(&self.mesh, s)?;
            let moved;
            let mesh = match snap.displacement {
                Some(_) => {
                    moved = snap.current_mesh(&self.mesh);
                    &moved
                }
                None => &self.mesh,
            };
            let wss = self.recovery.recover(mesh, &snap.velocity, self.viscosity);
            let axial = self
                .sites
                .iter()
                .map(|site| wss[site.surface_index].dot(&site.axis))
                .collect();
            self.read.insert(s.step, (s.time, axial));
        }
        Ok(steps
            .iter()
            .filter(|s| s.time >= from)
            .filter_map(|s| self.read.get(&s.step).cloned())
            .collect())
    }
}

/// A watched quantity: its name, its (time, value) samples, and whether its change is measured
/// against its swing (else its peak).
type Watched = (String, Vec<(f64, f64)>, bool);

/// One quantity's last cycle against the one before, at the end of a cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct CycleRow {
    /// Cycles run since the run's start.
    pub cycle: usize,
    /// The cycle's end \[s\].
    pub time: f64,
    pub quantity: String,
    /// max_t |x(t) − x(t − T)| over the cycle.
    pub change: f64,
    /// What the change is measured against: the cycle's peak |x| (WSS, inflow), or its swing
    /// max x − min x (the lumen volume, whose peak is almost all the undeformed volume).
    pub scale: f64,
}

impl CycleRow {
    pub fn relative(&self) -> f64 {
        self.change / self.scale
    }
}

impl SiteWatch {
    /// Every complete cycle of the run in `sim_dir` from its second, against the one before:
    /// the sites' axial WSS, and from `log.parquet` the inflow and, where the wall moves, the
    /// lumen volume. Cycles of `period` count from the run's start `start` \[s\].
    pub fn cycles(
        &mut self,
        sim_dir: &Path,
        start: f64,
        period: f64,
    ) -> Result<Vec<CycleRow>, ExtractError> {
        let sites = self.histories(sim_dir, start)?;
        let log_path = sim_dir.join(tables::log::FILE);
        let log = pipeline::table::read_parquet(&log_path).map_err(ExtractError::Other)?;
        let column = |name: &str| {
            pipeline::table::reals(&log, name)
                .map_err(|e| ExtractError::input(&log_path, e.to_string()))
        };
        let times = column(tables::log::TIME)?;
        let mut series: Vec<Watched> = self
            .names()
            .iter()
            .enumerate()
            .map(|(k, name)| {
                let points = sites.iter().map(|(t, v)| (*t, v[k])).collect();
                (name.to_string(), points, false)
            })
            .collect();
        let logged = |name: &str| -> Result<Vec<(f64, f64)>, ExtractError> {
            Ok(times
                .iter()
                .copied()
                .zip(column(name)?)
                .filter(|p| p.0 >= start)
                .collect())
        };
        series.push((
            tables::periodicity::INFLOW.into(),
            logged(tables::log::INFLOW)?,
            false,
        ));
        let volume = logged(tables::log::LUMEN_VOLUME)?;
        let (lo, hi) = volume
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.1), hi.max(p.1))
            });
        // A rigid wall's lumen keeps its volume: nothing to watch.
        if hi - lo > 1e-12 * hi.abs() {
            series.push((tables::periodicity::LUMEN_VOLUME.into(), volume, true));
        }
        let last = times.last().copied().unwrap_or(start);
        let complete = ((last - start) / period + 1e-6).floor() as usize;
        let mut rows = Vec::new();
        for cycle in 2..=complete {
            let end = start + cycle as f64 * period;
            for (quantity, points, by_swing) in &series {
                let upto = points.partition_point(|p| p.0 <= end + 1e-6 * period);
                // The run's samples from its start: the first sits a step after it.
                if let Some(c) = pipeline::periodicity::cycle_change(&points[..upto], period) {
                    rows.push(CycleRow {
                        cycle,
                        time: end,
                        quantity: quantity.clone(),
                        change: c.change,
                        scale: if *by_swing { c.swing } else { c.peak },
                    });
                }
            }
        }
        Ok(rows)
    }
}

/// The periodicity table of `rows` (`pipeline::tables::periodicity`), written to `dir`.
pub fn write_cycles(dir: &Path, rows: &[CycleRow]) -> Result<(), ExtractError> {
    use crate::table::{Table, Value::*};
    let mut t = Table::new(tables::periodicity::COLUMNS);
    for r in rows {
        t.push(&[
            U(r.cycle as u64),
            F(r.time),
            S(&r.quantity),
            F(r.change),
            F(r.scale),
            F(r.relative()),
        ]);
    }
    t.write(dir, tables::periodicity::FILE)
}
