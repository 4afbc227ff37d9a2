//! VTU (VTK XML unstructured grid) files through `vtkio`: the generic grid, and the tagged
//! mesh's two files — the volume (`mesh.vtu`: quadratic tetrahedra, cell array `region`) and
//! the boundary (`boundary.vtu`: quadratic triangles, cell arrays `tag` and `cell`, over the same
//! points, so node numbers agree between the two files); and the PVD collections that list a
//! series of VTU files by time ([`write_pvd`]).

mod parse;

use crate::mesh::{Region, SurfaceTag, TaggedMesh};
use std::path::Path;
use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataSet, IOBuffer, UnstructuredGridPiece,
    Version, VertexNumbers, Vtk,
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

    /// Read a single-piece, single-cell-type VTU file; see [`Grid::parse`].
    pub fn read(path: &Path) -> Result<Grid, VtuError> {
        let bytes = std::fs::read(path).map_err(|e| VtuError::Read {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Grid::parse(&bytes, path)
    }

    /// Parse a single-piece, single-cell-type VTU file (inline `ascii` or uncompressed `binary`
    /// arrays, as [`Grid::write`] writes them); `path` names the file in the error, which is
    /// one line. Counts in the file are checked against its size before anything is allocated.
    pub fn parse(bytes: &[u8], path: &Path) -> Result<Grid, VtuError> {
        Grid::parse_impl(bytes).map_err(|message| VtuError::Read {
            path: path.display().to_string(),
            message,
        })
    }

    fn parse_impl(bytes: &[u8]) -> Result<Grid, String> {
        let text = std::str::from_utf8(bytes).map_err(|e| format!("not UTF-8 text: {e}"))?;
        let root = parse::xml(text)?;
        if root.name != "VTKFile" || root.attribute("type") != Some("UnstructuredGrid") {
            return Err(format!(
                "expected <VTKFile type=\"UnstructuredGrid\">, found <{}> of type {:?}",
                root.name,
                root.attribute("type").unwrap_or("")
            ));
        }
        let encoding = parse::Encoding::of(&root)?;
        let grid = root.only_child("UnstructuredGrid")?;
        let pieces = grid.children_named("Piece").count();
        if pieces != 1 {
            return Err(format!("expected one piece, found {pieces}"));
        }
        let piece = grid.only_child("Piece")?;
        let count = |name: &str| -> Result<usize, String> {
            let value = piece.attribute(name).unwrap_or("");
            let n = value
                .trim()
                .parse::<usize>()
                .map_err(|_| format!("Piece {name} {value:?}, expected a count"))?;
            // A point is at least 3 bytes of the file and a cell at least one, in any of the
            // encodings read here: a larger count is a corrupt header, refused before any array
            // is decoded.
            let least = if name == "NumberOfPoints" { 3 } else { 1 };
            if n.checked_mul(least).is_none_or(|b| b > bytes.len()) {
                return Err(format!(
                    "Piece {name}=\"{n}\" is more than a file of {} bytes can hold",
                    bytes.len()
                ));
            }
            Ok(n)
        };
        let (n_points, n_cells) = (count("NumberOfPoints")?, count("NumberOfCells")?);

        let arrays = |parent: Option<&parse::Element>| -> Result<Vec<parse::Array>, String> {
            parent.map_or(Ok(Vec::new()), |p| {
                p.children_named("DataArray")
                    .map(|a| parse::data_array(a, encoding))
                    .collect()
            })
        };
        let points = arrays(Some(piece.only_child("Points")?))?;
        let [coords] = <[_; 1]>::try_from(points)
            .map_err(|p| format!("<Points> has {} data arrays, expected one", p.len()))?;
        if coords.components != 3 || coords.values.len() != 3 * n_points {
            return Err(format!(
                "expected 3 coordinates for each of the {n_points} points, found {} values in {} \
                 components",
                coords.values.len(),
                coords.components
            ));
        }
        let points: Vec<[f64; 3]> = coords
            .values
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();

        let cells = arrays(Some(piece.only_child("Cells")?))?;
        let cell_array = |name: &str| -> Result<&parse::Array, String> {
            cells
                .iter()
                .find(|a| a.name == name)
                .ok_or_else(|| format!("<Cells> has no DataArray {name:?}"))
        };
        let (conn, offsets, types) = (
            cell_array("connectivity")?,
            cell_array("offsets")?,
            cell_array("types")?,
        );
        if types.values.len() != n_cells || offsets.values.len() != n_cells {
            return Err(format!(
                "expected {n_cells} cell types and offsets, found {} and {}",
                types.values.len(),
                offsets.values.len()
            ));
        }
        let first = types.values.first().copied();
        if types.values.iter().any(|t| Some(*t) != first) {
            return Err("expected a single cell type".into());
        }
        let (cell_type, nodes_per_cell) = match first {
            Some(24.0) => (VTK_QUADRATIC_TETRA, 10),
            Some(22.0) => (VTK_QUADRATIC_TRIANGLE, 6),
            Some(10.0) => (10, 4),
            Some(5.0) => (5, 3),
            other => {
                return Err(format!(
                    "unsupported cell type {}, expected 5, 10, 22 or 24",
                    other.map_or("(no cells)".to_string(), |t| t.to_string())
                ))
            }
        };
        if offsets
            .values
            .iter()
            .enumerate()
            .any(|(i, &o)| o != ((i + 1) * nodes_per_cell) as f64)
        {
            return Err("cell offsets do not match the cell type".into());
        }
        if conn.values.len() != n_cells * nodes_per_cell {
            return Err(format!(
                "expected {} connectivity entries for {n_cells} cells, found {}",
                n_cells * nodes_per_cell,
                conn.values.len()
            ));
        }
        // Ids are whole and below the number of points, so the cast to u32 is exact.
        let n = points.len() as f64;
        if let Some(bad) = conn
            .values
            .iter()
            .find(|&&i| !(i >= 0.0 && i < n && i.fract() == 0.0) || i > u32::MAX as f64)
        {
            return Err(format!(
                "connectivity refers to point {bad}, the file has {n_points} points"
            ));
        }

        let fields = |parent: Option<&parse::Element>,
                      count: usize,
                      what: &str|
         -> Result<Vec<Field>, String> {
            arrays(parent)?
                .into_iter()
                .map(|a| {
                    if a.components.checked_mul(count) != Some(a.values.len()) {
                        return Err(format!(
                            "{what} array {:?} has {} values for {count} entries of {} \
                             component(s)",
                            a.name,
                            a.values.len(),
                            a.components
                        ));
                    }
                    Ok(Field {
                        integer: !a.scalar.is_real(),
                        name: a.name,
                        components: a.components,
                        values: a.values,
                    })
                })
                .collect()
        };
        let point_data = piece.children_named("PointData").next();
        let cell_data = piece.children_named("CellData").next();
        Ok(Grid {
            point_data: fields(point_data, points.len(), "point")?,
            cell_data: fields(cell_data, n_cells, "cell")?,
            points,
            nodes_per_cell,
            cell_type,
            connectivity: conn.values.iter().map(|&i| i as u32).collect(),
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
        TaggedMesh::from_grids(v, volume, b, boundary)
    }

    /// The tagged mesh of a volume grid and a boundary grid read from `volume` and `boundary`
    /// (named in the error, which is one line): checks the cell types, that the two share
    /// their points, and the `region`, `tag` and `cell` arrays.
    pub fn from_grids(
        v: Grid,
        volume: &Path,
        b: Grid,
        boundary: &Path,
    ) -> Result<TaggedMesh, VtuError> {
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
        // One value per cell: a many-component array would give more regions than tetrahedra.
        let scalar = |g: &Grid, p: &Path, name: &str| -> Result<Vec<f64>, VtuError> {
            let f = g
                .cell_field(name)
                .ok_or_else(|| fail(p, format!("missing cell array '{name}'")))?;
            if f.components != 1 {
                return Err(fail(
                    p,
                    format!(
                        "cell array '{name}' has {} components, expected 1",
                        f.components
                    ),
                ));
            }
            Ok(f.values.clone())
        };
        let regions = scalar(&v, volume, "region")?
            .iter()
            .map(|&r| {
                Region::from_id(r as i32)
                    .filter(|_| r.fract() == 0.0)
                    .ok_or_else(|| {
                        fail(
                            volume,
                            format!("region: unknown id {r}, expected 1 (fluid) or 2 (wall)"),
                        )
                    })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let face_tags = scalar(&b, boundary, "tag")?
            .iter()
            .map(|&t| {
                SurfaceTag::from_id(t as i32)
                    .filter(|_| t.fract() == 0.0)
                    .ok_or_else(|| {
                        fail(
                            boundary,
                            format!(
                                "tag: unknown surface id {t}, expected 1 (lumen), 2 (outer), \
                                 100–199 (the openings) or 200–299 (their rings)"
                            ),
                        )
                    })
            })
            .collect::<Result<Vec<_>, _>>()?;
        // The owning tetrahedron of each face indexes the volume's cells: checked here, not
        // where the solver would index out of bounds.
        let n_tets = v.num_cells();
        let face_cells = scalar(&b, boundary, "cell")?
            .iter()
            .map(|&c| {
                if c >= 0.0 && c < n_tets as f64 && c.fract() == 0.0 {
                    Ok(c as u32)
                } else {
                    Err(fail(
                        boundary,
                        format!(
                            "cell: tetrahedron {c}, expected 0 to {} of the volume",
                            n_tets as i64 - 1
                        ),
                    ))
                }
            })
            .collect::<Result<Vec<_>, _>>()?;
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

    /// The one-line error of `Grid::parse` on `text`.
    fn error(text: &str) -> String {
        let m = Grid::parse(text.as_bytes(), Path::new("x.vtu"))
            .unwrap_err()
            .to_string();
        assert!(!m.contains('\n') && !m.contains('\r'), "one line: {m}");
        m
    }

    /// A VTU file around the arrays `points` and `cells` (inner XML) of a piece with `n` points
    /// and `c` cells.
    fn vtu(n: &str, c: &str, points: &str, cells: &str) -> String {
        format!(
            "<VTKFile type=\"UnstructuredGrid\" header_type=\"UInt64\"><UnstructuredGrid>\
             <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{c}\"><Points>{points}</Points>\
             <Cells>{cells}</Cells></Piece></UnstructuredGrid></VTKFile>"
        )
    }

    /// A header claiming 10^12 points is refused before anything is allocated.
    #[test]
    fn a_header_claiming_more_points_than_the_file_holds_is_refused() {
        assert_eq!(
            error(&vtu("1000000000000", "1", "", "")),
            "x.vtu: cannot read VTU: Piece NumberOfPoints=\"1000000000000\" is more than a \
             file of 197 bytes can hold"
        );
        assert!(error(&vtu("1", "99999999999999999999", "", ""))
            .contains("Piece NumberOfCells \"99999999999999999999\", expected a count"));
    }

    /// A binary array shorter than its byte-count header (vtkio sliced past its end).
    #[test]
    fn a_binary_array_shorter_than_its_header_is_refused() {
        let points =
            r#"<DataArray type="Float64" NumberOfComponents="3" format="binary">AAA=</DataArray>"#;
        assert_eq!(
            error(&vtu("1", "0", points, "")),
            "x.vtu: cannot read VTU: DataArray \"\": 2 bytes of binary data, shorter than its \
             8-byte header"
        );
        // A header claiming more bytes than follow it.
        let points = r#"<DataArray type="Float64" NumberOfComponents="3" format="binary">/////////////w==</DataArray>"#;
        assert!(error(&vtu("1", "0", points, ""))
            .contains("its header says 18446744073709552000 bytes, the data has 2"));
    }

    #[test]
    fn compressed_appended_and_malformed_files_are_refused_in_one_line() {
        let ascii = |ty: &str, name: &str, text: &str| {
            format!("<DataArray type=\"{ty}\" Name=\"{name}\" format=\"ascii\">{text}</DataArray>")
        };
        let tri = [
            ascii("Int64", "connectivity", "0 1 2"),
            ascii("Int64", "offsets", "3"),
            ascii("UInt8", "types", "5"),
        ]
        .concat();
        let points = r#"<DataArray type="Float32" NumberOfComponents="3" format="ascii">0 0 0 1 0 0 0 1 0</DataArray>"#;
        let good = vtu("3", "1", points, &tri);
        let g = Grid::parse(good.as_bytes(), Path::new("x.vtu")).unwrap();
        assert_eq!((g.points.len(), g.num_cells(), g.cell_type), (3, 1, 5));
        for (text, expected) in [
            (
                good.replace("<VTKFile", "<VTKFile compressor=\"vtkZLibDataCompressor\""),
                "compressed data arrays are not supported",
            ),
            (
                good.replace("format=\"ascii\"", "format=\"appended\""),
                "format \"appended\", expected ascii or binary",
            ),
            (
                good.replace("0 1 2", "0 1 3"),
                "connectivity refers to point 3, the file has 3 points",
            ),
            (
                good.replace(">3<", ">4<"),
                "cell offsets do not match the cell type",
            ),
            (good.replace(">5<", ">7<"), "unsupported cell type 7"),
            (
                good.replace(">5<", ">300<"),
                "expected a UInt8 value, found \"300\"",
            ),
            (
                good.replace("Name=\"types\"", "Name=\"ty\npes\""),
                "<Cells> has no DataArray \"types\"",
            ),
            (
                good.replace("</Piece>", "</Piece><Piece/>"),
                "expected one piece, found 2",
            ),
            // Found by fuzzing: vtkio unwrapped the missing <Points>.
            (
                good.replace(&format!("<Points>{points}</Points>"), ""),
                "<Piece> has no <Points>",
            ),
            (
                good.replace("UnstructuredGrid\" ", "PolyData\" "),
                "expected <VTKFile type=\"UnstructuredGrid\">",
            ),
        ] {
            let m = error(&text);
            assert!(
                m.starts_with("x.vtu: cannot read VTU: ") && m.contains(expected),
                "{m}"
            );
        }
    }

    /// A boundary face naming a tetrahedron the volume does not have, a tag array of two
    /// components, or a tag id outside 1, 2, 100–299 is the reader's error, not an index out of
    /// bounds or a nameless surface in a later stage.
    #[test]
    fn tagged_mesh_checks_the_faces_owning_cells_and_tags() {
        let points: Vec<[f64; 3]> = (0..10).map(|i| [i as f64, 0.0, 0.0]).collect();
        let volume = Grid {
            points: points.clone(),
            nodes_per_cell: 10,
            cell_type: VTK_QUADRATIC_TETRA,
            connectivity: (0..10).collect(),
            point_data: vec![],
            cell_data: vec![Field::ids("region", [1])],
        };
        let boundary = |cell: i64, tag_components: usize, tag: f64| Grid {
            points: points.clone(),
            nodes_per_cell: 6,
            cell_type: VTK_QUADRATIC_TRIANGLE,
            connectivity: (0..6).collect(),
            point_data: vec![],
            cell_data: vec![
                Field {
                    name: "tag".into(),
                    components: tag_components,
                    values: vec![tag; tag_components],
                    integer: true,
                },
                Field::ids("cell", [cell]),
            ],
        };
        let (v, b) = (Path::new("mesh.vtu"), Path::new("boundary.vtu"));
        let read_tagged = |cell, components, tag| {
            TaggedMesh::from_grids(volume.clone(), v, boundary(cell, components, tag), b)
        };
        let read = |cell, components| read_tagged(cell, components, 100.0);
        assert_eq!(read(0, 1).unwrap().face_cells, vec![0]);
        for (id, tag) in [
            (1.0, SurfaceTag::LUMEN),
            (2.0, SurfaceTag::OUTER),
            (199.0, SurfaceTag::disk(99)),
            (200.0, SurfaceTag::ring(0)),
        ] {
            assert_eq!(read_tagged(0, 1, id).unwrap().face_tags, vec![tag]);
        }
        for id in [0.0, 12.0, 99.0, 100.5, 300.0, f64::NAN] {
            assert_eq!(
                read_tagged(0, 1, id).unwrap_err().to_string(),
                format!(
                    "boundary.vtu: cannot read VTU: tag: unknown surface id {id}, expected 1 \
                     (lumen), 2 (outer), 100–199 (the openings) or 200–299 (their rings)"
                )
            );
        }
        assert_eq!(
            read(1, 1).unwrap_err().to_string(),
            "boundary.vtu: cannot read VTU: cell: tetrahedron 1, expected 0 to 0 of the volume"
        );
        assert_eq!(
            read(0, 2).unwrap_err().to_string(),
            "boundary.vtu: cannot read VTU: cell array 'tag' has 2 components, expected 1"
        );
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
