//! The carotid's RCR outlets (cases/carotid.toml, `pulsatile-windkessel`), tuned in the 0D
//! model to the rigid case's inflow and mean flows: diastole 80 mmHg, systole 120 mmHg,
//! proximal resistances the branches' characteristic impedances ρc/A (docs/windkessel.md).
//! Prints the case's `windkessel = { ... }` tables, pressures relative to diastole (the mesh
//! is the artery at diastolic pressure).
//!
//! `cargo run --release -p analytic --example carotid_windkessel`

use analytic::windkessel::{capacitor_pressure, pressure_range, tune};
use pipeline::waveform::Waveform;
use std::f64::consts::PI;

fn main() {
    let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap();
    let w = Waveform::read(repo.join("cases/waveforms/ica_flow_normalized.txt")).unwrap();
    let (q_ica, q_eca) = (1.9190452145651697e-6, 1.5701279028260477e-6);
    let inflow = w.scaled((q_ica + q_eca) / w.mean());
    let flow = inflow.fourier(100);
    let mmhg = 133.322;
    let (diastolic, pulse) = (80.0 * mmhg, 40.0 * mmhg);
    // Moens–Korteweg c = √(Eh/(ρD)) with h = 0.1 D is the same in every branch.
    let (rho, e, d): (f64, f64, f64) = (1410.0, 3e5, 0.008);
    let c = (e * 0.1 / rho).sqrt();
    let impedance = |diameter: f64| rho * c / (PI * diameter * diameter / 4.0);
    let proximal = [impedance(0.70 * d), impedance(0.58 * d)];
    let outlets = tune(
        &flow,
        w.period(),
        &[q_ica, q_eca],
        &proximal,
        diastolic,
        pulse,
    );
    let (lo, hi) = pressure_range(&outlets, &flow, w.period(), 4000);
    println!(
        "c = {c:.3} m/s; 0D inlet pressure {:.2}–{:.2} mmHg; τ = {:.4} s",
        lo / mmhg,
        hi / mmhg,
        outlets[0].distal * outlets[0].capacitance
    );
    for (j, name) in ["outlet_ica", "outlet_eca"].iter().enumerate() {
        let o = &outlets[j];
        let p_c0 = capacitor_pressure(&outlets, j, &flow, w.period(), 0.0);
        println!(
            "boundary.{name} = {{ profile = \"parabolic\", windkessel = {{ proximal_resistance = {:.5e}, capacitance = {:.5e}, distal_resistance = {:.5e}, distal_pressure = {:.2}, initial_pressure = {:.2} }} }}",
            o.proximal,
            o.capacitance,
            o.distal,
            -diastolic,
            p_c0 - diastolic
        );
    }
}
