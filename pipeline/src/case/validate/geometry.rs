//! `[geometry.tube]`, `[geometry.carotid]` and `[geometry.surface]`: dimensions in range, a
//! body gmsh can build, and openings a case can name.

use super::{field, in_range, Fault};
use crate::case::{Carotid, Surface, Tube};

/// The tube: D from 0.1 mm to 1 m, 1 to 100 diameters long, a wall thinner than the radius.
pub(super) fn tube(t: &Tube) -> Result<(), Fault> {
    in_range("geometry.tube.diameter", t.diameter, 1e-4, 1.0, "m")?;
    in_range(
        "geometry.tube.length",
        t.length,
        t.diameter,
        100.0 * t.diameter,
        "m (1 to 100 diameters)",
    )?;
    if t.wall_thickness.is_nan() || t.wall_thickness <= 0.0 {
        return Err(field(
            "geometry.tube.wall_thickness",
            format!("{} must be positive", t.wall_thickness),
        ));
    }
    if t.wall_thickness >= 0.5 * t.diameter {
        return Err(field(
            "geometry.tube.wall_thickness",
            format!(
                "{} m is not less than the lumen radius {} m",
                t.wall_thickness,
                0.5 * t.diameter
            ),
        ));
    }
    Ok(())
}

/// The carotid: each proportion of D in its range, and a bend wider than the wall around it.
pub(super) fn carotid(c: &Carotid) -> Result<(), Fault> {
    let p = "geometry.carotid.";
    let f = |n: &str| format!("{p}{n}");
    in_range(&f("cca_diameter"), c.cca_diameter, 1e-4, 0.1, "m")?;
    for (n, v) in [
        ("ica_diameter", c.ica_diameter),
        ("eca_diameter", c.eca_diameter),
    ] {
        if v.is_nan() || v <= 0.0 {
            return Err(field(&f(n), format!("{v} must be positive (× D)")));
        }
        if v >= 1.0 {
            return Err(field(
                &f(n),
                format!("{v} × D is not narrower than the CCA; expected a branch below 1.0 × D"),
            ));
        }
        in_range(&f(n), v, 0.2, 1.0, "× D")?;
    }
    if c.sinus_diameter < c.ica_diameter || c.sinus_diameter > 1.5 {
        return Err(field(
            &f("sinus_diameter"),
            format!(
                "{} × D is out of range; expected from the ICA diameter ({}) to 1.5 × D",
                c.sinus_diameter, c.ica_diameter
            ),
        ));
    }
    in_range(&f("sinus_position"), c.sinus_position, 0.5, 4.0, "× D")?;
    in_range(&f("sinus_taper"), c.sinus_taper, 0.5, 6.0, "× D")?;
    for (n, v) in [("ica_angle", c.ica_angle), ("eca_angle", c.eca_angle)] {
        in_range(&f(n), v, 10.0, 60.0, "degrees from the CCA axis")?;
    }
    in_range(&f("cca_length"), c.cca_length, 2.0, 50.0, "× D")?;
    let ica_min = c.sinus_position + c.sinus_taper + 1.0;
    in_range(
        &f("ica_length"),
        c.ica_length,
        ica_min,
        100.0,
        "× D (past the end of the sinus)",
    )?;
    in_range(&f("eca_length"), c.eca_length, 3.0, 100.0, "× D")?;
    in_range(&f("apex_radius"), c.apex_radius, 0.02, 0.4, "× D")?;
    in_range(&f("bend_radius"), c.bend_radius, 0.2, 5.0, "× D")?;
    let t = c.wall_thickness_ratio;
    if t.is_nan() || t <= 0.0 {
        return Err(field(
            &f("wall_thickness_ratio"),
            format!("{t} must be positive"),
        ));
    }
    if t >= 0.5 {
        return Err(field(
            &f("wall_thickness_ratio"),
            format!("{t} × the local diameter is not less than the radius; expected below 0.5"),
        ));
    }
    in_range(
        &f("wall_thickness_ratio"),
        t,
        0.01,
        0.5,
        "× the local lumen diameter",
    )?;
    // The loft's sections are normal to the axis: on the bend's inner side they cross once the
    // wall's outer radius exceeds the bend's (gmsh was seen to hang on such a body). The outer
    // radius at the end of the arc, with the sinus's smoothstep swelling already begun there.
    let half = c.bend_radius * (0.5 * c.ica_angle.to_radians()).tan();
    let u = (half / c.sinus_position).clamp(0.0, 1.0);
    let swell = u * u * (3.0 - 2.0 * u);
    let outer = (1.0 + 2.0 * t) * 0.5 * (1.0 + (c.sinus_diameter - 1.0) * swell);
    if c.bend_radius <= outer {
        return Err(field(
            &f("bend_radius"),
            format!(
                "{} × D is not wider than the wall's outer radius there ({outer:.3} × D): the \
                 sections would cross on the bend's inner side; expected above {outer:.3} × D",
                c.bend_radius
            ),
        ));
    }
    Ok(())
}

/// A surface: a file the reader knows by its extension, an outlet at least, names a boundary
/// condition can use, finite points, one wall thickness and tolerances in range.
pub(super) fn surface(s: &Surface) -> Result<(), Fault> {
    let p = "geometry.surface.";
    let f = |n: &str| format!("{p}{n}");
    let ext = s
        .file
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase());
    if !matches!(ext.as_deref(), Some("stl" | "vtp" | "vtk")) {
        return Err(field(
            &f("file"),
            format!("'{}' must end in .stl, .vtp or .vtk", s.file.display()),
        ));
    }
    if s.outlets.is_empty() {
        return Err(field(&f("outlets"), "expected at least one outlet".into()));
    }
    if s.inlet.iter().any(|x| !x.is_finite()) {
        return Err(field(
            &f("inlet"),
            format!("{:?} must be a finite point", s.inlet),
        ));
    }
    for (name, point) in &s.outlets {
        let key = f(&format!("outlets.{name}"));
        let word = !name.is_empty()
            && name
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
        if !word || name == "inlet" || name.ends_with("_ring") {
            return Err(field(
                &key,
                format!(
                    "'{name}' must use only lower-case letters, digits and '_', be other than \
                     'inlet' and not end in '_ring'"
                ),
            ));
        }
        if point.iter().any(|x| !x.is_finite()) {
            return Err(field(&key, format!("{point:?} must be a finite point")));
        }
    }
    match (s.wall_thickness, s.wall_thickness_ratio) {
        (Some(h), None) => in_range(&f("wall_thickness"), h, 1e-6, 0.1, "m")?,
        (None, Some(r)) => in_range(
            &f("wall_thickness_ratio"),
            r,
            0.01,
            0.4,
            "(× the local lumen diameter)",
        )?,
        _ => {
            return Err(field(
                &f("wall_thickness"),
                "give one of wall_thickness [m] and wall_thickness_ratio".into(),
            ))
        }
    }
    in_range(
        &f("planarity"),
        s.planarity,
        1e-4,
        0.5,
        "(× the opening's radius)",
    )?;
    in_range(&f("reach"), s.reach, 0.01, 10.0, "(× the opening's radius)")?;
    for (name, at) in &s.sections {
        let key = f(&format!("sections.{name}"));
        let finite = |v: &[f64; 3]| v.iter().all(|x| x.is_finite());
        match (&at.centerline, at.distance, at.origin, at.normal) {
            (Some(line), Some(distance), None, None) => {
                if !s.outlets.contains_key(line) {
                    return Err(field(
                        &format!("{key}.centerline"),
                        format!(
                            "'{line}' must name an outlet (the centreline from the inlet to it)"
                        ),
                    ));
                }
                if !distance.is_finite() || distance < 0.0 {
                    return Err(field(
                        &format!("{key}.distance"),
                        format!("{distance} must be a distance from the inlet, 0 or more"),
                    ));
                }
            }
            (None, None, Some(origin), Some(normal)) => {
                if !finite(&origin) {
                    return Err(field(
                        &format!("{key}.origin"),
                        format!("{origin:?} must be a finite point"),
                    ));
                }
                if !finite(&normal) || normal.iter().all(|&x| x == 0.0) {
                    return Err(field(
                        &format!("{key}.normal"),
                        format!("{normal:?} must be a finite, nonzero direction"),
                    ));
                }
            }
            _ => {
                return Err(field(
                    &key,
                    "must be either { centerline = OUTLET, distance = D } or \
                     { origin = [x, y, z], normal = [x, y, z] }"
                        .to_string(),
                ))
            }
        }
        if let Some(e) = at.in_plane {
            let n = at.normal.unwrap_or([0.0; 3]);
            let along = (e[0] * n[0] + e[1] * n[1] + e[2] * n[2]).abs();
            let (ne, nn) = (
                e.iter().map(|x| x * x).sum::<f64>().sqrt(),
                n.iter().map(|x| x * x).sum::<f64>().sqrt(),
            );
            if !finite(&e) || ne == 0.0 || (nn > 0.0 && along > 0.99 * ne * nn) {
                return Err(field(
                    &format!("{key}.in_plane"),
                    format!("{e:?} must be a finite direction not along the normal"),
                ));
            }
        }
        if let Some(r) = at.radius {
            if !(r.is_finite() && r > 0.0) {
                return Err(field(
                    &format!("{key}.radius"),
                    format!("{r} must be a positive length"),
                ));
            }
        }
    }
    for (name, z) in &s.refine {
        let key = f(&format!("refine.{name}"));
        if z.center.iter().any(|x| !x.is_finite()) {
            return Err(field(
                &format!("{key}.center"),
                format!("{:?} must be a finite point", z.center),
            ));
        }
        if !(z.radius.is_finite() && z.radius > 0.0) {
            return Err(field(
                &format!("{key}.radius"),
                format!("{} must be a positive length", z.radius),
            ));
        }
        in_range(
            &format!("{key}.size"),
            z.size,
            0.05,
            1.0,
            "(× the profile's size)",
        )?;
    }
    for (name, point) in &s.sites {
        if point.iter().any(|x| !x.is_finite()) {
            return Err(field(
                &f(&format!("sites.{name}")),
                format!("{point:?} must be a finite point"),
            ));
        }
    }
    let e = &s.flow_extensions;
    in_range(&f("flow_extensions.inlet"), e.inlet, 0.0, 50.0, "diameters")?;
    in_range(
        &f("flow_extensions.outlets"),
        e.outlets,
        0.0,
        50.0,
        "diameters",
    )?;
    if let Some(c) = &s.caps {
        in_range(&f("caps.flat"), c.flat, 0.01, 30.0, "degrees")?;
        in_range(
            &f("caps.rim"),
            c.rim,
            c.flat,
            90.0,
            "degrees (at least caps.flat)",
        )?;
    }
    Ok(())
}
