//! The long-wave pulse speeds of an elastic tube of lumen diameter D = 2a, wall thickness h
//! (outer radius b = a + h), Young's modulus E and Poisson's ratio ν, filled with a fluid of
//! density ρ: Moens–Korteweg's thin-wall speeds and the thick-wall speeds c = 1/√(ρ D_A), with
//! D_A the distensibility 2u/(a p) of a Lamé cylinder.

/// How the wall is held along the axis, for the thick-wall speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axial {
    /// Axially unloaded, σ_z = 0 (the solver's reference, docs/fsi.md):
    /// D_A = 2((1 − ν)a² + (1 + ν)b²) / (E (b² − a²)).
    Unloaded,
    /// Plane strain, ε_z = 0: D_A = 2(1 + ν)((1 − 2ν)a² + b²) / (E (b² − a²)).
    PlaneStrain,
}

/// Moens–Korteweg's speed c = √(E h / (ρ D)) (thin wall, free ends).
pub fn moens_korteweg(diameter: f64, thickness: f64, e: f64, rho: f64) -> f64 {
    (e * thickness / (rho * diameter)).sqrt()
}

/// The thick-wall speed c = 1/√(ρ D_A), D_A the Lamé distensibility of the wall held `axial`.
pub fn thick_wall(diameter: f64, thickness: f64, e: f64, nu: f64, rho: f64, axial: Axial) -> f64 {
    let a = diameter / 2.0;
    let b = a + thickness;
    let distensibility = match axial {
        Axial::Unloaded => 2.0 / e * ((1.0 - nu) * a * a + (1.0 + nu) * b * b) / (b * b - a * a),
        Axial::PlaneStrain => {
            2.0 * (1.0 + nu) / e * ((1.0 - 2.0 * nu) * a * a + b * b) / (b * b - a * a)
        }
    };
    1.0 / (rho * distensibility).sqrt()
}

/// A reference wave speed with the formula it comes from.
pub struct WaveSpeed {
    pub name: &'static str,
    pub formula: &'static str,
    pub speed: f64,
}

/// Moens–Korteweg (thin wall, free ends), its axially tethered form c/√(1 − ν²), and the
/// thick-wall speeds axially unloaded and in plane strain, in that order.
pub fn wave_speeds(diameter: f64, thickness: f64, e: f64, nu: f64, rho: f64) -> Vec<WaveSpeed> {
    let mk = moens_korteweg(diameter, thickness, e, rho);
    vec![
        WaveSpeed {
            name: "Moens–Korteweg",
            formula: "√(E h / (ρ D))",
            speed: mk,
        },
        WaveSpeed {
            name: "Moens–Korteweg, tethered",
            formula: "√(E h / (ρ D (1 − ν²)))",
            speed: mk / (1.0 - nu * nu).sqrt(),
        },
        WaveSpeed {
            name: "thick wall (Lamé, σ_z = 0)",
            formula: "1/√(ρ · 2((1−ν)a² + (1+ν)b²)/(E (b² − a²)))",
            speed: thick_wall(diameter, thickness, e, nu, rho, Axial::Unloaded),
        },
        WaveSpeed {
            name: "thick wall (Lamé, plane strain)",
            formula: "1/√(ρ · 2(1+ν)((1−2ν)a² + b²)/(E (b² − a²)))",
            speed: thick_wall(diameter, thickness, e, nu, rho, Axial::PlaneStrain),
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_papers_tube_gives_10_and_10_5_m_per_s() {
        let c = wave_speeds(0.02, 0.002, 1e6, 0.3, 1e3);
        assert!((c[0].speed - 10.0).abs() < 1e-12);
        assert!((c[1].speed - 10.48).abs() < 0.01, "{}", c[1].speed);
        // Slower for h/D = 0.1: the hoop stress peaks at the lumen, which distends more than
        // the thin-wall formula's mean stress says;
        assert!(
            c[3].speed < c[1].speed && c[3].speed > 9.0,
            "{}",
            c[3].speed
        );
        // The axially unloaded wall: 9.25 m/s (docs/fsi.md).
        assert!((c[2].speed - 9.25).abs() < 0.01, "{}", c[2].speed);
        // Both tend to their Moens–Korteweg values as the wall thins.
        let thin = wave_speeds(0.02, 1e-5, 1e6, 0.3, 1e3);
        assert!((thin[3].speed / thin[1].speed - 1.0).abs() < 1e-3);
        assert!((thin[2].speed / thin[0].speed - 1.0).abs() < 1e-3);
    }
}
