//! Why a simulation could not run, or stopped: each a line naming the file, the field or the
//! step, for the `solve` stage to print.

use linalg::LinearError;
use std::path::PathBuf;

/// Why a run could not start, or stopped.
#[derive(Debug, thiserror::Error)]
pub enum SolveError {
    /// A stage input is missing, malformed or not this run's (the mesh, the sidecar, a
    /// checkpoint, the case's conditions on this mesh); the message names the file.
    #[error("{0}")]
    Input(String),
    /// A file the run writes could not be written.
    #[error("{0}")]
    Output(String),
    /// The mesh motion's operator could not be set up.
    #[error("mesh motion: {0}")]
    MeshMotion(LinearError),
    /// The steady start did not converge.
    #[error("the steady start (start = \"steady\") at t = 0: {0}")]
    SteadyStart(String),
    /// A step did not converge; the last good state was saved.
    #[error("step {step} (t = {time} s) diverged: {why}; the last good state (step {last_good}) is in {} and {}", .fields.display(), .checkpoints.display())]
    Diverged {
        step: usize,
        /// Rounded to 1 ns: k Δt prints as 0.080835, not 0.08083499999999999.
        time: f64,
        /// What failed, with the step's residual history.
        why: String,
        last_good: usize,
        fields: PathBuf,
        checkpoints: PathBuf,
    },
}
