//! The discrete problem on one mesh: DOF map, sparsity pattern and element colouring built
//! once; each nonlinear iteration refills the matrix in place, applies the boundary
//! conditions, and solves (directly, or by FGMRES with the block preconditioner).
//!
//! Rigid walls: the velocity lives on the fluid's nodes only. A flexible wall adds the wall
//! region to the same DOF map — the lumen's nodes carry one velocity for both sides — and its
//! element kernel ([`crate::wall`]) to the same assembly: the monolithic system is the sum of
//! the fluid's and the wall's element matrices over the shared velocity unknowns. The fluid's
//! elements are integrated on the moving mesh (reference positions plus the mesh
//! displacement), the wall's on the reference configuration (small strain).

use crate::boundary::Conditions;
use crate::fluid::{fluid_element, Fluid, History, Weights};
use crate::krylov::{BlockTriangular, Fgmres, Ilu0, Schur};
use crate::linear::{DirectLu, LinearError, LinearSolver, LuFactor};
use crate::output::State;
use crate::wall::{add_support, wall_element, Solid, WallHistory, WallWeights};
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
    /// The wall's material when the wall is flexible.
    pub solid: Option<Solid>,
    /// The tetrahedra that carry velocity (the fluid's, then the wall's): mesh indices, nodes,
    /// regions.
    pub cells: Vec<usize>,
    pub tets: Vec<[u32; 10]>,
    pub regions: Vec<Region>,
    /// Which velocity nodes belong to a fluid element, and which to a wall element (the
    /// lumen's belong to both).
    pub fluid_node: Vec<bool>,
    pub wall_node: Vec<bool>,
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
    /// The tissue support's S_ij = k_s ∫ N_i N_j dA over each wall cell's `outer` faces (by
    /// position in `cells`; empty without a support).
    support: std::collections::HashMap<usize, Box<[[f64; 10]; 10]>>,
    /// With a flexible wall: FGMRES preconditioned by the LU factors of an earlier matrix of
    /// the run, refactored only when they stop paying for themselves.
    frozen: Mutex<Option<Fgmres<FrozenLu>>>,
}

/// The LU factors of an earlier matrix as a preconditioner.
///
/// Why, for the flexible wall: the block preconditioner's Schur approximation (Cahouet–Chabard
/// with the wall's inertia as a Robin term, tried) leaves FGMRES at 100–250 iterations on the tube
/// wave, where the velocity block alone takes 27 with ILU(0): the pressure waves the wall
/// carries are what the approximation misses. The monolithic matrix changes little from step
/// to step (the wall is linear, the mesh moves by a fraction of a percent), so the factors of
/// one matrix precondition the next ones to a few iterations each, and the factorisation is
/// paid once every few solves.
pub struct FrozenLu {
    lu: LuFactor,
    /// FGMRES iterations since the factorisation, which counts as [`FACTOR_COST`] of them.
    spent: f64,
    solves: usize,
    stale: bool,
}

/// What a factorisation costs, in FGMRES iterations (an LU solve and a matrix product each):
/// on the flexible carotid's matrix 5.4 s against 0.21 s. A count, not a clock, so that a run
/// takes the same decisions, and gives the same numbers, every time.
const FACTOR_COST: f64 = 25.0;

impl FrozenLu {
    fn new(pattern: &SparsityPattern, values: &[f64]) -> Result<FrozenLu, LinearError> {
        Ok(FrozenLu {
            lu: LuFactor::new(pattern, values)?,
            spent: FACTOR_COST,
            solves: 0,
            stale: false,
        })
    }

    /// Factors `values` on the kept ordering (the pattern is the mesh's).
    fn refactor(&mut self, values: &[f64]) -> Result<(), LinearError> {
        self.lu.refactor(values)?;
        (self.spent, self.solves, self.stale) = (FACTOR_COST, 0, false);
        Ok(())
    }

    /// Counts a solve of `iterations`; the factors go stale when it cost more than the mean
    /// since the factorisation, whose cost is shared among them: for factors that precondition
    /// later matrices less and less well, refactoring then minimises the mean cost per solve,
    /// (F + Σ_{j≤k} c_j)/k, which falls with k exactly while c_{k+1} is below it.
    fn record(&mut self, iterations: usize) {
        self.solves += 1;
        self.spent += iterations as f64;
        self.stale = iterations as f64 > self.spent / self.solves as f64;
    }
}

impl crate::krylov::Preconditioner for FrozenLu {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        self.lu.solve_into(r, z);
    }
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

/// What one step's assembly needs besides the iterate: the last step's state and the time
/// integrator's weights on both regions, and where the mesh is.
pub struct StepData<'a> {
    /// The last step (None for a steady solve).
    pub old: Option<&'a State>,
    pub weights: Weights,
    pub wall_weights: WallWeights,
    /// ũⁿ of the wall's equation (13) per velocity unknown (empty without a wall or steady).
    pub wall_history: &'a [f64],
    /// The mesh displacement and mesh velocity per velocity unknown (empty: at rest).
    pub mesh_displacement: &'a [f64],
    pub mesh_velocity: &'a [f64],
}

/// A direction of the solution that the linear solves hold fixed and a scalar equation of its
/// own moves: x gains a·`vector`, and a is set by Σ_d w_d (b − A x)_d = 0 over `equation`'s
/// rows as assembled. Two kinds:
/// - a pressure-loaded opening whose velocity keeps a profile: v_Γ = a ψ on its unknowns (ψ of
///   unit length), tested by ψ, so its momentum rows reduce to ψᵀ(b − A x)_Γ = 0: the
///   pressure's work on the profile, −p ∫ ψ·n dA, is balanced by the flow's, and the pressure
///   is imposed as the profile's weighted mean (a defective condition, Formaggia et al. 2002);
/// - the pressure level, when every opening's velocity is held and the wall is rigid: the
///   linear solves pin one vertex, and its continuity row, left out of them, sets the level.
pub struct HeldMode {
    pub vector: Vec<(usize, f64)>,
    pub equation: Vec<(usize, f64)>,
    pub held: Vec<usize>,
    /// Whether the start of a step is projected onto the mode (a profile) or not (the level).
    pub projects: bool,
    /// A profile's resistance R in series and its outward flux per unit amplitude,
    /// q = Σ N_d ψ_d: the opening's pressure p + R q a adds −R q² a to the mode's equation.
    pub resistance: f64,
    pub flux: f64,
}

impl HeldMode {
    /// The amplitude of `x` on the mode's unknowns: a = Σ w_d x_d.
    pub fn amplitude(&self, x: &[f64]) -> f64 {
        self.vector.iter().map(|&(d, w)| w * x[d]).sum()
    }

    /// x += a · vector.
    pub fn add(&self, x: &mut [f64], a: f64) {
        for &(d, w) in &self.vector {
            x[d] += a * w;
        }
    }
}

/// A held mode's rows of the matrix as assembled (before they are replaced by identity rows)
/// and its residual g = Σ w_d (b − A x)_d.
pub struct ModeRows {
    pub residual: f64,
    rows: Vec<f64>,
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

/// S_ij = k_s ∫ N_i N_j dA over the `outer` faces of the wall cells, in each cell's node
/// numbering, keyed by the cell's position in `cells`; on the reference configuration, like
/// the wall's other terms.
fn support_matrices(
    mesh: &TaggedMesh,
    cells: &[usize],
    stiffness: f64,
) -> std::collections::HashMap<usize, Box<[[f64; 10]; 10]>> {
    use pipeline::mesh::{tri6_tangents, tri6_values, SurfaceTag};
    let position: std::collections::HashMap<usize, usize> =
        cells.iter().enumerate().map(|(e, &t)| (t, e)).collect();
    let rule = QuadratureRule::tri(4);
    let mut out: std::collections::HashMap<usize, Box<[[f64; 10]; 10]>> = Default::default();
    for f in (0..mesh.faces.len()).filter(|&f| mesh.face_tags[f] == SurfaceTag::Outer) {
        let t = mesh.face_cells[f] as usize;
        let e = position[&t];
        let local: [usize; 6] = std::array::from_fn(|a| {
            mesh.tets[t]
                .iter()
                .position(|&n| n == mesh.faces[f][a])
                .expect("a face's nodes are its cell's")
        });
        let x = mesh.face_nodes(f);
        let s = out.entry(e).or_insert_with(|| Box::new([[0.0; 10]; 10]));
        for (l, w) in rule.points.iter().zip(&rule.weights) {
            let l = [l[0], l[1], l[2]];
            let (t1, t2) = tri6_tangents(&x, l);
            let da = t1.cross(&t2).norm() * w;
            let n = tri6_values(l);
            for a in 0..6 {
                for b in 0..6 {
                    s[local[a]][local[b]] += stiffness * n[a] * n[b] * da;
                }
            }
        }
    }
    out
}

impl<'m> FlowSystem<'m> {
    /// Build the DOF map, pattern, colouring and pressure operators for the fluid of `mesh`,
    /// and its wall when `solid` is given. `pressure_fixed` are the fluid vertices where the
    /// pressure level is set.
    pub fn new(
        mesh: &'m TaggedMesh,
        fluid: Fluid,
        solid: Option<Solid>,
        pressure_fixed: &[u32],
    ) -> FlowSystem<'m> {
        let solved: &[Region] = match solid {
            Some(_) => &[Region::Fluid, Region::Wall],
            None => &[Region::Fluid],
        };
        let mut cells: Vec<usize> = Vec::new();
        for region in solved {
            cells.extend((0..mesh.tets.len()).filter(|&t| mesh.regions[t] == *region));
        }
        let tets: Vec<[u32; 10]> = cells.iter().map(|&t| mesh.tets[t]).collect();
        let regions: Vec<Region> = cells.iter().map(|&t| mesh.regions[t]).collect();
        let dofs = DofMap::new(mesh.points.len(), &mesh.tets, &mesh.regions, solved);
        let element_dofs =
            |e: usize, out: &mut Vec<usize>| dofs.element_dofs(&tets[e], regions[e], out);
        let pattern = SparsityPattern::from_elements(dofs.n_dofs(), tets.len(), element_dofs);
        let assembler = Assembler::new(mesh.points.len(), &tets);
        let scatter = Scatter::new(&pattern, tets.len(), element_dofs);
        // Degree 5: exact for the convection term β·∇v·w on straight elements (14 points).
        let reference = ReferenceValues::new(QuadratureRule::tet_symmetric(5));
        let mut fluid_node = vec![false; dofs.n_velocity_nodes];
        let mut wall_node = vec![false; dofs.n_velocity_nodes];
        for (tet, region) in tets.iter().zip(&regions) {
            let flags = match region {
                Region::Fluid => &mut fluid_node,
                Region::Wall => &mut wall_node,
            };
            for &n in tet {
                flags[dofs.velocity_node[n as usize] as usize] = true;
            }
        }

        let np = dofs.n_pressure;
        let n_fluid = regions.iter().filter(|r| **r == Region::Fluid).count();
        let fluid_assembler = Assembler::new(mesh.points.len(), &tets[..n_fluid]);
        let (ppattern, mut lap, mass) = pressure_operators(
            mesh,
            &cells[..n_fluid],
            &tets[..n_fluid],
            &dofs,
            &fluid_assembler,
            &reference,
        );
        let mut scratch = vec![0.0; np];
        for &v in pressure_fixed {
            let k = dofs.pressure_node[v as usize] as usize;
            ppattern.fix_row(&mut lap, &mut scratch, k, 0.0);
        }
        let viscosity_over_mass = mass.iter().map(|m| fluid.viscosity / m).collect();
        let support = match solid {
            Some(solid) if solid.support > 0.0 => support_matrices(mesh, &cells, solid.support),
            _ => Default::default(),
        };
        FlowSystem {
            mesh,
            dofs,
            fluid,
            solid,
            cells,
            tets,
            regions,
            fluid_node,
            wall_node,
            pattern,
            assembler,
            scatter,
            reference,
            viscosity_over_mass,
            laplacian: (ppattern, lap),
            krylov: Mutex::new(None),
            frozen: Mutex::new(None),
            support,
        }
    }

    pub fn n_dofs(&self) -> usize {
        self.dofs.n_dofs()
    }

    /// Nodal vectors of the velocity-block array `v` at an element's nodes (zero for an
    /// empty `v`).
    fn nodal(&self, v: &[f64], tet: &[u32; 10]) -> [Vector3<f64>; 10] {
        if v.is_empty() {
            return [Vector3::zeros(); 10];
        }
        std::array::from_fn(|a| {
            let d = self.dofs.velocity_dof(tet[a], 0).expect("velocity node");
            Vector3::new(v[d], v[d + 1], v[d + 2])
        })
    }

    /// The nodes of element `e` where the mesh is: reference positions plus `displacement`
    /// (per velocity unknown; empty: the reference).
    pub fn element_nodes(&self, e: usize, displacement: &[f64]) -> [[f64; 3]; 10] {
        let mut x = self.mesh.tet_nodes(self.cells[e]);
        if !displacement.is_empty() {
            let d = self.nodal(displacement, &self.tets[e]);
            for a in 0..10 {
                for c in 0..3 {
                    x[a][c] += d[a][c];
                }
            }
        }
        x
    }

    /// Assemble the matrix and right-hand side of one nonlinear iteration at the velocity
    /// iterate `iterate` (velocity block). Fluid elements: the Oseen matrix advecting with
    /// β = v_k − v_m on the moving mesh, or with `newton` Newton's matrix (the mesh motion's
    /// dependence on v is not differentiated). Wall elements: eq. (13) on the reference
    /// configuration.
    pub fn assemble(
        &self,
        iterate: &[f64],
        step: &StepData,
        newton: bool,
        values: &mut [f64],
        rhs: &mut [f64],
    ) {
        let nv = self.dofs.n_velocity();
        self.assembler.assemble_with(
            &self.scatter,
            values,
            rhs,
            ElementValues::default,
            |e, ev, local| {
                let tet = &self.tets[e];
                match self.regions[e] {
                    Region::Fluid => {
                        ev.reinit(
                            &self.reference,
                            &self.element_nodes(e, step.mesh_displacement),
                        )
                        .expect("elements checked before assembly");
                        let v = self.nodal(iterate, tet);
                        let vm = self.nodal(step.mesh_velocity, tet);
                        let beta: [Vector3<f64>; 10] = std::array::from_fn(|a| v[a] - vm[a]);
                        let history = match step.old {
                            Some(old) => History {
                                velocity: self.nodal(&old.solution[..nv], tet),
                                acceleration: self.nodal(&old.acceleration, tet),
                            },
                            None => History::ZERO,
                        };
                        fluid_element(
                            &self.reference,
                            ev,
                            &beta,
                            &history,
                            newton.then_some(&v),
                            &self.fluid,
                            &step.weights,
                            |_| Vector3::zeros(),
                            local,
                        );
                    }
                    Region::Wall => {
                        ev.reinit(&self.reference, &self.mesh.tet_nodes(self.cells[e]))
                            .expect("a valid element");
                        let history = match step.old {
                            Some(old) => WallHistory {
                                velocity: self.nodal(&old.solution[..nv], tet),
                                acceleration: self.nodal(&old.wall_acceleration, tet),
                                displacement: self.nodal(step.wall_history, tet),
                            },
                            None => WallHistory::ZERO,
                        };
                        wall_element(
                            &self.reference,
                            ev,
                            &history,
                            self.solid.as_ref().expect("wall elements have a solid"),
                            &step.wall_weights,
                            local,
                        );
                        if let Some(support) = self.support.get(&e) {
                            add_support(support, &history, &step.wall_weights, local);
                        }
                    }
                }
            },
        );
    }

    /// The smallest ratio det J(x_ref + d)/det J(x_ref) over the fluid elements' quadrature
    /// points for the mesh displacement `d` (per velocity unknown), and the mesh cell where it
    /// is: ≤ 0 is an inverted element.
    pub fn min_jacobian(&self, displacement: &[f64]) -> (f64, usize) {
        use rayon::prelude::*;
        (0..self.cells.len())
            .into_par_iter()
            .filter(|&e| self.regions[e] == Region::Fluid)
            .map(|e| {
                let x0 = self.mesh.tet_nodes(self.cells[e]);
                let x = self.element_nodes(e, displacement);
                let mut worst = f64::INFINITY;
                for l in &self.reference.rule.points {
                    let l = [l[0], l[1], l[2], l[3]];
                    let j0 = pipeline::mesh::tet10_jacobian(&x0, l).determinant();
                    let j = pipeline::mesh::tet10_jacobian(&x, l).determinant();
                    worst = worst.min(j / j0);
                }
                (worst, self.cells[e])
            })
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
            .unwrap_or((1.0, 0))
    }

    /// The volume of the fluid where the mesh is (curved elements, exact for P2 maps).
    pub fn fluid_volume(&self, displacement: &[f64]) -> f64 {
        use rayon::prelude::*;
        let parts: Vec<f64> = (0..self.cells.len())
            .into_par_iter()
            .filter(|&e| self.regions[e] == Region::Fluid)
            .map(|e| {
                let x = self.element_nodes(e, displacement);
                self.reference
                    .rule
                    .points
                    .iter()
                    .zip(&self.reference.rule.weights)
                    .map(|(l, w)| {
                        w * pipeline::mesh::tet10_jacobian(&x, [l[0], l[1], l[2], l[3]])
                            .determinant()
                    })
                    .sum::<f64>()
            })
            .collect();
        parts.iter().sum()
    }

    /// The conditions at time `t` resolved to unknowns: the openings' (and the wall's outer)
    /// tractions as loads, the imposed velocities, the wall's held end rings and the pinned
    /// pressure as values (in order: no-slip wins on the rims). Computed once per step; [`FlowSystem::impose`] applies it after each assembly.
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
        for &(node, c) in &conditions.end_rings {
            values.push((self.dofs.velocity_dof(node, c).expect("wall node"), 0.0));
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

    /// Add the tractions to the right-hand side and replace the imposed rows by identity rows,
    /// keeping first what the held modes' equations need of their rows, at the iterate `x`.
    pub fn impose(
        &self,
        imposed: &Imposed,
        values: &mut [f64],
        rhs: &mut [f64],
        modes: &[HeldMode],
        x: &[f64],
    ) -> Vec<ModeRows> {
        for &(d, l) in &imposed.traction {
            rhs[d] += l;
        }
        let p = &self.pattern;
        let kept = modes
            .iter()
            .map(|m| {
                let mut rows = Vec::new();
                let mut residual = 0.0;
                for &(d, w) in &m.equation {
                    let (a, b) = (p.row_ptr[d], p.row_ptr[d + 1]);
                    let ax = fem::sparsity::row_dot(&values[a..b], &p.cols[a..b], x);
                    residual += w * (rhs[d] - ax);
                    rows.extend_from_slice(&values[a..b]);
                }
                residual -= m.resistance * m.flux * m.flux * m.amplitude(x);
                ModeRows { residual, rows }
            })
            .collect();
        for &(d, v) in &imposed.values {
            p.fix_row(values, rhs, d, v);
        }
        kept
    }

    /// Σ w_d (A z)_d over a held mode's equation, with its kept rows.
    pub fn mode_product(&self, mode: &HeldMode, rows: &ModeRows, z: &[f64]) -> f64 {
        let p = &self.pattern;
        let mut at = 0;
        let mut sum = 0.0;
        for &(d, w) in &mode.equation {
            let (a, b) = (p.row_ptr[d], p.row_ptr[d + 1]);
            sum += w * fem::sparsity::row_dot(&rows.rows[at..at + b - a], &p.cols[a..b], z);
            at += b - a;
        }
        sum
    }

    /// The held modes of `conditions` on this system: each pressure-loaded opening with a
    /// velocity profile, and the pressure level when `rigid` and no opening leaves its velocity
    /// free.
    pub fn held_modes(&self, conditions: &Conditions, rigid: bool) -> Vec<HeldMode> {
        let mut modes: Vec<HeldMode> = conditions
            .pressure
            .iter()
            .filter_map(|o| o.profile.as_ref().map(|profile| (o, profile)))
            .map(|(o, profile)| {
                let mut vector = Vec::new();
                for (&node, v) in profile.nodes.iter().zip(profile.unit_flow_shape()) {
                    for c in 0..3 {
                        vector.push((self.dofs.velocity_dof(node, c).expect("fluid node"), v[c]));
                    }
                }
                let norm = vector.iter().map(|(_, s)| s * s).sum::<f64>().sqrt();
                vector.iter_mut().for_each(|(_, s)| *s /= norm);
                let flux = if o.resistance > 0.0 {
                    let mut psi = vec![0.0; self.dofs.n_velocity()];
                    vector.iter().for_each(|&(d, s)| psi[d] = s);
                    conditions
                        .normal_integrals(self.mesh, &self.dofs, &o.faces)
                        .iter()
                        .map(|&(d, n)| n * psi[d])
                        .sum()
                } else {
                    0.0
                };
                HeldMode {
                    held: vector.iter().map(|&(d, _)| d).collect(),
                    equation: vector.clone(),
                    vector,
                    projects: true,
                    resistance: o.resistance,
                    flux,
                }
            })
            .collect();
        if rigid && !modes.is_empty() && conditions.free_traction_faces().is_empty() {
            let vertex = conditions
                .profiled_level_vertex(self.mesh)
                .expect("a profiled opening");
            let pin = self.dofs.pressure_dof(vertex).expect("a fluid vertex");
            let nv = self.dofs.n_velocity();
            modes.push(HeldMode {
                vector: (nv..self.n_dofs()).map(|d| (d, 1.0)).collect(),
                equation: vec![(pin, 1.0)],
                held: vec![pin],
                projects: false,
                resistance: 0.0,
                flux: 0.0,
            });
        }
        modes
    }

    /// Refactor the kept LU factors at the next solve: the matrix changes kind (a steady
    /// solve's, without the mass term, before the steps').
    pub fn renew_factors(&self) {
        if let Some(solver) = self.frozen.lock().expect("not poisoned").as_mut() {
            solver.preconditioner.stale = true;
        }
    }

    /// FGMRES preconditioned by the kept LU factors of an earlier matrix ([`FrozenLu`]).
    fn solve_frozen(
        &self,
        values: &[f64],
        rhs: &[f64],
        settings: &SolverSettings,
    ) -> Result<LinearSolve, LinearError> {
        let mut kept = self.frozen.lock().expect("not poisoned");
        let solver = match kept.as_mut() {
            Some(solver) => {
                if solver.preconditioner.stale {
                    solver.preconditioner.refactor(values)?;
                }
                solver
            }
            None => kept.insert(Fgmres {
                preconditioner: FrozenLu::new(&self.pattern, values)?,
                restart: RESTART,
                tol: settings.linear_tolerance,
                max_iterations: MAX_LINEAR,
                iterations: 0,
            }),
        };
        solver.tol = settings.linear_tolerance;
        let solution = match solver.solve(&self.pattern, values, rhs) {
            Ok(x) => x,
            // Too stale to converge: refactor and solve again.
            Err(_) if solver.preconditioner.solves > 0 => {
                solver.preconditioner.refactor(values)?;
                solver.solve(&self.pattern, values, rhs)?
            }
            Err(e) => return Err(e),
        };
        solver.preconditioner.record(solver.iterations);
        Ok(LinearSolve {
            solution,
            iterations: solver.iterations,
        })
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
            LinearMethod::FrozenLu => self.solve_frozen(values, rhs, settings),
            LinearMethod::Iterative if self.solid.is_some() => {
                self.solve_frozen(values, rhs, settings)
            }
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
