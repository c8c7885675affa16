//! Run-time side of kane.
//!
//! - [`attitude`]: direction cosines, Euler parameters and 3-2-1 / 3-2-3 Euler angles as
//!   outputs (docs/MODEL.md §3), and unwrapping of angle histories.
//! - [`constants`]: the Earth-Moon system constants and unit conversions of docs/MODEL.md §1.
//! - [`model`]: the [`KaneModel`] trait every `#[kane_model]` struct implements.
//! - [`loads`]: Encke gravity, gravity-gradient torque, the ideal sail and the sunlight frame,
//!   and their Jacobians ([`loads::jacobian`]).
//! - [`integrate`]: adaptive Runge-Kutta integrators (DOP853, DOPRI5), dense output, events.
//! - [`coupled`]: the coupled orbit-attitude simulation of a model about a reference orbit.
//! - [`control`]: turn-and-hold multiple shooting of a solar sail's normal (paper eqs. 32-39).
//! - [`cr3bp`]: CR3BP dynamics, libration points, periodic orbits and families, reference
//!   trajectories.
//! - [`display`]: numbers in messages, rounded.
//! - [`lanes`]: four `f64` lanes (AVX2 where built for it), the generated code's vector type.
//! - [`roots`]: the one scalar root finder (Illinois), for events and family searches.
//! - [`stability`]: the coupled state-transition matrix and monodromy, linearization about
//!   equilibria at the collinear points, periodic orbit-attitude solutions and their families.

#![warn(missing_docs)]

pub mod attitude;
pub mod constants;
pub mod control;
pub mod coupled;
pub mod cr3bp;
pub mod differences;
pub mod display;
pub mod integrate;
pub mod lanes;
pub mod loads;
pub mod model;
pub mod roots;
pub mod stability;

pub use kane_derive::kane_model;
pub use model::ParameterError;
pub use model::{
    BodyKinematics, FloatingRoot, FrameRate, Jacobian, JointAxis, JointInfo, JointType, KaneModel,
    KinematicsJacobian, Loads, LoadsJacobian, MassProperties, ModelSizes, OpCount, Operations,
    ReferenceFrame, SizeVisitor,
};
pub use nalgebra;
