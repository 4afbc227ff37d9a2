//! Boundary conditions on the openings, resolved against a mesh: velocity profiles carrying a
//! flow rate, pressures applied as tractions, no-slip on a rigid lumen, and the pressure level
//! when nothing else fixes it.
//!
//! Flow rates are imposed exactly in the discrete sense. The flux of a P2 velocity through a
//! curved P2 face, ∫ v·n dA = ∫ v(ξ)·(∂x/∂ξ × ∂x/∂η) dξ dη, is a polynomial of degree 4 in the
//! reference coordinates, so a degree-4 rule computes it exactly; and because the divergence
//! theorem holds element by element for the isoparametric map, the sum of the P1 continuity
//! equations is exactly the net boundary flux. Scaling each opening's nodal profile to carry
//! its flow rate in this measure therefore makes an all-velocity rigid problem consistent, and
//! makes "mass is conserved" a statement checkable to the linear solver's tolerance.

use crate::windkessel::Rcr;
use analytic::womersley::Womersley;
use fem::dofmap::DofMap;
use fem::quadrature::QuadratureRule;
use fem::shape::{tri6_tangents, tri6_values};
use nalgebra::Vector3;
use pipeline::case::{Case, ElasticWall, Simulation, VelocityProfile, WallEnds, WallModel};
use pipeline::mesh::{SurfaceTag, TaggedMesh};
use pipeline::sidecar::Sidecar;
use pipeline::signal::TimeSignal;
use std::collections::BTreeSet;
use std::path::Path;

/// One opening where the velocity is imposed.
pub struct VelocityOpening {
    pub faces: Vec<usize>,
    /// The opening's nodes off the lumen (the rim is no-slip) and their radial positions r/R.
    pub nodes: Vec<u32>,
    radii: Vec<f64>,
    /// The profile's shape at the nodes: 2(1 − r²/R²) (zero outside R, where curved rims may
    /// reach) for parabolic and Womersley profiles, 1 for plug; and its discrete downstream
    /// flux when it points along `direction`.
    base: Vec<f64>,
    base_flux: f64,
    /// The fully developed pulsatile profile, for a Womersley condition.
    womersley: Option<Womersley>,
    /// Unit vector of downstream flow: into the domain at the inlet, out of it at outlets.
    pub direction: Vector3<f64>,
    /// −1 at the inlet, +1 at outlets: downstream flux = sign × outward flux.
    sign: f64,
    pub flow: TimeSignal,
}

/// One opening loaded by a pressure, as the traction −p n.
pub struct PressureOpening {
    pub faces: Vec<usize>,
    pub pressure: TimeSignal,
    /// The velocity's shape there when the case gives one (its flow signal is unused: the
    /// flow is an unknown).
    pub profile: Option<VelocityOpening>,
    /// The resistance R in series [Pa·s/m³] (0: none): the opening sees p + R Q_out. For a
    /// Windkessel, its R_eff (eq. 29).
    pub resistance: f64,
    /// A Windkessel downstream: `pressure` is then unused, the step's load being its p₀.
    pub windkessel: Option<Rcr>,
}

/// Every condition of a simulation on its mesh.
pub struct Conditions {
    pub(crate) velocity: Vec<VelocityOpening>,
    pub(crate) pressure: Vec<PressureOpening>,
    /// Lumen nodes held at rest (rigid wall).
    pub no_slip: Vec<u32>,
    /// The fluid vertex whose pressure is fixed at 0 when every opening is velocity-driven.
    pub(crate) pressure_pin: Option<u32>,
    /// Faces of the openings left traction-free.
    pub(crate) traction_free: Vec<usize>,
    /// Flexible wall: the end rings' held velocity components (node, component), at rest,
    /// and which components of each opening's nodes the mesh motion holds.
    pub(crate) end_rings: Vec<(u32, usize)>,
    pub(crate) opening_held: Vec<(SurfaceTag, [bool; 3])>,
    /// Flexible wall: the pressure on the wall's `outer` faces.
    pub(crate) outer_pressure: Option<(Vec<usize>, f64)>,
    /// What the conditions took from a rule rather than a number, as (what, value, rule): the
    /// tuned Windkessels, for the log beside `Case::derived_values`.
    pub(crate) derived: Vec<(String, String, String)>,
    rule: QuadratureRule,
}

/// Position of `x` relative to the opening's center, in the plane: r = |(x − c) − ((x − c)·n)n|.
fn radial_distance(x: &[f64; 3], center: &[f64; 3], normal: &Vector3<f64>) -> f64 {
    let d = Vector3::from(*x) - Vector3::from(*center);
    (d - normal * d.dot(normal)).norm()
}

impl Conditions {
    /// Resolve a simulation's conditions on `mesh`, with the openings' geometry and surface
    /// tags from the geometry sidecar (read from `sidecar_file`) and waveform files relative to
    /// `case_dir`. Errors are one line naming the case field or the file.
    pub(crate) fn new(
        case: &Case,
        sim_name: &str,
        sim: &Simulation,
        mesh: &TaggedMesh,
        (sidecar, sidecar_file): (&Sidecar, &Path),
        case_dir: &Path,
    ) -> Result<Conditions, String> {
        let props = case
            .fluid
            .expect("validated: a case with simulations has [fluid]");
        let fluid = crate::fluid::Fluid {
            density: props.density,
            viscosity: props.viscosity,
        };
        let rule = QuadratureRule::tri(4);
        let windkessels = analytic::windkessel::case_outlets(case, sim_name, case_dir)?;
        let lumen: BTreeSet<u32> = faces_of(mesh, SurfaceTag::LUMEN)
            .flat_map(|f| mesh.faces[f])
            .collect();
        let mut conditions = Conditions {
            velocity: Vec::new(),
            pressure: Vec::new(),
            no_slip: match sim.wall {
                WallModel::Rigid => lumen.iter().copied().collect(),
                WallModel::Elastic(_) => Vec::new(),
            },
            pressure_pin: None,
            traction_free: Vec::new(),
            end_rings: Vec::new(),
            opening_held: Vec::new(),
            outer_pressure: None,
            derived: windkessels
                .iter()
                .filter_map(|(o, w, how)| {
                    let value = format!(
                        "R_p {:.5e} Pa·s/m³, C {:.5e} m³/Pa, R_d {:.5e} Pa·s/m³, P_d {:.2} Pa, P_c(0) {:.2} Pa",
                        w.proximal_resistance,
                        w.capacitance,
                        w.distal_resistance,
                        w.distal_pressure,
                        w.initial_pressure.unwrap_or(w.distal_pressure)
                    );
                    Some((format!("boundary.{o}.windkessel"), value, how.clone()?))
                })
                .collect(),
            rule,
        };
        if let Some(wall) = sim.wall.elastic() {
            conditions.wall_ends(case, sim_name, wall, mesh, (sidecar, sidecar_file))?;
        }
        for name in &case.openings() {
            let field = format!("simulation.{sim_name}.boundary.{name}");
            let (tag, _) = sidecar.opening_tags(name, sidecar_file)?;
            let faces: Vec<usize> = faces_of(mesh, tag).collect();
            if faces.is_empty() {
                return Err(format!(
                    "the mesh has no '{name}' faces (boundary.vtu tag {})",
                    tag.id()
                ));
            }
            let Some(bc) = sim.boundary.get(name) else {
                conditions.traction_free.extend(faces);
                continue;
            };
            if bc.pressure.is_some() || bc.windkessel.is_some() {
                let profile = match bc.profile {
                    Some(profile) => Some(VelocityOpening::new(
                        name,
                        faces.clone(),
                        profile,
                        TimeSignal::Constant(0.0),
                        (&conditions, mesh, sidecar, &lumen, &fluid),
                        &field,
                    )?),
                    None => None,
                };
                let windkessel = windkessels
                    .iter()
                    .find(|(o, ..)| o == name)
                    .map(|(_, w, _)| Rcr::new(w, sim.time.map(|t| t.dt)));
                let pressure = match &bc.pressure {
                    Some(p) => TimeSignal::new(p, case_dir, &format!("{field}.pressure"))?,
                    None => TimeSignal::Constant(0.0),
                };
                conditions.pressure.push(PressureOpening {
                    faces,
                    pressure,
                    profile,
                    resistance: windkessel.map_or_else(
                        || case.resistance(sim, name, bc).map_or(0.0, |r| r.value),
                        |w| w.effective_resistance(),
                    ),
                    windkessel,
                });
                continue;
            }
            let v = bc
                .velocity
                .as_ref()
                .expect("validated: velocity or pressure");
            let flow = TimeSignal::new(&v.flow, case_dir, &format!("{field}.velocity.flow"))?;
            let opening = VelocityOpening::new(
                name,
                faces,
                v.profile,
                flow,
                (&conditions, mesh, sidecar, &lumen, &fluid),
                &format!("{field}.velocity"),
            )?;
            conditions.velocity.push(opening);
        }
        if conditions.pressure.is_empty() && conditions.traction_free.is_empty() {
            let first = conditions.velocity[0].faces[0];
            conditions.pressure_pin = Some(mesh.faces[first][0]);
        }
        Ok(conditions)
    }

    /// The wall's end rings and outer load, and what the mesh motion holds at the openings;
    /// `sidecar_file` is where `sidecar` was read.
    fn wall_ends(
        &mut self,
        case: &Case,
        sim_name: &str,
        wall: &ElasticWall,
        mesh: &TaggedMesh,
        (sidecar, sidecar_file): (&Sidecar, &Path),
    ) -> Result<(), String> {
        for name in &case.openings() {
            let (disk, ring) = sidecar.opening_tags(name, sidecar_file)?;
            let held = match wall.ends {
                WallEnds::Clamped => [true; 3],
                WallEnds::Sliding => {
                    let opening = sidecar.opening(name).ok_or_else(|| {
                        format!("geometry.json: no opening '{name}'; rerun the geometry stage")
                    })?;
                    let axis = (0..3).find(|&c| (opening.normal[c].abs() - 1.0).abs() < 1e-9);
                    let Some(axis) = axis else {
                        return Err(format!(
                            "simulation.{sim_name}.wall.ends: sliding ends need openings normal to a coordinate axis; '{name}' has normal {:?} (use \"clamped\")",
                            opening.normal
                        ));
                    };
                    std::array::from_fn(|c| c == axis)
                }
            };
            self.opening_held.push((disk, held));
            let nodes: BTreeSet<u32> = faces_of(mesh, ring).flat_map(|f| mesh.faces[f]).collect();
            if nodes.is_empty() {
                return Err(format!(
                    "the mesh has no '{name}_ring' faces (boundary.vtu tag {}): the wall's end ring at '{name}'",
                    ring.id()
                ));
            }
            for n in nodes {
                self.end_rings
                    .extend((0..3).filter(|&c| held[c]).map(|c| (n, c)));
            }
        }
        if wall.external_pressure != 0.0 {
            self.outer_pressure = Some((
                faces_of(mesh, SurfaceTag::OUTER).collect(),
                wall.external_pressure,
            ));
        }
        Ok(())
    }

    /// Which components of the mesh's nodes on opening `tag` the mesh motion holds.
    pub(crate) fn mesh_held(&self, tag: SurfaceTag) -> [bool; 3] {
        self.opening_held
            .iter()
            .find(|(t, _)| *t == tag)
            .map_or([true; 3], |(_, h)| *h)
    }

    /// The fluid vertices where the pressure level is set: those of the openings whose velocity
    /// is free under a traction, else one vertex of a profiled pressure opening (whose
    /// equation sets the level through it, [`crate::defective::HeldMode`]), else the pinned one.
    pub(crate) fn pressure_level_vertices(&self, mesh: &TaggedMesh) -> Vec<u32> {
        let mut fixed: Vec<u32> = self
            .free_traction_faces()
            .iter()
            .flat_map(|&f| mesh.faces[f][..3].to_vec())
            .collect();
        if fixed.is_empty() {
            fixed.extend(self.profiled_level_vertex(mesh));
        }
        fixed.extend(self.pressure_pin);
        fixed.sort_unstable();
        fixed.dedup();
        fixed
    }

    /// A vertex of the first profiled pressure opening, if there is one.
    pub(crate) fn profiled_level_vertex(&self, mesh: &TaggedMesh) -> Option<u32> {
        self.pressure
            .iter()
            .find(|o| o.profile.is_some())
            .map(|o| mesh.faces[o.faces[0]][0])
    }

    /// The faces of the openings loaded by a traction whose velocity is free there:
    /// pressure-driven without a profile, and traction-free.
    pub(crate) fn free_traction_faces(&self) -> Vec<usize> {
        self.pressure
            .iter()
            .filter(|o| o.profile.is_none())
            .flat_map(|o| o.faces.iter().copied())
            .chain(self.traction_free.iter().copied())
            .collect()
    }

    /// ∫ v·n dA over `faces` (n out of the fluid) of the P2 field with nodal values `value(n)`.
    pub fn flux(
        &self,
        mesh: &TaggedMesh,
        faces: &[usize],
        value: impl Fn(u32) -> Vector3<f64>,
    ) -> f64 {
        let mut total = 0.0;
        for &f in faces {
            let x = mesh.face_nodes(f);
            let v: [Vector3<f64>; 6] = std::array::from_fn(|a| value(mesh.faces[f][a]));
            for (l, w) in self.rule.points.iter().zip(&self.rule.weights) {
                let l = [l[0], l[1], l[2]];
                let (t1, t2) = tri6_tangents(&x, l);
                let n = tri6_values(l);
                let vq: Vector3<f64> = (0..6).map(|a| v[a] * n[a]).sum();
                total += w * vq.dot(&t1.cross(&t2));
            }
        }
        total
    }

    /// Every imposed nodal velocity at time `t`: the openings' profiles, then no-slip, which
    /// wins on the rims.
    pub(crate) fn velocity_values(&self, mesh: &TaggedMesh, t: f64) -> Vec<(u32, Vector3<f64>)> {
        let mut out = Vec::new();
        for o in &self.velocity {
            out.extend(o.nodes.iter().copied().zip(o.values(self, mesh, t)));
        }
        out.extend(self.no_slip.iter().map(|&n| (n, Vector3::zeros())));
        out
    }

    /// The Windkessels of the pressure openings, in their order.
    pub(crate) fn windkessels(&self) -> impl Iterator<Item = (&PressureOpening, &Rcr)> {
        self.pressure
            .iter()
            .filter_map(|o| o.windkessel.as_ref().map(|w| (o, w)))
    }

    /// The Windkessels' capacitors' pressures at a fresh run's start, in their order.
    pub(crate) fn set_initial_capacitors(&mut self, pressures: &[f64]) {
        let outlets = self
            .pressure
            .iter_mut()
            .filter_map(|o| o.windkessel.as_mut());
        for (w, &p) in outlets.zip(pressures) {
            w.initial_pressure = p;
        }
    }

    /// Each pressure opening's load over the step to `t`: its signal at t, or for a
    /// Windkessel p₀ of eq. (29) from its capacitor's pressure and outflow at the step's start
    /// (`capacitors`, `outflows`: one per Windkessel, in order).
    pub(crate) fn opening_pressures(
        &self,
        t: f64,
        capacitors: &[f64],
        outflows: &[f64],
    ) -> Vec<f64> {
        let mut k = 0;
        self.pressure
            .iter()
            .map(|o| match &o.windkessel {
                Some(w) => {
                    k += 1;
                    w.step_pressure(capacitors[k - 1], outflows[k - 1])
                }
                None => o.pressure.value(t),
            })
            .collect()
    }

    /// Add the openings' tractions −p n to the momentum right-hand side, p from `pressures`
    /// (one per pressure opening): rhs_(a,c) −= p ∫ N_a n_c dA.
    /// The wall's outer pressure, if any, is applied the same way on `outer` (its normal
    /// points out of the wall).
    pub(crate) fn add_tractions(
        &self,
        mesh: &TaggedMesh,
        dofs: &DofMap,
        pressures: &[f64],
        rhs: &mut [f64],
    ) {
        let loads = self
            .pressure
            .iter()
            .zip(pressures)
            .map(|(o, &p)| (&o.faces, p))
            .chain(self.outer_pressure.iter().map(|(f, p)| (f, *p)));
        for (faces, p) in loads {
            if p == 0.0 {
                continue;
            }
            for (d, n) in self.normal_integrals(mesh, dofs, faces) {
                rhs[d] -= p * n;
            }
        }
    }

    /// N_d = ∫ φ_a n_c dA over `faces` (n outward) per velocity unknown d = (a, c), one entry
    /// per face node and quadrature point: the flux out of a nodal velocity x is Σ N_d x_d,
    /// and a pressure p loads the momentum rows with −p N.
    pub(crate) fn normal_integrals(
        &self,
        mesh: &TaggedMesh,
        dofs: &DofMap,
        faces: &[usize],
    ) -> Vec<(usize, f64)> {
        let mut out = Vec::new();
        for &f in faces {
            let x = mesh.face_nodes(f);
            for (l, w) in self.rule.points.iter().zip(&self.rule.weights) {
                let l = [l[0], l[1], l[2]];
                let (t1, t2) = tri6_tangents(&x, l);
                let n_da = t1.cross(&t2) * *w;
                let n = tri6_values(l);
                for a in 0..6 {
                    let node = mesh.faces[f][a];
                    for c in 0..3 {
                        if let Some(d) = dofs.velocity_dof(node, c) {
                            out.push((d, n[a] * n_da[c]));
                        }
                    }
                }
            }
        }
        out
    }
}

impl VelocityOpening {
    /// The opening `name` (its mesh faces `faces`) with a normal velocity of shape `profile`
    /// carrying `flow`. `field` names the case field in errors.
    fn new(
        name: &str,
        faces: Vec<usize>,
        profile: VelocityProfile,
        flow: TimeSignal,
        (conditions, mesh, sidecar, lumen, fluid): (
            &Conditions,
            &TaggedMesh,
            &Sidecar,
            &BTreeSet<u32>,
            &crate::fluid::Fluid,
        ),
        field: &str,
    ) -> Result<VelocityOpening, String> {
        let opening = sidecar.opening(name).ok_or_else(|| {
            format!("geometry.json: no opening '{name}'; rerun the geometry stage")
        })?;
        let normal = Vector3::from(opening.normal);
        let sign = if name == "inlet" { -1.0 } else { 1.0 };
        let direction = normal * sign;
        let nodes: Vec<u32> = faces
            .iter()
            .flat_map(|&f| mesh.faces[f])
            .collect::<BTreeSet<u32>>()
            .into_iter()
            .filter(|n| !lumen.contains(n))
            .collect();
        let radii: Vec<f64> = nodes
            .iter()
            .map(|&n| {
                radial_distance(&mesh.points[n as usize], &opening.center, &normal)
                    / opening.lumen_radius
            })
            .collect();
        let base = match profile {
            VelocityProfile::Plug => vec![1.0; nodes.len()],
            _ => radii
                .iter()
                .map(|r| (2.0 * (1.0 - r * r)).max(0.0))
                .collect(),
        };
        let womersley = match profile {
            VelocityProfile::Womersley => Some(
                Womersley::of_signal(&flow, opening.lumen_radius, fluid.density, fluid.viscosity)
                    .map_err(|e| format!("{field}: {e}"))?,
            ),
            _ => None,
        };
        let mut opening = VelocityOpening {
            faces,
            nodes,
            radii,
            base,
            base_flux: 0.0,
            womersley,
            direction,
            sign,
            flow,
        };
        opening.base_flux = opening.downstream_flux(conditions, mesh, &opening.base);
        if opening.base_flux <= 0.0 {
            return Err(format!(
                "{field}: the profile carries no flow through the mesh's '{name}' faces (flux {:e}); are the opening's normal and the mesh consistent?",
                opening.base_flux
            ));
        }
        Ok(opening)
    }

    /// The profile's nodal velocities for a unit downstream flow rate [1/m²], at `nodes`.
    pub fn unit_flow_shape(&self) -> Vec<Vector3<f64>> {
        self.scaled(&self.base, 1.0 / self.base_flux)
    }

    /// Nodal velocities at time `t` carrying the flow rate Q(t) exactly (discrete flux).
    /// Parabolic and plug profiles are scaled; a Womersley profile, whose flux passes through
    /// zero with Q, is corrected additively by the parabolic profile:
    /// v = v_W + (Q − Q_h(v_W)) / Q_h(v_P) v_P.
    pub fn values(&self, conditions: &Conditions, mesh: &TaggedMesh, t: f64) -> Vec<Vector3<f64>> {
        let q = self.flow.value(t);
        let Some(w) = &self.womersley else {
            return self.scaled(&self.base, q / self.base_flux);
        };
        let raw: Vec<f64> = self
            .radii
            .iter()
            .map(|&r| w.velocity(r.min(1.0) * w.radius(), t))
            .collect();
        let c = (q - self.downstream_flux(conditions, mesh, &raw)) / self.base_flux;
        raw.iter()
            .zip(&self.base)
            .map(|(u, s)| (u + c * s) * self.direction)
            .collect()
    }

    fn scaled(&self, shape: &[f64], factor: f64) -> Vec<Vector3<f64>> {
        shape.iter().map(|s| s * factor * self.direction).collect()
    }

    /// Downstream flux of the field `values` (at `nodes`, zero elsewhere) times `direction`.
    fn downstream_flux(&self, conditions: &Conditions, mesh: &TaggedMesh, values: &[f64]) -> f64 {
        self.sign
            * conditions.flux(mesh, &self.faces, |n| {
                self.nodes
                    .binary_search(&n)
                    .map_or(Vector3::zeros(), |k| values[k] * self.direction)
            })
    }
}

/// The faces of `mesh` tagged `tag`.
pub fn faces_of(mesh: &TaggedMesh, tag: SurfaceTag) -> impl Iterator<Item = usize> + '_ {
    (0..mesh.faces.len()).filter(move |&f| mesh.face_tags[f] == tag)
}
