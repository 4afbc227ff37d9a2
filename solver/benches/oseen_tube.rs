//! One implicit P2/P1 Oseen iteration in the rigid tube (prints, asserts nothing), the system
//! of docs/linear-solvers.md: R = 0.01 m, L = 0.1 m, fluid only, gmsh size 2.5 mm, Δt = 1e-3 s
//! (generalized-α, ρ∞ = 0.5), ρ = 1000, μ = 4e-3, Poiseuille inflow and advecting velocity,
//! no-slip wall, traction-free outlet, streamline upwind on. Prints unknowns, nonzeros, pattern,
//! assembly, preconditioner and solve times (medians of `OSEEN_BENCH_REPEAT`, default 3),
//! FGMRES iterations to 1e-8 for two Schur approximations, and peak memory.
//!
//! Run: `cargo bench -p solver --bench oseen_tube`.

#![allow(clippy::needless_range_loop)]

use fem::assembler::Assembler;
use fem::dofmap::DofMap;
use fem::element::{ElementValues, ReferenceValues};
use fem::quadrature::QuadratureRule;
use fem::sparsity::SparsityPattern;
use nalgebra::Vector3;
use pipeline::case::{Case, Profile};
use pipeline::mesh::{Region, SurfaceTag, TaggedMesh};
use solver::fluid::{fluid_element, Fluid, History, Weights};
use solver::krylov::{BlockTriangular, Fgmres, Ilu0, Schur};
use solver::linear::{LinearSolver, LuFactor};
use solver::time::GeneralizedAlpha;
use std::path::Path;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn peak_memory_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM"))
                .map(|l| l.to_string())
        })
        .and_then(|l| {
            l.split_whitespace()
                .nth(1)
                .and_then(|v| v.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn main() {
    let repeat: usize = std::env::var("OSEEN_BENCH_REPEAT")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let text = "[geometry.tube]\n[mesh]\nsize = 0.125\n"; // 0.125 × 20 mm = 2.5 mm
    let case = Case::parse(text, Path::new("oseen-bench.toml"), "oseen-bench").unwrap();
    let dir = repo.join("target").join("bench-out").join("oseen-tube");
    geometry::model(&case).build(&dir).unwrap();
    meshing::run(&case, &dir, Profile::Coarse).unwrap();
    let p = dir.join("coarse");
    let mesh = TaggedMesh::read(&p.join("mesh.vtu"), &p.join("boundary.vtu")).unwrap();

    let fluid = Fluid {
        density: 1000.0,
        viscosity: 4e-3,
    };
    let (r, u_mean, dt) = (0.01, 0.1, 1e-3);
    let ga = GeneralizedAlpha::first_order(0.5);
    let weights = Weights::generalized_alpha(&ga, dt, true);
    let poiseuille = |x: &[f64; 3]| 2.0 * u_mean * (1.0 - (x[1] * x[1] + x[2] * x[2]) / (r * r));

    let cells: Vec<usize> = (0..mesh.tets.len())
        .filter(|&t| mesh.regions[t] == Region::Fluid)
        .collect();
    let tets: Vec<[u32; 10]> = cells.iter().map(|&t| mesh.tets[t]).collect();
    let dofs = DofMap::new(
        mesh.points.len(),
        &mesh.tets,
        &mesh.regions,
        &[Region::Fluid],
    );
    let element_dofs =
        |e: usize, out: &mut Vec<usize>| dofs.element_dofs(&tets[e], Region::Fluid, out);

    let t = Instant::now();
    let pattern = SparsityPattern::from_elements(dofs.n_dofs(), tets.len(), element_dofs);
    let assembler = Assembler::new(mesh.points.len(), &tets);
    let setup = t.elapsed().as_secs_f64();
    let reference = ReferenceValues::new(QuadratureRule::tet(4));
    let beta: Vec<Vector3<f64>> = mesh
        .points
        .iter()
        .map(|x| Vector3::new(poiseuille(x), 0.0, 0.0))
        .collect();

    let mut values = vec![0.0; pattern.nnz()];
    let mut rhs = vec![0.0; dofs.n_dofs()];
    let mut assembly = Vec::new();
    for _ in 0..repeat {
        let t = Instant::now();
        assembler.assemble(&pattern, &mut values, &mut rhs, |e, local| {
            element_dofs(e, &mut local.dofs);
            let mut ev = ElementValues::default();
            ev.reinit(&reference, &mesh.tet_nodes(cells[e]))
                .expect("valid element");
            let b: [Vector3<f64>; 10] = std::array::from_fn(|a| beta[tets[e][a] as usize]);
            // The last step's state: the same flow, at rest in time.
            let old = History {
                velocity: b,
                acceleration: [Vector3::zeros(); 10],
            };
            fluid_element(
                &reference,
                &ev,
                &b,
                &old,
                &fluid,
                &weights,
                |_| Vector3::zeros(),
                local,
            );
        });
        assembly.push(t.elapsed().as_secs_f64());
    }
    // Velocity conditions (lumen last: no-slip on the inlet's rim); the outlet is traction-free.
    let mut fixed = vec![None; mesh.points.len()];
    for tag in [SurfaceTag::Inlet, SurfaceTag::Lumen] {
        for (f, &t) in mesh.faces.iter().zip(&mesh.face_tags) {
            if t == tag {
                for &n in f {
                    fixed[n as usize] = Some(if tag == SurfaceTag::Lumen {
                        0.0
                    } else {
                        poiseuille(&mesh.points[n as usize])
                    });
                }
            }
        }
    }
    for (n, u) in fixed.iter().enumerate() {
        if let Some(u) = u {
            for c in 0..3 {
                pattern.fix_row(
                    &mut values,
                    &mut rhs,
                    dofs.velocity_dof(n as u32, c).unwrap(),
                    if c == 0 { *u } else { 0.0 },
                );
            }
        }
    }

    // Pressure operators on the fluid's vertices: lumped mass, and the Laplacian with p = 0 on
    // the outlet (where the traction condition fixes the pressure level).
    let nv = dofs.n_velocity();
    let np = dofs.n_pressure;
    let pdofs = |e: usize, out: &mut Vec<usize>| {
        out.clear();
        out.extend(
            tets[e][..4]
                .iter()
                .map(|&v| dofs.pressure_node[v as usize] as usize),
        );
    };
    let t = Instant::now();
    let ppattern = SparsityPattern::from_elements(np, tets.len(), pdofs);
    let mut lap = vec![0.0; ppattern.nnz()];
    let mut mass = vec![0.0; np];
    assembler.assemble(&ppattern, &mut lap, &mut mass, |e, local| {
        pdofs(e, &mut local.dofs);
        local.reset(4);
        let mut ev = ElementValues::default();
        ev.reinit(&reference, &mesh.tet_nodes(cells[e]))
            .expect("valid element");
        for q in 0..reference.len() {
            let l = reference.rule.points[q];
            for i in 0..4 {
                local.rhs[i] += l[i] * ev.dx[q];
                for j in 0..4 {
                    local.matrix[i * 4 + j] += ev.grad_p1[q][i].dot(&ev.grad_p1[q][j]) * ev.dx[q];
                }
            }
        }
    });
    let mut zero = vec![0.0; np];
    for (f, &t) in mesh.faces.iter().zip(&mesh.face_tags) {
        if t == SurfaceTag::Outlet {
            for &v in &f[..3] {
                ppattern.fix_row(
                    &mut lap,
                    &mut zero,
                    dofs.pressure_node[v as usize] as usize,
                    0.0,
                );
            }
        }
    }
    let ilu_start = Instant::now();
    let ilu = || Ilu0::new(&pattern, &values, nv).unwrap();
    let _ = ilu();
    let ilu_time = ilu_start.elapsed().as_secs_f64();
    let pressure_setup = t.elapsed().as_secs_f64() - ilu_time;
    let mu_over_m: Vec<f64> = mass.iter().map(|m| fluid.viscosity / m).collect();

    println!(
        "unknowns {} (velocity {nv}, pressure {np}), fluid tets {}, nonzeros {} ({:.0} per row)",
        dofs.n_dofs(),
        tets.len(),
        pattern.nnz(),
        pattern.nnz() as f64 / dofs.n_dofs() as f64
    );
    println!("pattern + colouring {setup:.3} s ({} colours); assembly {:.3} s (median of {repeat}); ILU(0) {ilu_time:.3} s; pressure operators {pressure_setup:.3} s",
        assembler.colours.len(), median(assembly.clone()));
    for (name, cc) in [("Cahouet-Chabard", true), ("pressure mass only", false)] {
        let schur = if cc {
            Schur::CahouetChabard {
                mass: mu_over_m.clone(),
                laplacian: Box::new(LuFactor::new(&ppattern, &lap).unwrap()),
                rho_cm: fluid.density * weights.mass,
            }
        } else {
            Schur::Diagonal(mu_over_m.iter().map(|d| -d).collect())
        };
        let mut solver = Fgmres {
            preconditioner: BlockTriangular {
                pattern: &pattern,
                values: &values,
                n_velocity: nv,
                velocity: ilu(),
                schur,
            },
            restart: 200,
            tol: 1e-8,
            max_iterations: 2000,
            iterations: 0,
        };
        let t = Instant::now();
        let result = solver.solve(&pattern, &values, &rhs);
        let solve = t.elapsed().as_secs_f64();
        println!("FGMRES + ILU(0) + {name}: {} iterations, {solve:.2} s ({}), {:.2} ms per iteration; iteration total (assembly + ILU + solve) {:.2} s",
            solver.iterations,
            if result.is_ok() { "converged" } else { "not converged" },
            1e3 * solve / solver.iterations.max(1) as f64,
            median(assembly.clone()) + ilu_time + solve);
    }
    println!("peak memory {:.0} MiB", peak_memory_mib());
}
