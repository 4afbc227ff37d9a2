//! The analytic references the pipeline's numbers are measured against, each computed with
//! none of the solver's machinery:
//!
//! - [`tube_wave`]: the axisymmetric linear solution of a pressure step in a thick-walled
//!   elastic tube (wall elastodynamics, potential flow), and the half-peak arrival of its front;
//! - [`womersley`]: fully developed pulsatile flow in a rigid pipe, for a case's flow signal;
//! - [`poiseuille`]: its steady limit, the wall shear stress and pressure drop of a flow rate;
//! - [`wave_speed`]: the long-wave pulse speeds of an elastic tube (Moens–Korteweg, Lamé);
//! - [`windkessel`]: the RCR outlet model in the frequency domain, and its tuning.

pub mod poiseuille;
pub mod tube_wave;
pub mod wave_speed;
pub mod windkessel;
pub mod womersley;
