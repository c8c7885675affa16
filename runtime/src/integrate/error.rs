//! Errors of the integrators.

/// Error a fallible right-hand side may return; it is carried through unchanged.
pub type RhsError = Box<dyn std::error::Error + Send + Sync + 'static>;

/// Why an integration stopped before reaching its end time.
#[derive(Debug, thiserror::Error)]
pub enum IntegrateError {
    /// The step size fell below the resolution of the time variable.
    #[error("step size underflow at t = {t}: h = {h:e} is below the resolution of t")]
    StepSizeUnderflow {
        /// Time reached.
        t: f64,
        /// The step size that was too small.
        h: f64,
    },
    /// The state or its derivative became NaN or infinite and shrinking the step did not help.
    #[error("non-finite state or derivative at t = {t}")]
    NonFinite {
        /// Time at which the non-finite value appeared.
        t: f64,
    },
    /// The step budget ran out.
    #[error("too many steps: {max_steps} steps taken, stopped at t = {t} before t_end = {t_end}")]
    TooManySteps {
        /// The budget.
        max_steps: usize,
        /// Time reached.
        t: f64,
        /// Time that was requested.
        t_end: f64,
    },
    /// The right-hand side reported an error.
    #[error("right-hand side failed at t = {t}: {source}")]
    Rhs {
        /// Time of the failing evaluation.
        t: f64,
        /// The error it returned.
        #[source]
        source: RhsError,
    },
    /// The problem was set up wrongly (bad tolerance, non-finite start, ...).
    #[error("invalid integrator input: {0}")]
    InvalidInput(String),
}
