//! What serde cannot check: ranges, the one geometry, which keys go together, and references
//! between simulations. One function per table of the case file, each returning the first
//! fault as (dotted field, message); the tables are checked in the file's order.

mod boundary;
mod geometry;
mod simulation;

use super::{Case, FluidProperties, Geometry, MeshSettings, Signal};

/// A fault: the dotted path of the field and what was expected.
type Fault = (String, String);

/// The whole case: its name, `[geometry]`, `[mesh]`, `[fluid]` when there are simulations,
/// then each `[simulation.NAME]`.
pub(super) fn case(case: &Case) -> Result<(), Fault> {
    if !case
        .name
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
    {
        return Err(field(
            "name",
            format!("'{}' must use only letters, digits, '-' and '_'", case.name),
        ));
    }
    geometry(&case.geometry)?;
    mesh(&case.mesh, &case.geometry)?;
    if !case.simulation.is_empty() {
        fluid(case.fluid.as_ref())?;
    }
    for (name, sim) in &case.simulation {
        simulation::simulation(case, name, sim)?;
    }
    if let Some(s) = &case.mesh.stokes_layer {
        let pulsatile = case.simulation.get(&s.simulation).is_some_and(|sim| {
            sim.boundary.values().any(|b| {
                b.velocity
                    .as_ref()
                    .is_some_and(|v| matches!(v.flow, Signal::Waveform(_)))
            })
        });
        if !pulsatile {
            return Err(field(
                "mesh.stokes_layer.simulation",
                format!(
                    "'{}' must name a simulation with a flow waveform on an opening",
                    s.simulation
                ),
            ));
        }
    }
    Ok(())
}

/// `[geometry]`: exactly one of the tube, the carotid and a surface, and its dimensions.
fn geometry(g: &Geometry) -> Result<(), Fault> {
    let given: Vec<&str> = [
        ("[geometry.tube]", g.tube.is_some()),
        ("[geometry.carotid]", g.carotid.is_some()),
        ("[geometry.surface]", g.surface.is_some()),
    ]
    .into_iter()
    .filter_map(|(name, set)| set.then_some(name))
    .collect();
    match (&g.tube, &g.carotid, &g.surface) {
        (Some(t), None, None) => geometry::tube(t),
        (None, Some(c), None) => geometry::carotid(c),
        (None, None, Some(s)) => geometry::surface(s),
        _ if given.is_empty() => Err(field(
            "geometry",
            "expected one of [geometry.tube], [geometry.carotid] or [geometry.surface]".into(),
        )),
        _ => Err(field(
            "geometry",
            format!("expected one geometry, found {}", given.join(" and ")),
        )),
    }
}

/// `[mesh]`: sizes from 0.01 to 2 reference diameters, each for the geometry it applies to.
fn mesh(m: &MeshSettings, geometry: &Geometry) -> Result<(), Fault> {
    for (name, v) in [
        ("mesh.size", m.size),
        ("mesh.apex_size", m.apex_size),
        ("mesh.sinus_size", m.sinus_size),
        ("mesh.lumen_size", m.lumen_size),
    ] {
        if let Some(v) = v {
            in_range(name, v, 0.01, 2.0, "× the reference diameter")?;
        }
    }
    if let Some(r) = m.refinement {
        in_range(
            "mesh.refinement",
            r,
            0.25,
            8.0,
            "(a factor on every size's inverse)",
        )?;
    }
    if geometry.carotid.is_none() && (m.apex_size.is_some() || m.sinus_size.is_some()) {
        return Err(field(
            "mesh.apex_size",
            "apex and sinus sizes apply to the carotid only".into(),
        ));
    }
    if geometry.tube.is_none() && m.lumen_size.is_some() {
        return Err(field(
            "mesh.lumen_size",
            "a lumen size applies to the tube only".into(),
        ));
    }
    if let Some(s) = &m.stokes_layer {
        if geometry.tube.is_none() {
            return Err(field(
                "mesh.stokes_layer",
                "a lumen sized by the Stokes layer applies to the tube only".into(),
            ));
        }
        if m.lumen_size.is_some() {
            return Err(field(
                "mesh.stokes_layer",
                "give either lumen_size or stokes_layer, not both".into(),
            ));
        }
        in_range(
            "mesh.stokes_layer.elements",
            s.elements,
            0.5,
            20.0,
            "elements",
        )?;
    }
    Ok(())
}

/// `[fluid]`, which a case with simulations needs: density and viscosity in range.
fn fluid(fluid: Option<&FluidProperties>) -> Result<(), Fault> {
    let Some(fluid) = fluid else {
        return Err(field(
            "fluid",
            "a case with simulations needs [fluid] density and viscosity".into(),
        ));
    };
    in_range("fluid.density", fluid.density, 1.0, 1e5, "kg/m³")?;
    in_range("fluid.viscosity", fluid.viscosity, 1e-6, 1e3, "Pa·s")?;
    Ok(())
}

fn field(name: &str, message: String) -> Fault {
    (name.to_string(), message)
}

/// `v` is finite and in [lo, hi], or a fault naming the range in `unit`.
fn in_range(name: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<(), Fault> {
    if !v.is_finite() || v < lo || v > hi {
        return Err(field(
            name,
            format!("{v} is out of range; expected {lo} to {hi} {unit}"),
        ));
    }
    Ok(())
}
