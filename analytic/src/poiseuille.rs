//! Steady Poiseuille flow of a flow rate Q through a rigid pipe of radius R (viscosity μ): the
//! parabolic profile u(r) = 2Q/(πR²) (1 − r²/R²), whose wall shear stress and pressure drop
//! over a length L are below.

use std::f64::consts::PI;

/// The wall shear stress τ = 4μQ/(πR³) \[Pa\], along the flow.
pub fn wall_shear_stress(viscosity: f64, flow: f64, radius: f64) -> f64 {
    4.0 * viscosity * flow / (PI * radius.powi(3))
}

/// The pressure drop Δp = 8μLQ/(πR⁴) \[Pa\] over a length L.
pub fn pressure_drop(viscosity: f64, length: f64, flow: f64, radius: f64) -> f64 {
    8.0 * viscosity * length * flow / (PI * radius.powi(4))
}
