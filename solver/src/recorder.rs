//! What a run records as it goes: the fields at output steps and their PVD series, the
//! checkpoints, the step log and residual history (Parquet, rewritten after every step), the
//! console line per step, and on divergence the last good state.

use crate::error::SolveError;
use crate::nonlinear::Diverged;
use crate::output::{
    checkpoint_path, checkpoints_newest_first, iteration_table, read_checkpoint,
    read_iteration_table, read_step_table, step_table, write_checkpoint, FieldWriter,
};
use crate::state::{IterationRecord, State, StepRecord};
use crate::system::FlowSystem;
use crate::time::TimeStep;
use pipeline::case::OutputSettings;
use pipeline::tables::{iterations, log};
use pipeline::vtu::write_pvd;
use std::path::{Path, PathBuf};
use std::time::Instant;

pub struct Recorder {
    out: PathBuf,
    writer: FieldWriter,
    output: OutputSettings,
    pub(crate) n_steps: usize,
    /// Δt (0 for a steady solve).
    dt: f64,
    /// The PVD series: time and file relative to `out`.
    pvd: Vec<(f64, String)>,
    pub steps: Vec<StepRecord>,
    iterations: Vec<IterationRecord>,
    pub quiet: bool,
    /// Whether to write files (on several ranks, rank 0 alone does).
    pub writes: bool,
    /// When and at which step this process's stepping began, for the time left.
    began: Option<(Instant, usize)>,
}

impl Recorder {
    /// A recorder into `out` for a run of `n_steps` steps of `dt`.
    pub fn new(
        system: &FlowSystem,
        output: OutputSettings,
        out: &Path,
        n_steps: usize,
        dt: f64,
    ) -> Recorder {
        Recorder {
            out: out.to_path_buf(),
            writer: FieldWriter::new(system),
            output,
            n_steps,
            dt,
            pvd: Vec::new(),
            steps: Vec::new(),
            iterations: Vec::new(),
            quiet: false,
            writes: true,
            began: None,
        }
    }

    fn fields_dir(&self) -> PathBuf {
        self.out.join("fields")
    }

    fn checkpoints_dir(&self) -> PathBuf {
        self.out.join("checkpoints")
    }

    fn is_output(&self, step: usize) -> bool {
        step.is_multiple_of(self.output.every) || step == self.n_steps
    }

    /// The state of the latest readable checkpoint, with the log rows and residual history up
    /// to it. One that cannot be read (cut short by a kill, of another mesh) is named and
    /// passed over for the one before.
    pub fn restart(
        &mut self,
        n_dofs: usize,
        n_velocity: usize,
        flexible: bool,
    ) -> Result<State, SolveError> {
        let dir = self.checkpoints_dir();
        let mut refused = Vec::new();
        for ck in checkpoints_newest_first(&dir) {
            match self.resume_from(&ck, n_dofs, n_velocity, flexible) {
                Ok(state) => {
                    for why in &refused {
                        eprintln!("warning: {why}; passed over for an earlier one");
                    }
                    if !self.quiet {
                        println!(
                            "restart from {} (step {}, t = {} s)",
                            ck.display(),
                            state.step,
                            state.time
                        );
                    }
                    return Ok(state);
                }
                Err(why) => refused.push(why),
            }
        }
        Err(SolveError::Input(match refused.first() {
            Some(why) => format!(
                "--restart: no usable checkpoint of the {} in {}; the latest: {why}",
                refused.len(),
                dir.display()
            ),
            None => format!("--restart: no checkpoint in {}", dir.display()),
        }))
    }

    /// The state of checkpoint `ck` and the logs' rows up to its step.
    fn resume_from(
        &mut self,
        ck: &Path,
        n_dofs: usize,
        n_velocity: usize,
        flexible: bool,
    ) -> Result<State, String> {
        let state = read_checkpoint(ck, n_dofs, n_velocity, flexible)?;
        let dt = self.dt;
        if (state.time - state.step as f64 * dt).abs() > 1e-9 * dt.max(1e-300) {
            return Err(format!(
                "{}: step {} at t = {} s does not fall on this case's steps of {dt} s",
                ck.display(),
                state.step,
                state.time
            ));
        }
        let log = self.out.join(log::PATH);
        let mut steps = match log.exists() {
            true => read_step_table(&log)?,
            false => Vec::new(),
        };
        steps.retain(|r| r.step <= state.step);
        // The logs are written before the checkpoint: a log whose rows stop short of it is
        // not this checkpoint's. (A run started from another's numbers its steps on from it.)
        if let Some(last) = steps.last().filter(|r| r.step != state.step) {
            return Err(format!(
                "{}: {} stops at step {} before this checkpoint's {}",
                ck.display(),
                log.display(),
                last.step,
                state.step
            ));
        }
        let history = self.out.join(iterations::PATH);
        let mut iterations = match history.exists() {
            true => read_iteration_table(&history)?,
            false => Vec::new(),
        };
        iterations.retain(|r| r.step <= state.step);
        (self.steps, self.iterations) = (steps, iterations);
        Ok(state)
    }

    /// Open the series at `state`: a fresh transient run's first frame is its start; a
    /// restarted one keeps the frames written up to it.
    pub fn begin(
        &mut self,
        system: &FlowSystem,
        state: &State,
        restart: bool,
        transient: bool,
    ) -> Result<(), SolveError> {
        std::fs::create_dir_all(&self.out).map_err(|e| {
            SolveError::Output(format!("{}: cannot create: {e}", self.out.display()))
        })?;
        self.pvd = (0..=state.step)
            .map(|s| (s, format!("step_{s:06}.vtu")))
            .filter(|(s, file)| self.is_output(*s) && self.fields_dir().join(file).exists())
            .map(|(s, file)| (s as f64 * self.dt, format!("fields/{file}")))
            .collect();
        if !restart && transient {
            let file = format!("step_{:06}.vtu", state.step);
            self.write_fields(system, state, &file)?;
            self.pvd = vec![(state.time, format!("fields/{file}"))];
        }
        self.began = Some((Instant::now(), state.step));
        Ok(())
    }

    /// Record a converged step: its console line, its fields and checkpoint when due, the logs.
    pub fn step(
        &mut self,
        system: &FlowSystem,
        state: &State,
        record: StepRecord,
        history: Vec<IterationRecord>,
    ) -> Result<(), SolveError> {
        self.iterations.extend(history);
        if !self.quiet {
            println!("{}", self.console_line(system, &record));
        }
        self.steps.push(record);
        let step = state.step;
        if self.is_output(step) {
            let file = format!("step_{step:06}.vtu");
            self.write_fields(system, state, &file)?;
            self.pvd.push((state.time, format!("fields/{file}")));
            let pvd = self.out.join("flow.pvd");
            if self.writes {
                write_pvd(&pvd, &self.pvd).map_err(|e| written(&pvd, e))?;
            }
        }
        // The logs first: a kill between the two leaves the previous checkpoint the latest.
        self.write_logs()?;
        if self.is_checkpoint(step) && self.writes {
            let ck = checkpoint_path(&self.checkpoints_dir(), step);
            write_checkpoint(&ck, state).map_err(|e| written(&ck, e))?;
        }
        Ok(())
    }

    /// Whether a checkpoint is written after `step`.
    pub fn is_checkpoint(&self, step: usize) -> bool {
        let every = self.output.checkpoint_every;
        every > 0 && step.is_multiple_of(every)
    }

    /// Save the last good state `state` (fields, checkpoint, logs with the failed step's
    /// residual history) and say where, for `step` that diverged.
    pub fn diverged(
        &mut self,
        system: &FlowSystem,
        state: &State,
        step: &TimeStep,
        diverged: Diverged,
    ) -> SolveError {
        self.iterations.extend(diverged.history);
        let file = format!("last_good_step_{:06}.vtu", state.step);
        let saved = self
            .write_fields(system, state, &file)
            .and_then(|_| {
                if !self.writes {
                    return Ok(());
                }
                let ck = checkpoint_path(&self.checkpoints_dir(), state.step);
                write_checkpoint(&ck, state).map_err(|e| written(&ck, e))
            })
            .and_then(|_| self.write_logs());
        if let Err(e) = saved {
            return e;
        }
        SolveError::Diverged {
            step: step.step,
            time: (step.time * 1e9).round() / 1e9,
            why: diverged.message,
            last_good: state.step,
            fields: self.fields_dir().join(&file),
            checkpoints: self.checkpoints_dir(),
        }
    }

    fn write_fields(
        &self,
        system: &FlowSystem,
        state: &State,
        file: &str,
    ) -> Result<(), SolveError> {
        if !self.writes {
            return Ok(());
        }
        let grid = self.writer.grid(system, state);
        grid.write(&self.fields_dir().join(file))
            .map_err(|e| SolveError::Output(e.to_string()))
    }

    fn write_logs(&self) -> Result<(), SolveError> {
        if !self.writes {
            return Ok(());
        }
        let log = self.out.join(log::PATH);
        pipeline::table::write_parquet(&log, &mut step_table(&self.steps))
            .map_err(|e| written(&log, e))?;
        // The residual history of a restarted run starts at the restart.
        let iterations = self.out.join(iterations::PATH);
        pipeline::table::write_parquet(&iterations, &mut iteration_table(&self.iterations))
            .map_err(|e| written(&iterations, e))
    }

    /// The step's line: iterations, residuals, flows, the wall's geometry, times, and the
    /// time left at the mean pace of this process's steps.
    fn console_line(&self, system: &FlowSystem, record: &StepRecord) -> String {
        let wall = if system.solid.is_some() {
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
        let left = match self.began {
            Some((t0, first)) if record.step > first && record.step < self.n_steps => {
                let pace = t0.elapsed().as_secs_f64() / (record.step - first) as f64;
                format!(
                    ", about {:.0} s left",
                    pace * (self.n_steps - record.step) as f64
                )
            }
            _ => String::new(),
        };
        format!(
            "step {}/{} t = {:.6} s: {} nonlinear ({} linear) iterations, residual {:.2e} → {:.2e}, inflow {:.4e} m³/s, net outflow {:.1e}{wall}, assembly {:.2} s, solve {:.2} s{left}",
            record.step,
            self.n_steps,
            record.time,
            record.nonlinear_iterations,
            record.linear_iterations,
            record.first_residual,
            record.residual,
            record.inflow,
            record.net_outflow,
            record.assembly_seconds,
            record.solve_seconds
        )
    }
}

/// A file that could not be written, named.
fn written(path: &Path, e: std::io::Error) -> SolveError {
    SolveError::Output(format!("{}: {e}", path.display()))
}
