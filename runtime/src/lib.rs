//! Run-time side of kane.
//!
//! - [`constants`]: the Earth-Moon system constants and unit conversions of MODEL.md §1.
//! - [`model`]: the [`KaneModel`] trait every `#[kane_model]` struct implements.
//! - [`loads`]: Encke gravity, gravity-gradient torque, the ideal sail and the sunlight frame.

pub mod constants;
pub mod loads;
pub mod model;

pub use kane_derive::kane_model;
pub use model::{BodyKinematics, KaneModel, Loads, MassProperties, OpCount, Operations};
pub use nalgebra;
