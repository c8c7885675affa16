//! The paper's spacecraft as `#[kane_model]` structs.
//!
//! - [`RigidBody`]: one rigid body, 6 degrees of freedom (`rigid_body`, paper Section V.I).
//! - [`TwoBody`]: bus and rotor on a revolute joint, 7 degrees of freedom (`two_body`,
//!   Sections II-IV and V.II).
//! - [`LockedTwoBody`]: the same pair welded together, 6 degrees of freedom
//!   (`locked_two_body`, the two-panel sail of Section VI.II).
//! - [`ReactionWheels`]: a bus with three reaction wheels on revolute joints, 9 degrees of
//!   freedom (`reaction_wheels`, for attitude control by wheels).
//! - [`GimballedPayload`]: a bus with a payload on a spherical joint, 9 degrees of freedom
//!   (`gimballed_payload`).
//!
//! The `kane` program (crate `kane-cli`) registers all five under those names.

#![warn(missing_docs)]

pub mod gimballed_payload;
pub mod reaction_wheels;
pub mod rigid_body;
pub mod two_body;

pub use gimballed_payload::GimballedPayload;
pub use reaction_wheels::ReactionWheels;
pub use rigid_body::RigidBody;
pub use two_body::{LockedTwoBody, TwoBody};
