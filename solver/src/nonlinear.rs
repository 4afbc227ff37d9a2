//! The nonlinear iteration of one step (eq. 23): Picard (Oseen), then Newton; with a flexible wall each
//! iteration first moves the mesh to where the iterate puts the wall.
//!
//! Picard's convecting velocity is the last iterate. On a fixed mesh it converges from any
//! start at the Reynolds numbers of these studies; Newton takes over once the residual has
//! fallen to `NEWTON_SWITCH` of its first (about 4 iterations against 10–15 to 1e-10 at Re ≈ 10
//! in the tube). On a moving mesh Newton's matrix carries the geometry's dependence on the wall
//! (eq. 27) and runs from the first iteration: there Picard also iterates the geometry as a
//! fixed point, which contracts by only ~0.5 per iteration near systole.
//!
//! A step converges (eq. 24) when the residual on the free rows (those not imposed by a condition),
//! ‖b − A(x_k) x_k‖, falls below `nonlinear_tolerance` × max(first residual of the step,
//! ‖b‖ on the free rows): relative to where the step started, or, for a step that starts
//! nearly converged, to the size of the step's own terms.

use crate::coupling::MeshCoupling;
use crate::defective::{HeldModes, ModeRows};
use crate::fluid::Weights;
use crate::motion::MeshMotion;
use crate::state::{IterationRecord, State, StepRecord};
use crate::system::{FlowSystem, Imposed, StepData};
use crate::time::{GeneralizedAlpha, TimeStep};
use crate::wall::WallWeights;
use fem::sparsity::SparsityPattern;
use linalg::{Coupling, LinearSolver};
use pipeline::case::SolverSettings;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Newton takes over from Picard once the residual is below this fraction of the step's
/// first: close enough for its quadratic convergence, far enough to save most iterations.
const NEWTON_SWITCH: f64 = 1e-1;

/// A residual this many times the step's first one is divergence.
const GROWTH_LIMIT: f64 = 1e8;

/// The nonlinear solver of a run and what it keeps from step to step: the linear strategy
/// (with its factors or preconditioner), the held modes, the mesh motion, the matrix's storage.
pub struct Nonlinear {
    pub settings: SolverSettings,
    pub linear: Box<dyn LinearSolver>,
    /// The linear strategy's name, for the log.
    pub linear_name: &'static str,
    pub modes: HeldModes,
    /// The fluid mesh's motion, for a flexible wall.
    motion: Option<MeshMotion>,
    values: Vec<f64>,
    rhs: Vec<f64>,
    /// C of eq. (27) while Newton runs on a moving mesh (empty otherwise).
    shape: Vec<f64>,
}

/// A converged step: the solution, the mesh displacement, its log row and residual history.
pub struct Converged {
    pub solution: Vec<f64>,
    pub displacement: Vec<f64>,
    pub record: StepRecord,
    pub history: Vec<IterationRecord>,
}

/// A step that did not converge: why, and the residual history.
pub struct Diverged {
    pub message: String,
    pub history: Vec<IterationRecord>,
}

/// The residual at an iterate and Newton's product there with a direction
/// ([`Run::linearisation`](crate::Run::linearisation)).
pub struct Linearisation {
    pub iterate: Vec<f64>,
    pub residual: Vec<f64>,
    pub product: Vec<f64>,
}

/// The mesh where the iterate puts the wall, for the assembly.
struct Geometry {
    displacement: Vec<f64>,
    mesh_velocity: Vec<f64>,
}

impl Geometry {
    /// Where the last step left the mesh, at rest.
    fn of(old: &State) -> Geometry {
        Geometry {
            displacement: old.displacement.clone(),
            mesh_velocity: vec![0.0; old.displacement.len()],
        }
    }
}

/// The wall's weights and the displacement its stiffness acts on from the last step, ũⁿ
/// (eq. 13), per velocity unknown (empty without a moving wall).
fn wall_terms(system: &FlowSystem, old: &State, step: &TimeStep) -> (WallWeights, Vec<f64>) {
    let moving = system.solid.is_some() && step.is_transient();
    match (&step.integrator, moving) {
        (Some(i), true) => (
            WallWeights::of(step),
            (0..system.dofs.n_velocity())
                .map(|k| {
                    i.wall.stiffness_history(
                        old.displacement[k],
                        old.solution[k],
                        old.wall_acceleration[k],
                        i.dt,
                    )
                })
                .collect(),
        ),
        _ => (WallWeights::STATIC, Vec::new()),
    }
}

impl Nonlinear {
    pub fn new(
        system: &FlowSystem,
        settings: SolverSettings,
        linear: (Box<dyn LinearSolver>, &'static str),
        modes: HeldModes,
        motion: Option<MeshMotion>,
    ) -> Nonlinear {
        Nonlinear {
            settings,
            linear: linear.0,
            linear_name: linear.1,
            modes,
            motion,
            values: vec![0.0; system.pattern.nnz()],
            rhs: vec![0.0; system.n_dofs()],
            shape: Vec::new(),
        }
    }

    /// The fluid mesh's motion, for a flexible wall.
    pub(crate) fn motion(&self) -> Option<&MeshMotion> {
        self.motion.as_ref()
    }

    /// Solve `step` from the last state `old` under the conditions of its time, `imposed`.
    pub fn solve(
        &mut self,
        system: &FlowSystem,
        mut imposed: Imposed,
        old: &State,
        step: &TimeStep,
    ) -> Result<Converged, Diverged> {
        let settings = self.settings;
        let weights = Weights::of(step);
        let moving = system.solid.is_some() && step.is_transient();
        let mut x = old.solution.clone();
        let mut history: Vec<IterationRecord> = Vec::new();
        let mut record = StepRecord::new(step.step, step.time, self.linear_name);
        let (wall_weights, wall_history) = wall_terms(system, old, step);
        let mut geometry = Geometry::of(old);
        // The iterate starts on the step's conditions and on the held modes.
        for &(d, v) in &imposed.values {
            x[d] = v;
        }
        self.modes.start(&mut x, &old.solution, &mut imposed);
        // Per held mode, the response z_j of the linear system to a unit amplitude, with the
        // other unknowns free: made at the step's first matrix, brought to each later one, and
        // made anew when the matrix changes kind.
        let mut responses: Vec<Vec<f64>> = Vec::new();
        let response_tolerance = match system.solid {
            Some(_) => ETA_MAX.max(settings.linear_tolerance),
            None => settings.linear_tolerance,
        };
        let mut r = vec![0.0; x.len()];
        let fail = |why: String, history: &[IterationRecord]| {
            let trail: Vec<String> = history
                .iter()
                .map(|h| format!("{:.2e}", h.residual))
                .collect();
            let message = match trail.is_empty() {
                true => why,
                false => format!("{why} (residuals {})", trail.join(", ")),
            };
            Err(Diverged {
                message,
                history: history.to_vec(),
            })
        };
        // On a moving mesh Picard is a fixed point of the geometry too, and Newton (27) wins
        // from the first iteration.
        let mut newton = settings.newton && moving;
        for k in 0..=settings.max_nonlinear {
            let t0 = Instant::now();
            if let (Some(i), true) = (&step.integrator, moving) {
                if let Err(why) = self.move_mesh(system, old, &x, i, &mut geometry, &mut record) {
                    return fail(why, &history);
                }
            }
            let data = StepData {
                old: step.is_transient().then_some(old),
                weights,
                wall_weights,
                wall_history: &wall_history,
                mesh_displacement: &geometry.displacement,
                mesh_velocity: &geometry.mesh_velocity,
            };
            let mut kept = self.assemble(system, &imposed, &x, &data, newton);
            if newton && moving {
                self.assemble_shape(system, &x, &data, step);
            }
            record.assembly_seconds += t0.elapsed().as_secs_f64();
            let (res, b_norm) = self.residual(system, &imposed.fixed, &kept, &x, &mut r);
            if k == 0 {
                record.first_residual = res;
            }
            record.residual = res;
            history.push(IterationRecord {
                step: step.step,
                iteration: k,
                residual: res,
                linear_iterations: 0,
            });
            if !res.is_finite() {
                return fail("the residual is not a number".into(), &history);
            }
            let target = settings.nonlinear_tolerance * record.first_residual.max(b_norm);
            if res <= target {
                return Ok(Converged {
                    solution: x,
                    displacement: geometry.displacement,
                    record,
                    history,
                });
            }
            if res > GROWTH_LIMIT * record.first_residual {
                let growth = res / record.first_residual;
                return fail(format!("the residual grew by {growth:.1e}"), &history);
            }
            if k == settings.max_nonlinear {
                return fail(
                    format!(
                        "no convergence to {:e} in {} nonlinear iterations",
                        settings.nonlinear_tolerance, settings.max_nonlinear
                    ),
                    &history,
                );
            }
            if settings.newton && !newton && res < NEWTON_SWITCH * record.first_residual {
                // Reassemble Newton's matrix at this iterate (the residual is the same).
                newton = true;
                let t0 = Instant::now();
                // (Only on a fixed mesh: a moving one starts on Newton.)
                kept = self.assemble(system, &imposed, &x, &data, true);
                record.assembly_seconds += t0.elapsed().as_secs_f64();
                responses.clear();
            }
            let t0 = Instant::now();
            let tolerance = if system.solid.is_some() {
                let contraction = match history.len() {
                    0 | 1 => 1.0,
                    k => res / history[k - 2].residual,
                };
                inexact(&settings, contraction, target / res)
            } else {
                settings.linear_tolerance
            };
            let coupling = (newton && moving)
                .then(|| mesh_coupling(&self.shape, self.motion.as_ref(), system, &imposed, step));
            let correction = correction(
                self.linear.as_mut(),
                &self.modes,
                (&system.pattern, &self.values),
                coupling.as_ref(),
                &imposed.fixed,
                &kept,
                &mut responses,
                &r,
                (tolerance, response_tolerance),
            );
            if let Some(c) = &coupling {
                record.mesh_linear_iterations += c.solves.load(Ordering::Relaxed);
            }
            let (dx, linear_iterations) = match correction {
                Ok(c) => c,
                Err(why) => return fail(why, &history),
            };
            record.solve_seconds += t0.elapsed().as_secs_f64();
            record.nonlinear_iterations += 1;
            record.linear_iterations += linear_iterations;
            history.last_mut().expect("pushed").linear_iterations = linear_iterations;
            for (xi, d) in x.iter_mut().zip(&dx) {
                *xi += d;
            }
        }
        unreachable!("the loop returns at its last iteration")
    }

    /// The residual r(x) = b − A x of `step` at the iterate `x` on the free rows (the mesh
    /// moved to where `x` puts the wall), and Newton's product J δ with `direction` (eq. 27
    /// with a moving wall, eq. 23 without): what a finite-difference check of Newton's matrix
    /// compares, r(x + εδ) − r(x − εδ) ≈ −2ε J δ. The held modes' equations are left out.
    pub fn linearisation(
        &mut self,
        system: &FlowSystem,
        imposed: &Imposed,
        old: &State,
        step: &TimeStep,
        x: &[f64],
        direction: &[f64],
    ) -> Result<Linearisation, String> {
        let (wall_weights, wall_history) = wall_terms(system, old, step);
        let mut geometry = Geometry::of(old);
        let mut record = StepRecord::new(step.step, step.time, self.linear_name);
        let moving = system.solid.is_some() && step.is_transient();
        if let (Some(i), true) = (&step.integrator, moving) {
            self.move_mesh(system, old, x, i, &mut geometry, &mut record)?;
        }
        let data = StepData {
            old: step.is_transient().then_some(old),
            weights: Weights::of(step),
            wall_weights,
            wall_history: &wall_history,
            mesh_displacement: &geometry.displacement,
            mesh_velocity: &geometry.mesh_velocity,
        };
        self.assemble(system, imposed, x, &data, true);
        let mut r = vec![0.0; x.len()];
        self.residual(system, &imposed.fixed, &[], x, &mut r);
        let mut product = vec![0.0; x.len()];
        system.pattern.mul(&self.values, direction, &mut product);
        if moving {
            self.assemble_shape(system, x, &data, step);
            let coupling = mesh_coupling(&self.shape, self.motion.as_ref(), system, imposed, step);
            coupling.add_product(direction, &mut product);
        }
        Ok(Linearisation {
            iterate: x.to_vec(),
            residual: r,
            product,
        })
    }

    /// Move the wall to where the iterate `x` puts it (eq. 11) and the fluid mesh after it
    /// (the extension, eq. 16), with the mesh velocity (u − uⁿ)/Δt on the fluid's nodes (eq. 17).
    fn move_mesh(
        &mut self,
        system: &FlowSystem,
        old: &State,
        x: &[f64],
        integrator: &crate::time::Integrator,
        geometry: &mut Geometry,
        record: &mut StepRecord,
    ) -> Result<(), String> {
        let (wall, dt): (&GeneralizedAlpha, f64) = (&integrator.wall, integrator.dt);
        let Geometry {
            displacement,
            mesh_velocity,
        } = geometry;
        for i in 0..displacement.len() {
            if system.wall_node[i / 3] {
                displacement[i] = wall.displacement(
                    old.displacement[i],
                    x[i],
                    old.solution[i],
                    old.wall_acceleration[i],
                    dt,
                );
            }
        }
        let motion = self.motion.as_ref().expect("a flexible run moves its mesh");
        motion.extend(displacement);
        record.mesh_linear_iterations += 1;
        crate::motion::mesh_velocity(
            &system.fluid_node,
            displacement,
            &old.displacement,
            dt,
            mesh_velocity,
        );
        let (jmin, cell) = system.min_jacobian(displacement);
        record.min_jacobian = jmin;
        record.min_jacobian_cell = cell;
        record.interface_iterations += 1;
        if jmin <= 0.0 {
            return Err(format!("fluid element {cell} of mesh.vtu is inverted by the wall's motion (det J/det J_ref = {jmin:.3})"));
        }
        Ok(())
    }

    /// Assemble at the iterate (Newton's matrix with `newton`, Oseen's otherwise), add the
    /// loads and impose the conditions, keeping first what the held modes need of their rows.
    fn assemble(
        &mut self,
        system: &FlowSystem,
        imposed: &Imposed,
        x: &[f64],
        data: &StepData,
        newton: bool,
    ) -> Vec<ModeRows> {
        let (values, rhs) = (&mut self.values, &mut self.rhs);
        system.assemble(x, data, newton, values, rhs);
        system.add_loads(imposed, rhs);
        let kept = self.modes.keep_rows(&system.pattern, values, rhs, x);
        system.fix_rows(imposed, values, rhs);
        kept
    }

    /// The residual r = b − A x on the free rows (0 on the imposed ones) into `r`, its norm
    /// with the held modes' equations, and ‖b‖ on the free rows.
    fn residual(
        &self,
        system: &FlowSystem,
        fixed: &[bool],
        kept: &[ModeRows],
        x: &[f64],
        r: &mut [f64],
    ) -> (f64, f64) {
        system.pattern.mul(&self.values, x, r);
        let owned = system.distribution.as_ref().map(|p| &p.owned);
        let (mut res, mut b_norm) = (0.0, 0.0);
        for d in 0..r.len() {
            // A distributed system's rank sums its own rows; the others are its neighbours'.
            let free = !fixed[d] && owned.is_none_or(|o| o[d]);
            r[d] = if free { self.rhs[d] - r[d] } else { 0.0 };
            res += r[d] * r[d];
            if free {
                b_norm += self.rhs[d] * self.rhs[d];
            }
        }
        if let Some(p) = &system.distribution {
            let mut sums = [res, b_norm];
            (p.sum)(&mut sums);
            [res, b_norm] = sums;
        }
        // The held modes' residuals are whole already (HeldModes::keep_rows).
        res += kept.iter().map(|k| k.residual * k.residual).sum::<f64>();
        (f64::sqrt(res), f64::sqrt(b_norm))
    }

    /// C of eq. (27) at the iterate, where `data` puts the mesh.
    fn assemble_shape(&mut self, system: &FlowSystem, x: &[f64], data: &StepData, step: &TimeStep) {
        let inverse_dt = step.integrator.as_ref().map_or(0.0, |i| 1.0 / i.dt);
        self.shape.resize(system.pattern.nnz(), 0.0);
        system.assemble_shape(x, data, inverse_dt, &mut self.shape);
    }
}

/// J − A of eq. (27) from C (`shape`, as last assembled) and the mesh's `motion`.
fn mesh_coupling<'a>(
    shape: &'a [f64],
    motion: Option<&'a MeshMotion>,
    system: &'a FlowSystem,
    imposed: &'a Imposed,
    step: &TimeStep,
) -> MeshCoupling<'a> {
    MeshCoupling {
        pattern: &system.pattern,
        shape,
        motion: motion.expect("a flexible run moves its mesh"),
        wall_rate: step
            .integrator
            .as_ref()
            .map_or(0.0, |i| i.dt * i.wall.beta / i.wall.gamma),
        n_velocity: system.dofs.n_velocity(),
        fixed: &imposed.fixed,
        solves: AtomicUsize::new(0),
    }
}

/// The correction δx of the iterate: J δx = r to the relative residual `tolerance.0`, J the
/// `matrix` plus the mesh motion's `coupling` while Newton runs on a moving mesh, plus the held
/// modes' responses scaled to satisfy their equations; and the linear iterations. The
/// responses are solved to `tolerance.1` at a step's first matrix and brought to each later
/// one's (`RESPONSE_UPDATE`): they set the held amplitudes, so an error in them, or a response of
/// another matrix, would bound Newton's convergence.
#[allow(clippy::too_many_arguments)]
fn correction(
    linear: &mut dyn LinearSolver,
    modes: &HeldModes,
    matrix: (&SparsityPattern, &[f64]),
    coupling: Option<&MeshCoupling>,
    fixed: &[bool],
    kept: &[ModeRows],
    responses: &mut Vec<Vec<f64>>,
    r: &[f64],
    tolerance: (f64, f64),
) -> Result<(Vec<f64>, usize), String> {
    let (pattern, values) = matrix;
    linear.set_tolerance(tolerance.0);
    let mut dx = match coupling {
        Some(c) => linear.solve_coupled(pattern, values, c, r),
        None => linear.solve(pattern, values, r),
    }
    .map_err(|e| e.to_string())?;
    let mut iterations = linear.iterations();
    if !modes.is_empty() {
        if responses.is_empty() {
            let (z, its) =
                modes.responses(pattern, values, coupling, fixed, linear, tolerance.1)?;
            *responses = z;
            iterations += its;
        } else {
            iterations += modes.update_responses(
                pattern,
                values,
                coupling,
                fixed,
                linear,
                RESPONSE_UPDATE,
                responses,
            )?;
        }
        let da = modes.amplitude_update(pattern, kept, coupling, responses, &dx)?;
        HeldModes::add_responses(responses, &da, &mut dx);
    }
    Ok((dx, iterations))
}

/// The relative residual to which a step's later iterations bring the held modes' responses
/// of its first matrix (`HeldModes::update_responses`): the defect they start from is already
/// ~1e-4 of a fresh response's right-hand side, and 1e-2 of it took 49–112 FGMRES iterations a
/// step against 56–131 at 1e-4 on the coarse flexible carotid, for the same Newton iterations.
const RESPONSE_UPDATE: f64 = 1e-2;

/// The loosest relative residual of a flexible step's linear solves (η_max of eq. 25), and the
/// one its held modes' responses are solved to. Not 10⁻²: on the split (eq. 28), which stops
/// where it is told to, the coarse carotid's first steps took 4–8 Newton iterations at 10⁻²,
/// 3–5 at 10⁻⁴ (docs/fsi.md).
const ETA_MAX: f64 = 1e-4;

/// The linear solves' tolerance for an inexact Newton step, eq. (25) (Eisenstat & Walker, SIAM J. Sci.
/// Comput. 17, 1996): A δx = r is solved only to the relative residual
/// η = clamp(0.1 max(ρ, r_target/r), η_min, η_max), with ρ = r_k/r_{k−1} the contraction the
/// iteration shows and r_target/r how far it is from the step's target. A solve more exact than
/// a tenth of what the nonlinear iteration gains per step is wasted, and so is one that brings
/// the residual further than a decade below the target; the step's test on the full residual
/// still decides. Used with a wall, where every FGMRES iteration applies the wall's factors and
/// an extension solve (27). Not on rigid walls: there the continuity rows would be
/// solved only to the step's tolerance, and the transient tube's net outflow grows from below
/// 1e-8 of the inflow (its test's bound) to 2.4e-7.
fn inexact(settings: &SolverSettings, contraction: f64, to_target: f64) -> f64 {
    let eta = 0.1 * contraction.max(to_target);
    eta.min(ETA_MAX).max(settings.linear_tolerance)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fluid::Fluid;
    use crate::test_support::cube;
    use linalg::DirectLu;
    use pipeline::case::{LinearMethod, Stabilisation};

    /// ρ = 1, μ = 0.01: Re ≈ 100 on the unit cube, where convection makes the steady problem
    /// nonlinear enough for Picard's and Newton's rates to differ.
    const CONVECTIVE: Fluid = Fluid {
        density: 1.0,
        viscosity: 0.01,
    };

    /// The unit cube's steady problem (`test_support::cube`, 3³ cubes, 1,093 unknowns) at
    /// Re ≈ 100, solved from rest to 1e-12 of its first residual: Newton taking over from
    /// Picard with `newton`, Picard throughout without. The linear solves are direct, so that
    /// each rate is the iteration's own.
    fn solve(
        stabilisation: Stabilisation,
        newton: bool,
        max_nonlinear: usize,
    ) -> Result<Converged, Diverged> {
        let mesh = fem::cube::unit_cube(3);
        let system = FlowSystem::new(&mesh, CONVECTIVE, None);
        let settings = SolverSettings {
            nonlinear_tolerance: 1e-12,
            max_nonlinear,
            newton,
            linear: LinearMethod::Direct,
            linear_tolerance: 1e-12,
            stabilisation,
        };
        let linear: Box<dyn LinearSolver> = Box::new(DirectLu::default());
        let modes = HeldModes::from_modes(Vec::new());
        let mut nonlinear = Nonlinear::new(&system, settings, (linear, "direct"), modes, None);
        let old = State::rest(system.n_dofs(), system.dofs.n_velocity(), false);
        let step = TimeStep::steady(1, stabilisation);
        nonlinear.solve(&system, cube::imposed(&system), &old, &step)
    }

    /// [`solve`] in at most 60 iterations.
    fn converged(stabilisation: Stabilisation, newton: bool) -> Converged {
        solve(stabilisation, newton, 60).unwrap_or_else(|d| panic!("{}", d.message))
    }

    /// The residuals of a history relative to its first.
    fn relative(history: &[IterationRecord]) -> Vec<f64> {
        history
            .iter()
            .map(|h| h.residual / history[0].residual)
            .collect()
    }

    fn printed(r: &[f64]) -> String {
        let r: Vec<String> = r.iter().map(|r| format!("{r:.2e}")).collect();
        r.join(", ")
    }

    /// Newton's iteration (eq. 23) takes over at the first residual below `NEWTON_SWITCH` of
    /// the step's first and converges quadratically from there under each stabilisation (its
    /// derivative carries the upwind weight's and SUPG's τ): the relative residuals meet
    /// ρ_{k+1} ≤ 2 ρ_k² while above round-off (1e-12). Measured: ρ_{k+1}/ρ_k² 0.38 and 0.20
    /// (upwind), 0.76, 0.66 and 0.67 (SUPG), 0.19 and 0.75 (none), in 6, 7 and 6 iterations. A
    /// term missing from Newton's matrix leaves the rate linear, and ρ_{k+1}/ρ_k² then grows as
    /// ρ_k falls.
    #[test]
    fn newton_converges_quadratically_once_it_takes_over() {
        for stabilisation in [
            Stabilisation::Upwind,
            Stabilisation::Supg,
            Stabilisation::Galerkin,
        ] {
            let r = relative(&converged(stabilisation, true).history);
            let switch = r.iter().position(|&r| r < NEWTON_SWITCH).unwrap();
            let quadratic: Vec<f64> = (switch..r.len() - 1)
                .filter(|&k| r[k + 1] > 1e-12)
                .map(|k| r[k + 1] / (r[k] * r[k]))
                .collect();
            println!(
                "{}: {} iterations, Newton's from iteration {switch}; relative residuals {}; ρ_k+1/ρ_k² {}",
                stabilisation.name(),
                r.len() - 1,
                printed(&r),
                printed(&quadratic)
            );
            assert!(
                quadratic.len() >= 2,
                "{}: too few Newton steps to tell",
                stabilisation.name()
            );
            assert!(
                quadratic.iter().all(|&c| c <= 2.0),
                "{}: not quadratic: ρ_k+1/ρ_k² {}",
                stabilisation.name(),
                printed(&quadratic)
            );
        }
    }

    /// Picard's iteration (Oseen's matrix at the last iterate) converges linearly: after its
    /// first two iterations each contracts the residual by a factor between 0.1 and 0.9
    /// (measured 0.21–0.67, upwind). It is Newton's iteration until Newton takes over (the same
    /// residuals, bit for bit), and both reach the same solution (within 1e-9; measured
    /// 1.2e-13), Newton in under a third of Picard's iterations (measured 6 against 31).
    #[test]
    fn picard_converges_linearly_to_newtons_solution() {
        let picard = converged(Stabilisation::Upwind, false);
        let newton = converged(Stabilisation::Upwind, true);
        let (p, n) = (relative(&picard.history), relative(&newton.history));
        let rates: Vec<f64> = p.windows(2).skip(2).map(|w| w[1] / w[0]).collect();
        let switch = n.iter().position(|&r| r < NEWTON_SWITCH).unwrap();
        let diff: f64 = picard
            .solution
            .iter()
            .zip(&newton.solution)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
        let size = newton.solution.iter().map(|a| a * a).sum::<f64>().sqrt();
        println!(
            "Picard: {} iterations, rates {}; Newton: {} iterations; solutions differ by {:.1e} of their size",
            p.len() - 1,
            printed(&rates),
            n.len() - 1,
            diff / size
        );
        assert!(
            rates.iter().all(|&c| (0.1..=0.9).contains(&c)),
            "not linear: rates {}",
            printed(&rates)
        );
        assert_eq!(
            p[..=switch],
            n[..=switch],
            "the iterations part before the switch"
        );
        assert!(
            3 * (n.len() - 1) < p.len() - 1,
            "Newton {} against Picard {} iterations",
            n.len() - 1,
            p.len() - 1
        );
        assert!(
            diff <= 1e-9 * size,
            "the solutions differ by {:.1e}",
            diff / size
        );
    }

    /// A step that runs out of iterations stops as diverged, saying so with its residuals: one
    /// per iteration tried, the first included.
    #[test]
    fn a_step_out_of_iterations_stops_with_its_residuals() {
        let Err(d) = solve(Stabilisation::Upwind, false, 3) else {
            panic!("Picard converged to 1e-12 in 3 iterations");
        };
        println!("{}", d.message);
        assert_eq!(d.history.len(), 4);
        let trail: Vec<String> = d
            .history
            .iter()
            .map(|h| format!("{:.2e}", h.residual))
            .collect();
        assert_eq!(
            d.message,
            format!(
                "no convergence to 1e-12 in 3 nonlinear iterations (residuals {})",
                trail.join(", ")
            )
        );
    }
}
