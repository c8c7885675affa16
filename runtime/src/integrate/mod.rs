//! Adaptive explicit Runge-Kutta integrators on static vectors `SVector<f64, N>`.
//!
//! - [`Dop853`]: Dormand-Prince 8(5,3) with 7th-order dense output (Hairer's `dop853.f`);
//! - [`Dopri5`]: Dormand-Prince 5(4) with 4th-order dense output (Hairer's `dopri5.f`);
//! - [`Stepper`]: Hairer's step-size control, one accepted step at a time, with the step's
//!   [`DenseOutput`]; [`Crossing`] locates sign changes on it;
//! - [`integrate`], [`integrate_fallible`], [`integrate_to_event`]: one-call drivers.
//!
//! Tolerances are scalar or per component ([`Tolerance`]); failures are [`IntegrateError`]s,
//! never panics, and every loop is bounded by the step budget.

mod dop853;
mod dopri5;
mod error;
mod events;
mod method;
mod solve;
mod stepper;
mod tolerance;

pub use dop853::{Dop853, Dop853Dense};
pub use dopri5::{Dopri5, Dopri5Dense};
pub use error::{IntegrateError, RhsError};
pub use events::{next_event, Crossing, Direction, Event};
pub use method::{DenseOutput, Fallible, InPlace, Method, Plain, Rhs, Trial};
pub use solve::{integrate, integrate_fallible, integrate_to_event, Solution};
pub use stepper::{Options, Stats, Stepper};
pub use tolerance::{Tolerance, Tolerances};

#[cfg(test)]
mod tests;
