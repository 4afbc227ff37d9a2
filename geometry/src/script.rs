//! Writing gmsh `.geo` statements for the OpenCASCADE kernel.

use std::fmt::Write;

/// A `.geo` script under construction, with its own tag counter so that entities created
/// here never collide.
pub struct Script {
    pub text: String,
    next: u32,
}

impl Script {
    pub fn new(title: &str) -> Script {
        let mut text = String::new();
        writeln!(
            text,
            "// {title}\n// Written by the geometry stage; units are metres."
        )
        .unwrap();
        writeln!(text, "SetFactory(\"OpenCASCADE\");").unwrap();
        // Tolerances relative to the model's size are set by the caller.
        Script { text, next: 1 }
    }

    /// A fresh script variable holding a new entity tag of the given kind (`newv` for volumes,
    /// `newc` for curves, `newll` for curve loops): gmsh picks tags that OpenCASCADE's own
    /// entities do not already use.
    pub fn tag(&mut self, kind: &str) -> String {
        let t = format!("t{}", self.next);
        self.next += 1;
        self.line(format!("{t} = {kind};"));
        t
    }

    pub fn line(&mut self, s: impl AsRef<str>) {
        self.text.push_str(s.as_ref());
        self.text.push('\n');
    }

    /// A cylinder from `base` along `axis` (its length is the cylinder's), returning its tag.
    pub fn cylinder(&mut self, base: [f64; 3], axis: [f64; 3], r: f64) -> String {
        let t = self.tag("newv");
        self.line(format!(
            "Cylinder({t}) = {{{}, {}, {}, {}, {}, {}, {}}};",
            g(base[0]),
            g(base[1]),
            g(base[2]),
            g(axis[0]),
            g(axis[1]),
            g(axis[2]),
            g(r)
        ));
        t
    }

    /// A circle of radius `r` centred at `c`, normal to the in-plane (z = 0) unit direction
    /// `dir`, as a curve loop; returns the loop's tag.
    pub fn section_loop(&mut self, c: [f64; 3], dir: [f64; 2], r: f64) -> String {
        let t = self.tag("newc");
        // gmsh 4.8's Circle lies in z = const; turn its normal from z to x, then to `dir`.
        self.line(format!("Circle({t}) = {{0, 0, 0, {}}};", g(r)));
        self.line(format!(
            "Rotate {{{{0, 1, 0}}, {{0, 0, 0}}, Pi/2}} {{ Curve{{{t}}}; }}"
        ));
        let angle = dir[1].atan2(dir[0]);
        if angle != 0.0 {
            self.line(format!(
                "Rotate {{{{0, 0, 1}}, {{0, 0, 0}}, {}}} {{ Curve{{{t}}}; }}",
                g(angle)
            ));
        }
        self.line(format!(
            "Translate {{{}, {}, {}}} {{ Curve{{{t}}}; }}",
            g(c[0]),
            g(c[1]),
            g(c[2])
        ));
        let l = self.tag("newll");
        self.line(format!("Curve Loop({l}) = {{{t}}};"));
        l
    }
}

/// A number as gmsh reads it back exactly.
pub fn g(v: f64) -> String {
    format!("{v:e}")
}
