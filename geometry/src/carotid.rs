//! A Bharadvaj-style carotid bifurcation in the plane z = 0: the common carotid (CCA) along +x
//! up to the bifurcation point O (the origin), the internal carotid (ICA) turning towards +y
//! through the carotid sinus (bulb), the external carotid (ECA) towards −y. See
//! `docs/geometry.md` for the parameters, their sources, and the construction.
//!
//! Construction of one body (the lumen at scale k = 1, the wall's outer body at k = 1 + 2t with
//! t the wall thickness ratio, so the wall is t × the local lumen diameter thick):
//! - the ICA body: a CCA cylinder, a loft through circular sections along the ICA axis — an arc
//!   of radius `bend_radius` turning the CCA axis into the ICA axis — whose radius r(s) swells
//!   into the sinus and tapers to the ICA, and a straight ICA cylinder to the outlet;
//! - the ECA: a cylinder starting inside the CCA and leaving its wall;
//! - their union, with the crease around the ECA root (which includes the flow divider)
//!   rounded by a fillet of radius `apex_radius`.

use crate::script::{g, Script};
use crate::Model;
use pipeline::case::Carotid;
use pipeline::sidecar::{Centerline, Nominal, Opening, Refinement, Section, Sidecar};

/// The construction in metres and radians, derived from the case's relative parameters.
#[derive(Debug, Clone)]
pub struct Construction {
    pub d: f64,
    pub r_cca: f64,
    pub r_ica: f64,
    pub r_eca: f64,
    pub r_sinus: f64,
    pub s_sinus: f64,
    pub l_taper: f64,
    pub theta_ica: f64,
    pub theta_eca: f64,
    pub l_cca: f64,
    pub l_ica: f64,
    pub l_eca: f64,
    pub fillet: f64,
    pub bend: f64,
    pub thickness_ratio: f64,
}

type P2 = [f64; 2];

fn add(a: P2, b: P2) -> P2 {
    [a[0] + b[0], a[1] + b[1]]
}
fn scale(a: P2, k: f64) -> P2 {
    [a[0] * k, a[1] * k]
}
fn dot(a: P2, b: P2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
fn unit(a: P2) -> P2 {
    let n = dot(a, a).sqrt();
    [a[0] / n, a[1] / n]
}
fn p3(a: P2) -> [f64; 3] {
    [a[0], a[1], 0.0]
}

/// Cubic smoothstep 3u² − 2u³: the radius changes with zero slope at both ends (G1 walls).
fn smoothstep(u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    u * u * (3.0 - 2.0 * u)
}

impl Construction {
    pub fn new(c: &Carotid) -> Construction {
        let d = c.cca_diameter;
        Construction {
            d,
            r_cca: 0.5 * d,
            r_ica: 0.5 * c.ica_diameter * d,
            r_eca: 0.5 * c.eca_diameter * d,
            r_sinus: 0.5 * c.sinus_diameter * d,
            s_sinus: c.sinus_position * d,
            l_taper: c.sinus_taper * d,
            theta_ica: c.ica_angle.to_radians(),
            theta_eca: c.eca_angle.to_radians(),
            l_cca: c.cca_length * d,
            l_ica: c.ica_length * d,
            l_eca: c.eca_length * d,
            fillet: c.apex_radius * d,
            bend: c.bend_radius * d,
            thickness_ratio: c.wall_thickness_ratio,
        }
    }

    pub fn d_ica(&self) -> P2 {
        [self.theta_ica.cos(), self.theta_ica.sin()]
    }

    pub fn d_eca(&self) -> P2 {
        [self.theta_eca.cos(), -self.theta_eca.sin()]
    }

    /// Half-length of the arc joining the CCA and ICA axes, measured along either axis from O.
    fn bend_half(&self) -> f64 {
        self.bend * (0.5 * self.theta_ica).tan()
    }

    /// Centre and unit tangent of the ICA body's axis at station s (distance from O along the
    /// axes; s < 0 on the CCA). Exact on the straight parts, s = arc-length-proportional on
    /// the arc.
    pub fn axis(&self, s: f64) -> (P2, P2) {
        let tb = self.bend_half();
        if s <= -tb {
            ([s, 0.0], [1.0, 0.0])
        } else if s >= tb {
            (scale(self.d_ica(), s), self.d_ica())
        } else {
            let phi = self.theta_ica * (s + tb) / (2.0 * tb);
            (
                [-tb + self.bend * phi.sin(), self.bend * (1.0 - phi.cos())],
                [phi.cos(), phi.sin()],
            )
        }
    }

    /// Lumen radius of the ICA body at station s: the CCA radius up to O, swelling to the sinus
    /// maximum at `s_sinus`, tapering to the ICA radius over `l_taper`.
    pub fn radius(&self, s: f64) -> f64 {
        if s <= 0.0 {
            self.r_cca
        } else if s <= self.s_sinus {
            self.r_cca + (self.r_sinus - self.r_cca) * smoothstep(s / self.s_sinus)
        } else {
            self.r_sinus
                + (self.r_ica - self.r_sinus) * smoothstep((s - self.s_sinus) / self.l_taper)
        }
    }

    /// Stations of the loft: from just upstream of the bend to past the end of the taper, about
    /// D/4 apart (evenly spaced: an uneven spacing makes the interpolating surface ripple).
    fn loft_stations(&self) -> Vec<f64> {
        let s0 = -self.bend_half() - 0.25 * self.d;
        let s1 = (self.s_sinus + self.l_taper + 0.5 * self.d).max(self.bend_half() + 0.5 * self.d);
        let n = ((s1 - s0) / (0.25 * self.d)).round().max(4.0) as usize;
        let mut st: Vec<f64> = (0..=n)
            .map(|k| s0 + (s1 - s0) * k as f64 / n as f64)
            .collect();
        // The widest section is a station, so the surface passes through it exactly.
        let nearest = st
            .iter()
            .enumerate()
            .skip(1)
            .take(n - 1)
            .min_by(|a, b| {
                (a.1 - self.s_sinus)
                    .abs()
                    .total_cmp(&(b.1 - self.s_sinus).abs())
            })
            .map(|(i, _)| i)
            .expect("several stations");
        st[nearest] = self.s_sinus;
        st
    }

    /// How far back along its axis the ECA cylinder starts, inside the CCA, so that its start
    /// disk is wholly inside the ICA body and its wall leaves the body transversally.
    fn eca_start(&self) -> f64 {
        let room = (0.9 * self.r_cca - self.r_eca) / self.theta_eca.sin();
        (0.5 * self.r_cca).min(room).max(0.0)
    }

    /// The divider-side wall of the ICA body in the bifurcation plane.
    fn ica_divider_wall(&self, s: f64) -> P2 {
        let (c, t) = self.axis(s);
        let n = [-t[1], t[0]];
        add(c, scale(n, -self.radius(s)))
    }

    /// The tip of the rounded flow divider. Where the ICA body's divider-side wall crosses the
    /// ECA's upper wall (the crease, found by bisection), the fillet circle of radius ρ tangent
    /// to both walls has its nose at P + ρ (1/sin(β/2) − 1) b, with β the angle between the
    /// walls and b their bisector.
    pub fn apex(&self) -> Result<P2, String> {
        let n_e = [self.theta_eca.sin(), self.theta_eca.cos()];
        let gap = |s: f64| dot(self.ica_divider_wall(s), n_e) - self.r_eca;
        let (mut lo, mut hi) = (0.0, self.l_ica);
        if gap(lo) >= 0.0 || gap(hi) <= 0.0 {
            return Err("the ICA and ECA walls do not meet at a flow divider".into());
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if gap(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let s = 0.5 * (lo + hi);
        let p = self.ica_divider_wall(s);
        let h = 1e-6 * self.d;
        let tw = unit(add(
            self.ica_divider_wall(s + h),
            scale(self.ica_divider_wall(s - h), -1.0),
        ));
        let b = unit(add(tw, self.d_eca()));
        let half = dot(tw, b).clamp(-1.0, 1.0).acos();
        Ok(add(p, scale(b, self.fillet * (1.0 / half.sin() - 1.0))))
    }

    /// The gmsh statements building one body at radius scale `k`; the result is volume `tag`.
    fn body(&self, s: &mut Script, k: f64) -> String {
        let stations = self.loft_stations();
        let loops: Vec<String> = stations
            .iter()
            .map(|&st| {
                let (c, t) = self.axis(st);
                s.section_loop(p3(c), t, k * self.radius(st))
            })
            .collect();
        let loft = s.tag("newv");
        s.line(format!("ThruSections({loft}) = {{{}}};", loops.join(", ")));
        let (s0, s1) = (stations[0], *stations.last().expect("stations"));
        let cca = s.cylinder(
            [-self.l_cca, 0.0, 0.0],
            [self.l_cca + s0, 0.0, 0.0],
            k * self.r_cca,
        );
        let (c1, _) = self.axis(s1);
        let (c_end, _) = self.axis(self.l_ica);
        let ica = s.cylinder(p3(c1), p3(add(c_end, scale(c1, -1.0))), k * self.radius(s1));
        let a = self.eca_start();
        let de = self.d_eca();
        let r_eca = k * self.r_eca;
        let eca = s.cylinder(p3(scale(de, -a)), p3(scale(de, self.l_eca + a)), r_eca);
        let body = s.tag("newv");
        s.line(format!(
            "BooleanUnion({body}) = {{ Volume{{{loft}}}; Delete; }}{{ Volume{{{cca}, {ica}, {eca}}}; Delete; }};"
        ));
        // The crease: curves near the ECA root whose end points lie on the ECA cylinder and
        // that are not the planar joint circles of the ICA body's pieces.
        let apex_x = self.apex().map(|p| p[0]).unwrap_or(2.0 * self.d);
        let tol = 1e-6 * self.d;
        let (x0, x1) = (
            -a * self.theta_eca.cos() - 2.0 * r_eca - 0.1 * self.d,
            apex_x + self.d,
        );
        let w = 2.0 * self.d;
        s.line(format!(
            "cand{body}() = Curve In BoundingBox{{{}, {}, {}, {}, {}, {}}};",
            g(x0),
            g(-w),
            g(-w),
            g(x1),
            g(w),
            g(w)
        ));
        s.line(format!("crease{body}() = {{}};"));
        s.line(format!("For i In {{0:#cand{body}()-1}}"));
        s.line(format!("  c = cand{body}(i); ok = 1;"));
        s.line("  pts() = PointsOf{ Curve{c}; };");
        s.line("  For j In {0:#pts()-1}");
        s.line("    q() = Point{pts(j)};");
        s.line(format!(
            "    px = q(0) + {}; py = q(1) + {}; ax = px*{} + py*{};",
            g(a * de[0]),
            g(a * de[1]),
            g(de[0]),
            g(de[1])
        ));
        s.line(format!(
            "    dist = Sqrt((px - ax*{})^2 + (py - ax*{})^2 + q(2)^2);",
            g(de[0]),
            g(de[1])
        ));
        s.line(format!(
            "    If (Fabs(dist - {}) > {}) ok = 0; EndIf",
            g(r_eca),
            g(1e3 * tol)
        ));
        s.line("  EndFor");
        s.line("  bb() = BoundingBox Curve{c};");
        s.line(format!("  If (bb(3) - bb(0) < {}) ok = 0; EndIf", g(tol)));
        s.line(format!("  If (ok) crease{body}() += c; EndIf"));
        s.line("EndFor");
        s.line(format!(
            "If (#crease{body}() == 0) Error(\"carotid: no crease found around the ECA root\"); EndIf"
        ));
        s.line(format!(
            "fil{body}() = Fillet{{{body}}}{{crease{body}()}}{{{}}};",
            g(self.fillet)
        ));
        format!("fil{body}(0)")
    }
}

/// The carotid model: script and sidecar.
pub fn model(c: &Carotid) -> Model {
    let k = Construction::new(c);
    let outer_scale = 1.0 + 2.0 * k.thickness_ratio;
    let mut s = Script::new(&format!(
        "Bharadvaj-style carotid bifurcation: D = {} m, ICA {} D, ECA {} D, sinus {} D, angles {}/{} degrees",
        c.cca_diameter, c.ica_diameter, c.eca_diameter, c.sinus_diameter, c.ica_angle, c.eca_angle
    ));
    s.line(format!("Geometry.Tolerance = {};", g(1e-9 * k.d / 0.008)));
    let outer = k.body(&mut s, outer_scale);
    let lumen = k.body(&mut s, 1.0);
    // Fragmenting the outer body by the lumen leaves the fluid and the wall sharing Γ.
    s.line(format!(
        "BooleanFragments{{ Volume{{{outer}}}; Delete; }}{{ Volume{{{lumen}}}; Delete; }}"
    ));
    Model {
        body: crate::Body::Cad(s.text),
        sidecar: sidecar(&k, outer_scale),
    }
}

fn sidecar(k: &Construction, outer_scale: f64) -> Sidecar {
    let apex = k.apex().unwrap_or([f64::NAN; 2]);
    let di = k.d_ica();
    let de = k.d_eca();
    let opening = |name: &str, c: P2, n: P2, r: f64| Opening {
        name: name.into(),
        center: p3(c),
        normal: p3(n),
        lumen_radius: r,
        outer_radius: outer_scale * r,
    };
    let section = |name: &str, st: f64| {
        let (c, t) = k.axis(st);
        Section {
            name: name.into(),
            origin: p3(c),
            normal: p3(t),
            in_plane: p3([-t[1], t[0]]),
            lumen_radius: k.radius(st),
        }
    };
    // Sections A and B: normal to the ICA axis, 2 and 5 CCA radii downstream of the apex.
    let s_of = |dist: f64| dot(apex, di) + dist;
    let sample = |from: f64, to: f64| -> Vec<f64> {
        let n = ((to - from) / (0.25 * k.d)).ceil().max(1.0) as usize;
        (0..=n)
            .map(|i| from + (to - from) * i as f64 / n as f64)
            .collect()
    };
    let tb = k.bend_half();
    let ica_st = sample(-tb, k.l_ica);
    let (sinus_centre, _) = k.axis(k.s_sinus);
    Sidecar {
        kind: "carotid".into(),
        reference_diameter: k.d,
        openings: vec![
            opening("inlet", [-k.l_cca, 0.0], [-1.0, 0.0], k.r_cca),
            opening("outlet_ica", k.axis(k.l_ica).0, di, k.r_ica),
            opening("outlet_eca", scale(de, k.l_eca), de, k.r_eca),
        ],
        centerlines: vec![
            Centerline {
                name: "cca".into(),
                points: vec![[-k.l_cca, 0.0, 0.0], [-tb, 0.0, 0.0]],
                radii: vec![k.r_cca, k.r_cca],
            },
            Centerline {
                name: "ica".into(),
                points: ica_st.iter().map(|&st| p3(k.axis(st).0)).collect(),
                radii: ica_st.iter().map(|&st| k.radius(st)).collect(),
            },
            Centerline {
                name: "eca".into(),
                points: vec![[0.0; 3], p3(scale(de, k.l_eca))],
                radii: vec![k.r_eca, k.r_eca],
            },
        ],
        apex: Some(p3(apex)),
        sections: vec![
            section("A", s_of(2.0 * k.r_cca)),
            section("B", s_of(5.0 * k.r_cca)),
            section("sinus_max", k.s_sinus),
        ],
        refinements: vec![
            Refinement {
                name: "apex".into(),
                center: p3(apex),
                radius: 2.0 * k.fillet,
            },
            Refinement {
                name: "sinus".into(),
                center: p3(sinus_centre),
                radius: k.r_sinus + 0.5 * k.l_taper,
            },
        ],
        sites: vec![],
        nominal: Nominal::default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radius_profile_meets_its_parameters() {
        let k = Construction::new(&Carotid::default());
        assert_eq!(k.radius(-1.0), k.r_cca);
        assert!((k.radius(k.s_sinus) - 0.55 * k.d).abs() < 1e-15);
        assert!((k.radius(k.s_sinus + k.l_taper) - 0.35 * k.d).abs() < 1e-15);
        assert!(k.loft_stations().contains(&k.s_sinus));
    }

    #[test]
    fn axis_is_continuous_through_the_bend() {
        let k = Construction::new(&Carotid::default());
        let tb = k.bend_half();
        for s in [-tb, tb] {
            let (a, ta) = k.axis(s - 1e-9);
            let (b, tb_) = k.axis(s + 1e-9);
            assert!((a[0] - b[0]).abs() + (a[1] - b[1]).abs() < 1e-8);
            assert!((ta[0] - tb_[0]).abs() + (ta[1] - tb_[1]).abs() < 1e-6);
        }
    }

    #[test]
    fn apex_lies_between_the_branches_downstream_of_o() {
        let k = Construction::new(&Carotid::default());
        let a = k.apex().unwrap();
        // About a CCA diameter past O, between the ICA and ECA axes.
        assert!(a[0] > 0.5 * k.d && a[0] < 2.0 * k.d, "{a:?}");
        let n_i = [-k.d_ica()[1], k.d_ica()[0]];
        let n_e = [k.theta_eca.sin(), k.theta_eca.cos()];
        assert!(dot(a, n_i) < 0.0 && dot(a, n_e) > 0.0, "{a:?}");
    }
}
