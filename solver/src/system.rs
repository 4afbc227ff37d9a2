//! The discrete flow problem on one mesh: DOF map, sparsity pattern and element colouring built
//! once; each nonlinear iteration refills the matrix in place, applies the boundary
//! conditions, and solves (directly, or by FGMRES with the block preconditioner).
//!
//! Rigid walls: the velocity lives on the fluid's nodes only. The flexible wall (next) adds
//! the wall region to the same DOF map and its element kernel to the same assembly.

use crate::boundary::Conditions;
use crate::fluid::{fluid_element, Fluid, History, Weights};
use crate::krylov::{BlockTriangular, Fgmres, Ilu0, Schur};
use crate::linear::{DirectLu, LinearError, LinearSolver, LuFactor};
use fem::assembler::{Assembler, Scatter};
use fem::dofmap::DofMap;
use fem::element::{ElementValues, ReferenceValues};
use fem::quadrature::QuadratureRule;
use fem::sparsity::SparsityPattern;
use nalgebra::Vector3;
use pipeline::case::{LinearMethod, SolverSettings};
use pipeline::mesh::{Region, TaggedMesh};
use std::sync::Mutex;

/// FGMRES restart length and iteration cap.
const RESTART: usize = 200;
const MAX_LINEAR: usize = 2000;

/// Block-Jacobi ILU(0) blocks of the velocity preconditioner: one per core of the machine this
/// was tuned on (2 blocks: 16 FGMRES iterations against 12 for one, but both cores factor and
/// solve; docs/solver.md). Fixed, not taken from the thread count, so that results do not
/// depend on the machine.
const ILU_BLOCKS: usize = 2;

pub struct FlowSystem<'m> {
    pub mesh: &'m TaggedMesh,
    pub dofs: DofMap,
    pub fluid: Fluid,
    /// The fluid's tetrahedra: mesh indices and nodes.
    cells: Vec<usize>,
    tets: Vec<[u32; 10]>,
    pub pattern: SparsityPattern,
    assembler: Assembler,
    scatter: Scatter,
    reference: ReferenceValues,
    /// μ / (M_p)_ii, the lumped P1 pressure mass's part of the Schur approximation.
    viscosity_over_mass: Vec<f64>,
    /// The P1 pressure Laplacian with p = 0 where the pressure level is set (traction openings
    /// or the pinned vertex), for Cahouet–Chabard.
    laplacian: (SparsityPattern, Vec<f64>),
    /// The iterative solver, kept between solves: the Laplacian's factor and the structures of
    /// the block preconditioner are built once, the ILU is refactored for each matrix.
    krylov: Mutex<Option<(f64, Fgmres<BlockTriangular>)>>,
}

/// The boundary conditions of one time, resolved to unknowns ([`FlowSystem::imposed`]).
pub struct Imposed {
    /// Traction loads on the momentum right-hand side.
    traction: Vec<(usize, f64)>,
    /// Imposed unknowns and their values, applied in order.
    pub values: Vec<(usize, f64)>,
    /// Which rows are imposed.
    pub fixed: Vec<bool>,
}

/// The outcome of one linear solve.
pub struct LinearSolve {
    pub solution: Vec<f64>,
    pub iterations: usize,
}

/// The P1 pressure operators of the Cahouet–Chabard Schur approximation, once per mesh: the
/// Laplacian (∇q_i, ∇q_j) on its pattern and the lumped mass ∫ q_i, over the fluid elements
/// `tets` (mesh cells `cells`).
pub fn pressure_operators(
    mesh: &TaggedMesh,
    cells: &[usize],
    tets: &[[u32; 10]],
    dofs: &DofMap,
    assembler: &Assembler,
    reference: &ReferenceValues,
) -> (SparsityPattern, Vec<f64>, Vec<f64>) {
    let np = dofs.n_pressure;
    let pdofs = |e: usize, out: &mut Vec<usize>| {
        out.clear();
        out.extend(
            tets[e][..4]
                .iter()
                .map(|&v| dofs.pressure_node[v as usize] as usize),
        );
    };
    let pattern = SparsityPattern::from_elements(np, tets.len(), pdofs);
    let scatter = Scatter::new(&pattern, tets.len(), pdofs);
    let mut lap = vec![0.0; pattern.nnz()];
    let mut mass = vec![0.0; np];
    assembler.assemble_with(
        &scatter,
        &mut lap,
        &mut mass,
        ElementValues::default,
        |e, ev, local| {
            local.reset(4);
            ev.reinit(reference, &mesh.tet_nodes(cells[e]))
                .expect("a valid element");
            for q in 0..reference.len() {
                let l = reference.rule.points[q];
                for i in 0..4 {
                    local.rhs[i] += l[i] * ev.dx[q];
                    for j in 0..4 {
                        local.matrix[i * 4 + j] +=
                            ev.grad_p1[q][i].dot(&ev.grad_p1[q][j]) * ev.dx[q];
                    }
                }
            }
        },
    );
    (pattern, lap, mass)
}

impl<'m> FlowSystem<'m> {
    /// Build the DOF map, pattern, colouring and pressure operators for the fluid of `mesh`.
    /// `pressure_fixed` are the fluid vertices where the pressure level is set.
    pub fn new(mesh: &'m TaggedMesh, fluid: Fluid, pressure_fixed: &[u32]) -> FlowSystem<'m> {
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
        let pattern = SparsityPattern::from_elements(dofs.n_dofs(), tets.len(), |e, out| {
            dofs.element_dofs(&tets[e], Region::Fluid, out)
        });
        let assembler = Assembler::new(mesh.points.len(), &tets);
        let scatter = Scatter::new(&pattern, tets.len(), |e, out| {
            dofs.element_dofs(&tets[e], Region::Fluid, out)
        });
        // Degree 5: exact for the convection term β·∇v·w on straight elements (14 points).
        let reference = ReferenceValues::new(QuadratureRule::tet_symmetric(5));

        let np = dofs.n_pressure;
        let (ppattern, mut lap, mass) =
            pressure_operators(mesh, &cells, &tets, &dofs, &assembler, &reference);
        let mut scratch = vec![0.0; np];
        for &v in pressure_fixed {
            let k = dofs.pressure_node[v as usize] as usize;
            ppattern.fix_row(&mut lap, &mut scratch, k, 0.0);
        }
        let viscosity_over_mass = mass.iter().map(|m| fluid.viscosity / m).collect();
        FlowSystem {
            mesh,
            dofs,
            fluid,
            cells,
            tets,
            pattern,
            assembler,
            scatter,
            reference,
            viscosity_over_mass,
            laplacian: (ppattern, lap),
            krylov: Mutex::new(None),
        }
    }

    pub fn n_dofs(&self) -> usize {
        self.dofs.n_dofs()
    }

    /// Nodal vectors of the velocity-block array `v` at an element's nodes.
    fn nodal(&self, v: &[f64], tet: &[u32; 10]) -> [Vector3<f64>; 10] {
        std::array::from_fn(|a| {
            let d = self.dofs.velocity_dof(tet[a], 0).expect("fluid node");
            Vector3::new(v[d], v[d + 1], v[d + 2])
        })
    }

    /// Assemble the Oseen matrix and right-hand side, advecting with `advecting` (velocity
    /// block), with the last step's velocity and acceleration `old` (both velocity blocks);
    /// with `newton`, Newton's matrix instead (the mesh is at rest, so the advecting velocity
    /// is the iterate).
    pub fn assemble(
        &self,
        advecting: &[f64],
        old: Option<(&[f64], &[f64])>,
        newton: bool,
        weights: &Weights,
        values: &mut [f64],
        rhs: &mut [f64],
    ) {
        self.assembler.assemble_with(
            &self.scatter,
            values,
            rhs,
            ElementValues::default,
            |e, ev, local| {
                let tet = &self.tets[e];
                ev.reinit(&self.reference, &self.mesh.tet_nodes(self.cells[e]))
                    .expect("a valid element");
                let beta = self.nodal(advecting, tet);
                let history = match old {
                    Some((v, a)) => History {
                        velocity: self.nodal(v, tet),
                        acceleration: self.nodal(a, tet),
                    },
                    None => History::ZERO,
                };
                fluid_element(
                    &self.reference,
                    ev,
                    &beta,
                    &history,
                    newton.then_some(&beta),
                    &self.fluid,
                    weights,
                    |_| Vector3::zeros(),
                    local,
                );
            },
        );
    }

    /// The conditions at time `t` resolved to unknowns: the openings' tractions as loads, the
    /// imposed velocities and the pinned pressure as values (in order: no-slip, last, wins on
    /// the rims). Computed once per step; [`FlowSystem::impose`] applies it after each assembly.
    pub fn imposed(&self, conditions: &Conditions, t: f64) -> Imposed {
        let mut load = vec![0.0; self.n_dofs()];
        conditions.add_tractions(self.mesh, &self.dofs, t, &mut load);
        let traction = load
            .iter()
            .enumerate()
            .filter(|(_, l)| **l != 0.0)
            .map(|(d, l)| (d, *l))
            .collect();
        let mut values = Vec::new();
        for (node, v) in conditions.velocity_values(self.mesh, t) {
            for c in 0..3 {
                values.push((self.dofs.velocity_dof(node, c).expect("fluid node"), v[c]));
            }
        }
        if let Some(v) = conditions.pressure_pin {
            values.push((self.dofs.pressure_dof(v).expect("fluid vertex"), 0.0));
        }
        let mut fixed = vec![false; self.n_dofs()];
        for &(d, _) in &values {
            fixed[d] = true;
        }
        Imposed {
            traction,
            values,
            fixed,
        }
    }

    /// Add the tractions to the right-hand side and replace the imposed rows by identity rows.
    pub fn impose(&self, imposed: &Imposed, values: &mut [f64], rhs: &mut [f64]) {
        for &(d, l) in &imposed.traction {
            rhs[d] += l;
        }
        for &(d, v) in &imposed.values {
            self.pattern.fix_row(values, rhs, d, v);
        }
    }

    /// Solve A x = b. `rho_cm` = ρ c_m weighs the pressure Laplacian in the Schur
    /// approximation (0 for a steady solve).
    pub fn solve(
        &self,
        values: &[f64],
        rhs: &[f64],
        settings: &SolverSettings,
        rho_cm: f64,
    ) -> Result<LinearSolve, LinearError> {
        match settings.linear {
            LinearMethod::Direct => Ok(LinearSolve {
                solution: DirectLu.solve(&self.pattern, values, rhs)?,
                iterations: 1,
            }),
            LinearMethod::Iterative => {
                let mut kept = self.krylov.lock().expect("not poisoned");
                match kept.as_mut() {
                    Some((r, solver)) if *r == rho_cm => solver.preconditioner.refresh(values)?,
                    _ => {
                        let nv = self.dofs.n_velocity();
                        let (lp, lv) = &self.laplacian;
                        let schur = Schur::CahouetChabard {
                            mass: self.viscosity_over_mass.clone(),
                            laplacian: Box::new(LuFactor::new(lp, lv)?),
                            rho_cm,
                        };
                        let velocity = Ilu0::block_jacobi(&self.pattern, values, nv, ILU_BLOCKS)?;
                        let preconditioner =
                            BlockTriangular::new(&self.pattern, values, nv, velocity, schur);
                        *kept = Some((
                            rho_cm,
                            Fgmres {
                                preconditioner,
                                restart: RESTART,
                                tol: settings.linear_tolerance,
                                max_iterations: MAX_LINEAR,
                                iterations: 0,
                            },
                        ));
                    }
                }
                let (_, solver) = kept.as_mut().expect("set above");
                solver.tol = settings.linear_tolerance;
                let solution = solver.solve(&self.pattern, values, rhs)?;
                Ok(LinearSolve {
                    solution,
                    iterations: solver.iterations,
                })
            }
        }
    }
}
