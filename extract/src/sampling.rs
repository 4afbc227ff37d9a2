//! Everything an extraction fixes before its first step — the mesh, the lumen's WSS recovery,
//! the named sites, the points sampled, the openings and the tube's wall — and the work of one
//! step over it.

use crate::fields::{OutputStep, Snapshot};
use crate::plan::{midplane_points, Placement, Plan};
use crate::sample::Frame;
use crate::sites::{self, Site};
use crate::surface::WallShearRecovery;
use crate::tube::TubeWall;
use crate::{ExtractError, ExtractPaths, Options};
use pipeline::case::{Case, GeometryKind, Simulation};
use pipeline::mesh::{SurfaceTag, TaggedMesh};
use pipeline::sidecar::{GeometryFiles, Sidecar};

/// What an extraction samples, fixed before its first step.
pub struct Sampling {
    pub mesh: TaggedMesh,
    pub viscosity: f64,
    pub recovery: WallShearRecovery,
    pub sites: Vec<Site>,
    pub plan: Plan,
    /// The case's openings and their disks' surface tags, in the case's order.
    pub openings: Vec<(String, SurfaceTag)>,
    /// The tube's wall, for a tube.
    pub tube: Option<TubeWall>,
    /// Whether the fields carry a displacement (the wall moves).
    pub moving: bool,
    /// Where the sample points are, when the mesh does not move.
    pub fixed: Option<Placement>,
}

impl Sampling {
    /// The sampling of simulation `name` (`sim`) of `case`, whose fluid has `viscosity` and
    /// whose output steps are `steps` (the first one tells whether the wall moves).
    pub fn new(
        case: &Case,
        name: &str,
        sim: &Simulation,
        viscosity: f64,
        paths: &ExtractPaths,
        options: &Options,
        steps: &[OutputStep],
    ) -> Result<Sampling, ExtractError> {
        let (volume, boundary) = (
            paths.mesh_dir.join("mesh.vtu"),
            paths.mesh_dir.join("boundary.vtu"),
        );
        for f in [&volume, &boundary] {
            if !f.exists() {
                return Err(ExtractError::input(
                    f,
                    "no such file; run the mesh stage first",
                ));
            }
        }
        let mesh =
            TaggedMesh::read(&volume, &boundary).map_err(|e| ExtractError::Other(e.to_string()))?;
        let sidecar_path = GeometryFiles::in_dir(&paths.geometry_dir).sidecar;
        let sidecar = Sidecar::read(&sidecar_path).map_err(ExtractError::Other)?;
        let is_tube = matches!(case.geometry_kind(), GeometryKind::Tube(_));
        let section_names: Vec<&str> = match case.geometry_kind() {
            GeometryKind::Tube(_) => vec!["mid"],
            GeometryKind::Carotid(_) => vec!["A", "B"],
            GeometryKind::Surface(_) => sidecar.sections.iter().map(|s| s.name.as_str()).collect(),
        };
        let frames = section_names
            .iter()
            .map(|&s| {
                sidecar
                    .section(s)
                    .map(|sec| (s.to_string(), Frame::of(sec)))
                    .ok_or_else(|| {
                        ExtractError::input(&sidecar_path, format!("sections: no section '{s}'"))
                    })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let recovery = WallShearRecovery::new(&mesh, options.recovery);
        let sites = sites::find_sites(&sidecar, &mesh, &recovery.lumen)
            .map_err(|e| ExtractError::input(&sidecar_path, e))?;
        let plan = Plan::new(&frames, midplane_points(&sidecar, &mesh, &sidecar_path)?);
        let tube = if is_tube {
            let dir = &paths.case_file_dir;
            Some(TubeWall::new(
                case,
                name,
                sim,
                dir,
                &mesh,
                &sidecar,
                &sidecar_path,
            )?)
        } else {
            None
        };
        let openings = case
            .openings()
            .into_iter()
            .map(|n| {
                let (disk, _) = sidecar
                    .opening_tags(&n, &sidecar_path)
                    .map_err(ExtractError::Other)?;
                Ok((n, disk))
            })
            .collect::<Result<_, ExtractError>>()?;
        let first = Snapshot::read(&mesh, &steps[0])?;
        let moving = first.displacement.is_some();
        let fixed = (!moving).then(|| plan.place(first.current_mesh(&mesh)));
        drop(first);
        Ok(Sampling {
            mesh,
            viscosity,
            recovery,
            sites,
            plan,
            openings,
            tube,
            moving,
            fixed,
        })
    }
}
