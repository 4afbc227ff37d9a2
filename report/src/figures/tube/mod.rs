//! The straight tube's figures: the wall displacement (Fig. 3), and the validation of the wave
//! speed and of the Womersley wall shear stress.

pub(super) mod wall;
pub(super) mod wave_speed;
pub(super) mod womersley;
