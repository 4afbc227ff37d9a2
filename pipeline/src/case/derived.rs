//! Case values that may be given as numbers or as the rule they follow from, so that a change
//! to the wall or the geometry carries through: an opening's series resistance as its
//! characteristic impedance, the tissue support as a share of the wall's ring stiffness. The
//! fields as the case file gives them, and a value with its rule, are `rule`'s.

use super::{
    BoundaryCondition, Case, Derived, ElasticWall, GeometryKind, Resistance, Simulation,
    SupportStiffness,
};
use std::f64::consts::PI;

impl Case {
    /// The lumen diameter of opening `name` as the geometry builds it \[m\].
    pub fn opening_diameter(&self, name: &str) -> Option<f64> {
        match self.geometry_kind() {
            GeometryKind::Tube(t) => matches!(name, "inlet" | "outlet").then_some(t.diameter),
            GeometryKind::Carotid(c) => match name {
                "inlet" => Some(c.cca_diameter),
                "outlet_ica" => Some(c.ica_diameter * c.cca_diameter),
                "outlet_eca" => Some(c.eca_diameter * c.cca_diameter),
                _ => None,
            },
            GeometryKind::Surface(s) => s.measured.iter().find(|(n, _)| n == name).map(|o| o.1),
        }
    }

    /// The wall's thickness where the lumen's diameter is `diameter` \[m\].
    pub fn wall_thickness(&self, diameter: f64) -> f64 {
        match self.geometry_kind() {
            GeometryKind::Tube(t) => t.wall_thickness,
            GeometryKind::Carotid(c) => c.wall_thickness_ratio * diameter,
            GeometryKind::Surface(s) => s
                .wall_thickness
                .unwrap_or_else(|| s.wall_thickness_ratio.unwrap_or(0.0) * diameter),
        }
    }

    /// Z = ρc/A at opening `name` for the wall `w`, with the long-wave (Moens–Korteweg) speed
    /// c = √(E h/(ρ D)), D the opening's diameter, A = πD²/4 and h the wall's thickness there
    /// (the series R of method.md eq. 20): the resistance that absorbs the waves reaching the
    /// opening.
    /// Returns (Z, c); None without a fluid or for an unknown opening.
    pub fn characteristic_impedance(&self, w: &ElasticWall, name: &str) -> Option<(f64, f64)> {
        let (d, rho) = (self.opening_diameter(name)?, self.fluid.as_ref()?.density);
        let c = (w.youngs_modulus * self.wall_thickness(d) / (rho * d)).sqrt();
        Some((rho * c / (0.25 * PI * d * d), c))
    }

    /// The series resistance of opening `name`'s condition `bc` in `sim` \[Pa·s/m³\] (None
    /// without one). A characteristic one needs an elastic wall (validated).
    pub fn resistance(
        &self,
        sim: &Simulation,
        name: &str,
        bc: &BoundaryCondition,
    ) -> Option<Derived> {
        match bc.resistance? {
            Resistance::Given(value) => Some(Derived { value, rule: None }),
            Resistance::Characteristic => {
                let (z, c) = self.characteristic_impedance(sim.wall.elastic()?, name)?;
                Some(Derived {
                    value: z,
                    rule: Some(format!(
                        "the characteristic impedance ρc/A, c = √(Eh/(ρD)) = {c:.4} m/s"
                    )),
                })
            }
        }
    }

    /// The tissue support k_s of the wall `w` \[Pa/m\]: given, or f E h/R² at the reference
    /// radius R (the ring stiffness of a thin wall of thickness h).
    pub fn support_stiffness(&self, w: &ElasticWall) -> Derived {
        match w.support_stiffness {
            SupportStiffness::Given(value) => Derived { value, rule: None },
            SupportStiffness::FractionOfWall(f) => {
                let d = self.reference_diameter();
                let ring = w.youngs_modulus * self.wall_thickness(d) / (0.25 * d * d);
                Derived {
                    value: f * ring,
                    rule: Some(format!(
                        "{f} of the wall's ring stiffness Eh/R² = {ring:.4e} Pa/m at the reference radius"
                    )),
                }
            }
        }
    }

    /// The values simulation `name` takes from a rule rather than a number, as
    /// (what, value with its unit, rule), for the run's log and the report.
    pub fn derived_values(&self, name: &str) -> Vec<(String, String, String)> {
        let Some(sim) = self.simulation.get(name) else {
            return Vec::new();
        };
        let mut out = Vec::new();
        if let Some(w) = sim.wall.elastic() {
            if let Derived {
                value,
                rule: Some(rule),
            } = self.support_stiffness(w)
            {
                out.push((
                    "wall.support_stiffness".into(),
                    format!("{value:.4e} Pa/m"),
                    rule,
                ));
            }
        }
        for (opening, bc) in &sim.boundary {
            if let Some(Derived {
                value,
                rule: Some(rule),
            }) = self.resistance(sim, opening, bc)
            {
                out.push((
                    format!("boundary.{opening}.resistance"),
                    format!("{value:.4e} Pa·s/m³"),
                    rule,
                ));
            }
        }
        out
    }
}
