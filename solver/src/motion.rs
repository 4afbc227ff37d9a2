//! ALE mesh motion: the wall's displacement on the lumen, extended into the fluid mesh.
//!
//! The extension is harmonic with Jacobian stiffening: each component d of the fluid mesh's
//! displacement solves
//!
//! ```text
//! ∇·(k_e ∇d) = 0 in Ω_f,   d = u_s on Γ (the lumen),   d = 0 (or d·n = 0) on the openings,
//! k_e = V̄ / V_e,
//! ```
//!
//! on the reference mesh, with V_e the element's volume and V̄ the mean. Why this one: it is
//! linear with a matrix fixed for the whole run (assembled and preconditioned once), and the
//! stiffening makes the small elements of the lumen's boundary layer move nearly rigidly with
//! the wall, where a plain harmonic extension would squeeze them first. The displacements of
//! these studies are a few percent of the radius, well within what it handles; an elastic
//! extension would buy nothing here for three coupled components.
//!
//! The openings are held: all components with clamped wall ends, the normal component only
//! with sliding ends (the openings' normals then lie along coordinate axes, so that is one
//! component). Lumen nodes take the wall's displacement, which wins on the rims.
//!
//! The matrix is factored once per run (UMFPACK): the extension is solved at every iteration
//! of a step, and inside every Krylov iteration of Newton's solve (eq. 27), where an
//! iterative solve would have to be exact to keep the operator fixed.

use fem::assembler::{Assembler, Scatter};
use fem::dofmap::DofMap;
use fem::element::{ElementValues, ReferenceValues};
use fem::measure::Measure;
use fem::quadrature::QuadratureRule;
use fem::sparsity::SparsityPattern;
use linalg::{LinearError, LuFactor};
use pipeline::mesh::{Region, SurfaceTag, TaggedMesh};

/// The mesh velocity of eq. (17), v_m = (dⁿ⁺¹ − dⁿ)/Δt, into `w` (per velocity unknown) on
/// the fluid's nodes; 0 elsewhere.
pub fn mesh_velocity(fluid_node: &[bool], d: &[f64], d_old: &[f64], dt: f64, w: &mut [f64]) {
    for (i, w) in w.iter_mut().enumerate() {
        *w = if fluid_node[i / 3] {
            (d[i] - d_old[i]) / dt
        } else {
            0.0
        };
    }
}

/// The extension on a run's fluid mesh, with its matrix factored once: each solve, the
/// extension of an iterate's wall and Newton's product with the wall's motion (eq. 27), is
/// then one pair of triangular sweeps.
pub struct MeshMotion {
    /// The fluid's nodes, numbered for the extension (velocity block only).
    dofs: DofMap,
    /// Rows held, and for each whether it takes the wall's displacement (the lumen) or 0.
    held: Vec<(usize, Held)>,
    /// The system's velocity unknown of each extension unknown.
    to_system: Vec<usize>,
    lu: LuFactor,
}

#[derive(Debug, Clone, Copy)]
enum Held {
    Wall,
    Zero,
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
        let mean_volume =
            cells.iter().map(|&t| mesh.tet_volume(t)).sum::<f64>() / cells.len() as f64;
        // Degree 2 integrates ∇N_i·∇N_j exactly on straight elements.
        let reference = ReferenceValues::new(QuadratureRule::tet(2));
        let mut values = vec![0.0; pattern.nnz()];
        let mut rhs = vec![0.0; n];
        assembler.assemble_with(
            &scatter,
            &mut values,
            &mut rhs,
            ElementValues::default,
            |e, ev, local| {
                local.reset(30);
                ev.reinit(&reference, &mesh.tet_nodes(cells[e]))
                    .expect("a valid element");
                let k = mean_volume / ev.dx.iter().sum::<f64>();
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
        let mut held_rows: Vec<Option<Held>> = vec![None; n];
        for f in 0..mesh.faces.len() {
            let tag = mesh.face_tags[f];
            if !tag.is_disk() {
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
            if mesh.face_tags[f] == SurfaceTag::LUMEN {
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
        for &(d, _) in &held {
            pattern.fix_row(&mut values, &mut rhs, d, 0.0);
        }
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
        Ok(MeshMotion {
            dofs,
            held,
            to_system,
            lu: LuFactor::new(&pattern, &values)?,
        })
    }

    /// Unknowns of the extension.
    pub fn len(&self) -> usize {
        self.dofs.n_velocity()
    }

    /// Whether the extension has no unknowns (a mesh without fluid).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Extend the wall displacement in `displacement` (per monolithic velocity unknown; read
    /// on the lumen) into the fluid: overwrites the fluid nodes' entries (the lumen's with
    /// the same values).
    pub fn extend(&self, displacement: &mut [f64]) {
        let d = self.solve(displacement);
        for (k, &s) in self.to_system.iter().enumerate() {
            displacement[s] = d[k];
        }
    }

    /// The extension of `wall` (per monolithic velocity unknown, read on the lumen) as a
    /// vector of `n` system unknowns: the fluid nodes' velocity entries, zero elsewhere.
    pub fn extension(&self, wall: &[f64], n: usize) -> Vec<f64> {
        let d = self.solve(wall);
        let mut out = vec![0.0; n];
        for (k, &s) in self.to_system.iter().enumerate() {
            out[s] = d[k];
        }
        out
    }

    fn solve(&self, wall: &[f64]) -> Vec<f64> {
        let mut b = vec![0.0; self.len()];
        for &(d, h) in &self.held {
            b[d] = match h {
                Held::Wall => wall[self.to_system[d]],
                Held::Zero => 0.0,
            };
        }
        self.lu.solve(&b)
    }
}

// The extension and the moving mesh's assembly on the coarse tube: gmsh meshes it, so
// `just test-fast` skips the `tube_tests` modules.
#[cfg(test)]
mod tube_tests;
