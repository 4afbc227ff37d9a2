//! Steady Poiseuille flow in the rigid validation tube, on the coarse mesh the pipeline makes:
//! parabolic velocity 2U(1 − r²/R²) at both openings, no-slip on the lumen, pressure pinned at
//! one vertex; Stokes is exact for Poiseuille flow, whose convective term vanishes. The velocity
//! must be within 0.3% of the exact profile's peak at every node, the pressure drop between the
//! mean inlet and outlet pressures within 0.15% of 8μLQ/(πR⁴), and the wall shear stress away
//! from the ends within 1% on average (3% at every point) of 4μQ/(πR³): a few times what each
//! measures, the curved wall's interpolation the only error.

use fem::assembler::Assembler;
use fem::dofmap::DofMap;
use fem::element::{ElementValues, ReferenceValues};
use fem::measure::Measure;
use fem::quadrature::QuadratureRule;
use fem::sparsity::SparsityPattern;
use linalg::{DirectLu, LinearSolver};
use nalgebra::Vector3;
use pipeline::case::{Case, Profile};
use pipeline::mesh::{Region, SurfaceTag, TaggedMesh};
use pipeline::sidecar::Sidecar;
use solver::{fluid_element, Fluid, History, Weights};
use std::path::Path;

#[test]
fn poiseuille_in_the_coarse_tube() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let case = Case::load(&repo.join("cases").join("tube.toml")).unwrap();
    let dir = repo.join("target").join("test-out").join("poiseuille");
    geometry::model(&case, std::path::Path::new("."))
        .unwrap()
        .build(&dir)
        .unwrap();
    meshing::run(&case, &dir, &dir, Profile::Coarse).unwrap();
    let mesh = TaggedMesh::read(
        &dir.join("coarse").join("mesh.vtu"),
        &dir.join("coarse").join("boundary.vtu"),
    )
    .unwrap();
    let sidecar_file = dir.join("geometry.json");
    let sidecar = Sidecar::read(&sidecar_file).unwrap();
    let disk = |name: &str| sidecar.opening_tags(name, &sidecar_file).unwrap().0;
    let (inlet, outlet) = (disk("inlet"), disk("outlet"));

    let fluid = Fluid {
        density: 1000.0,
        viscosity: 4e-3,
    };
    let (r, l, u_mean) = (0.01, 0.1, 0.1);
    let exact = |x: &[f64; 3]| 2.0 * u_mean * (1.0 - (x[1] * x[1] + x[2] * x[2]) / (r * r));

    let dofs = DofMap::new(
        mesh.points.len(),
        &mesh.tets,
        &mesh.regions,
        &[Region::Fluid],
    );
    let fluid_tets: Vec<usize> = (0..mesh.tets.len())
        .filter(|&t| mesh.regions[t] == Region::Fluid)
        .collect();
    let element_dofs = |e: usize, out: &mut Vec<usize>| {
        dofs.element_dofs(&mesh.tets[fluid_tets[e]], Region::Fluid, out)
    };
    let pattern = SparsityPattern::from_elements(dofs.n_dofs(), fluid_tets.len(), element_dofs);
    let tets: Vec<[u32; 10]> = fluid_tets.iter().map(|&t| mesh.tets[t]).collect();
    let assembler = Assembler::new(mesh.points.len(), &tets);
    let reference = ReferenceValues::new(QuadratureRule::tet_symmetric(5));
    let mut values = vec![0.0; pattern.nnz()];
    let mut rhs = vec![0.0; dofs.n_dofs()];
    let zero = [Vector3::zeros(); 10];
    assembler.assemble(&pattern, &mut values, &mut rhs, |e, local| {
        element_dofs(e, &mut local.dofs);
        let mut ev = ElementValues::default();
        ev.reinit(&reference, &mesh.tet_nodes(fluid_tets[e]))
            .expect("valid element");
        fluid_element(
            &reference,
            &ev,
            &zero,
            &History::ZERO,
            None,
            &fluid,
            &Weights::STEADY,
            |_| Vector3::zeros(),
            local,
        );
    });

    // Velocity conditions, lumen last so that the no-slip wins on the openings' rims.
    let mut fixed = vec![None; mesh.points.len()];
    for tag in [inlet, outlet, SurfaceTag::LUMEN] {
        for (f, &t) in mesh.faces.iter().zip(&mesh.face_tags) {
            if t == tag {
                for &n in f {
                    let u = if tag == SurfaceTag::LUMEN {
                        0.0
                    } else {
                        exact(&mesh.points[n as usize])
                    };
                    fixed[n as usize] = Some(u);
                }
            }
        }
    }
    for (n, u) in fixed.iter().enumerate() {
        if let Some(u) = u {
            for c in 0..3 {
                let value = if c == 0 { *u } else { 0.0 };
                pattern.fix_row(
                    &mut values,
                    &mut rhs,
                    dofs.velocity_dof(n as u32, c).unwrap(),
                    value,
                );
            }
        }
    }
    let pinned = tets[0][0];
    pattern.fix_row(
        &mut values,
        &mut rhs,
        dofs.pressure_dof(pinned).unwrap(),
        0.0,
    );
    let start = std::time::Instant::now();
    let x = DirectLu::default().solve(&pattern, &values, &rhs).unwrap();
    println!(
        "{} unknowns ({} nonzeros), direct solve {:.1} s",
        dofs.n_dofs(),
        pattern.nnz(),
        start.elapsed().as_secs_f64()
    );

    let u_max = 2.0 * u_mean;
    let mut worst: f64 = 0.0;
    for n in 0..mesh.points.len() as u32 {
        if let Some(d) = dofs.velocity_dof(n, 0) {
            let p = mesh.points[n as usize];
            let e = Vector3::new(x[d] - exact(&p), x[d + 1], x[d + 2]).norm() / u_max;
            worst = worst.max(e);
        }
    }
    // Mean pressure over an opening: ∫ p dA / A with p linear on each face's vertices.
    let mean_p = |tag: SurfaceTag| {
        let (mut pa, mut a) = (0.0, 0.0);
        for f in 0..mesh.faces.len() {
            if mesh.face_tags[f] == tag {
                let area = mesh.face_area(f);
                let p: f64 = (0..3)
                    .map(|k| x[dofs.pressure_dof(mesh.faces[f][k]).unwrap()])
                    .sum::<f64>()
                    / 3.0;
                pa += p * area;
                a += area;
            }
        }
        pa / a
    };
    let dp = mean_p(inlet) - mean_p(outlet);
    let q = u_mean * std::f64::consts::PI * r * r;
    let dp_exact = analytic::poiseuille::pressure_drop(fluid.viscosity, l, q, r);
    let dp_err = (dp - dp_exact).abs() / dp_exact;
    println!("velocity: worst nodal error {:.3}% of the peak; pressure drop {dp:.5} Pa vs {dp_exact:.5} Pa ({:.3}%)", 100.0 * worst, 100.0 * dp_err);
    // Measured: velocity 0.099% of the peak, pressure drop 0.040%.
    assert!(
        worst < 3e-3,
        "velocity off by {:.3}% of the peak",
        100.0 * worst
    );
    assert!(
        dp_err < 1.5e-3,
        "pressure drop off by {:.3}%",
        100.0 * dp_err
    );

    // Wall shear stress on the lumen away from the ends (a tube length's fifth), against
    // 4μQ/(πR³), at every face quadrature point and on average.
    let shear = extract::wss::WallShear::default();
    let tau_exact = analytic::poiseuille::wall_shear_stress(fluid.viscosity, q, r);
    let (mut worst_tau, mut sum, mut area): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for f in 0..mesh.faces.len() {
        let c = mesh.face_nodes(f)[0][0];
        if mesh.face_tags[f] != SurfaceTag::LUMEN || c < 0.2 * l || c > 0.8 * l {
            continue;
        }
        let s = shear.face(&mesh, &dofs, &x, fluid.viscosity, f);
        for (a, w) in s.areas.iter().zip(&s.shear) {
            worst_tau = worst_tau.max((w - Vector3::new(tau_exact, 0.0, 0.0)).norm());
            sum += a * w[0];
            area += a;
        }
    }
    let mean_err = (sum / area - tau_exact).abs() / tau_exact;
    println!(
        "wall shear stress {tau_exact:.5} Pa: mean off by {:.3}%, worst point off by {:.3}%",
        100.0 * mean_err,
        100.0 * worst_tau / tau_exact
    );
    // Measured: mean 0.310%, worst point 1.212%.
    assert!(mean_err < 0.01, "mean WSS off by {:.2}%", 100.0 * mean_err);
    assert!(
        worst_tau < 0.03 * tau_exact,
        "a point's WSS off by {:.2}%",
        100.0 * worst_tau / tau_exact
    );
}
