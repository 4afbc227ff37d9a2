//! Parametric artery geometries.
//!
//! A geometry is built as two OpenCASCADE solids — the lumen and the outer body of the wall —
//! which gmsh fragments into the fluid volume and the wall volume sharing the lumen surface, so
//! the mesh is conforming across the interface by construction. This crate writes the gmsh
//! script ([`Model::script`]) and the sidecar ([`pipeline::Sidecar`]); the `geometry` tool runs
//! gmsh on the script to produce the CAD model (`geometry.brep`).

pub mod carotid;
mod script;
pub mod surface;
pub mod tube;

use pipeline::case::{Case, GeometryKind};
use pipeline::Sidecar;

/// A geometry ready to be built by gmsh.
#[derive(Debug, Clone)]
pub struct Model {
    /// gmsh `.geo` script (OpenCASCADE kernel) that leaves exactly two volumes: lumen and wall.
    pub script: String,
    pub sidecar: Sidecar,
}

/// Build the model of a validated case.
pub fn model(case: &Case) -> Model {
    match case.geometry_kind() {
        GeometryKind::Tube(t) => tube::model(t),
        GeometryKind::Carotid(c) => carotid::model(c),
    }
}

/// Why a geometry could not be built.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error(transparent)]
    Gmsh(#[from] pipeline::gmsh::GmshError),
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
}

impl Model {
    /// Run gmsh on the script to make `geometry.brep`, then write the script and the sidecar.
    /// Nothing is left in `dir` unless all three are written. Returns gmsh's time in seconds.
    pub fn build(&self, dir: &std::path::Path) -> Result<f64, BuildError> {
        use pipeline::{atomic, gmsh};
        let files = pipeline::GeometryFiles::in_dir(dir);
        let io = |path: &std::path::Path| {
            let path = path.display().to_string();
            move |source| BuildError::Io { path, source }
        };
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let tmp_script = pipeline::atomic::temp_path(&files.script);
        let tmp_brep = pipeline::atomic::temp_path(&files.brep);
        let name =
            |p: &std::path::Path| p.file_name().expect("file").to_string_lossy().into_owned();
        let cleanup = || {
            let _ = std::fs::remove_file(&tmp_script);
            let _ = std::fs::remove_file(&tmp_brep);
        };
        std::fs::write(&tmp_script, &self.script).map_err(io(&tmp_script))?;
        let run = gmsh::run(
            std::path::Path::new(&name(&tmp_script)),
            &["-0", "-o", &name(&tmp_brep)],
            dir,
            &dir.join("geometry.log"),
        );
        let run = match run {
            Ok(r) if tmp_brep.exists() => r,
            Ok(_) => {
                cleanup();
                return Err(BuildError::Io {
                    path: files.brep.display().to_string(),
                    source: std::io::Error::other("gmsh wrote no CAD model"),
                });
            }
            Err(e) => {
                cleanup();
                return Err(e.into());
            }
        };
        let commit = (|| {
            atomic::commit(&tmp_brep, &files.brep).map_err(io(&files.brep))?;
            atomic::commit(&tmp_script, &files.script).map_err(io(&files.script))?;
            self.sidecar
                .write(&files.sidecar)
                .map_err(io(&files.sidecar))
        })();
        if let Err(e) = commit {
            cleanup();
            return Err(e);
        }
        Ok(run.seconds)
    }
}
