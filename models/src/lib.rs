//! The paper's spacecraft as `#[kane_model]` structs, and what the `kane` program shows.
//!
//! - [`RigidBody`]: one rigid body, 6 degrees of freedom (MODEL.md `rigid_body`).
//! - [`TwoBody`]: bus and rotor on a revolute joint, 7 degrees of freedom (`two_body`).
//! - [`LockedTwoBody`]: the same pair welded together, 6 degrees of freedom (`locked_two_body`).
//! - [`derivative`]: `kane derivative`, one model at one state (MODEL.md §6).
//! - [`scenario`], [`simulation`]: `kane run` scenario files and the coupled runs they describe.
//! - [`plot`]: every figure kane draws (families, time series, orbit projections).

pub mod derivative;
pub mod plot;
pub mod rigid_body;
pub mod scenario;
pub mod simulation;
pub mod two_body;

pub use rigid_body::RigidBody;
pub use two_body::{LockedTwoBody, TwoBody};
