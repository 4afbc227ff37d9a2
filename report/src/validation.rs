//! The analytic values the measured ones are compared with: the tube's pulse-wave speeds (from
//! the case's dimensions and wall), and the names of the extract stage's validation rows.

/// Fluid density of the tube case [kg/m³] (the paper, Sec. 3), for a case without a fluid.
pub const PAPER_DENSITY: f64 = 1.0e3;

/// The reader's name of a row of `extract/validation.parquet` (docs/extract.md); an unknown
/// quantity is shown as it is.
pub fn label(quantity: &str) -> &str {
    match quantity {
        "wss_mean_middle_third" => "Poiseuille mean WSS, middle third [Pa]",
        "wss_worst_node_middle_third" => "Poiseuille WSS at the worst node, middle third [Pa]",
        "pressure_drop" => "Poiseuille pressure drop [Pa]",
        "wss_history_peak" => "Womersley peak of the mean WSS, last period [Pa]",
        "wss_history_worst_error" => {
            "Womersley worst WSS error, last period (against the peak) [Pa]"
        }
        other => other,
    }
}

/// A reference wave speed with the formula it comes from.
pub struct WaveSpeed {
    pub name: &'static str,
    pub formula: &'static str,
    pub speed: f64,
}

/// Moens–Korteweg (thin wall, free ends), its axially tethered form, and the thick-wall speeds
/// c = 1/√(ρ D), with D the distensibility 2u/(a p) of a Lamé cylinder (inner radius a, outer
/// b) axially unloaded (σ_z = 0: the solver's reference, docs/fsi.md) and in plane strain.
pub fn wave_speeds(diameter: f64, thickness: f64, e: f64, nu: f64, rho: f64) -> Vec<WaveSpeed> {
    let a = diameter / 2.0;
    let b = a + thickness;
    let mk = (e * thickness / (rho * diameter)).sqrt();
    let distensibility =
        2.0 * (1.0 + nu) / e * ((1.0 - 2.0 * nu) * a * a + b * b) / (b * b - a * a);
    let free = 2.0 / e * ((1.0 - nu) * a * a + (1.0 + nu) * b * b) / (b * b - a * a);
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
            speed: 1.0 / (rho * free).sqrt(),
        },
        WaveSpeed {
            name: "thick wall (Lamé, plane strain)",
            formula: "1/√(ρ · 2(1+ν)((1−2ν)a² + b²)/(E (b² − a²)))",
            speed: 1.0 / (rho * distensibility).sqrt(),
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
