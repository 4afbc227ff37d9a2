//! The mesh report: counts per tag, volumes, areas, element quality and times, as JSON (for
//! people and later stages) and as a Parquet table with a row per region and surface tag.

use crate::sizes::Sizes;
use crate::tagging::{radius_ratio, TaggingStats};
use fem::measure::Measure;
use pipeline::case::{Case, Profile};
use pipeline::gmsh::GmshRun;
use pipeline::mesh::{Region, TaggedMesh};
use pipeline::Sidecar;
use polars::prelude::*;
use rayon::prelude::*;
use serde::Serialize;
use std::path::Path;

#[derive(Debug, Clone, Serialize)]
pub struct RegionReport {
    pub name: String,
    pub id: i32,
    pub tets: usize,
    /// Volume of the curved elements \[m³\].
    pub volume: f64,
    /// Radius ratio 3 r_in / r_circ of the straight elements: min and mean.
    pub quality_min: f64,
    pub quality_mean: f64,
    /// Smallest det J / det J_straight over the curved elements (> 0: none inverted).
    pub jacobian_ratio_min: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct SurfaceReport {
    pub name: String,
    pub id: i32,
    pub faces: usize,
    /// Area of the curved faces \[m²\].
    pub area: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct MeshReport {
    pub case: String,
    pub kind: String,
    pub profile: String,
    pub sizes: Sizes,
    /// All nodes (vertices and edge nodes: the P2 velocity nodes).
    pub nodes: usize,
    /// Vertices only (the P1 pressure nodes, over both regions).
    pub vertices: usize,
    pub regions: Vec<RegionReport>,
    pub surfaces: Vec<SurfaceReport>,
    pub straightened_edges: usize,
    /// Fluid caps (every vertex on the lumen) handed to the wall.
    pub caps_to_wall: usize,
    pub gmsh_warnings: usize,
    pub gmsh_seconds: f64,
    pub total_seconds: f64,
}

impl MeshReport {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        case: &Case,
        profile: Profile,
        sizes: &Sizes,
        sidecar: &Sidecar,
        mesh: &TaggedMesh,
        stats: &TaggingStats,
        run: &GmshRun,
        seconds: f64,
    ) -> MeshReport {
        let regions = Region::ALL
            .iter()
            .map(|&r| {
                let ids: Vec<usize> = (0..mesh.tets.len())
                    .filter(|&t| mesh.regions[t] == r)
                    .collect();
                let q: Vec<(f64, f64, f64)> = ids
                    .par_iter()
                    .map(|&t| {
                        let x = mesh.tet_nodes(t);
                        (
                            radius_ratio(&[x[0], x[1], x[2], x[3]]),
                            mesh.min_jacobian_ratio(t),
                            mesh.tet_volume(t),
                        )
                    })
                    .collect();
                let n = q.len().max(1) as f64;
                RegionReport {
                    name: r.name().into(),
                    id: r.id(),
                    tets: ids.len(),
                    volume: q.iter().map(|v| v.2).sum(),
                    quality_min: q.iter().map(|v| v.0).fold(f64::INFINITY, f64::min),
                    quality_mean: q.iter().map(|v| v.0).sum::<f64>() / n,
                    jacobian_ratio_min: q.iter().map(|v| v.1).fold(f64::INFINITY, f64::min),
                }
            })
            .collect();
        let mut vertex = vec![false; mesh.points.len()];
        for t in &mesh.tets {
            for &v in &t[..4] {
                vertex[v as usize] = true;
            }
        }
        let surfaces = sidecar
            .surfaces()
            .into_iter()
            .filter(|&(t, _)| mesh.count_tag(t) > 0)
            .map(|(t, name)| SurfaceReport {
                name,
                id: t.id(),
                faces: mesh.count_tag(t),
                area: mesh.tag_area(t),
            })
            .collect();
        MeshReport {
            case: case.name.clone(),
            kind: sidecar.kind.clone(),
            profile: profile.name().into(),
            sizes: sizes.clone(),
            nodes: mesh.points.len(),
            vertices: vertex.iter().filter(|&&v| v).count(),
            regions,
            surfaces,
            straightened_edges: stats.straightened_edges,
            caps_to_wall: stats.caps_to_wall,
            gmsh_warnings: run.warnings.len(),
            gmsh_seconds: run.seconds,
            total_seconds: seconds,
        }
    }

    pub fn region(&self, name: &str) -> Option<&RegionReport> {
        self.regions.iter().find(|r| r.name == name)
    }

    pub fn surface(&self, name: &str) -> Option<&SurfaceReport> {
        self.surfaces.iter().find(|s| s.name == name)
    }

    /// The per-tag table: kind (`region`/`surface`), name, id, count, measure (m³ or m²).
    pub fn table(&self) -> DataFrame {
        let mut kind = Vec::new();
        let mut name = Vec::new();
        let mut id = Vec::new();
        let mut count = Vec::new();
        let mut measure = Vec::new();
        for r in &self.regions {
            kind.push("region");
            name.push(r.name.clone());
            id.push(r.id);
            count.push(r.tets as u64);
            measure.push(r.volume);
        }
        for s in &self.surfaces {
            kind.push("surface");
            name.push(s.name.clone());
            id.push(s.id);
            count.push(s.faces as u64);
            measure.push(s.area);
        }
        DataFrame::new(vec![
            Column::new("kind".into(), kind),
            Column::new("name".into(), name),
            Column::new("id".into(), id),
            Column::new("count".into(), count),
            Column::new("measure".into(), measure),
        ])
        .expect("columns of equal length")
    }

    pub fn write(&self, json: &Path, parquet: &Path) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(self).expect("report serialises");
        pipeline::atomic::write(json, text.as_bytes())?;
        pipeline::table::write_parquet(parquet, &mut self.table())
    }

    /// One line per region and tag, for the terminal.
    pub fn summary(&self) -> String {
        let mut s = format!(
            "{} ({}, {}): {} nodes, gmsh {:.1} s, total {:.1} s, {} edges straightened, {} caps to the wall\n",
            self.case,
            self.kind,
            self.profile,
            self.nodes,
            self.gmsh_seconds,
            self.total_seconds,
            self.straightened_edges,
            self.caps_to_wall
        );
        for r in &self.regions {
            s += &format!(
                "  {:<16} {:>8} tets  {:.4e} m3  quality min {:.3} mean {:.3}  min J ratio {:.3}\n",
                r.name, r.tets, r.volume, r.quality_min, r.quality_mean, r.jacobian_ratio_min
            );
        }
        for t in &self.surfaces {
            s += &format!("  {:<16} {:>8} faces {:.4e} m2\n", t.name, t.faces, t.area);
        }
        s
    }
}
