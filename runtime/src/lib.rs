//! Run-time side of kane.
//!
//! - [`constants`]: the Earth-Moon system constants and unit conversions of MODEL.md §1.
//! - [`model`]: the [`KaneModel`] trait every `#[kane_model]` struct implements.

pub mod constants;
pub mod model;

pub use kane_derive::kane_model;
pub use model::{BodyKinematics, KaneModel, Loads, MassProperties, OpCount, Operations};
pub use nalgebra;
