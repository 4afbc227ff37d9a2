//! What the report adds to the extract stage's validation: the fluid density of a case without
//! one, and the reader's names of the validation rows. (The tube's reference wave speeds are
//! `analytic::wave_speed`.)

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
