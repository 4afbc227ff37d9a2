//! `TaggedMesh::from_grids` on a volume and a boundary file, the input split after the first
//! `</VTKFile>` (a seed is mesh.vtu followed by boundary.vtu): no panic, an error is one line
//! naming the file at fault, and an accepted mesh's faces name existing tetrahedra.
#![no_main]
use hemo_fuzz as _;
use libfuzzer_sys::fuzz_target;
use pipeline::mesh::TaggedMesh;
use pipeline::vtu::Grid;
use std::path::Path;

const END: &[u8] = b"</VTKFile>";

fuzz_target!(|data: &[u8]| {
    let split = data
        .windows(END.len())
        .position(|w| w == END)
        .map_or(data.len(), |p| p + END.len());
    let (volume, boundary) = data.split_at(split);
    let (vp, bp) = (Path::new("mesh.vtu"), Path::new("boundary.vtu"));
    let one_line = |m: String| {
        assert!(
            (m.starts_with("mesh.vtu: ") || m.starts_with("boundary.vtu: "))
                && !m.contains(['\n', '\r']),
            "{m}"
        )
    };
    let (v, b) = match (Grid::parse(volume, vp), Grid::parse(boundary, bp)) {
        (Ok(v), Ok(b)) => (v, b),
        (Err(e), _) | (_, Err(e)) => return one_line(e.to_string()),
    };
    match TaggedMesh::from_grids(v, vp, b, bp) {
        Err(e) => one_line(e.to_string()),
        Ok(m) => {
            assert_eq!(m.regions.len(), m.tets.len());
            assert_eq!(m.face_tags.len(), m.faces.len());
            assert_eq!(m.face_cells.len(), m.faces.len());
            assert!(m.face_cells.iter().all(|&c| (c as usize) < m.tets.len()));
        }
    }
});
