//! What the stages of the pipeline share, and nothing else: the case-file schema ([`case`]) and
//! the inputs it names — periodic waveform files ([`waveform`]) and the boundary signals built
//! from them ([`signal`]) —, the geometry sidecar ([`sidecar`]), the tagged mesh model
//! ([`mesh`]), the nearest point of a triangulated surface ([`nearest`]), and the file formats
//! the stages talk through — VTU and PVD for meshes and fields ([`vtu`]), Parquet for tables
//! ([`table`]) and their schemas ([`tables`]).
//!
//! Every output is written to a temporary file in the destination folder and renamed into place
//! ([`atomic`]), so a failed stage never leaves a half-written file behind; each stage records a
//! hash of its inputs beside its outputs ([`stamp`]) and is skipped while they are unchanged.

pub mod atomic;
pub mod case;
pub mod convergence;
pub mod gmsh;
pub mod lock;
pub mod mesh;
pub mod nearest;
pub mod periodicity;
pub mod sidecar;
pub mod signal;
pub mod stamp;
pub mod table;
pub mod tables;
pub mod vtu;
pub mod waveform;

pub use case::{Case, CaseError};
pub use mesh::{Region, SurfaceTag, TaggedMesh};
pub use sidecar::{GeometryFiles, Sidecar};
