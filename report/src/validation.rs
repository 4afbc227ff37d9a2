//! What the report adds to the extract stage's validation: the fluid density of a case without
//! one, and the reader's names of the validation rows. (The tube's reference wave speeds are
//! `analytic::wave_speed`.)

use pipeline::tables::validation::{
    PRESSURE_DROP, WSS_HISTORY_PEAK, WSS_HISTORY_WORST_ERROR, WSS_MEAN_MIDDLE_THIRD,
    WSS_WORST_NODE_MIDDLE_THIRD,
};

/// Fluid density of the tube case [kg/m³] (the paper, Sec. 3), for a case without a fluid.
pub const PAPER_DENSITY: f64 = 1.0e3;

/// The reader's name of a row of `extract/validation.parquet` (docs/extract.md); an unknown
/// quantity is shown as it is.
pub fn label(quantity: &str) -> &str {
    match quantity {
        WSS_MEAN_MIDDLE_THIRD => "Poiseuille mean WSS, middle third [Pa]",
        WSS_WORST_NODE_MIDDLE_THIRD => "Poiseuille WSS at the worst node, middle third [Pa]",
        PRESSURE_DROP => "Poiseuille pressure drop [Pa]",
        WSS_HISTORY_PEAK => "Womersley peak of the mean WSS, last period [Pa]",
        WSS_HISTORY_WORST_ERROR => "Womersley worst WSS error, last period (against the peak) [Pa]",
        other => other,
    }
}
