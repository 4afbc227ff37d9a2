//! The discrete problem on one mesh, fixed for a run: DOF map, sparsity pattern and element
//! colouring built once; each nonlinear iteration refills the matrix in place and applies the
//! boundary conditions. The linear solves are a run's strategy ([`crate::strategy`]).
//!
//! Rigid walls: the velocity lives on the fluid's nodes only. A flexible wall adds the wall
//! region to the same DOF map — the lumen's nodes carry one velocity for both sides — and its
//! element kernel ([`crate::wall`]) to the same assembly: the monolithic system is the sum of
//! the fluid's and the wall's element matrices over the shared velocity unknowns. The fluid's
//! elements are integrated on the moving mesh (reference positions plus the mesh
//! displacement), the wall's on the reference configuration (small strain).

use crate::boundary::Conditions;
use crate::fluid::{fluid_element, Fluid, History, Stabilisation, Weights};
use crate::shape::fluid_shape_derivative;
use crate::state::State;
use crate::supg::add_supg;
use crate::wall::{add_support, support_matrices, wall_element, Solid, WallHistory, WallWeights};
use fem::assembler::{Assembler, Scatter};
use fem::dofmap::DofMap;
use fem::element::{ElementValues, ReferenceValues};
use fem::quadrature::QuadratureRule;
use fem::sparsity::SparsityPattern;
use nalgebra::Vector3;
use pipeline::mesh::{Region, TaggedMesh};

/// A run's discretisation of `mesh`: the DOF map and sparsity pattern of its fluid (and of a
/// flexible wall), built once, and the element colouring its assembly uses; the fluid's volume
/// and the mesh's Jacobian check where a displacement puts it.
pub struct FlowSystem<'m> {
    /// The tagged mesh (reference positions).
    pub mesh: &'m TaggedMesh,
    /// P2 velocity on the solved regions' nodes, then P1 pressure on the fluid's vertices.
    pub dofs: DofMap,
    pub fluid: Fluid,
    /// The wall's material when the wall is flexible.
    pub solid: Option<Solid>,
    /// The tetrahedra that carry velocity (the fluid's, then the wall's): mesh indices, nodes,
    /// regions.
    pub(crate) cells: Vec<usize>,
    pub(crate) tets: Vec<[u32; 10]>,
    pub(crate) regions: Vec<Region>,
    /// Which velocity nodes belong to a fluid element, and which to a wall element (the
    /// lumen's belong to both).
    pub(crate) fluid_node: Vec<bool>,
    pub wall_node: Vec<bool>,
    pub pattern: SparsityPattern,
    assembler: Assembler,
    scatter: Scatter,
    /// The quadrature's reference values (degree 5).
    pub(crate) reference: ReferenceValues,
    /// The tissue support's S_ij = k_s ∫ N_i N_j dA over each wall cell's `outer` faces (by
    /// position in `cells`; empty without a support).
    support: std::collections::HashMap<usize, Box<[[f64; 10]; 10]>>,
    /// This rank's share when the solve is distributed (None: the whole system).
    pub(crate) distribution: Option<Distribution>,
}

/// One rank's share of a distributed system: the rows it assembles and owns, and the sum over
/// the ranks of each rank's partial sums (of the residual's squares on its rows).
pub struct Distribution {
    pub owned: Vec<bool>,
    pub sum: fn(&mut [f64]),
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

#[cfg(test)]
impl Imposed {
    /// The imposed values `values` on `n_dofs` unknowns, with no tractions (a mesh without
    /// openings).
    pub(crate) fn values(values: Vec<(usize, f64)>, n_dofs: usize) -> Imposed {
        let mut fixed = vec![false; n_dofs];
        for &(d, _) in &values {
            fixed[d] = true;
        }
        Imposed {
            traction: Vec::new(),
            values,
            fixed,
        }
    }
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

impl<'m> FlowSystem<'m> {
    /// Build the DOF map, pattern and colouring for the fluid of `mesh`, and its wall when
    /// `solid` is given.
    pub fn new(mesh: &'m TaggedMesh, fluid: Fluid, solid: Option<Solid>) -> FlowSystem<'m> {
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
            support,
            distribution: None,
        }
    }

    /// Assemble only the rows where `owned` is true, their elements and the layer that
    /// borders them ([`Scatter::restrict`]); `sum` adds up the ranks' partial sums.
    #[cfg(feature = "mpi")]
    pub(crate) fn distribute(&mut self, owned: Vec<bool>, sum: fn(&mut [f64])) {
        self.scatter.restrict(&owned);
        self.distribution = Some(Distribution { owned, sum });
    }

    /// The unknowns: velocities, then pressures.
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
    pub(crate) fn element_nodes(&self, e: usize, displacement: &[f64]) -> [[f64; 3]; 10] {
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

    /// Fluid element `e`'s values where `step` puts the mesh (into `ev`), its velocity
    /// iterate, advecting velocity β = v − v_m and the last step's state at its nodes.
    fn fluid_inputs(
        &self,
        e: usize,
        iterate: &[f64],
        step: &StepData,
        ev: &mut ElementValues,
    ) -> ([Vector3<f64>; 10], [Vector3<f64>; 10], History) {
        let tet = &self.tets[e];
        let nv = self.dofs.n_velocity();
        let nodes = self.element_nodes(e, step.mesh_displacement);
        match step.weights.stabilisation {
            Stabilisation::Supg => ev.reinit_with_hessians(&self.reference, &nodes),
            _ => ev.reinit(&self.reference, &nodes),
        }
        .expect("elements checked before assembly");
        let v = self.nodal(iterate, tet);
        let vm = self.nodal(step.mesh_velocity, tet);
        let beta = std::array::from_fn(|a| v[a] - vm[a]);
        let history = match step.old {
            Some(old) => History {
                velocity: self.nodal(&old.solution[..nv], tet),
                acceleration: self.nodal(&old.acceleration, tet),
            },
            None => History::ZERO,
        };
        (v, beta, history)
    }

    /// Assemble the matrix and right-hand side of one nonlinear iteration at the iterate
    /// `iterate` (velocity and pressure). Fluid elements: the Oseen matrix advecting with
    /// β = v_k − v_m on the moving mesh, or with `newton` Newton's matrix at a fixed mesh (the
    /// mesh's part is [`FlowSystem::assemble_shape`]). Wall elements: eq. (13) on the reference
    /// configuration.
    pub(crate) fn assemble(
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
                        let (v, beta, history) = self.fluid_inputs(e, iterate, step, ev);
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
                        if step.weights.stabilisation == Stabilisation::Supg {
                            let pressure: [f64; 4] = std::array::from_fn(|k| {
                                iterate[self.dofs.pressure_dof(tet[k]).expect("fluid vertex")]
                            });
                            add_supg(
                                &self.reference,
                                ev,
                                &beta,
                                &history,
                                newton.then_some((&v, &pressure)),
                                &self.fluid,
                                &step.weights,
                                |_| Vector3::zeros(),
                                local,
                            );
                        }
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

    /// The fluid residual's derivative in the mesh displacement, C of eq. (27), on the
    /// system's pattern (rows as assembled, columns the velocity unknowns that carry a node's
    /// displacement), at the iterate `x` (velocity and pressure) where `step` puts the mesh;
    /// `inverse_dt` is v_m's 1/Δt (17). The wall's rows are zero: its elements stay on the
    /// reference configuration.
    pub(crate) fn assemble_shape(
        &self,
        x: &[f64],
        step: &StepData,
        inverse_dt: f64,
        values: &mut [f64],
    ) {
        let nv = self.dofs.n_velocity();
        let mut scratch = vec![0.0; x.len()];
        self.assembler.assemble_with(
            &self.scatter,
            values,
            &mut scratch,
            || (ElementValues::default(), Box::new([[0.0; 30]; 34])),
            |e, (ev, out), local| {
                let tet = &self.tets[e];
                if self.regions[e] != Region::Fluid {
                    local.reset(30);
                    return;
                }
                local.reset(34);
                let (v, beta, history) = self.fluid_inputs(e, &x[..nv], step, ev);
                let pressure: [f64; 4] = std::array::from_fn(|k| {
                    x[self.dofs.pressure_dof(tet[k]).expect("fluid vertex")]
                });
                fluid_shape_derivative(
                    &self.reference,
                    ev,
                    &beta,
                    &v,
                    &pressure,
                    &history,
                    &self.fluid,
                    &step.weights,
                    inverse_dt,
                    out,
                );
                for r in 0..34 {
                    local.matrix[r * 34..r * 34 + 30].copy_from_slice(&out[r]);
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
                    let j0 = fem::shape::tet10_jacobian(&x0, l).determinant();
                    let j = fem::shape::tet10_jacobian(&x, l).determinant();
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
                        w * fem::shape::tet10_jacobian(&x, [l[0], l[1], l[2], l[3]]).determinant()
                    })
                    .sum::<f64>()
            })
            .collect();
        parts.iter().sum()
    }

    /// The conditions at time `t` resolved to unknowns: the openings' (and the wall's outer)
    /// tractions as loads (the pressure openings' from `pressures`, one each), the imposed velocities, the wall's held end rings and the pinned
    /// pressure as values (in order: no-slip wins on the rims). Computed once per step;
    /// [`FlowSystem::add_loads`] and [`FlowSystem::fix_rows`] apply it after each assembly.
    pub(crate) fn imposed(&self, conditions: &Conditions, t: f64, pressures: &[f64]) -> Imposed {
        let mut load = vec![0.0; self.n_dofs()];
        conditions.add_tractions(self.mesh, &self.dofs, pressures, &mut load);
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

    /// Add the tractions of `imposed` to the right-hand side.
    pub(crate) fn add_loads(&self, imposed: &Imposed, rhs: &mut [f64]) {
        for &(d, l) in &imposed.traction {
            rhs[d] += l;
        }
    }

    /// Replace the imposed rows by identity rows with the imposed values on the right.
    pub(crate) fn fix_rows(&self, imposed: &Imposed, values: &mut [f64], rhs: &mut [f64]) {
        for &(d, v) in &imposed.values {
            self.pattern.fix_row(values, rhs, d, v);
        }
    }
}
