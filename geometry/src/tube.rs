//! The straight flexible tube of the validation case (the paper's Sec. 3), along +x from x = 0.

use crate::script::Script;
use crate::Model;
use pipeline::case::Tube;
use pipeline::sidecar::{Centerline, Nominal, Opening, Section, Sidecar};
use std::f64::consts::PI;

pub fn model(t: &Tube) -> Model {
    let r = 0.5 * t.diameter;
    let ro = r + t.wall_thickness;
    let l = t.length;
    let mut s = Script::new(&format!(
        "Straight tube: D = {} m, L = {} m, wall {} m",
        t.diameter, l, t.wall_thickness
    ));
    let outer = s.cylinder([0.0; 3], [l, 0.0, 0.0], ro);
    let lumen = s.cylinder([0.0; 3], [l, 0.0, 0.0], r);
    // Fragmenting the outer body by the lumen leaves the fluid and the wall sharing Γ.
    s.line(format!(
        "BooleanFragments{{ Volume{{{outer}}}; Delete; }}{{ Volume{{{lumen}}}; Delete; }}"
    ));
    let sidecar = Sidecar {
        kind: "tube".into(),
        reference_diameter: t.diameter,
        openings: vec![
            Opening {
                name: "inlet".into(),
                center: [0.0; 3],
                normal: [-1.0, 0.0, 0.0],
                lumen_radius: r,
                outer_radius: ro,
            },
            Opening {
                name: "outlet".into(),
                center: [l, 0.0, 0.0],
                normal: [1.0, 0.0, 0.0],
                lumen_radius: r,
                outer_radius: ro,
            },
        ],
        centerlines: vec![Centerline {
            name: "tube".into(),
            points: vec![[0.0; 3], [l, 0.0, 0.0]],
            radii: vec![r, r],
        }],
        apex: None,
        sections: vec![Section {
            name: "mid".into(),
            origin: [0.5 * l, 0.0, 0.0],
            normal: [1.0, 0.0, 0.0],
            in_plane: [0.0, 1.0, 0.0],
            lumen_radius: r,
        }],
        refinements: vec![],
        sites: vec![],
        nominal: Nominal {
            fluid_volume: Some(PI * r * r * l),
            wall_volume: Some(PI * (ro * ro - r * r) * l),
            lumen_area: Some(2.0 * PI * r * l),
        },
    };
    Model {
        body: crate::Body::Cad(s.text),
        sidecar,
    }
}
