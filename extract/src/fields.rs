//! The solver's output of one simulation as the extraction reads it: the output steps listed in
//! `flow.pvd`, and each step's VTU turned into arrays indexed by the mesh stage's node numbers
//! (through the VTU's `node` array), so that the lumen faces of `boundary.vtu` apply as they are.

use crate::ExtractError;
use nalgebra::Vector3;
use pipeline::mesh::{Point, Region, TaggedMesh};
use pipeline::vtu::Grid;
use std::path::{Path, PathBuf};

/// One output step: its number, time and VTU file.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputStep {
    pub step: usize,
    pub time: f64,
    pub file: PathBuf,
}

/// The output steps of a simulation folder, in time order, from its `flow.pvd`.
pub fn output_steps(sim_dir: &Path) -> Result<Vec<OutputStep>, ExtractError> {
    let fields = sim_dir.join("fields");
    if !fields.is_dir() {
        return Err(ExtractError::input(
            &fields,
            "no such folder; run the solve stage first",
        ));
    }
    let pvd = sim_dir.join("flow.pvd");
    let entries = pipeline::vtu::read_pvd(&pvd).map_err(|e| ExtractError::input(&pvd, e))?;
    let mut steps = Vec::new();
    for (time, file) in entries {
        let step = Path::new(&file)
            .file_stem()
            .and_then(|s| s.to_str())
            .and_then(|s| s.strip_prefix("step_"))
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| {
                ExtractError::input(
                    &pvd,
                    format!("DataSet whose file is not step_NNNNNN.vtu: {file}"),
                )
            })?;
        steps.push(OutputStep {
            step,
            time,
            file: sim_dir.join(file),
        });
    }
    if steps.is_empty() {
        return Err(ExtractError::input(&pvd, "lists no output steps"));
    }
    steps.sort_by(|a, b| a.time.total_cmp(&b.time));
    Ok(steps)
}

/// One step's fields on the mesh's nodes. Nodes the VTU does not carry (the wall's, in a
/// rigid run) keep their mesh position and NaN values.
#[derive(Debug, Clone)]
pub struct Snapshot {
    pub step: usize,
    pub time: f64,
    /// Positions at this step: the deformed ones when the wall moves.
    pub positions: Vec<Point>,
    pub velocity: Vec<Vector3<f64>>,
    /// At every node; only the vertices' values are used (the pressure is P1).
    pub pressure: Vec<f64>,
    /// The wall's displacement, when the run has a flexible wall.
    pub displacement: Option<Vec<Vector3<f64>>>,
}

impl Snapshot {
    /// Read `step`'s VTU for `mesh`: point arrays `velocity` (3), `pressure` (1), `node` (1)
    /// are required, `displacement` (3) is optional.
    pub fn read(mesh: &TaggedMesh, step: &OutputStep) -> Result<Snapshot, ExtractError> {
        let path = &step.file;
        if !path.exists() {
            return Err(ExtractError::input(
                path,
                "no such file (listed in flow.pvd)",
            ));
        }
        let grid = Grid::read(path).map_err(|e| ExtractError::Input {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        let field = |name: &str, components: usize| {
            let f = grid.point_field(name).ok_or_else(|| {
                ExtractError::input(path, format!("missing point array '{name}'"))
            })?;
            if f.components != components {
                return Err(ExtractError::input(
                    path,
                    format!(
                        "point array '{name}' has {} components, expected {components}",
                        f.components
                    ),
                ));
            }
            Ok(&f.values)
        };
        let velocity = field("velocity", 3)?;
        let pressure = field("pressure", 1)?;
        let node = field("node", 1)?;
        let displacement = match grid.point_field("displacement") {
            Some(_) => Some(field("displacement", 3)?),
            None => None,
        };
        let n = mesh.points.len();
        let mut snap = Snapshot {
            step: step.step,
            time: step.time,
            positions: mesh.points.clone(),
            velocity: vec![Vector3::repeat(f64::NAN); n],
            pressure: vec![f64::NAN; n],
            displacement: displacement.map(|_| vec![Vector3::zeros(); n]),
        };
        let mut seen = vec![false; n];
        for (i, &id) in node.iter().enumerate() {
            let m = id as usize;
            if id < 0.0 || m >= n {
                return Err(ExtractError::input(
                    path,
                    format!("point array 'node': {id} is not a node of the mesh ({n} nodes)"),
                ));
            }
            seen[m] = true;
            snap.positions[m] = grid.points[i];
            snap.velocity[m] =
                Vector3::new(velocity[3 * i], velocity[3 * i + 1], velocity[3 * i + 2]);
            snap.pressure[m] = pressure[i];
            if let (Some(d), Some(out)) = (displacement, snap.displacement.as_mut()) {
                out[m] = Vector3::new(d[3 * i], d[3 * i + 1], d[3 * i + 2]);
            }
        }
        let missing = mesh
            .tets
            .iter()
            .zip(&mesh.regions)
            .filter(|(_, &r)| r == Region::Fluid)
            .flat_map(|(t, _)| t.iter())
            .filter(|&&a| !seen[a as usize])
            .count();
        if missing > 0 {
            return Err(ExtractError::input(
                path,
                "point array 'node': the fluid's nodes are not all present (a VTU of another mesh?)",
            ));
        }
        Ok(snap)
    }

    /// The mesh at this step's positions.
    pub fn current_mesh(&self, mesh: &TaggedMesh) -> TaggedMesh {
        TaggedMesh {
            points: self.positions.clone(),
            ..mesh.clone()
        }
    }
}
