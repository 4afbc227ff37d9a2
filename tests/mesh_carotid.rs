//! The carotid bifurcation through the geometry and mesh stages: opening areas, a closed lumen,
//! the widest sinus section against its parameter, conformity, third-party reading.

mod common;

use common::*;
use fem::measure::Measure;
use fem::shape::tri6_point;
use nalgebra::Vector3;
use pipeline::mesh::{Region, SurfaceTag, TaggedMesh};
use std::collections::HashMap;
use std::f64::consts::PI;

/// Area enclosed by the cut of the lumen surface with a plane, counting only the loop within
/// `clip` of `origin`. Each curved face is split into flat sub-triangles fine enough that the
/// chord error is negligible; each cut segment is oriented by the face's outward normal so
/// that the shoelace sum gives the enclosed area.
fn section_area(mesh: &TaggedMesh, origin: [f64; 3], normal: [f64; 3], clip: f64) -> f64 {
    let o = Vector3::from(origin);
    let n = Vector3::from(normal).normalize();
    let k = 8;
    let mut area = 0.0;
    for f in 0..mesh.faces.len() {
        if mesh.face_tags[f] != SurfaceTag::LUMEN {
            continue;
        }
        let x = mesh.face_nodes(f);
        let p = |i: usize, j: usize| {
            tri6_point(
                &x,
                [
                    1.0 - (i + j) as f64 / k as f64,
                    i as f64 / k as f64,
                    j as f64 / k as f64,
                ],
            )
        };
        let mut subs = Vec::new();
        for i in 0..k {
            for j in 0..k - i {
                subs.push([p(i, j), p(i + 1, j), p(i, j + 1)]);
                if i + j + 1 < k {
                    subs.push([p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)]);
                }
            }
        }
        for t in subs {
            let d: Vec<f64> = t.iter().map(|v| (v - o).dot(&n)).collect();
            let mut cut = Vec::new();
            for e in 0..3 {
                let (a, b) = (e, (e + 1) % 3);
                if (d[a] < 0.0) != (d[b] < 0.0) {
                    let s = d[a] / (d[a] - d[b]);
                    cut.push(t[a] + (t[b] - t[a]) * s);
                }
            }
            if cut.len() != 2 {
                continue;
            }
            let (mut a, mut b) = (cut[0], cut[1]);
            if ((a + b) * 0.5 - o).norm() > clip {
                continue;
            }
            let m = (t[1] - t[0]).cross(&(t[2] - t[0]));
            if (b - a).dot(&n.cross(&m)) < 0.0 {
                std::mem::swap(&mut a, &mut b);
            }
            area += 0.5 * (a - o).cross(&(b - o)).dot(&n);
        }
    }
    area.abs()
}

#[test]
fn coarse_carotid_is_conforming_closed_and_true_to_its_parameters() {
    let dir = scratch("carotid-coarse");
    let (mesh, sidecar, _) = geometry_and_mesh("carotid.toml", &dir, "coarse");
    check_conformity(&mesh, &sidecar, &["inlet", "outlet_ica", "outlet_eca"]);

    // Openings: areas within 3% of π(d/2)² for their diameters.
    for o in &sidecar.openings {
        let (disk, _) = sidecar
            .opening_tags(&o.name, &dir.join("geometry.json"))
            .unwrap();
        let got = mesh.tag_area(disk);
        let want = PI * o.lumen_radius * o.lumen_radius;
        println!(
            "{}: area {got:.4e} vs {want:.4e} ({:.2}%)",
            o.name,
            100.0 * rel_err(got, want)
        );
        assert!(
            rel_err(got, want) < 0.03,
            "{} area off by {:.2}%",
            o.name,
            100.0 * rel_err(got, want)
        );
    }

    // The lumen surface plus the openings is closed: every edge is shared by two faces.
    let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
    for (f, tag) in mesh.faces.iter().zip(&mesh.face_tags) {
        if *tag == SurfaceTag::LUMEN || tag.is_disk() {
            for (a, b) in [(f[0], f[1]), (f[1], f[2]), (f[2], f[0])] {
                *edges.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
    }
    let open = edges.values().filter(|&&c| c != 2).count();
    assert_eq!(
        open,
        0,
        "{open} of {} lumen edges are not shared by exactly two faces",
        edges.len()
    );

    // No fluid element has all four vertices on the lumen: the moving mesh could not keep it.
    let mut on_lumen = vec![false; mesh.points.len()];
    for (f, tag) in mesh.faces.iter().zip(&mesh.face_tags) {
        if *tag == SurfaceTag::LUMEN {
            for &v in &f[..3] {
                on_lumen[v as usize] = true;
            }
        }
    }
    let caps = (0..mesh.tets.len())
        .filter(|&t| mesh.regions[t] == Region::Fluid)
        .filter(|&t| mesh.tets[t][..4].iter().all(|&v| on_lumen[v as usize]))
        .count();
    assert_eq!(
        caps, 0,
        "{caps} fluid elements have every vertex on the lumen"
    );

    // The widest sinus section against the parameter.
    let s = sidecar.section("sinus_max").unwrap();
    let got = section_area(&mesh, s.origin, s.normal, 1.5 * s.lumen_radius);
    let want = PI * s.lumen_radius * s.lumen_radius;
    println!(
        "sinus section: {got:.4e} vs {want:.4e} ({:.2}%)",
        100.0 * rel_err(got, want)
    );
    assert!(
        rel_err(got, want) < 0.03,
        "sinus section area off by {:.2}%",
        100.0 * rel_err(got, want)
    );

    check_with_meshio(&dir.join("coarse"));
}
