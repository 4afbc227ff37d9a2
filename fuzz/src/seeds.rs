//! Writes the seeds that cannot be copied from the study's files (`just fuzz-seeds`): a small
//! volume and boundary VTU pair, a field file, an ASCII grid, and checkpoints of tiny states,
//! into `$HEMO_FUZZ_CORPUS/<target>/`. With `HEMO_FUZZ_CHECK="FILE..."` it reads VTU files
//! instead (a mesh.vtu with its boundary.vtu also as a tagged mesh), to confirm the reader
//! accepts real ones. Built like the targets (instrumented code needs libFuzzer's runtime), it
//! does its work in libFuzzer's init hook and exits.
#![no_main]
use hemo_fuzz as _;
use pipeline::mesh::{Region, SurfaceTag, TaggedMesh};
use pipeline::vtu::Grid;
use solver::State;
use std::path::{Path, PathBuf};

libfuzzer_sys::fuzz_target!(
    init: {
        // Always true; an `if` so that the code the macro puts after it is not unreachable.
        if seeds() {
            std::process::exit(0);
        }
    },
    |_data: &[u8]| {}
);

/// Writes (or checks) the files; true when done.
fn seeds() -> bool {
    if let Ok(files) = std::env::var("HEMO_FUZZ_CHECK") {
        for f in files.split_whitespace() {
            let path = Path::new(f);
            let grid = Grid::read(path).unwrap_or_else(|e| panic!("{e}"));
            println!(
                "{f}: {} points, {} cells, {} point arrays, {} cell arrays",
                grid.points.len(),
                grid.num_cells(),
                grid.point_data.len(),
                grid.cell_data.len()
            );
            if path.file_name().is_some_and(|n| n == "mesh.vtu") {
                let b = path.with_file_name("boundary.vtu");
                let m = TaggedMesh::read(path, &b).unwrap_or_else(|e| panic!("{e}"));
                println!(
                    "  tagged mesh: {} tets, {} faces",
                    m.tets.len(),
                    m.faces.len()
                );
            }
        }
        return true;
    }
    let corpus = PathBuf::from(std::env::var("HEMO_FUZZ_CORPUS").unwrap_or("corpus".into()));

    // Two quadratic tetrahedra sharing a face, one fluid, one wall, and their outer faces.
    let mut points: Vec<[f64; 3]> = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 1.0, 1.0],
    ];
    let mut mid = std::collections::BTreeMap::new();
    let mut edge = |a: u32, b: u32, points: &mut Vec<[f64; 3]>| -> u32 {
        *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
            let (p, q) = (points[a as usize], points[b as usize]);
            points.push([
                0.5 * (p[0] + q[0]),
                0.5 * (p[1] + q[1]),
                0.5 * (p[2] + q[2]),
            ]);
            (points.len() - 1) as u32
        })
    };
    let mut tet = |v: [u32; 4], points: &mut Vec<[f64; 3]>| -> [u32; 10] {
        let e = pipeline::mesh::TET10_EDGES.map(|(i, j)| edge(v[i], v[j], points));
        [v[0], v[1], v[2], v[3], e[0], e[1], e[2], e[3], e[4], e[5]]
    };
    let t0 = tet([0, 1, 2, 3], &mut points);
    let t1 = tet([1, 2, 3, 4], &mut points);
    let tri = |t: &[u32; 10], a: usize, b: usize, c: usize| -> [u32; 6] {
        let m = |i: usize, j: usize| {
            let k = pipeline::mesh::TET10_EDGES
                .iter()
                .position(|&(p, q)| (p, q) == (i.min(j), i.max(j)))
                .unwrap();
            t[4 + k]
        };
        [t[a], t[b], t[c], m(a, b), m(b, c), m(a, c)]
    };
    let mesh = TaggedMesh {
        points,
        tets: vec![t0, t1],
        regions: vec![Region::Fluid, Region::Wall],
        faces: vec![
            tri(&t0, 0, 2, 1),
            tri(&t0, 0, 1, 3),
            tri(&t1, 1, 2, 3),
            tri(&t1, 0, 1, 3),
        ],
        face_tags: vec![
            SurfaceTag::disk(0),
            SurfaceTag::disk(1),
            SurfaceTag::LUMEN,
            SurfaceTag::OUTER,
        ],
        face_cells: vec![0, 0, 0, 1],
    };
    let dir = std::env::temp_dir().join(format!("hemo-fuzz-seeds-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (volume, boundary) = (dir.join("mesh.vtu"), dir.join("boundary.vtu"));
    mesh.write(&volume, &boundary).unwrap();
    let back = TaggedMesh::read(&volume, &boundary).unwrap();
    assert_eq!(back.face_cells, mesh.face_cells, "the seed pair reads back");
    let (v, b) = (
        std::fs::read(&volume).unwrap(),
        std::fs::read(&boundary).unwrap(),
    );
    let write = |target: &str, name: &str, bytes: &[u8]| {
        let d = corpus.join(target);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join(name), bytes).unwrap();
    };
    write("vtu", "mesh.vtu", &v);
    write("vtu", "boundary.vtu", &b);
    write("tagged_mesh", "pair.vtu", &[v.clone(), b.clone()].concat());
    // A velocity field on the volume, as the solver writes them.
    let mut field = mesh.volume_grid();
    let n = field.points.len();
    field.point_data = vec![
        pipeline::vtu::Field::real("velocity", 3, (0..3 * n).map(|i| i as f64 * 0.1).collect()),
        pipeline::vtu::Field::real("pressure", 1, vec![-1.5; n]),
        pipeline::vtu::Field::ids("node", 0..n as i64),
    ];
    let fpath = dir.join("field.vtu");
    field.write(&fpath).unwrap();
    write("vtu", "field.vtu", &std::fs::read(&fpath).unwrap());
    write("vtu", "ascii.vtu", ASCII.as_bytes());
    std::fs::remove_dir_all(&dir).unwrap();

    // Checkpoints: a flexible run (5 unknowns, 3 velocities) and a rigid one with Windkessel
    // pressures; each prefixed by the three bytes the target reads as the run's sizes.
    let states = [
        (
            [5u8, 3, 1],
            State {
                step: 7,
                time: 0.07,
                solution: vec![1.0, -2.5, 3.25e-300, f64::MIN_POSITIVE, 5.0],
                acceleration: vec![0.1, 0.2, 0.3],
                wall_acceleration: vec![0.4, 0.5, 0.6],
                displacement: vec![1e-7, 2e-7, 3e-7],
                windkessel: vec![-147.54, 1.0 / 3.0],
            },
        ),
        (
            [4u8, 2, 0],
            State {
                step: 1,
                time: 1e-3,
                solution: vec![0.0, 1.0, 2.0, 3.0],
                acceleration: vec![0.5, -0.5],
                wall_acceleration: vec![],
                displacement: vec![],
                windkessel: vec![],
            },
        ),
    ];
    for (k, (sizes, state)) in states.iter().enumerate() {
        let p = std::env::temp_dir().join(format!("hemo-fuzz-ck-{}-{k}.bin", std::process::id()));
        solver::write_checkpoint(&p, state).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        std::fs::remove_file(&p).unwrap();
        write(
            "checkpoint",
            &format!("state{k}.bin"),
            &[&sizes[..], &bytes].concat(),
        );
    }
    true
}

/// One linear tetrahedron in ASCII arrays, as VTK itself would write it.
const ASCII: &str = r#"<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian">
  <UnstructuredGrid>
    <Piece NumberOfPoints="4" NumberOfCells="1">
      <PointData Scalars="p">
        <DataArray type="Float32" Name="p" format="ascii">0 1 2 3</DataArray>
      </PointData>
      <CellData>
        <DataArray type="Int32" Name="region" format="ascii">1</DataArray>
      </CellData>
      <Points>
        <DataArray type="Float64" NumberOfComponents="3" format="ascii">
          0 0 0  1 0 0  0 1 0  0 0 1
        </DataArray>
      </Points>
      <Cells>
        <DataArray type="Int64" Name="connectivity" format="ascii">0 1 2 3</DataArray>
        <DataArray type="Int64" Name="offsets" format="ascii">4</DataArray>
        <DataArray type="UInt8" Name="types" format="ascii">10</DataArray>
      </Cells>
    </Piece>
  </UnstructuredGrid>
</VTKFile>
"#;
