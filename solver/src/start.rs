//! Where a fresh run starts (the case's `start`): at rest, from the steady flow under the
//! conditions at t = 0, or from another simulation's checkpoint, carried over node by node.

use crate::error::SolveError;
use crate::output::{checkpoint_path, read_checkpoint};
use crate::run::{Run, RunPaths};
use crate::state::{State, StepRecord};
use fem::dofmap::DofMap;
use pipeline::case::{Case, Start, StartFrom};
use pipeline::mesh::Region;
use pipeline::sidecar::Sidecar;
use std::path::{Path, PathBuf};
use std::time::Instant;

impl Run<'_> {
    /// The state a fresh run starts from, by the simulation's `start`: none for rest.
    pub fn start(
        &mut self,
        case: &Case,
        name: &str,
        sidecar: &Sidecar,
        paths: &RunPaths,
    ) -> Result<Option<State>, SolveError> {
        match &self.sim.start {
            Start::Rest => Ok(None),
            Start::Steady => self.steady_start(case, name, sidecar, paths).map(Some),
            Start::From(from) => self.start_from(case, from, paths).map(Some),
        }
    }

    /// The steady flow under the conditions at t = 0 on the undeformed wall, as the state at
    /// t = 0 (`start = "steady"`): velocity and pressure from the steady equations (the
    /// accelerations zero), a flexible wall at rest. With a wall, the steady problem is solved
    /// with the wall rigid (its lumen no-slip) and carried over node by node: the velocity-
    /// shared wall has no steady state of its own to solve for, and at t = 0 it carries the
    /// load the undeformed mesh stands for.
    fn steady_start(
        &mut self,
        case: &Case,
        name: &str,
        sidecar: &Sidecar,
        paths: &RunPaths,
    ) -> Result<State, SolveError> {
        let t0 = Instant::now();
        let (start, record) = if self.system.solid.is_some() {
            let mut rigid_case = case.clone();
            let sim = rigid_case
                .simulation
                .get_mut(name)
                .expect("this run's simulation");
            sim.wall = pipeline::case::WallModel::Rigid;
            // The LU the flexible run factors anyway, not the block preconditioner.
            sim.solver.linear = pipeline::case::LinearMethod::FrozenLu;
            let mut rigid = Run::new(&rigid_case, name, self.system.mesh, sidecar, paths)?;
            let (solved, record) = rigid.steady_state()?;
            let state = carry_over(&rigid.system.dofs, &solved, &self.system.dofs, true);
            (state, record)
        } else {
            self.steady_state()?
        };
        if !self.quiet {
            let fluxes = self.opening_fluxes(&start);
            println!(
                "steady start at t = 0: {} nonlinear ({} linear) iterations, residual {:.2e} → {:.2e}, inflow {:.4e} m³/s, net outflow {:.1e}, {:.1} s",
                record.nonlinear_iterations,
                record.linear_iterations,
                record.first_residual,
                record.residual,
                -fluxes[0].1,
                fluxes.iter().map(|(_, q)| q).sum::<f64>(),
                t0.elapsed().as_secs_f64()
            );
        }
        Ok(start)
    }

    /// The state of simulation `from.from` at `from.time`, from its checkpoint there, carried
    /// over node by node (`start = { from, time }`); the run's steps continue from it.
    fn start_from(
        &self,
        case: &Case,
        from: &StartFrom,
        paths: &RunPaths,
    ) -> Result<State, SolveError> {
        let source = &case.simulation[&from.from];
        let file = start_checkpoint(case, from, &paths.mesh_dir);
        if !file.exists() {
            return Err(SolveError::Input(format!(
                "{}: no such file; start.from needs simulation {} run first",
                file.display(),
                from.from
            )));
        }
        let mesh = self.system.mesh;
        let flexible = source.wall.elastic().is_some();
        let regions: &[Region] = if flexible {
            &[Region::Fluid, Region::Wall]
        } else {
            &[Region::Fluid]
        };
        // The source's numbering: a function of the mesh and its regions alone.
        let dofs = DofMap::new(mesh.points.len(), &mesh.tets, &mesh.regions, regions);
        let saved = read_checkpoint(&file, dofs.n_dofs(), dofs.n_velocity(), flexible)
            .map_err(SolveError::Input)?;
        let mut state = carry_over(
            &dofs,
            &saved,
            &self.system.dofs,
            self.system.solid.is_some(),
        );
        let own_dt = self.sim.time.expect("validated: a start needs [time]").dt;
        state.step = (from.time / own_dt).round() as usize;
        state.time = state.step as f64 * own_dt;
        if !self.quiet {
            println!(
                "start from {} at t = {} s ({})",
                from.from,
                from.time,
                file.display()
            );
        }
        Ok(state)
    }

    /// The steady solve under the conditions at t = 0, from rest, and its log row.
    fn steady_state(&mut self) -> Result<(State, StepRecord), SolveError> {
        let system = &self.system;
        let rest = State::rest(
            system.n_dofs(),
            system.dofs.n_velocity(),
            system.solid.is_some(),
        );
        let step = crate::time::TimeStep::steady(0, self.sim.solver.stabilisation);
        let n = self.conditions.windkessels().count();
        let pressures = self
            .conditions
            .opening_pressures(step.time, &vec![0.0; n], &vec![0.0; n]);
        let imposed = system.imposed(&self.conditions, step.time, &pressures);
        self.nonlinear.linear.renew(0.0);
        match self.nonlinear.solve(&self.system, imposed, &rest, &step) {
            Ok(solved) => Ok((
                State {
                    solution: solved.solution,
                    ..rest
                },
                solved.record,
            )),
            Err(d) => Err(SolveError::SteadyStart(d.message)),
        }
    }
}

/// The checkpoint a `start = { from, time }` reads: the source simulation's at that time, in
/// the mesh folder `mesh_dir` (validated: the source is transient and checkpoints there).
pub fn start_checkpoint(case: &Case, from: &StartFrom, mesh_dir: &Path) -> PathBuf {
    let dt = case.simulation[&from.from]
        .time
        .expect("validated: the source is transient")
        .dt;
    checkpoint_path(
        &mesh_dir.join(&from.from).join("checkpoints"),
        (from.time / dt).round() as usize,
    )
}

/// `state`, numbered by `from`, renumbered by `to` node by node: velocity, fluid acceleration
/// and pressure, and the wall's displacement and acceleration where both have a wall (a wall
/// new to `to` starts at rest, with the rigid lumen's zero velocity).
fn carry_over(from: &DofMap, state: &State, to: &DofMap, flexible: bool) -> State {
    let mut out = State::rest(to.n_dofs(), to.n_velocity(), flexible);
    out.step = state.step;
    out.time = state.time;
    let wall = flexible && !state.displacement.is_empty();
    for node in 0..from.velocity_node.len() as u32 {
        for c in 0..3 {
            if let (Some(a), Some(b)) = (from.velocity_dof(node, c), to.velocity_dof(node, c)) {
                out.solution[b] = state.solution[a];
                out.acceleration[b] = state.acceleration[a];
                if wall {
                    out.displacement[b] = state.displacement[a];
                    out.wall_acceleration[b] = state.wall_acceleration[a];
                }
            }
        }
        if let (Some(a), Some(b)) = (from.pressure_dof(node), to.pressure_dof(node)) {
            out.solution[b] = state.solution[a];
        }
    }
    out
}
