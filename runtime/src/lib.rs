//! Run-time side of kane.
//!
//! - [`constants`]: the Earth-Moon system constants and unit conversions of MODEL.md §1.
//! - [`model`]: the [`KaneModel`] trait every `#[kane_model]` struct implements.
//! - [`loads`]: Encke gravity, gravity-gradient torque, the ideal sail and the sunlight frame.
//! - [`integrate`]: adaptive Runge-Kutta integrators (DOP853, DOPRI5), dense output, events.
//! - [`cr3bp`]: CR3BP dynamics, libration points, periodic orbits and families, reference
//!   trajectories.

pub mod constants;
pub mod cr3bp;
pub mod integrate;
pub mod loads;
pub mod model;

pub use kane_derive::kane_model;
pub use model::{BodyKinematics, KaneModel, Loads, MassProperties, OpCount, Operations};
pub use nalgebra;
