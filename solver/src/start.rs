//! Where a fresh run starts (the case's `start`): at rest, from the steady flow under the
//! conditions at t = 0, or from another simulation's checkpoint, carried over node by node.

use crate::boundary::faces_of;
use crate::error::SolveError;
use crate::fluid::Weights;
use crate::output::{checkpoint_path, read_checkpoint};
use crate::run::{Run, RunPaths};
use crate::state::{State, StepRecord};
use crate::system::{FlowSystem, StepData};
use crate::wall::WallWeights;
use analytic::windkessel::{self, Rcr};
use fem::dofmap::DofMap;
use linalg::LuFactor;
use pipeline::case::{Case, Start, StartFrom, WallStart};
use pipeline::mesh::{Region, SurfaceTag, TaggedMesh};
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
        match &self.sim.start.clone() {
            Start::Rest => Ok(None),
            Start::Steady => self.steady_start(case, name, sidecar, paths).map(Some),
            Start::From(from) => self.start_from(case, name, from, paths).map(Some),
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
    /// over node by node (`start = { from, time }`); the run's steps continue from it. A wall
    /// new to the run starts at rest, undeformed or (`wall = "loaded"`) under [`Run::load_wall`].
    fn start_from(
        &mut self,
        case: &Case,
        name: &str,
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
        if from.wall == WallStart::Loaded {
            self.load_wall(case, name, &mut state, &paths.case_file_dir)?;
        }
        Ok(state)
    }

    /// The wall of `state` displaced by a uniform lumen pressure p₀, the mesh extended with
    /// it, and the Windkessels' capacitors set to match: p₀ and the capacitors' pressures are
    /// the periodic state at the start of the 0D model whose outlets' root holds the artery's
    /// compliance C_a, the lumen volume the wall adds under p₀ per pascal ([`StaticWall`]).
    /// The slow mode of an artery filling to its mean pressure through the RCRs (time constant
    /// ≈ R_d (C + C_a)) then starts near zero (docs/windkessel.md, "A loaded start").
    fn load_wall(
        &mut self,
        case: &Case,
        name: &str,
        state: &mut State,
        case_dir: &Path,
    ) -> Result<(), SolveError> {
        let input = |e: String| SolveError::Input(format!("simulation.{name}.start.wall: {e}"));
        let (elements, distal): (Vec<Rcr>, Vec<f64>) = self
            .conditions
            .windkessels()
            .map(|(_, w)| (w.elements, w.distal_pressure))
            .unzip();
        if distal.iter().any(|&p| p != distal[0]) {
            return Err(input(format!(
                "\"loaded\" needs one distal pressure for every Windkessel outlet; they have {distal:?}"
            )));
        }
        let (flow, period) = windkessel::inflow(case, name, case_dir).map_err(input)?;
        let outer = self.conditions.outer_pressure.as_ref().map_or(0.0, |o| o.1);
        let mesh = self.system.mesh;
        let wall_mesh = mesh.region_only(Region::Wall);
        let wall = StaticWall::new(&wall_mesh, self)?;
        let rest = self.system.fluid_volume(&state.displacement);
        let motion = self
            .nonlinear
            .motion()
            .expect("a flexible run moves its mesh");
        // C_a and p₀ depend on each other, and the volume on the load's square: the load acts
        // on the displaced lumen (as the fluid's does) and the volume grows by the strain's
        // square, a few % at the carotid's distension. A fixed point, from the linear C_a.
        let mut compliance = wall.linear_compliance(self);
        let linear = compliance;
        let (mut load, mut capacitors) = (0.0, Vec::new());
        for _ in 0..6 {
            let (root, c) =
                windkessel::compliant_root(&elements, compliance, &flow, period, state.time);
            (load, capacitors) = (root + distal[0] - outer, c);
            state.displacement = wall.displacement(self, &state.displacement, load);
            motion.extend(&mut state.displacement);
            compliance = (self.system.fluid_volume(&state.displacement) - rest) / load;
        }
        let capacitors: Vec<f64> = capacitors.iter().map(|p| p + distal[0]).collect();
        self.conditions.set_initial_capacitors(&capacitors);
        if !self.quiet {
            println!(
                "loaded wall: C_a = {compliance:.4e} m³/Pa (linear {linear:.4e}), lumen pressure {load:.2} Pa and capacitors {} Pa from the 0D model with it at t = {} s",
                capacitors
                    .iter()
                    .map(|p| format!("{p:.2}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                state.time
            );
        }
        Ok(())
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
    for (a, b) in shared_velocity_dofs(from, to) {
        out.solution[b] = state.solution[a];
        out.acceleration[b] = state.acceleration[a];
        if wall {
            out.displacement[b] = state.displacement[a];
            out.wall_acceleration[b] = state.wall_acceleration[a];
        }
    }
    for node in 0..from.velocity_node.len() as u32 {
        if let (Some(a), Some(b)) = (from.pressure_dof(node), to.pressure_dof(node)) {
            out.solution[b] = state.solution[a];
        }
    }
    out
}

/// The velocity unknowns two numberings of one mesh share, node by node: (`from`'s, `to`'s).
fn shared_velocity_dofs<'d>(
    from: &'d DofMap,
    to: &'d DofMap,
) -> impl Iterator<Item = (usize, usize)> + 'd {
    (0..from.velocity_node.len() as u32).flat_map(move |node| {
        (0..3).filter_map(move |c| Some((from.velocity_dof(node, c)?, to.velocity_dof(node, c)?)))
    })
}

/// The wall alone, static, factored once: K u = p N (eq. 13 with the static weights; N_d =
/// ∫ φ_a n_c dA over the lumen, n into the wall), its end rings held as the run holds them
/// and its outer surface on the run's support.
struct StaticWall<'w> {
    system: FlowSystem<'w>,
    lu: LuFactor,
    held: Vec<usize>,
    lumen: Vec<usize>,
}

impl<'w> StaticWall<'w> {
    fn new(wall_mesh: &'w TaggedMesh, run: &Run) -> Result<StaticWall<'w>, SolveError> {
        let system = FlowSystem::new(wall_mesh, run.system.fluid, run.system.solid);
        let mut values = vec![0.0; system.pattern.nnz()];
        let mut rhs = vec![0.0; system.n_dofs()];
        let data = StepData {
            old: None,
            weights: Weights::STEADY,
            wall_weights: WallWeights::STATIC,
            wall_history: &[],
            mesh_displacement: &[],
            mesh_velocity: &[],
        };
        let zero = vec![0.0; system.n_dofs()];
        system.assemble(&zero, &data, false, &mut values, &mut rhs);
        let held: Vec<usize> = run
            .conditions
            .end_rings
            .iter()
            .map(|&(node, c)| {
                system
                    .dofs
                    .velocity_dof(node, c)
                    .expect("rings are wall nodes")
            })
            .collect();
        for &d in &held {
            system.pattern.fix_row(&mut values, &mut rhs, d, 0.0);
        }
        let lu = LuFactor::new(&system.pattern, &values)
            .map_err(|e| SolveError::Input(format!("the wall's static solve: {e}")))?;
        let lumen = faces_of(run.system.mesh, SurfaceTag::LUMEN).collect();
        Ok(StaticWall {
            system,
            lu,
            held,
            lumen,
        })
    }

    /// C_a = N·u₁ \[m³/Pa\] with u₁ = K⁻¹N on the undeformed lumen.
    fn linear_compliance(&self, run: &Run) -> f64 {
        let n = run
            .conditions
            .normal_integrals(run.system.mesh, &self.system.dofs, &self.lumen);
        let u = self.solve(&n, 1.0);
        n.iter().map(|&(d, v)| v * u[d]).sum()
    }

    /// The wall's displacement under the lumen pressure `p` acting on the lumen displaced by
    /// `displacement` (both per velocity unknown of the run's system; zero off the wall).
    fn displacement(&self, run: &Run, displacement: &[f64], p: f64) -> Vec<f64> {
        let (mesh, dofs) = (run.system.mesh, &run.system.dofs);
        let moved = |n: u32| -> [f64; 3] {
            let x = mesh.points[n as usize];
            std::array::from_fn(|c| x[c] + dofs.velocity_dof(n, c).map_or(0.0, |d| displacement[d]))
        };
        let deformed = TaggedMesh {
            points: (0..mesh.points.len() as u32).map(moved).collect(),
            ..mesh.clone()
        };
        let n = run
            .conditions
            .normal_integrals(&deformed, &self.system.dofs, &self.lumen);
        let u = self.solve(&n, p);
        let mut out = vec![0.0; dofs.n_velocity()];
        for (a, b) in shared_velocity_dofs(&self.system.dofs, dofs) {
            out[b] = u[a];
        }
        out
    }

    /// K⁻¹ (p N) with the held rows zero, per unknown of the wall alone.
    fn solve(&self, n: &[(usize, f64)], p: f64) -> Vec<f64> {
        let mut rhs = vec![0.0; self.system.n_dofs()];
        for &(d, v) in n {
            rhs[d] += p * v;
        }
        for &d in &self.held {
            rhs[d] = 0.0;
        }
        self.lu.solve(&rhs)
    }
}
