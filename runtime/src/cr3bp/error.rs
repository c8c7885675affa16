//! Errors of the orbit construction.

use super::libration::LibrationPoint;
use crate::integrate::IntegrateError;

/// Why an orbit or a family could not be built.
#[derive(Debug, thiserror::Error)]
pub enum OrbitError {
    /// A propagation failed.
    #[error("propagation failed: {0}")]
    Integrate(#[from] IntegrateError),
    /// Differential correction did not converge.
    #[error("differential correction did not converge after {iterations} iterations (residual {residual:e})")]
    NoConvergence {
        /// Newton iterations taken.
        iterations: usize,
        /// Norm of the residual reached.
        residual: f64,
    },
    /// The linear system of a Newton step was singular.
    #[error("singular Jacobian in the differential correction")]
    Singular,
    /// The point has no family of this kind.
    #[error("{point} is not a collinear point: {what} orbits exist only about L1, L2 and L3 here")]
    NotCollinear {
        /// The requested point.
        point: LibrationPoint,
        /// The orbit kind.
        what: &'static str,
    },
    /// The requested size is outside what the family reaches.
    #[error("requested {what} = {requested} is outside the family's range [{min}, {max}]")]
    OutOfRange {
        /// Name and unit of the size parameter.
        what: &'static str,
        /// The requested value.
        requested: f64,
        /// Smallest value available.
        min: f64,
        /// Largest value the continuation reached.
        max: f64,
    },
    /// The continuation could not go on.
    #[error("continuation stopped: {0}")]
    Continuation(String),
}
