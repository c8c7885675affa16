//! Stability of the coupled orbit-attitude motion (issue 9, items 3-5).
//!
//! - [`stm`]: the variational equations of the whole coupled state, the state-transition
//!   matrix along a coupled trajectory and the monodromy matrix over a reference period;
//! - [`chart`]: local charts that replace each set of Euler parameters by a small rotation;
//! - [`equilibrium`]: x' = A x + B l about the model at rest in the rotating frame at a collinear
//!   libration point, and the spectrum of its attitude block;
//! - [`rest`]: the rest of a spacecraft's attitude and joints there, by Newton's method;
//! - [`map`]: the attitude stability of one rigid body over the inertia-ratio plane;
//! - [`periodic`]: attitude motions that repeat with a periodic reference orbit (shooting with
//!   the state-transition matrix), their Floquet multipliers;
//! - [`family`]: those periodic solutions continued along a halo family.

pub mod chart;
pub mod equilibrium;
pub mod error;
pub mod family;
pub mod map;
pub mod periodic;
pub mod rest;
pub mod stm;

pub use error::StabilityError;
