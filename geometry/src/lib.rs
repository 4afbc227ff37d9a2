//! Artery geometries: the parametric tube and carotid, and a lumen surface of your own.
//!
//! A parametric geometry is built as two OpenCASCADE solids — the lumen and the outer body of
//! the wall — which gmsh fragments into the fluid volume and the wall volume sharing the lumen
//! surface, so the mesh is conforming across the interface by construction. This crate writes
//! the gmsh script ([`Body::Cad`]) and the sidecar ([`pipeline::Sidecar`]); the `geometry` tool
//! runs gmsh on the script to produce the CAD model (`geometry.brep`). A surface is checked,
//! its openings found and named, and closed by flat caps ([`Body::Surface`], written as
//! `geometry.msh`); the mesh stage remeshes it and extrudes the wall from it.

pub mod carotid;
pub mod centerline;
mod script;
pub mod segmented;
pub mod surface;
pub mod tube;

use pipeline::case::{Case, GeometryKind};
use pipeline::Sidecar;
use std::path::Path;

/// A geometry ready for the mesh stage.
#[derive(Debug, Clone)]
pub struct Model {
    pub body: Body,
    pub sidecar: Sidecar,
}

/// What the mesh stage meshes.
#[derive(Debug, Clone)]
pub enum Body {
    /// A gmsh `.geo` script (OpenCASCADE kernel) that leaves exactly two volumes: lumen and wall.
    Cad(String),
    /// The lumen closed over its openings, the caps in the sidecar's opening order.
    Surface(surface::Closed),
}

/// The model of a validated case; a surface's file is relative to `case_file_dir`.
pub fn model(case: &Case, case_file_dir: &Path) -> Result<Model, BuildError> {
    Ok(match case.geometry_kind() {
        GeometryKind::Tube(t) => tube::model(t),
        GeometryKind::Carotid(c) => carotid::model(c),
        GeometryKind::Surface(s) => segmented::model(s, case_file_dir)?,
    })
}

/// Why a geometry could not be built.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error(transparent)]
    Gmsh(#[from] pipeline::gmsh::GmshError),
    #[error(transparent)]
    Surface(#[from] surface::SurfaceError),
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
}

impl Model {
    /// The files [`Model::build`] writes.
    pub fn outputs(&self, dir: &Path) -> Vec<std::path::PathBuf> {
        let files = pipeline::GeometryFiles::in_dir(dir);
        match self.body {
            Body::Cad(_) => vec![files.script, files.brep, files.sidecar],
            Body::Surface(_) => vec![files.surface, files.sidecar],
        }
    }

    /// Write the model into `dir`: for a CAD script, run gmsh on it to make `geometry.brep`,
    /// then write the script and the sidecar; for a surface, `geometry.msh` (the lumen as
    /// surface 1, the caps as 2, 3, … in the openings' order) and the sidecar. Nothing is left
    /// in `dir` unless all are written. Returns gmsh's time in seconds (0 for a surface).
    pub fn build(&self, dir: &Path) -> Result<f64, BuildError> {
        use pipeline::{atomic, gmsh};
        let files = pipeline::GeometryFiles::in_dir(dir);
        let io = |path: &Path| {
            let path = path.display().to_string();
            move |source| BuildError::Io { path, source }
        };
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let script = match &self.body {
            Body::Cad(script) => script,
            Body::Surface(closed) => {
                let mut patches = vec![(1, closed.lumen.as_slice())];
                for (k, cap) in closed.caps.iter().enumerate() {
                    patches.push((2 + k as i32, cap.as_slice()));
                }
                gmsh::write_triangles(&files.surface, &closed.points, &patches)
                    .map_err(io(&files.surface))?;
                self.sidecar
                    .write(&files.sidecar)
                    .map_err(io(&files.sidecar))?;
                return Ok(0.0);
            }
        };
        let tmp_script = pipeline::atomic::temp_path(&files.script);
        let tmp_brep = pipeline::atomic::temp_path(&files.brep);
        let name = |p: &Path| p.file_name().expect("file").to_string_lossy().into_owned();
        let cleanup = || {
            let _ = std::fs::remove_file(&tmp_script);
            let _ = std::fs::remove_file(&tmp_brep);
        };
        std::fs::write(&tmp_script, script).map_err(io(&tmp_script))?;
        let run = gmsh::run(
            Path::new(&name(&tmp_script)),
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
