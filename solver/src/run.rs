//! One simulation of a case, start to end: read the mesh and the geometry's sidecar, resolve
//! the boundary conditions, then for each step impose the conditions of its time, solve its
//! nonlinear system ([`crate::nonlinear`]), advance the generalized-α state (eqs. 10–11) and
//! record ([`crate::recorder`]). Where it starts from is [`crate::start`].

use crate::boundary::{faces_of, Conditions};
use crate::defective::HeldModes;
use crate::error::SolveError;
use crate::fluid::{Fluid, Weights};
use crate::motion::MeshMotion;
use crate::nonlinear::{Linearisation, Nonlinear};
use crate::recorder::Recorder;
use crate::state::{State, StepRecord};
use crate::strategy;
use crate::system::FlowSystem;
use crate::time::{Integrator, TimeStep};
use crate::wall::Solid;
use crate::windkessel;
use nalgebra::Vector3;
use pipeline::case::{Case, Simulation};
use pipeline::mesh::TaggedMesh;
use pipeline::sidecar::{GeometryFiles, Sidecar};
use std::path::PathBuf;
use std::time::Instant;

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

/// Whether a `time.periodic` run's last cycle repeats the one before: asked with the state at
/// the end of each period past the case's `end`; an error stops the run.
pub type CycleCheck<'a> = dyn FnMut(&State) -> Result<bool, String> + 'a;

/// A `time.periodic` run's cycles, in steps.
#[derive(Debug, Clone, Copy)]
struct Cycles {
    /// Steps in one period of the waveforms.
    period: usize,
    /// The last step the run may take: its start plus `max_cycles` periods.
    last: usize,
    max_cycles: usize,
}

/// What a finished run reports: its last state, the log's rows of the steps it took, its
/// unknowns and its wall-clock seconds.
pub struct Summary {
    pub state: State,
    pub steps: Vec<StepRecord>,
    pub n_dofs: usize,
    pub seconds: f64,
}

/// One simulation of a case on a mesh already read, set up once ([`Run::new`]) and run to its
/// end or on through its cycles: the discretisation, the conditions on the mesh, the nonlinear
/// and linear solvers with what they keep from step to step, and what it records.
pub struct Run<'m> {
    pub(crate) sim: Simulation,
    pub system: FlowSystem<'m>,
    /// The simulation's conditions resolved on the mesh.
    pub conditions: Conditions,
    pub(crate) nonlinear: Nonlinear,
    recorder: Recorder,
    /// Generalized-α with the case's Δt; `None` for a steady simulation.
    integrator: Option<Integrator>,
    n_steps: usize,
    cycles: Option<Cycles>,
    /// Why the linear strategy is not the one the case names, where it is not.
    linear_note: Option<String>,
    /// What solves a distributed run (PETSc's solver and the ranks).
    engine: Option<String>,
    /// Faces of every opening, inlet first.
    openings: Vec<(String, Vec<usize>)>,
    /// No console lines (a rank other than 0 is quiet whatever this says).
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
    ) -> Result<Run<'m>, SolveError> {
        let sim = case
            .simulation_named(name)
            .map_err(|e| SolveError::Input(e.to_string()))?
            .clone();
        let fluid = Fluid::from(
            case.fluid
                .expect("validated: a case with simulations has [fluid]"),
        );
        let sidecar_file = GeometryFiles::in_dir(&paths.geometry_dir).sidecar;
        let conditions = Conditions::new(
            case,
            name,
            &sim,
            mesh,
            (sidecar, &sidecar_file),
            &paths.case_file_dir,
        )
        .map_err(SolveError::Input)?;
        let solid = sim.wall.elastic().map(|w| Solid::of(case, w));
        let mut system = FlowSystem::new(mesh, fluid, solid);
        let mut modes = HeldModes::new(&system, &conditions, solid.is_none());
        let (method, linear_note) = strategy::choose(
            sim.solver.linear,
            solid.is_some(),
            system.n_dofs(),
            distributed(),
        );
        let pressure_fixed = conditions.pressure_level_vertices(mesh);
        // On several ranks, PETSc's solvers, and rank 0 writes.
        let (linear, writes, engine) =
            linear_solver(method, &mut system, &mut modes, &pressure_fixed)?;
        let motion = match solid {
            Some(_) => Some(
                MeshMotion::new(mesh, &system.dofs, &|tag| conditions.mesh_held(tag))
                    .map_err(SolveError::MeshMotion)?,
            ),
            None => None,
        };
        let nonlinear = Nonlinear::new(&system, sim.solver, (linear, method.name()), modes, motion);
        let integrator = sim.time.map(|t| Integrator::new(t.dt, t.rho_inf));
        let n_steps = sim
            .time
            .map_or(1, |t| (t.end / t.dt - 1e-9).ceil() as usize);
        let dt = integrator.map_or(0.0, |i| i.dt);
        let cycles = match sim.time.and_then(|t| t.periodic) {
            Some(periodic) => Some(Self::cycles(&sim, periodic, dt, paths)?),
            None => None,
        };
        let mut recorder = Recorder::new(&system, sim.output, &paths.out_dir, n_steps, dt);
        recorder.writes = writes;
        let openings = case
            .openings()
            .into_iter()
            .map(|n| {
                let (disk, _) = sidecar
                    .opening_tags(&n, &sidecar_file)
                    .map_err(SolveError::Input)?;
                Ok((n, faces_of(mesh, disk).collect()))
            })
            .collect::<Result<_, SolveError>>()?;
        Ok(Run {
            sim,
            system,
            conditions,
            nonlinear,
            recorder,
            integrator,
            n_steps,
            cycles,
            linear_note,
            engine,
            openings,
            quiet: false,
            initial: None,
        })
    }

    /// A periodic run's steps per period (which Δt must divide) and its last step allowed.
    fn cycles(
        sim: &Simulation,
        periodic: pipeline::case::Periodic,
        dt: f64,
        paths: &RunPaths,
    ) -> Result<Cycles, SolveError> {
        let period = sim
            .period(&paths.case_file_dir)
            .map_err(SolveError::Input)?
            .ok_or_else(|| {
                SolveError::Input("time.periodic: no waveform condition gives a period".into())
            })?;
        let steps = period / dt;
        if (steps - steps.round()).abs() > 1e-6 * steps || steps.round() < 1.0 {
            return Err(SolveError::Input(format!(
                "time.dt: {dt} s does not divide the waveforms' period {period} s, as time.periodic needs"
            )));
        }
        let first = (sim.start.time() / dt).round() as usize;
        let period = steps.round() as usize;
        Ok(Cycles {
            period,
            last: first + periodic.max_cycles * period,
            max_cycles: periodic.max_cycles,
        })
    }

    /// Run on to step `n` (a periodic run's next cycle, or a restart past the case's `end`).
    fn end_at(&mut self, n: usize) {
        self.n_steps = n;
        self.recorder.n_steps = n;
    }

    /// Step `step` of the run (a steady simulation's one step is at t = 0).
    pub(crate) fn time_step(&self, step: usize) -> TimeStep {
        let stabilisation = self.sim.solver.stabilisation;
        match &self.integrator {
            Some(i) => i.step(step, stabilisation),
            None => TimeStep::steady(step, stabilisation),
        }
    }

    /// Run to the end (or resume from the latest checkpoint with `restart`).
    pub fn run(&mut self, restart: bool) -> Result<Summary, SolveError> {
        self.run_observed(restart, &mut |_| {})
    }

    /// [`Run::run`], calling `observe` with the state after every step. A periodic run
    /// stops at the case's `end`: only [`Run::run_cycles`] can tell a cycle repeats.
    pub fn run_observed(
        &mut self,
        restart: bool,
        observe: &mut dyn FnMut(&State),
    ) -> Result<Summary, SolveError> {
        self.run_cycles(restart, observe, &mut |_| Ok(true))
    }

    /// [`Run::run_observed`], and a `time.periodic` run goes on past `end` a period at a time
    /// until `periodic` says its last cycle repeats the one before, or its cycles run out.
    pub fn run_cycles(
        &mut self,
        restart: bool,
        observe: &mut dyn FnMut(&State),
        periodic: &mut CycleCheck,
    ) -> Result<Summary, SolveError> {
        let began = Instant::now();
        let system = &self.system;
        let (n, nv, flexible) = (
            system.n_dofs(),
            system.dofs.n_velocity(),
            system.solid.is_some(),
        );
        self.recorder.quiet = self.quiet || !self.recorder.writes;
        let mut state = match (restart, &self.initial) {
            (true, _) => self.recorder.restart(n, nv, flexible)?,
            (false, Some(initial)) => initial.clone(),
            (false, None) => State::rest(n, nv, flexible),
        };
        let capacitors =
            windkessel::initial_pressures(self.conditions.windkessels().map(|(_, w)| w));
        if !restart {
            state.windkessel = capacitors;
        } else if state.windkessel.len() != capacitors.len() {
            return Err(SolveError::Input(format!(
                "--restart: the checkpoint has {} Windkessel pressures where the case has {} Windkessel outlets",
                state.windkessel.len(),
                capacitors.len()
            )));
        }
        if let Some(c) = self.cycles {
            // A restart past `end` resumes the cycle it stopped in.
            let past = state.step.saturating_sub(self.n_steps);
            self.end_at(self.n_steps + past.div_ceil(c.period) * c.period);
        }
        let system = &self.system;
        self.recorder
            .begin(system, &state, restart, self.integrator.is_some())?;
        let first = self.time_step(state.step + 1);
        let mass_weight = system.fluid.density * Weights::of(&first).mass;
        self.nonlinear.linear.renew(mass_weight);
        loop {
            state = self.steps_to_end(state, observe)?;
            let Some(c) = self.cycles else { break };
            if periodic(&state).map_err(SolveError::Input)? {
                break;
            }
            if self.n_steps + c.period > c.last {
                if !self.quiet {
                    println!(
                        "not periodic at t = {:.6} s: its {} cycles (time.periodic.max_cycles) are run",
                        state.time, c.max_cycles
                    );
                }
                break;
            }
            self.end_at(self.n_steps + c.period);
        }
        Ok(Summary {
            state,
            steps: std::mem::take(&mut self.recorder.steps),
            n_dofs: n,
            seconds: began.elapsed().as_secs_f64(),
        })
    }

    /// Step `state` on to the run's end step, recording each step.
    fn steps_to_end(
        &mut self,
        mut state: State,
        observe: &mut dyn FnMut(&State),
    ) -> Result<State, SolveError> {
        while state.step < self.n_steps {
            let step = self.time_step(state.step + 1);
            let outflows = self.windkessel_outflows(&state.solution);
            let pressures =
                self.conditions
                    .opening_pressures(step.time, &state.windkessel, &outflows);
            let imposed = self.system.imposed(&self.conditions, step.time, &pressures);
            let solved = match self.nonlinear.solve(&self.system, imposed, &state, &step) {
                Ok(solved) => solved,
                Err(d) => return Err(self.recorder.diverged(&self.system, &state, &step, d)),
            };
            let capacitors = windkessel::capacitors(
                self.conditions.windkessels().map(|(_, w)| w),
                &state.windkessel,
                &outflows,
                &self.windkessel_outflows(&solved.solution),
            );
            state = state.advance(&step, solved.solution, solved.displacement, capacitors);
            observe(&state);
            let record = self.measured(&state, solved.record);
            self.recorder
                .step(&self.system, &state, record, solved.history)?;
            if self.recorder.is_checkpoint(state.step) {
                self.nonlinear.linear.forget();
            }
        }
        Ok(state)
    }

    /// The residual of the step after `old` at the iterate `x` (its conditions imposed on it
    /// first) and Newton's product with `direction` (eq. 27 with a moving wall, eq. 23
    /// without), for checking Newton's matrix against differences of the residual; the held
    /// modes' equations are left out.
    pub fn linearisation(
        &mut self,
        old: &State,
        x: &[f64],
        direction: &[f64],
    ) -> Result<Linearisation, String> {
        let step = self.time_step(old.step + 1);
        let outflows = self.windkessel_outflows(&old.solution);
        let pressures = self
            .conditions
            .opening_pressures(step.time, &old.windkessel, &outflows);
        let imposed = self.system.imposed(&self.conditions, step.time, &pressures);
        let mut x = x.to_vec();
        let mut direction = direction.to_vec();
        for &(d, v) in &imposed.values {
            (x[d], direction[d]) = (v, 0.0);
        }
        self.nonlinear
            .linearisation(&self.system, &imposed, old, &step, &x, &direction)
    }

    /// The step's log row with what the converged state measures: the inflow, the net
    /// outflow through every opening and the lumen's volume.
    fn measured(&self, state: &State, mut record: StepRecord) -> StepRecord {
        let fluxes = self.opening_fluxes(state);
        record.inflow = -fluxes[0].1;
        record.net_outflow = fluxes.iter().map(|(_, q)| q).sum();
        record.lumen_volume = self.system.fluid_volume(&state.displacement);
        record
    }

    /// Flux of the state's velocity out through each opening.
    pub fn opening_fluxes(&self, state: &State) -> Vec<(String, f64)> {
        self.openings
            .iter()
            .map(|(name, faces)| (name.clone(), self.outflow(faces, &state.solution)))
            .collect()
    }

    /// Flux of the velocity of `x` out through `faces`.
    fn outflow(&self, faces: &[usize], x: &[f64]) -> f64 {
        let dofs = &self.system.dofs;
        self.conditions.flux(self.system.mesh, faces, |n| {
            let d = dofs.velocity_dof(n, 0).expect("fluid node");
            Vector3::new(x[d], x[d + 1], x[d + 2])
        })
    }

    /// The outflow of `x` through each Windkessel outlet ([`windkessel::outflows`]).
    fn windkessel_outflows(&self, x: &[f64]) -> Vec<f64> {
        let faces = self
            .conditions
            .windkessels()
            .map(|(o, _)| o.faces.as_slice());
        windkessel::outflows(faces, |f| self.outflow(f, x))
    }

    /// Whether this process writes the run's files and lines (on several ranks, rank 0 alone).
    pub fn writes(&self) -> bool {
        self.recorder.writes
    }

    /// The run's first console line: its size and its linear strategy.
    pub fn describe(&self, name: &str) -> String {
        let system = &self.system;
        let note = match &self.linear_note {
            Some(why) => format!(
                " (linear = \"{}\" in the case: {why})",
                self.sim.solver.linear.name()
            ),
            None => String::new(),
        };
        let engine = match &self.engine {
            Some(e) => format!(" ({e})"),
            None => String::new(),
        };
        format!(
            "simulation {name}: {} unknowns ({} velocity, {} pressure), {} fluid tetrahedra, linear solver {}{engine}{note}",
            system.n_dofs(),
            system.dofs.n_velocity(),
            system.dofs.n_pressure,
            system.mesh.count_region(pipeline::mesh::Region::Fluid),
            self.nonlinear.linear_name,
        )
    }
}

/// Read the stage inputs and run simulation `name`; a `time.periodic` one goes on until
/// `periodic` says its cycle repeats ([`Run::run_cycles`]).
pub fn run_simulation(
    case: &Case,
    name: &str,
    paths: &RunPaths,
    restart: bool,
    quiet: bool,
    periodic: &mut CycleCheck,
) -> Result<Summary, SolveError> {
    let (volume, boundary) = (
        paths.mesh_dir.join("mesh.vtu"),
        paths.mesh_dir.join("boundary.vtu"),
    );
    for f in [&volume, &boundary] {
        if !f.exists() {
            return Err(SolveError::Input(format!(
                "{}: no such file; run the mesh stage first",
                f.display()
            )));
        }
    }
    let mesh =
        TaggedMesh::read(&volume, &boundary).map_err(|e| SolveError::Input(e.to_string()))?;
    let sidecar = Sidecar::read(&GeometryFiles::in_dir(&paths.geometry_dir).sidecar)
        .map_err(|e| SolveError::Input(e.to_string()))?;
    let mut run = Run::new(case, name, &mesh, &sidecar, paths)?;
    run.quiet = quiet || !run.writes();
    if !run.quiet {
        println!("{}", run.describe(name));
        let derived = case.derived_values(name);
        for (what, value, rule) in derived.iter().chain(&run.conditions.derived) {
            println!("  {what} = {value}: {rule}");
        }
    }
    if !restart {
        run.initial = run.start(case, name, &sidecar, paths)?;
    }
    run.run_cycles(restart, &mut |_| {}, periodic)
}

/// Whether this process is one of MPI ranks that solve together.
fn distributed() -> bool {
    #[cfg(feature = "mpi")]
    return petsc::world().is_some();
    #[cfg(not(feature = "mpi"))]
    false
}

/// The run's linear solver for `method`, whether this process writes the run's files, and
/// what solves a distributed run: on several MPI ranks, PETSc's, with `system` restricted to
/// this rank's rows (crate::distributed).
type Linear = (Box<dyn linalg::LinearSolver>, bool, Option<String>);

// Without the `mpi` feature the held modes stay as they are.
#[cfg_attr(not(feature = "mpi"), allow(unused_variables))]
fn linear_solver(
    method: pipeline::case::LinearMethod,
    system: &mut FlowSystem,
    modes: &mut HeldModes,
    pressure_fixed: &[u32],
) -> Result<Linear, SolveError> {
    #[cfg(feature = "mpi")]
    if let Some(world) = petsc::world() {
        use crate::distributed::{kind_of, sum_over_ranks, Distributed, Layout};
        let name = kind_of(method).map_err(SolveError::Input)?;
        let layout = Layout::of(system, world.rank, world.size).map_err(SolveError::Input)?;
        system.distribute(layout.owned.clone(), sum_over_ranks);
        modes.distribute(&layout.owned, sum_over_ranks);
        let linear = Distributed::new(method, system, layout).map_err(SolveError::Input)?;
        let ranks = match world.size {
            1 => "1 MPI rank".to_string(),
            n => format!("{n} MPI ranks"),
        };
        return Ok((
            Box::new(linear),
            world.rank == 0,
            Some(format!("{name} on {ranks}")),
        ));
    }
    Ok((strategy::build(method, system, pressure_fixed), true, None))
}
