//! The coupled orbit-attitude simulation (docs/MODEL.md §4, §6; paper Sections IV-V).
//!
//! The state is the reference state (6, nondimensional, when the reference is integrated
//! alongside) followed by the model's q and u (SI). Time is in seconds from the reference
//! orbit's epoch.
//!
//! - [`initial`]: the initial state from attitude, rates, delta and velocity;
//! - [`tolerances`]: absolute tolerances by kind of state component;
//! - [`system`]: the right-hand side of one model in one environment about one reference;
//! - [`simulate`]: DOP853 with dense output, output sampling, the |delta| stop event and
//!   rectification;
//! - [`monitor`]: the Euler-parameter norm, the reference's Jacobi constant and the coupled
//!   system's Jacobi integral.

pub mod initial;
pub mod monitor;
pub mod simulate;
pub mod system;
pub mod tolerances;

pub use initial::{InitialConditions, Translation};
pub use simulate::{run, Primary, Ranges, RunOptions, RunResult, Sample, StopReason};
pub use system::{check_frame, CoupledError, CoupledSystem, ReferenceSource};
pub use tolerances::CoupledTolerances;
