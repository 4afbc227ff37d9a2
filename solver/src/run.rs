//! One simulation of a case, start to end: read the mesh and the geometry's sidecar, resolve
//! the boundary conditions, step in time (or solve the steady problem) with Picard iterations
//! in each step, and write fields, logs and checkpoints as it goes.
//!
//! Nonlinear iterations are Picard (Oseen): the convecting velocity is the last iterate. It
//! converges from any start at the Reynolds numbers of these studies, needs no derivative of
//! the streamline-upwind term, and keeps the matrix of the preconditioner the same kind at
//! every iteration; Newton would converge in fewer iterations (about 4 against 10–15 to 1e-10
//! at Re ≈ 10 in the tube) and is the natural next step for the steady solve.
//!
//! A step converges when the residual on the free rows (those not imposed by a condition),
//! ‖b − A(x_k) x_k‖, falls below `nonlinear_tolerance` × max(first residual of the step,
//! ‖b‖ on the free rows): relative to where the step started, or, for a step that starts
//! nearly converged, to the size of the step's own terms.

use crate::boundary::{faces_of, Conditions};
use crate::fluid::{Fluid, Weights};
use crate::motion::MeshMotion;
use crate::output::{
    checkpoint_path, iteration_table, latest_checkpoint, read_checkpoint, read_step_table,
    step_table, write_checkpoint, write_pvd, FieldWriter, IterationRecord, State, StepRecord,
};
use crate::system::{FlowSystem, HeldMode, ModeRows, StepData};
use crate::time::GeneralizedAlpha;
use crate::wall::{Solid, WallWeights};
use fem::dofmap::DofMap;
use nalgebra::Vector3;
use pipeline::case::{Case, Simulation, SolverSettings, Start, StartFrom};
use pipeline::mesh::{Region, SurfaceTag, TaggedMesh};
use pipeline::sidecar::Sidecar;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// A converged step (solution, displacement, log row, residual history), or why it failed and
/// the history.
type StepOutcome =
    Result<(Vec<f64>, Vec<f64>, StepRecord, Vec<IterationRecord>), (String, Vec<IterationRecord>)>;

/// Newton takes over from Picard once the residual is below this fraction of the step's
/// first: close enough for its quadratic convergence, far enough to save most iterations.
const NEWTON_SWITCH: f64 = 1e-1;

/// A residual this many times the step's first one is divergence.
const GROWTH_LIMIT: f64 = 1e8;

/// Where a run reads and writes.
pub struct RunPaths {
    /// The case file's folder (waveform files are relative to it).
    pub case_file_dir: PathBuf,
    /// The geometry stage's folder (`geometry.json`).
    pub geometry_dir: PathBuf,
    /// The mesh stage's folder (`mesh.vtu`, `boundary.vtu`).
    pub mesh_dir: PathBuf,
    /// This simulation's output folder.
    pub out_dir: PathBuf,
}

/// What a finished run reports.
pub struct Summary {
    pub state: State,
    pub steps: Vec<StepRecord>,
    pub n_dofs: usize,
    pub seconds: f64,
}

pub struct Run<'m> {
    sim: Simulation,
    pub system: FlowSystem<'m>,
    pub conditions: Conditions,
    writer: FieldWriter,
    /// The fluid mesh's motion, for a flexible wall.
    motion: Option<Mutex<MeshMotion>>,
    /// Faces of every opening, inlet first.
    openings: Vec<(String, Vec<usize>)>,
    /// The directions of the solution the linear solves hold: profiled pressure openings, and
    /// then the pressure level.
    modes: Vec<HeldMode>,
    out: PathBuf,
    pub quiet: bool,
    /// The state at t = 0 of a fresh run (default: at rest).
    pub initial: Option<State>,
}

impl<'m> Run<'m> {
    /// Set up simulation `name` of `case` on `mesh`.
    pub fn new(
        case: &Case,
        name: &str,
        mesh: &'m TaggedMesh,
        sidecar: &Sidecar,
        paths: &RunPaths,
    ) -> Result<Run<'m>, String> {
        let sim = case.simulation_named(name)?.clone();
        let fluid = Fluid::from(
            case.fluid
                .expect("validated: a case with simulations has [fluid]"),
        );
        let conditions = Conditions::new(case, name, &sim, mesh, sidecar, &paths.case_file_dir)?;
        let solid = sim.wall.elastic().map(|w| Solid::from(*w));
        let system = FlowSystem::new(
            mesh,
            fluid,
            solid,
            &conditions.pressure_level_vertices(mesh),
        );
        let modes = system.held_modes(&conditions, solid.is_none());
        let writer = FieldWriter::new(&system);
        let motion = match solid {
            Some(_) => Some(Mutex::new(
                MeshMotion::new(mesh, &system.dofs, &|tag| conditions.mesh_held(tag))
                    .map_err(|e| format!("mesh motion: {e}"))?,
            )),
            None => None,
        };
        let openings = case
            .openings()
            .iter()
            .map(|n| {
                let tag = SurfaceTag::from_name(n).expect("an opening");
                (n.to_string(), faces_of(mesh, tag).collect())
            })
            .collect();
        Ok(Run {
            sim,
            system,
            conditions,
            writer,
            motion,
            openings,
            modes,
            out: paths.out_dir.clone(),
            quiet: false,
            initial: None,
        })
    }

    fn fields_dir(&self) -> PathBuf {
        self.out.join("fields")
    }

    fn checkpoints_dir(&self) -> PathBuf {
        self.out.join("checkpoints")
    }

    fn flexible(&self) -> bool {
        self.system.solid.is_some()
    }

    /// Flux of the state's velocity out through each opening.
    pub fn opening_fluxes(&self, state: &State) -> Vec<(String, f64)> {
        let x = &state.solution;
        let dofs = &self.system.dofs;
        self.openings
            .iter()
            .map(|(name, faces)| {
                let q = self.conditions.flux(self.system.mesh, faces, |n| {
                    let d = dofs.velocity_dof(n, 0).expect("fluid node");
                    Vector3::new(x[d], x[d + 1], x[d + 2])
                });
                (name.clone(), q)
            })
            .collect()
    }

    fn write_fields(&self, state: &State, file: &str) -> Result<(), String> {
        let grid = self.writer.grid(&self.system, state);
        grid.write(&self.fields_dir().join(file))
            .map_err(|e| e.to_string())
    }

    /// Run to the end (or resume from the latest checkpoint with `restart`).
    pub fn run(&mut self, restart: bool) -> Result<Summary, String> {
        self.run_observed(restart, &mut |_| {})
    }

    /// [`Run::run`], calling `observe` with the state after every step.
    pub fn run_observed(
        &mut self,
        restart: bool,
        observe: &mut dyn FnMut(&State),
    ) -> Result<Summary, String> {
        let start = Instant::now();
        std::fs::create_dir_all(&self.out)
            .map_err(|e| format!("{}: cannot create: {e}", self.out.display()))?;
        let n = self.system.n_dofs();
        let nv = self.system.dofs.n_velocity();
        let (dt, n_steps, ga) = match &self.sim.time {
            Some(t) => (
                t.dt,
                (t.end / t.dt - 1e-9).ceil() as usize,
                Some(GeneralizedAlpha::first_order(t.rho_inf)),
            ),
            None => (0.0, 1, None),
        };
        let flexible = self.flexible();
        let mut state = self
            .initial
            .clone()
            .unwrap_or_else(|| State::rest(n, nv, flexible));
        let mut steps: Vec<StepRecord> = Vec::new();
        let mut iterations: Vec<IterationRecord> = Vec::new();
        let log_path = self.out.join("log.parquet");
        let iter_path = self.out.join("iterations.parquet");
        if restart {
            let ck = latest_checkpoint(&self.checkpoints_dir()).ok_or_else(|| {
                format!(
                    "--restart: no checkpoint in {}",
                    self.checkpoints_dir().display()
                )
            })?;
            state = read_checkpoint(&ck, n, nv, flexible)?;
            if (state.time - state.step as f64 * dt).abs() > 1e-9 * dt.max(1e-300) {
                return Err(format!(
                    "{}: step {} at t = {} s does not fall on this case's steps of {dt} s",
                    ck.display(),
                    state.step,
                    state.time
                ));
            }
            if log_path.exists() {
                steps = read_step_table(&log_path)?;
                steps.retain(|r| r.step <= state.step);
            }
            if !self.quiet {
                println!(
                    "restart from {} (step {}, t = {} s)",
                    ck.display(),
                    state.step,
                    state.time
                );
            }
        }
        let mut pvd: Vec<(f64, String)> = Vec::new();
        let every = self.sim.output.every;
        let is_output = |s: usize| s.is_multiple_of(every) || s == n_steps;
        for s in 0..=state.step {
            let file = format!("step_{s:06}.vtu");
            if is_output(s) && self.fields_dir().join(&file).exists() {
                pvd.push((s as f64 * dt, format!("fields/{file}")));
            }
        }
        if !restart && ga.is_some() {
            // The start (at rest, or the state carried over) is the series' first frame.
            let file = format!("step_{:06}.vtu", state.step);
            self.write_fields(&state, &file)?;
            pvd = vec![(state.time, format!("fields/{file}"))];
        }

        let mut values = vec![0.0; self.system.pattern.nnz()];
        let mut rhs = vec![0.0; n];
        while state.step < n_steps {
            let step = state.step + 1;
            let t_new = if ga.is_some() { step as f64 * dt } else { 0.0 };
            let (weights, rho_cm) = match &ga {
                Some(ga) => {
                    let w = Weights::generalized_alpha(ga, dt, self.sim.solver.upwind);
                    (w, self.system.fluid.density * w.mass)
                }
                None => (
                    Weights {
                        upwind: self.sim.solver.upwind,
                        ..Weights::STEADY
                    },
                    0.0,
                ),
            };
            let outcome = self.solve_step(
                &state,
                step,
                t_new,
                &weights,
                rho_cm,
                dt,
                ga.is_some(),
                &mut values,
                &mut rhs,
            );
            let (x, displacement, mut record, history) = match outcome {
                Ok(ok) => ok,
                Err((message, history)) => {
                    iterations.extend(history);
                    let file = format!("last_good_step_{:06}.vtu", state.step);
                    self.write_fields(&state, &file)?;
                    write_checkpoint(
                        &checkpoint_path(&self.checkpoints_dir(), state.step),
                        &state,
                    )
                    .map_err(|e| e.to_string())?;
                    self.write_logs(&log_path, &steps, &iter_path, &iterations)?;
                    return Err(format!(
                        "step {step} (t = {} s) diverged: {message}; the last good state (step {}) is in {} and {}",
                        // Rounded to 1 ns: k Δt prints as 0.080835, not 0.08083499999999999.
                        (t_new * 1e9).round() / 1e9,
                        state.step,
                        self.fields_dir().join(&file).display(),
                        self.checkpoints_dir().display()
                    ));
                }
            };
            iterations.extend(history);
            // One acceleration history per side (eq. 10 with each side's γ), from the same v.
            let acceleration = match &ga {
                Some(ga) => (0..nv)
                    .map(|i| ga.acceleration(x[i], state.solution[i], state.acceleration[i], dt))
                    .collect(),
                None => state.acceleration,
            };
            let wall_acceleration = match (&ga, flexible) {
                (Some(_), true) => {
                    let gs = GeneralizedAlpha::second_order(self.rho_inf());
                    (0..nv)
                        .map(|i| {
                            gs.acceleration(x[i], state.solution[i], state.wall_acceleration[i], dt)
                        })
                        .collect()
                }
                _ => state.wall_acceleration,
            };
            state = State {
                step,
                time: t_new,
                solution: x,
                acceleration,
                wall_acceleration,
                displacement,
            };
            observe(&state);
            let fluxes = self.opening_fluxes(&state);
            record.inflow = -fluxes[0].1;
            record.net_outflow = fluxes.iter().map(|(_, q)| q).sum();
            record.lumen_volume = self.system.fluid_volume(&state.displacement);
            if !self.quiet {
                let wall = if flexible {
                    format!(
                        ", lumen volume {:.6e} m³, min det J/J₀ {:.4} (cell {}), mesh {} linear",
                        record.lumen_volume,
                        record.min_jacobian,
                        record.min_jacobian_cell,
                        record.mesh_linear_iterations
                    )
                } else {
                    String::new()
                };
                println!(
                    "step {step}/{n_steps} t = {t_new:.6} s: {} nonlinear ({} linear) iterations, residual {:.2e} → {:.2e}, inflow {:.4e} m³/s, net outflow {:.1e}{wall}, assembly {:.2} s, solve {:.2} s",
                    record.nonlinear_iterations,
                    record.linear_iterations,
                    record.first_residual,
                    record.residual,
                    record.inflow,
                    record.net_outflow,
                    record.assembly_seconds,
                    record.solve_seconds
                );
            }
            steps.push(record);
            if is_output(step) {
                let file = format!("step_{step:06}.vtu");
                self.write_fields(&state, &file)?;
                pvd.push((t_new, format!("fields/{file}")));
                write_pvd(&self.out.join("flow.pvd"), &pvd).map_err(|e| e.to_string())?;
            }
            let every_ck = self.sim.output.checkpoint_every;
            if every_ck > 0 && step.is_multiple_of(every_ck) {
                write_checkpoint(&checkpoint_path(&self.checkpoints_dir(), step), &state)
                    .map_err(|e| e.to_string())?;
            }
            self.write_logs(&log_path, &steps, &iter_path, &iterations)?;
        }
        Ok(Summary {
            state,
            steps,
            n_dofs: n,
            seconds: start.elapsed().as_secs_f64(),
        })
    }

    fn write_logs(
        &self,
        log: &Path,
        steps: &[StepRecord],
        iter_path: &Path,
        iterations: &[IterationRecord],
    ) -> Result<(), String> {
        pipeline::table::write_parquet(log, &mut step_table(steps)).map_err(|e| e.to_string())?;
        // The residual history of a restarted run starts at the restart.
        pipeline::table::write_parquet(iter_path, &mut iteration_table(iterations))
            .map_err(|e| e.to_string())
    }

    /// The state a fresh run starts from, by the simulation's `start`: none for rest.
    pub fn start(
        &self,
        case: &Case,
        name: &str,
        sidecar: &Sidecar,
        paths: &RunPaths,
    ) -> Result<Option<State>, String> {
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
        &self,
        case: &Case,
        name: &str,
        sidecar: &Sidecar,
        paths: &RunPaths,
    ) -> Result<State, String> {
        let t0 = Instant::now();
        let (start, record) = if self.flexible() {
            let mut rigid_case = case.clone();
            let sim = rigid_case
                .simulation
                .get_mut(name)
                .expect("this run's simulation");
            sim.wall = pipeline::case::WallModel::Rigid;
            // The LU the flexible run factors anyway, not the block preconditioner.
            sim.solver.linear = pipeline::case::LinearMethod::FrozenLu;
            let rigid = Run::new(&rigid_case, name, self.system.mesh, sidecar, paths)?;
            let (solved, record) = rigid.steady_state()?;
            let state = carry_over(&rigid.system.dofs, &solved, &self.system.dofs, true);
            (state, record)
        } else {
            let start = self.steady_state()?;
            self.system.renew_factors();
            start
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
    fn start_from(&self, case: &Case, from: &StartFrom, paths: &RunPaths) -> Result<State, String> {
        let source = &case.simulation[&from.from];
        let file = start_checkpoint(case, from, &paths.mesh_dir);
        if !file.exists() {
            return Err(format!(
                "{}: no such file; start.from needs simulation {} run first",
                file.display(),
                from.from
            ));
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
        let saved = read_checkpoint(&file, dofs.n_dofs(), dofs.n_velocity(), flexible)?;
        let mut state = carry_over(&dofs, &saved, &self.system.dofs, self.flexible());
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
    fn steady_state(&self) -> Result<(State, StepRecord), String> {
        let n = self.system.n_dofs();
        let rest = State::rest(n, self.system.dofs.n_velocity(), self.flexible());
        let weights = Weights {
            upwind: self.sim.solver.upwind,
            ..Weights::STEADY
        };
        let mut values = vec![0.0; self.system.pattern.nnz()];
        let mut rhs = vec![0.0; n];
        match self.solve_step(
            &rest,
            0,
            0.0,
            &weights,
            0.0,
            0.0,
            false,
            &mut values,
            &mut rhs,
        ) {
            Ok((solution, _, record, _)) => Ok((State { solution, ..rest }, record)),
            Err((why, _)) => Err(format!(
                "the steady start (start = \"steady\") at t = 0: {why}"
            )),
        }
    }

    /// ρ∞ of the time stepping (unused by a steady solve).
    fn rho_inf(&self) -> f64 {
        self.sim.time.map_or(0.5, |t| t.rho_inf)
    }

    /// The nonlinear iterations of one step: Picard, then Newton; with a flexible wall each
    /// iteration first moves the mesh to where the iterate puts the wall (eq. 11 on the wall,
    /// the extension into the fluid), so the step converges in flow and geometry together.
    /// On failure, the message and the residual history.
    #[allow(clippy::too_many_arguments)]
    fn solve_step(
        &self,
        state: &State,
        step: usize,
        t_new: f64,
        weights: &Weights,
        rho_cm: f64,
        dt: f64,
        transient: bool,
        values: &mut [f64],
        rhs: &mut [f64],
    ) -> StepOutcome {
        let nv = self.system.dofs.n_velocity();
        let settings = &self.sim.solver;
        let mut x = state.solution.clone();
        let mut history = Vec::new();
        let mut record = StepRecord {
            step,
            time: t_new,
            nonlinear_iterations: 0,
            linear_iterations: 0,
            first_residual: 0.0,
            residual: 0.0,
            assembly_seconds: 0.0,
            solve_seconds: 0.0,
            inflow: 0.0,
            net_outflow: 0.0,
            min_jacobian: 1.0,
            min_jacobian_cell: 0,
            lumen_volume: 0.0,
            interface_iterations: 0,
            mesh_linear_iterations: 0,
        };
        // The wall's generalized-α (second-order family) and the displacement its stiffness
        // acts on from the last step, ũⁿ (eq. 13).
        let wall_ga = GeneralizedAlpha::second_order(self.rho_inf());
        let flexible = self.flexible();
        let (wall_weights, wall_history) = if flexible && transient {
            let h = (0..nv)
                .map(|i| {
                    wall_ga.stiffness_history(
                        state.displacement[i],
                        state.solution[i],
                        state.wall_acceleration[i],
                        dt,
                    )
                })
                .collect();
            (WallWeights::generalized_alpha(&wall_ga, dt), h)
        } else {
            (WallWeights::STATIC, Vec::new())
        };
        let mut displacement = state.displacement.clone();
        let mut mesh_velocity = vec![0.0; displacement.len()];
        // The conditions of the step's time, the same at every iteration; the iterate starts
        // on them.
        let mut imposed = self.system.imposed(&self.conditions, t_new);
        for &(d, v) in &imposed.values {
            x[d] = v;
        }
        // A held mode's unknowns are held in the linear solves, which move them through the
        // mode's amplitude below; a profile's start is projected onto it.
        for m in &self.modes {
            if m.projects {
                for &(d, _) in &m.vector {
                    x[d] = 0.0;
                }
                m.add(&mut x, m.amplitude(&state.solution));
            }
            for &d in &m.held {
                imposed.values.push((d, x[d]));
                imposed.fixed[d] = true;
            }
        }
        // Per held mode, the response z_j of the linear system to a unit amplitude, with the
        // other unknowns free: refreshed when the matrix changes kind.
        let mut responses: Vec<Vec<f64>> = Vec::new();
        let fixed = &imposed.fixed;
        let mut r = vec![0.0; x.len()];
        let fail = |why: String, history: &Vec<IterationRecord>| {
            let trail: Vec<String> = history
                .iter()
                .map(|h| format!("{:.2e}", h.residual))
                .collect();
            Err((
                format!("{why} (residuals {})", trail.join(", ")),
                history.clone(),
            ))
        };
        let mut newton = false;
        for k in 0..=settings.max_nonlinear {
            let t0 = Instant::now();
            if flexible && transient {
                // The wall where the iterate puts it (eq. 11), and the fluid mesh after it.
                for i in 0..nv {
                    if self.system.wall_node[i / 3] {
                        displacement[i] = wall_ga.displacement(
                            state.displacement[i],
                            x[i],
                            state.solution[i],
                            state.wall_acceleration[i],
                            dt,
                        );
                    }
                }
                let motion = self.motion.as_ref().expect("a flexible run moves its mesh");
                let mut motion = motion.lock().expect("not poisoned");
                match motion.extend(&mut displacement) {
                    Ok(its) => record.mesh_linear_iterations += its,
                    Err(e) => return fail(format!("mesh motion: {e}"), &history),
                }
                for i in 0..nv {
                    mesh_velocity[i] = if self.system.fluid_node[i / 3] {
                        (displacement[i] - state.displacement[i]) / dt
                    } else {
                        0.0
                    };
                }
                let (jmin, cell) = self.system.min_jacobian(&displacement);
                record.min_jacobian = jmin;
                record.min_jacobian_cell = cell;
                record.interface_iterations += 1;
                if jmin <= 0.0 {
                    return fail(
                        format!("fluid element {cell} of mesh.vtu is inverted by the wall's motion (det J/det J_ref = {jmin:.3})"),
                        &history,
                    );
                }
            }
            let data = StepData {
                old: transient.then_some(state),
                weights: *weights,
                wall_weights,
                wall_history: &wall_history,
                mesh_displacement: &displacement,
                mesh_velocity: &mesh_velocity,
            };
            self.system.assemble(&x[..nv], &data, newton, values, rhs);
            let mut kept = self.system.impose(&imposed, values, rhs, &self.modes, &x);
            record.assembly_seconds += t0.elapsed().as_secs_f64();
            self.system.pattern.mul(values, &x, &mut r);
            let (mut res, mut b_norm) = (0.0, 0.0);
            for d in 0..r.len() {
                r[d] = if fixed[d] { 0.0 } else { rhs[d] - r[d] };
                res += r[d] * r[d];
                if !fixed[d] {
                    b_norm += rhs[d] * rhs[d];
                }
            }
            res += kept.iter().map(|k| k.residual * k.residual).sum::<f64>();
            let (res, b_norm) = (f64::sqrt(res), f64::sqrt(b_norm));
            if k == 0 {
                record.first_residual = res;
            }
            record.residual = res;
            history.push(IterationRecord {
                step,
                iteration: k,
                residual: res,
                linear_iterations: 0,
            });
            if !res.is_finite() {
                return fail("the residual is not a number".into(), &history);
            }
            let target = settings.nonlinear_tolerance * record.first_residual.max(b_norm);
            if res <= target {
                return Ok((x, displacement, record, history));
            }
            if res > GROWTH_LIMIT * record.first_residual {
                return fail(
                    format!("the residual grew by {:.1e}", res / record.first_residual),
                    &history,
                );
            }
            if k == settings.max_nonlinear {
                return fail(
                    format!(
                        "no convergence to {:e} in {} nonlinear iterations",
                        settings.nonlinear_tolerance, settings.max_nonlinear
                    ),
                    &history,
                );
            }
            if settings.newton && !newton && res < NEWTON_SWITCH * record.first_residual {
                // Reassemble Newton's matrix at this iterate (the residual is the same).
                newton = true;
                let t0 = Instant::now();
                self.system.assemble(&x[..nv], &data, true, values, rhs);
                kept = self.system.impose(&imposed, values, rhs, &self.modes, &x);
                record.assembly_seconds += t0.elapsed().as_secs_f64();
                responses.clear();
            }
            let t0 = Instant::now();
            let linear = if flexible {
                let contraction = match history.len() {
                    0 | 1 => 1.0,
                    k => res / history[k - 2].residual,
                };
                inexact(settings, contraction, target / res)
            } else {
                *settings
            };
            let settings = &linear;
            let solve = match self.system.solve(values, &r, settings, rho_cm) {
                Ok(s) => s,
                Err(e) => return fail(e.to_string(), &history),
            };
            let mut linear_iterations = solve.iterations;
            let mut dx = solve.solution;
            if !self.modes.is_empty() {
                if responses.is_empty() {
                    match self.mode_responses(values, fixed, settings, rho_cm) {
                        Ok((z, its)) => {
                            responses = z;
                            linear_iterations += its;
                        }
                        Err(e) => return fail(e, &history),
                    }
                }
                match self.amplitude_update(&kept, &responses, &dx) {
                    Ok(da) => {
                        for (z, a) in responses.iter().zip(da) {
                            for (d, zi) in dx.iter_mut().zip(z) {
                                *d += a * zi;
                            }
                        }
                    }
                    Err(e) => return fail(e, &history),
                }
            }
            record.solve_seconds += t0.elapsed().as_secs_f64();
            record.nonlinear_iterations += 1;
            record.linear_iterations += linear_iterations;
            history.last_mut().expect("pushed").linear_iterations = linear_iterations;
            for (xi, d) in x.iter_mut().zip(&dx) {
                *xi += d;
            }
        }
        unreachable!("the loop returns at its last iteration")
    }
}

/// The linear solves' settings for an inexact Newton step (Eisenstat & Walker, SIAM J. Sci.
/// Comput. 17, 1996): A δx = r is solved only to the relative residual
/// η = clamp(0.1 max(ρ, r_target/r), η_min, 10⁻²), with ρ = r_k/r_{k−1} the contraction the
/// iteration shows and r_target/r how far it is from the step's target. A solve more exact than
/// a tenth of what the nonlinear iteration gains per step is wasted, and so is one that brings
/// the residual further than a decade below the target; the step's test on the full residual
/// still decides. Used with a wall, where every FGMRES iteration applies a frozen LU and the
/// geometry's fixed point sets the rate. Not on rigid walls: there the continuity rows would be
/// solved only to the step's tolerance, and the transient tube's net outflow grows from below
/// 1e-8 of the inflow (its test's bound) to 2.4e-7.
fn inexact(settings: &SolverSettings, contraction: f64, to_target: f64) -> SolverSettings {
    let eta = 0.1 * contraction.max(to_target);
    SolverSettings {
        linear_tolerance: eta.min(1e-2).max(settings.linear_tolerance),
        ..*settings
    }
}

impl Run<'_> {
    /// The response z_j = m_j + y_j of the imposed system D to a unit amplitude of held mode
    /// j (vector m_j): D y_j = −D m_j on the free rows, 0 on the held ones; and the linear
    /// iterations spent.
    fn mode_responses(
        &self,
        values: &[f64],
        fixed: &[bool],
        settings: &pipeline::case::SolverSettings,
        rho_cm: f64,
    ) -> Result<(Vec<Vec<f64>>, usize), String> {
        let n = fixed.len();
        let mut its = 0;
        let mut out = Vec::new();
        for m in &self.modes {
            let mut mode = vec![0.0; n];
            m.add(&mut mode, 1.0);
            let mut b = vec![0.0; n];
            self.system.pattern.mul(values, &mode, &mut b);
            for (bi, &f) in b.iter_mut().zip(fixed) {
                *bi = if f { 0.0 } else { -*bi };
            }
            let solve = self
                .system
                .solve(values, &b, settings, rho_cm)
                .map_err(|e| e.to_string())?;
            its += solve.iterations;
            let mut z = solve.solution;
            for (zi, p) in z.iter_mut().zip(&mode) {
                *zi += p;
            }
            out.push(z);
        }
        Ok((out, its))
    }

    /// The amplitudes' update δa that makes the held modes' equations hold for
    /// x + dx + Σ δa_j z_j to first order: S δa = g − c, S_ij = e_i(A z_j), c_i = e_i(A dx),
    /// e_i the equation of mode i on the rows as assembled.
    fn amplitude_update(
        &self,
        kept: &[ModeRows],
        responses: &[Vec<f64>],
        dx: &[f64],
    ) -> Result<Vec<f64>, String> {
        let m = self.modes.len();
        // A resistance's term R q² a, whose rows the held equations leave out of A, acts on
        // the mode's own amplitude: z_j has amplitude δ_ij on mode i.
        let s = nalgebra::DMatrix::from_fn(m, m, |i, j| {
            let mode = &self.modes[i];
            let series = if i == j {
                mode.resistance * mode.flux * mode.flux
            } else {
                0.0
            };
            self.system.mode_product(mode, &kept[i], &responses[j]) + series
        });
        let rhs = nalgebra::DVector::from_fn(m, |i, _| {
            kept[i].residual - self.system.mode_product(&self.modes[i], &kept[i], dx)
        });
        s.lu()
            .solve(&rhs)
            .map(|v| v.iter().copied().collect())
            .ok_or_else(|| {
                "the held modes' equations (profiled openings, pressure level) are singular"
                    .to_string()
            })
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

/// Read the stage inputs and run simulation `name`.
pub fn run_simulation(
    case: &Case,
    name: &str,
    paths: &RunPaths,
    restart: bool,
    quiet: bool,
) -> Result<Summary, String> {
    let (volume, boundary) = (
        paths.mesh_dir.join("mesh.vtu"),
        paths.mesh_dir.join("boundary.vtu"),
    );
    for f in [&volume, &boundary] {
        if !f.exists() {
            return Err(format!(
                "{}: no such file; run the mesh stage first",
                f.display()
            ));
        }
    }
    let mesh = TaggedMesh::read(&volume, &boundary).map_err(|e| e.to_string())?;
    let sidecar = Sidecar::read(&paths.geometry_dir.join("geometry.json"))?;
    let mut run = Run::new(case, name, &mesh, &sidecar, paths)?;
    run.quiet = quiet;
    if !quiet {
        println!(
            "simulation {name}: {} unknowns ({} velocity, {} pressure), {} fluid tetrahedra",
            run.system.n_dofs(),
            run.system.dofs.n_velocity(),
            run.system.dofs.n_pressure,
            mesh.count_region(pipeline::mesh::Region::Fluid)
        );
    }
    if !restart {
        run.initial = run.start(case, name, &sidecar, paths)?;
    }
    run.run(restart)
}
