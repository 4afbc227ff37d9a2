//! ALE mesh motion: the wall's displacement on the lumen, extended into the fluid mesh.
//!
//! The extension is harmonic with Jacobian stiffening: each component d of the fluid mesh's
//! displacement solves
//!
//! ```text
//! ∇·(k_e ∇d) = 0 in Ω_f,   d = u_s on Γ (the lumen),   d = 0 (or d·n = 0) on the openings,
//! k_e = (V̄ / V_e) · (V_e / v_e)^χ,   χ = STIFFENING,
//! ```
//!
//! on the reference mesh, with V_e the element's reference volume, V̄ the mean and v_e its
//! volume in the current mesh ([`MeshMotion::stiffen`], once per time step from the last
//! converged mesh). Why this one: the first factor makes the small elements of the lumen's
//! boundary move nearly rigidly with the wall; the second stiffens whichever elements the
//! motion has compressed so far, so that the next steps' compression goes to their larger,
//! better neighbours instead of finishing them off. The carotid needs it: where the ECA
//! leaves the CCA the lumen folds inward as the wall distends, and with V̄/V_e alone the
//! elements there lost 6% of their volume per step. The equation stays linear within a step
//! (the stiffness lags by one step), so each nonlinear iteration's extension is one linear
//! solve with a matrix and ILU(0) refreshed only per step.
//!
//! The openings are held: all components with clamped wall ends, the normal component only
//! with sliding ends (the openings' normals then lie along coordinate axes, so that is one
//! component). Lumen nodes take the wall's displacement, which wins on the rims.

use crate::krylov::{Fgmres, Ilu0, Preconditioner};
use crate::linear::{LinearError, LinearSolver};
use fem::assembler::{Assembler, Scatter};
use fem::dofmap::DofMap;
use fem::element::{ElementValues, ReferenceValues};
use fem::quadrature::QuadratureRule;
use fem::sparsity::SparsityPattern;
use pipeline::mesh::{Region, SurfaceTag, TaggedMesh};

/// Relative tolerance of the extension's solves: its error is a displacement of the mesh's
/// interior, which moves where the flow is computed but not the interface, so 1e-10 of the
/// wall's displacement is far below the discretisation error.
const TOLERANCE: f64 = 1e-10;

/// The exponent χ of the compression stiffening (V_e / v_e)^χ: 2 is the usual choice in
/// Jacobian-based stiffening (Stein, Tezduyar & Benney 2003 use χ around 1–2).
const STIFFENING: f64 = 2.0;

pub struct MeshMotion {
    /// The fluid's nodes, numbered for the extension (velocity block only).
    dofs: DofMap,
    /// The fluid's elements (their 10 nodes, mesh numbering) and reference volumes.
    tets: Vec<[u32; 10]>,
    volumes: Vec<f64>,
    mean_volume: f64,
    reference_points: Vec<[f64; 3]>,
    scatter: Scatter,
    assembler: Assembler,
    reference: ReferenceValues,
    pattern: SparsityPattern,
    values: Vec<f64>,
    /// Rows held, and for each whether it takes the wall's displacement (the lumen) or 0.
    held: Vec<(usize, Held)>,
    /// The system's velocity unknown of each extension unknown.
    to_system: Vec<usize>,
    solver: Fgmres<Ilu0>,
    /// The last extension, the start of the next solve.
    last: Vec<f64>,
}

#[derive(Debug, Clone, Copy)]
enum Held {
    Wall,
    Zero,
}

impl Preconditioner for Ilu0 {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        self.solve(r, z);
    }
}

impl MeshMotion {
    /// The extension on the fluid of `mesh`; `system` numbers the monolithic velocity unknowns
    /// the wall displacement comes in and the mesh displacement goes out in. `opening_held`
    /// says which components of an opening's nodes are held (all three for clamped ends).
    pub fn new(
        mesh: &TaggedMesh,
        system: &DofMap,
        opening_held: &dyn Fn(SurfaceTag) -> [bool; 3],
    ) -> Result<MeshMotion, LinearError> {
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
        let n = dofs.n_velocity();
        let element_dofs = |e: usize, out: &mut Vec<usize>| {
            out.clear();
            for &node in &tets[e] {
                for c in 0..3 {
                    out.push(dofs.velocity_dof(node, c).expect("fluid node"));
                }
            }
        };
        let pattern = SparsityPattern::from_elements(n, tets.len(), element_dofs);
        let scatter = Scatter::new(&pattern, tets.len(), element_dofs);
        let assembler = Assembler::new(mesh.points.len(), &tets);
        let volumes: Vec<f64> = cells.iter().map(|&t| mesh.tet_volume(t)).collect();
        let mean_volume = volumes.iter().sum::<f64>() / cells.len() as f64;
        // Degree 2 integrates ∇N_i·∇N_j exactly on straight elements.
        let reference = ReferenceValues::new(QuadratureRule::tet(2));
        let values = vec![0.0; pattern.nnz()];
        let mut held_rows: Vec<Option<Held>> = vec![None; n];
        for f in 0..mesh.faces.len() {
            let tag = mesh.face_tags[f];
            if !matches!(
                tag,
                SurfaceTag::Inlet
                    | SurfaceTag::Outlet
                    | SurfaceTag::OutletIca
                    | SurfaceTag::OutletEca
            ) {
                continue;
            }
            let held = opening_held(tag);
            for &node in &mesh.faces[f] {
                for c in (0..3).filter(|&c| held[c]) {
                    held_rows[dofs.velocity_dof(node, c).expect("fluid node")] = Some(Held::Zero);
                }
            }
        }
        for f in 0..mesh.faces.len() {
            if mesh.face_tags[f] == SurfaceTag::Lumen {
                for &node in &mesh.faces[f] {
                    for c in 0..3 {
                        held_rows[dofs.velocity_dof(node, c).expect("fluid node")] =
                            Some(Held::Wall);
                    }
                }
            }
        }
        let held: Vec<(usize, Held)> = held_rows
            .iter()
            .enumerate()
            .filter_map(|(d, h)| h.map(|h| (d, h)))
            .collect();
        let mut to_system = vec![0; n];
        for node in 0..mesh.points.len() as u32 {
            if let Some(d) = dofs.velocity_dof(node, 0) {
                let s = system
                    .velocity_dof(node, 0)
                    .expect("a fluid node carries velocity");
                for c in 0..3 {
                    to_system[d + c] = s + c;
                }
            }
        }
        // A placeholder (the identity's) until `assemble` builds the matrix and its own.
        let mut identity = values.clone();
        let mut scratch = vec![0.0; n];
        for d in 0..n {
            pattern.fix_row(&mut identity, &mut scratch, d, 0.0);
        }
        let preconditioner = Ilu0::block_jacobi(&pattern, &identity, n, 2)?;
        let mut motion = MeshMotion {
            dofs,
            tets,
            volumes,
            mean_volume,
            reference_points: mesh.points.clone(),
            scatter,
            assembler,
            reference,
            pattern,
            values,
            held,
            to_system,
            solver: Fgmres {
                preconditioner,
                restart: 100,
                tol: TOLERANCE,
                max_iterations: 2000,
                iterations: 0,
            },
            last: vec![0.0; n],
        };
        motion.assemble()?;
        Ok(motion)
    }

    /// Refresh k_e for the mesh `displacement` (per monolithic velocity unknown: the last
    /// converged step's), which also becomes the start of the next extension. Call once per
    /// time step; a restarted run calls it with the same state, so it repeats the same steps.
    pub fn stiffen(&mut self, displacement: &[f64]) -> Result<(), LinearError> {
        for (d, &s) in self.to_system.iter().enumerate() {
            self.last[d] = displacement[s];
        }
        self.assemble()
    }

    /// Assemble the extension's matrix for the current mesh (`last`), hold the held rows and
    /// refresh the preconditioner.
    fn assemble(&mut self) -> Result<(), LinearError> {
        let n = self.len();
        let mut rhs = vec![0.0; n];
        let (tets, volumes, mean_volume) = (&self.tets, &self.volumes, self.mean_volume);
        let (points, dofs, last) = (&self.reference_points, &self.dofs, &self.last);
        let reference = &self.reference;
        let moved = |node: u32| -> [f64; 3] {
            let x = points[node as usize];
            let d = dofs.velocity_dof(node, 0).expect("fluid node");
            [x[0] + last[d], x[1] + last[d + 1], x[2] + last[d + 2]]
        };
        self.assembler.assemble_with(
            &self.scatter,
            &mut self.values,
            &mut rhs,
            || (ElementValues::default(), ElementValues::default()),
            |e, (ev, current), local| {
                local.reset(30);
                let x0 = tets[e].map(|i| points[i as usize]);
                ev.reinit(reference, &x0).expect("a valid element");
                // An element inverted in the current mesh has already stopped the run; a
                // failed reinit here only means no extra stiffening.
                let ratio = match current.reinit(reference, &tets[e].map(moved)) {
                    Some(()) => volumes[e] / current.dx.iter().sum::<f64>(),
                    None => 1.0,
                };
                let k = mean_volume / volumes[e] * ratio.max(0.0).powf(STIFFENING);
                for q in 0..reference.len() {
                    let g = &ev.grad_p2[q];
                    for i in 0..10 {
                        for j in 0..10 {
                            let a = k * g[i].dot(&g[j]) * ev.dx[q];
                            for c in 0..3 {
                                local.matrix[(3 * i + c) * 30 + 3 * j + c] += a;
                            }
                        }
                    }
                }
            },
        );
        for &(d, _) in &self.held {
            self.pattern.fix_row(&mut self.values, &mut rhs, d, 0.0);
        }
        self.solver.preconditioner = Ilu0::block_jacobi(&self.pattern, &self.values, n, 2)?;
        Ok(())
    }

    /// Unknowns of the extension.
    pub fn len(&self) -> usize {
        self.dofs.n_velocity()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Extend the wall displacement in `displacement` (per monolithic velocity unknown; read
    /// on the lumen) into the fluid: overwrites the fluid nodes' entries (the lumen's with
    /// the same values). Returns the extension's linear iterations.
    pub fn extend(&mut self, displacement: &mut [f64]) -> Result<usize, LinearError> {
        let n = self.len();
        let mut b = vec![0.0; n];
        for &(d, h) in &self.held {
            b[d] = match h {
                Held::Wall => displacement[self.to_system[d]],
                Held::Zero => 0.0,
            };
        }
        // Solve for the change from the last extension: A δ = b − A d_last.
        let mut r = vec![0.0; n];
        self.pattern.mul(&self.values, &self.last, &mut r);
        for (ri, bi) in r.iter_mut().zip(&b) {
            *ri = bi - *ri;
        }
        let scale = crate::krylov::dot(&b, &b).sqrt();
        let residual = crate::krylov::dot(&r, &r).sqrt();
        let mut iterations = 0;
        if residual > TOLERANCE * scale && residual > 0.0 {
            // Relative to the change's own residual, tightened so that the result is within
            // TOLERANCE of the full displacement.
            self.solver.tol = (TOLERANCE * scale / residual).min(0.1);
            let delta = self.solver.solve(&self.pattern, &self.values, &r)?;
            iterations = self.solver.iterations;
            for (l, d) in self.last.iter_mut().zip(&delta) {
                *l += d;
            }
        }
        for (d, &s) in self.to_system.iter().enumerate() {
            displacement[s] = self.last[d];
        }
        Ok(iterations)
    }
}
