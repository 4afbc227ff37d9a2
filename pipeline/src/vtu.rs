//! VTU (VTK XML unstructured grid) files through `vtkio`: the generic grid, and the tagged
//! mesh's two files — the volume (`mesh.vtu`: quadratic tetrahedra, cell array `region`) and
//! the boundary (`boundary.vtu`: quadratic triangles, cell arrays `tag` and `cell`, over the same
//! points, so node numbers agree between the two files); and the PVD collections that list a
//! series of VTU files by time ([`write_pvd`]).

use crate::mesh::{Region, SurfaceTag, TaggedMesh};
use std::path::Path;
use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataSet, IOBuffer, Piece,
    UnstructuredGridPiece, Version, VertexNumbers, Vtk,
};

/// A data array on points or cells: name, components per entry, values (entry-major).
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    pub name: String,
    pub components: usize,
    pub values: Vec<f64>,
    /// Written as Int32 (ids and tags) rather than Float64. Said, not guessed from the values:
    /// a real field that happens to be whole (a velocity at rest) must stay real.
    pub integer: bool,
}

impl Field {
    /// A real-valued field with `components` per entry.
    pub fn real(name: &str, components: usize, values: Vec<f64>) -> Field {
        Field {
            name: name.into(),
            components,
            values,
            integer: false,
        }
    }

    /// One integer id per entry.
    pub fn ids(name: &str, ids: impl IntoIterator<Item = i64>) -> Field {
        Field {
            name: name.into(),
            components: 1,
            values: ids.into_iter().map(|i| i as f64).collect(),
            integer: true,
        }
    }
}

/// A single-piece unstructured grid with one cell type.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    pub points: Vec<[f64; 3]>,
    /// Nodes per cell (10 for quadratic tetrahedra, 6 for quadratic triangles).
    pub nodes_per_cell: usize,
    pub cell_type: u8,
    pub connectivity: Vec<u32>,
    pub point_data: Vec<Field>,
    pub cell_data: Vec<Field>,
}

/// VTK cell type ids.
pub const VTK_QUADRATIC_TRIANGLE: u8 = 22;
pub const VTK_QUADRATIC_TETRA: u8 = 24;

#[derive(Debug, thiserror::Error)]
pub enum VtuError {
    #[error("{path}: cannot write VTU: {source}")]
    Write {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: cannot read VTU: {message}")]
    Read { path: String, message: String },
}

fn cell_type(id: u8) -> CellType {
    match id {
        VTK_QUADRATIC_TRIANGLE => CellType::QuadraticTriangle,
        VTK_QUADRATIC_TETRA => CellType::QuadraticTetra,
        5 => CellType::Triangle,
        10 => CellType::Tetra,
        _ => panic!("cell type {id} is not used by this project"),
    }
}

impl Grid {
    pub fn num_cells(&self) -> usize {
        self.connectivity.len() / self.nodes_per_cell
    }

    pub fn cell_field(&self, name: &str) -> Option<&Field> {
        self.cell_data.iter().find(|f| f.name == name)
    }

    pub fn point_field(&self, name: &str) -> Option<&Field> {
        self.point_data.iter().find(|f| f.name == name)
    }

    /// Write the grid (base64-encoded binary arrays, little endian) atomically.
    pub fn write(&self, path: &Path) -> Result<(), VtuError> {
        let n = self.num_cells();
        let offsets: Vec<u64> = (1..=n).map(|c| (c * self.nodes_per_cell) as u64).collect();
        let to_attr = |f: &Field| -> Attribute {
            let attr = Attribute::scalars(f.name.clone(), f.components as u32);
            if f.integer {
                attr.with_data(f.values.iter().map(|&v| v as i32).collect::<Vec<i32>>())
            } else {
                attr.with_data(f.values.clone())
            }
        };
        let vtk = Vtk {
            version: Version::new((1, 0)),
            title: String::new(),
            byte_order: ByteOrder::LittleEndian,
            file_path: None,
            data: DataSet::inline(UnstructuredGridPiece {
                points: IOBuffer::F64(self.points.iter().flatten().copied().collect()),
                cells: Cells {
                    cell_verts: VertexNumbers::XML {
                        connectivity: self.connectivity.iter().map(|&i| i as u64).collect(),
                        offsets,
                    },
                    types: vec![cell_type(self.cell_type); n],
                },
                data: Attributes {
                    point: self.point_data.iter().map(to_attr).collect(),
                    cell: self.cell_data.iter().map(to_attr).collect(),
                },
            }),
        };
        let err = |e: std::io::Error| VtuError::Write {
            path: path.display().to_string(),
            source: e,
        };
        crate::atomic::write_with(path, |w| {
            let mut w = KeepError {
                inner: w,
                error: None,
            };
            vtk.write_xml(&mut w).map_err(|e| {
                w.error
                    .take()
                    .unwrap_or_else(|| std::io::Error::other(e.to_string()))
            })
        })
        .map_err(err)
    }

    /// Read a single-piece, single-cell-type VTU file.
    pub fn read(path: &Path) -> Result<Grid, VtuError> {
        let fail = |m: String| VtuError::Read {
            path: path.display().to_string(),
            message: m,
        };
        let mut vtk = Vtk::import(path).map_err(|e| fail(e.to_string()))?;
        vtk.load_all_pieces().map_err(|e| fail(e.to_string()))?;
        let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else {
            return Err(fail("expected an UnstructuredGrid".into()));
        };
        let [Piece::Inline(piece)] = <[_; 1]>::try_from(pieces)
            .map_err(|p| fail(format!("expected one piece, found {}", p.len())))?
        else {
            return Err(fail("expected an inline piece".into()));
        };
        let coords: Vec<f64> = piece
            .points
            .cast_into()
            .ok_or_else(|| fail("points are not numeric".into()))?;
        let points: Vec<[f64; 3]> = coords.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        let types = piece.cells.types.clone();
        let (conn, offsets) = piece.cells.cell_verts.into_xml();
        let first = types.first().copied();
        if types.iter().any(|t| Some(*t) != first) {
            return Err(fail("expected a single cell type".into()));
        }
        let (cell_type, nodes_per_cell) = match first {
            Some(CellType::QuadraticTetra) => (VTK_QUADRATIC_TETRA, 10),
            Some(CellType::QuadraticTriangle) => (VTK_QUADRATIC_TRIANGLE, 6),
            Some(CellType::Tetra) => (10, 4),
            Some(CellType::Triangle) => (5, 3),
            other => return Err(fail(format!("unsupported cell type {other:?}"))),
        };
        if offsets.len() != types.len()
            || offsets
                .iter()
                .enumerate()
                .any(|(i, &o)| o as usize != (i + 1) * nodes_per_cell)
        {
            return Err(fail("cell offsets do not match the cell type".into()));
        }
        if conn.iter().any(|&i| i as usize >= points.len()) {
            return Err(fail("connectivity refers to a missing point".into()));
        }
        let fields =
            |attrs: Vec<Attribute>, count: usize, what: &str| -> Result<Vec<Field>, VtuError> {
                let mut out = Vec::new();
                for a in attrs {
                    if let Attribute::DataArray(d) = a {
                        let integer = !matches!(d.data, IOBuffer::F32(_) | IOBuffer::F64(_));
                        let values: Vec<f64> = d.data.cast_into().ok_or_else(|| {
                            fail(format!("{what} array {} is not numeric", d.name))
                        })?;
                        let components = values.len().checked_div(count).unwrap_or(1);
                        if components == 0 || components * count != values.len() {
                            return Err(fail(format!(
                                "{what} array {} has {} values for {count} entries",
                                d.name,
                                values.len()
                            )));
                        }
                        out.push(Field {
                            name: d.name,
                            components,
                            values,
                            integer,
                        });
                    }
                }
                Ok(out)
            };
        let n_cells = types.len();
        Ok(Grid {
            point_data: fields(piece.data.point, points.len(), "point")?,
            cell_data: fields(piece.data.cell, n_cells, "cell")?,
            points,
            nodes_per_cell,
            cell_type,
            connectivity: conn.into_iter().map(|i| i as u32).collect(),
        })
    }
}

impl TaggedMesh {
    /// The volume grid: quadratic tetrahedra with the `region` cell array.
    pub fn volume_grid(&self) -> Grid {
        Grid {
            points: self.points.clone(),
            nodes_per_cell: 10,
            cell_type: VTK_QUADRATIC_TETRA,
            connectivity: self.tets.iter().flatten().copied().collect(),
            point_data: vec![],
            cell_data: vec![Field::ids(
                "region",
                self.regions.iter().map(|r| r.id() as i64),
            )],
        }
    }

    /// The boundary grid: quadratic triangles with `tag` and `cell` (owning tetrahedron).
    pub fn boundary_grid(&self) -> Grid {
        Grid {
            points: self.points.clone(),
            nodes_per_cell: 6,
            cell_type: VTK_QUADRATIC_TRIANGLE,
            connectivity: self.faces.iter().flatten().copied().collect(),
            point_data: vec![],
            cell_data: vec![
                Field::ids("tag", self.face_tags.iter().map(|t| t.id() as i64)),
                Field::ids("cell", self.face_cells.iter().map(|&c| c as i64)),
            ],
        }
    }

    /// Read the pair written by the mesh stage.
    pub fn read(volume: &Path, boundary: &Path) -> Result<TaggedMesh, VtuError> {
        let v = Grid::read(volume)?;
        let b = Grid::read(boundary)?;
        let fail = |p: &Path, m: String| VtuError::Read {
            path: p.display().to_string(),
            message: m,
        };
        if v.cell_type != VTK_QUADRATIC_TETRA {
            return Err(fail(
                volume,
                "expected quadratic tetrahedra (VTK type 24)".into(),
            ));
        }
        if b.cell_type != VTK_QUADRATIC_TRIANGLE {
            return Err(fail(
                boundary,
                "expected quadratic triangles (VTK type 22)".into(),
            ));
        }
        if b.points.len() != v.points.len() {
            return Err(fail(
                boundary,
                "its points are not the volume mesh's".into(),
            ));
        }
        let region = v
            .cell_field("region")
            .ok_or_else(|| fail(volume, "missing cell array 'region'".into()))?;
        let regions = region
            .values
            .iter()
            .map(|&r| {
                Region::from_id(r as i32).ok_or_else(|| {
                    fail(
                        volume,
                        format!("region: unknown id {r}, expected 1 (fluid) or 2 (wall)"),
                    )
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let tag = b
            .cell_field("tag")
            .ok_or_else(|| fail(boundary, "missing cell array 'tag'".into()))?;
        let face_tags = tag
            .values
            .iter()
            .map(|&t| {
                SurfaceTag::from_id(t as i32)
                    .ok_or_else(|| fail(boundary, format!("tag: unknown surface id {t}")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let cell = b
            .cell_field("cell")
            .ok_or_else(|| fail(boundary, "missing cell array 'cell'".into()))?;
        let face_cells = cell.values.iter().map(|&c| c as u32).collect();
        Ok(TaggedMesh {
            tets: v
                .connectivity
                .chunks_exact(10)
                .map(|c| c.try_into().expect("10 nodes"))
                .collect(),
            faces: b
                .connectivity
                .chunks_exact(6)
                .map(|c| c.try_into().expect("6 nodes"))
                .collect(),
            points: v.points,
            regions,
            face_tags,
            face_cells,
        })
    }

    /// Write `mesh.vtu` and `boundary.vtu`.
    pub fn write(&self, volume: &Path, boundary: &Path) -> Result<(), VtuError> {
        self.volume_grid().write(volume)?;
        self.boundary_grid().write(boundary)
    }
}

/// A writer that passes writes through and keeps the first I/O error: vtkio reports one only
/// as text, and a full disk should read as one.
struct KeepError<'a> {
    inner: &'a mut dyn std::io::Write,
    error: Option<std::io::Error>,
}

impl std::io::Write for KeepError<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.inner.write(buf).inspect_err(|e| self.keep(e))
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush().inspect_err(|e| self.keep(e))
    }
}

impl KeepError<'_> {
    fn keep(&mut self, e: &std::io::Error) {
        if self.error.is_none() {
            self.error = Some(match e.raw_os_error() {
                Some(code) => std::io::Error::from_raw_os_error(code),
                None => std::io::Error::new(e.kind(), e.to_string()),
            });
        }
    }
}

/// A PVD collection: one VTU file per output time, paths relative to the PVD's folder.
/// Written atomically; the times with 13 significant digits, enough to order any run's steps.
pub fn write_pvd(path: &Path, entries: &[(f64, String)]) -> std::io::Result<()> {
    crate::atomic::write_with(path, |w| {
        writeln!(w, "<?xml version=\"1.0\"?>")?;
        writeln!(
            w,
            "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">"
        )?;
        writeln!(w, "  <Collection>")?;
        for (t, file) in entries {
            writeln!(
                w,
                "    <DataSet timestep=\"{t:.12e}\" group=\"\" part=\"0\" file=\"{file}\"/>"
            )?;
        }
        writeln!(w, "  </Collection>")?;
        writeln!(w, "</VTKFile>")
    })
}

/// The entries of a PVD collection as [`write_pvd`] writes them: (time, file relative to the
/// PVD's folder), in file order. An error names the first `<DataSet>` without a numeric
/// `timestep` or a `file`, with the line.
pub fn read_pvd(path: &Path) -> Result<Vec<(f64, String)>, String> {
    let text =
        std::fs::read_to_string(path).map_err(|e| format!("cannot read the time series: {e}"))?;
    let attribute = |line: &str, name: &str| -> Option<String> {
        let start = line.find(&format!("{name}=\""))? + name.len() + 2;
        let end = start + line[start..].find('"')?;
        Some(line[start..end].to_string())
    };
    text.lines()
        .filter(|l| l.contains("<DataSet"))
        .map(|line| {
            let bad = |what: &str| format!("DataSet {what}: {}", line.trim());
            let time = attribute(line, "timestep")
                .and_then(|t| t.parse().ok())
                .ok_or_else(|| bad("without a numeric timestep"))?;
            let file = attribute(line, "file").ok_or_else(|| bad("without a file"))?;
            Ok((time, file))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_round_trips() {
        let dir = std::env::temp_dir().join(format!("vtu-test-{}", std::process::id()));
        let path = dir.join("g.vtu");
        let points: Vec<[f64; 3]> = (0..10).map(|i| [i as f64, 0.5 * i as f64, 0.1]).collect();
        let g = Grid {
            points,
            nodes_per_cell: 10,
            cell_type: VTK_QUADRATIC_TETRA,
            connectivity: (0..10).collect(),
            // Whole-valued but real: must come back real.
            point_data: vec![Field::real("u", 3, (0..30).map(|i| i as f64).collect())],
            cell_data: vec![Field::ids("region", [2])],
        };
        g.write(&path).unwrap();
        let back = Grid::read(&path).unwrap();
        assert_eq!(back, g);
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn pvd_lists_the_files_by_time() {
        let dir = std::env::temp_dir().join(format!("pvd-test-{}", std::process::id()));
        let path = dir.join("flow.pvd");
        let entries = [
            (0.0, "fields/step_000000.vtu".to_string()),
            (2.5e-3, "a.vtu".into()),
        ];
        write_pvd(&path, &entries).unwrap();
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "<?xml version=\"1.0\"?>\n\
             <VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  \
             <Collection>\n    \
             <DataSet timestep=\"0.000000000000e0\" group=\"\" part=\"0\" file=\"fields/step_000000.vtu\"/>\n    \
             <DataSet timestep=\"2.500000000000e-3\" group=\"\" part=\"0\" file=\"a.vtu\"/>\n  \
             </Collection>\n\
             </VTKFile>\n"
        );
        assert_eq!(read_pvd(&path).unwrap(), entries);
        std::fs::write(&path, "<DataSet file=\"a.vtu\"/>\n").unwrap();
        assert!(read_pvd(&path)
            .unwrap_err()
            .contains("without a numeric timestep"));
        std::fs::remove_dir_all(dir).unwrap();
    }
}
