//! Run-time side of kane.
//!
//! - [`constants`]: the Earth-Moon system constants and unit conversions of MODEL.md §1.
//! - [`integrate`]: adaptive Runge-Kutta integrators (DOP853, DOPRI5), dense output, events.
//! - [`cr3bp`]: CR3BP dynamics, libration points, periodic orbits and families, reference
//!   trajectories.

pub mod constants;
pub mod cr3bp;
pub mod integrate;
