//! One implicit P2/P1 Oseen iteration in the rigid tube (prints, asserts nothing), the system
//! docs/solver.md times: R = 0.01 m, L = 0.1 m, fluid only, Δt = 1e-3 s (generalized-α,
//! ρ∞ = 0.5), ρ = 1000, μ = 4e-3, Poiseuille inflow and advecting velocity, no-slip wall,
//! traction-free outlet, streamline upwind on. For each gmsh size it prints unknowns,
//! nonzeros, assembly, preconditioner setup, FGMRES iterations to 1e-8 and solve time (medians
//! of `OSEEN_BENCH_REPEAT`, default 3), the whole iteration, and peak memory (VmHWM, reset
//! before each size); then the growth exponent of the iteration's cost between sizes.
//!
//! Run: `cargo bench -p solver --bench oseen_tube` (about 20 s: gmsh sizes 3.5, 2.5 and
//! 1.7 mm, 20k, 49k and 144k unknowns); `OSEEN_BENCH_SIZES=2.5` (mm, comma-separated) selects
//! sizes; `OSEEN_BENCH_BLOCKS` sets the number of block-Jacobi ILU(0) blocks (default 2: the
//! velocity block in two halves, factored and solved in parallel; a constant, so the results
//! do not depend on the thread count); `OSEEN_BENCH_PROFILE=1` adds the cost of the parts
//! (kernels alone, scatter alone, one SpMV, one ILU(0) solve, one preconditioner application).

#![allow(clippy::needless_range_loop)]

use fem::assembler::{Assembler, Scatter};
use fem::dofmap::DofMap;
use fem::element::{ElementValues, ReferenceValues};
use fem::quadrature::QuadratureRule;
use fem::sparsity::SparsityPattern;
use linalg::{BlockTriangular, Fgmres, Ilu0, Schur};
use linalg::{LinearSolver, LuFactor};
use nalgebra::Vector3;
use pipeline::case::{Case, Profile};
use pipeline::mesh::{Region, SurfaceTag, TaggedMesh};
use pipeline::sidecar::Sidecar;
use solver::{fluid_element, pressure_operators, Fluid, GeneralizedAlpha, History, Weights};
use std::path::Path;
use std::time::Instant;

mod common;

use common::{env, median, peak_memory_mib, reset_peak_memory};

/// One size's figures (times in seconds, medians).
struct Row {
    size_mm: f64,
    unknowns: usize,
    nonzeros: usize,
    setup: f64,
    assembly: f64,
    preconditioner: f64,
    iterations: usize,
    solve: f64,
    peak_mib: f64,
}

impl Row {
    fn iteration(&self) -> f64 {
        self.assembly + self.preconditioner + self.solve
    }
}

fn run(size_mm: f64, repeat: usize, blocks: usize) -> Row {
    reset_peak_memory();
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    // [mesh] size is a fraction of the diameter D = 20 mm.
    let text = format!("[geometry.tube]\n[mesh]\nsize = {}\n", size_mm / 20.0);
    let case = Case::parse(&text, Path::new("oseen-bench.toml"), "oseen-bench").unwrap();
    let dir = repo
        .join("target")
        .join("bench-out")
        .join(format!("oseen-tube-{size_mm}mm"));
    geometry::model(&case, std::path::Path::new("."))
        .unwrap()
        .build(&dir)
        .unwrap();
    meshing::run(&case, &dir, &dir, Profile::Coarse).unwrap();
    let p = dir.join("coarse");
    let mesh = TaggedMesh::read(&p.join("mesh.vtu"), &p.join("boundary.vtu")).unwrap();
    let sidecar_file = dir.join("geometry.json");
    let sidecar = Sidecar::read(&sidecar_file).unwrap();
    let disk = |name: &str| sidecar.opening_tags(name, &sidecar_file).unwrap().0;
    let (inlet, outlet) = (disk("inlet"), disk("outlet"));

    let fluid = Fluid {
        density: 1000.0,
        viscosity: 4e-3,
    };
    let (r, u_mean, dt) = (0.01, 0.1, 1e-3);
    let ga = GeneralizedAlpha::first_order(0.5);
    let weights = Weights::generalized_alpha(&ga, dt, pipeline::case::Stabilisation::Upwind);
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
    let scatter = Scatter::new(&pattern, tets.len(), element_dofs);
    let setup = t.elapsed().as_secs_f64();
    let reference = ReferenceValues::new(QuadratureRule::tet_symmetric(5));
    let beta: Vec<Vector3<f64>> = mesh
        .points
        .iter()
        .map(|x| Vector3::new(poiseuille(x), 0.0, 0.0))
        .collect();

    // Velocity conditions (lumen last: no-slip on the inlet's rim); the outlet is traction-free.
    let mut fixed = vec![None; mesh.points.len()];
    for tag in [inlet, SurfaceTag::LUMEN] {
        for (f, &t) in mesh.faces.iter().zip(&mesh.face_tags) {
            if t == tag {
                for &n in f {
                    fixed[n as usize] = Some(if tag == SurfaceTag::LUMEN {
                        0.0
                    } else {
                        poiseuille(&mesh.points[n as usize])
                    });
                }
            }
        }
    }
    let mut values = vec![0.0; pattern.nnz()];
    let mut rhs = vec![0.0; dofs.n_dofs()];
    // Assemble the Oseen system advected by `advect` (at the mesh points), with the Poiseuille
    // flow as the last step's state.
    let assemble = |advect: &[Vector3<f64>], values: &mut [f64], rhs: &mut [f64]| {
        assembler.assemble_with(
            &scatter,
            values,
            rhs,
            ElementValues::default,
            |e, ev, local| {
                ev.reinit(&reference, &mesh.tet_nodes(cells[e]))
                    .expect("valid element");
                let b: [Vector3<f64>; 10] = std::array::from_fn(|a| beta[tets[e][a] as usize]);
                let adv: [Vector3<f64>; 10] = std::array::from_fn(|a| advect[tets[e][a] as usize]);
                // The last step's state: the same flow, at rest in time.
                let old = History {
                    velocity: b,
                    acceleration: [Vector3::zeros(); 10],
                };
                fluid_element(
                    &reference,
                    ev,
                    &adv,
                    &old,
                    None,
                    &fluid,
                    &weights,
                    |_| Vector3::zeros(),
                    local,
                );
            },
        );
        for (n, u) in fixed.iter().enumerate() {
            if let Some(u) = u {
                for c in 0..3 {
                    pattern.fix_row(
                        values,
                        rhs,
                        dofs.velocity_dof(n as u32, c).unwrap(),
                        if c == 0 { *u } else { 0.0 },
                    );
                }
            }
        }
    };
    let mut assembly = Vec::new();
    for _ in 0..repeat {
        let t = Instant::now();
        assemble(&beta, &mut values, &mut rhs);
        assembly.push(t.elapsed().as_secs_f64());
    }
    // Bit-for-bit reproducibility of the assembly.
    let (mut v2, mut r2) = (vec![0.0; values.len()], vec![0.0; rhs.len()]);
    assemble(&beta, &mut v2, &mut r2);
    let reproducible = v2 == values && r2 == rhs;

    // Pressure operators on the fluid's vertices (once per mesh): lumped mass, and the
    // Laplacian with p = 0 on the outlet (where the traction condition fixes the pressure).
    let nv = dofs.n_velocity();
    let np = dofs.n_pressure;
    let t = Instant::now();
    let (ppattern, mut lap, mass) =
        pressure_operators(&mesh, &cells, &tets, &dofs, &assembler, &reference);
    let mut zero = vec![0.0; np];
    for (f, &t) in mesh.faces.iter().zip(&mesh.face_tags) {
        if t == outlet {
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
    let laplacian = LuFactor::new(&ppattern, &lap).unwrap();
    let pressure_setup = t.elapsed().as_secs_f64();
    let mu_over_m: Vec<f64> = mass.iter().map(|m| fluid.viscosity / m).collect();

    // The preconditioner's structure is built once per mesh (with a first factorisation);
    // each Picard iteration refactors the velocity block for the new values (`refresh`: a
    // fresh ILU(0), no reuse of old values), then FGMRES solves.
    let t = Instant::now();
    let ilu = Ilu0::block_jacobi(&pattern, &values, nv, blocks).unwrap();
    let schur = Schur::CahouetChabard {
        mass: mu_over_m.clone(),
        laplacian: Box::new(laplacian),
        rho_cm: fluid.density * weights.mass,
    };
    let preconditioner = BlockTriangular::new(&pattern, &values, nv, ilu, schur);
    let first_factor = t.elapsed().as_secs_f64();
    let mut solver = Fgmres {
        preconditioner,
        restart: 200,
        tol: 1e-8,
        max_iterations: 2000,
        iterations: 0,
    };
    let (mut precond, mut solve, mut iterations) = (Vec::new(), Vec::new(), 0);
    let mut solution: Vec<f64> = Vec::new();
    for _ in 0..repeat {
        let t = Instant::now();
        solver.preconditioner.refresh(&pattern, &values).unwrap();
        precond.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        let x = solver
            .solve(&pattern, &values, &rhs)
            .expect("FGMRES converges");
        solve.push(t.elapsed().as_secs_f64());
        iterations = solver.iterations;
        assert!(
            solution.is_empty() || x == solution,
            "FGMRES is not reproducible"
        );
        solution = x;
    }
    // A second Picard iteration (advected by the first one's velocity): its system solved with
    // the first iteration's preconditioner kept, then with it refreshed for the new values.
    let advect: Vec<Vector3<f64>> = (0..mesh.points.len() as u32)
        .map(|n| Vector3::from_fn(|c, _| dofs.velocity_dof(n, c).map_or(0.0, |d| solution[d])))
        .collect();
    assemble(&advect, &mut v2, &mut r2);
    let t = Instant::now();
    solver.solve(&pattern, &v2, &r2).expect("FGMRES converges");
    let (kept_its, kept) = (solver.iterations, t.elapsed().as_secs_f64());
    let t = Instant::now();
    solver.preconditioner.refresh(&pattern, &v2).unwrap();
    let refresh = t.elapsed().as_secs_f64();
    let t = Instant::now();
    solver.solve(&pattern, &v2, &r2).expect("FGMRES converges");
    let (fresh_its, fresh) = (solver.iterations, t.elapsed().as_secs_f64());
    drop((v2, r2));
    if std::env::var("OSEEN_BENCH_PROFILE").is_ok() {
        use linalg::Preconditioner;
        let x: Vec<f64> = (0..dofs.n_dofs()).map(|i| (i as f64).sin()).collect();
        let mut y = vec![0.0; x.len()];
        let time = |f: &mut dyn FnMut()| {
            let t = Instant::now();
            for _ in 0..20 {
                f();
            }
            1e3 * t.elapsed().as_secs_f64() / 20.0
        };
        let kernels = time(&mut || {
            use rayon::prelude::*;
            let s: f64 = (0..tets.len())
                .into_par_iter()
                .map_init(
                    || {
                        (
                            ElementValues::default(),
                            fem::assembler::LocalSystem::default(),
                        )
                    },
                    |(ev, local), e| {
                        ev.reinit(&reference, &mesh.tet_nodes(cells[e])).unwrap();
                        let b: [Vector3<f64>; 10] =
                            std::array::from_fn(|a| beta[tets[e][a] as usize]);
                        let old = History {
                            velocity: b,
                            acceleration: [Vector3::zeros(); 10],
                        };
                        fluid_element(
                            &reference,
                            ev,
                            &b,
                            &old,
                            None,
                            &fluid,
                            &weights,
                            |_| Vector3::zeros(),
                            local,
                        );
                        local.matrix[0]
                    },
                )
                .sum();
            assert!(s.is_finite());
        });
        let reinit = time(&mut || {
            use rayon::prelude::*;
            (0..tets.len())
                .into_par_iter()
                .for_each_init(ElementValues::default, |ev, e| {
                    ev.reinit(&reference, &mesh.tet_nodes(cells[e])).unwrap();
                });
        });
        let (mut v3, mut r3) = (vec![0.0; values.len()], vec![0.0; rhs.len()]);
        let scatter_only = time(&mut || {
            assembler.assemble_with(
                &scatter,
                &mut v3,
                &mut r3,
                || (),
                |_, _, local| local.reset(34),
            )
        });
        let zero = time(&mut || {
            use rayon::prelude::*;
            v3.par_iter_mut().for_each(|v| *v = 0.0)
        });
        println!("  profile: element kernels alone {kernels:.1} ms (reinit {reinit:.1} ms), scatter alone {scatter_only:.1} ms (zeroing {zero:.1} ms), duplication {:.3}", scatter.duplication());
        let spmv = time(&mut || pattern.mul(&values, &x, &mut y));
        let ilu = time(&mut || solver.preconditioner.velocity.solve(&x, &mut y));
        let apply = time(&mut || solver.preconditioner.apply(&x, &mut y));
        println!(
            "  profile: SpMV {spmv:.2} ms, ILU(0) solve {ilu:.2} ms, preconditioner apply \
             {apply:.2} ms"
        );
    }

    let row = Row {
        size_mm,
        unknowns: dofs.n_dofs(),
        nonzeros: pattern.nnz(),
        setup: setup + pressure_setup,
        assembly: median(assembly),
        preconditioner: median(precond),
        iterations,
        solve: median(solve),
        peak_mib: peak_memory_mib(),
    };
    println!(
        "{size_mm} mm: {} unknowns (velocity {nv}, pressure {np}), {} fluid tets, {} nonzeros \
         ({:.0} per row); once per mesh {:.3} s (pattern, {} colours, scatter, pressure LU \
         {pressure_setup:.3} s); assembly reproducible: {reproducible}",
        row.unknowns,
        tets.len(),
        row.nonzeros,
        row.nonzeros as f64 / row.unknowns as f64,
        row.setup,
        assembler.colours.len(),
    );
    println!(
        "  assembly {:.3} s, ILU(0) ({blocks} block(s); first with structure \
         {first_factor:.3} s) {:.3} s, FGMRES + Cahouet-Chabard {} iterations {:.3} s \
         ({:.2} ms per iteration); whole iteration {:.3} s (medians of {repeat}); peak memory \
         {:.0} MiB",
        row.assembly,
        row.preconditioner,
        row.iterations,
        row.solve,
        1e3 * row.solve / row.iterations.max(1) as f64,
        row.iteration(),
        row.peak_mib
    );
    println!(
        "  second Picard iteration: preconditioner kept {kept_its} iterations {kept:.3} s; \
         refreshed ({refresh:.3} s) {fresh_its} iterations {fresh:.3} s"
    );
    row
}

fn main() {
    let repeat: usize = env("OSEEN_BENCH_REPEAT", 3);
    let blocks: usize = env("OSEEN_BENCH_BLOCKS", 2);
    let sizes: Vec<f64> = std::env::var("OSEEN_BENCH_SIZES")
        .unwrap_or_else(|_| "3.5,2.5,1.7".into())
        .split(',')
        .map(|s| s.trim().parse().expect("OSEEN_BENCH_SIZES: sizes in mm"))
        .collect();
    let rows: Vec<Row> = sizes.iter().map(|&s| run(s, repeat, blocks)).collect();
    println!();
    println!("| size | unknowns | nonzeros | assembly s | precond. s | its | solve s | iteration s | peak MiB | growth |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for (k, row) in rows.iter().enumerate() {
        let growth = if k == 0 {
            "–".to_string()
        } else {
            let prev = &rows[k - 1];
            format!(
                "N^{:.2}",
                (row.iteration() / prev.iteration()).ln()
                    / (row.unknowns as f64 / prev.unknowns as f64).ln()
            )
        };
        println!(
            "| {} mm | {} | {} | {:.3} | {:.3} | {} | {:.3} | {:.3} | {:.0} | {growth} |",
            row.size_mm,
            row.unknowns,
            row.nonzeros,
            row.assembly,
            row.preconditioner,
            row.iterations,
            row.solve,
            row.iteration(),
            row.peak_mib
        );
    }
}
