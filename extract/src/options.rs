//! What an extraction is given: where it reads, and how it recovers the wall shear.

use crate::surface::Recovery;
use std::path::PathBuf;

/// Where an extraction reads.
#[derive(Debug, Clone)]
pub struct ExtractPaths {
    /// The case file's folder (waveform files are relative to it).
    pub case_file_dir: PathBuf,
    /// The geometry stage's folder (`geometry.json`).
    pub geometry_dir: PathBuf,
    /// The mesh stage's folder (`mesh.vtu`, `boundary.vtu`).
    pub mesh_dir: PathBuf,
    /// The simulation's output folder; the extraction writes `extract/` in it.
    pub sim_dir: PathBuf,
}

#[derive(Debug, Clone, Copy, Default)]
pub struct Options {
    pub recovery: Recovery,
    /// No progress lines.
    pub quiet: bool,
}
