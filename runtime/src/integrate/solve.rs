//! One-call drivers: integrate to an end time, or to the first event.

use super::error::{IntegrateError, RhsError};
use super::events::{next_event, Crossing, Direction, Event};
use super::method::{Fallible, Method, Plain, Rhs};
use super::stepper::{Options, Stats, Stepper};
use nalgebra::SVector;

/// The end of an integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solution<const N: usize> {
    /// Final time.
    pub t: f64,
    /// Final state.
    pub y: SVector<f64, N>,
    /// Step statistics.
    pub stats: Stats,
}

/// Integrate y' = f(t, y) from `(t0, y0)` to `t_end` with `method`.
pub fn integrate<const N: usize, M, F>(
    method: M,
    f: F,
    t0: f64,
    y0: SVector<f64, N>,
    t_end: f64,
    opts: &Options<N>,
) -> Result<Solution<N>, IntegrateError>
where
    M: Method<N>,
    F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
{
    to_end(method, Plain::new(f), t0, y0, t_end, opts)
}

/// Steps `rhs` from `(t0, y0)` to `t_end`.
fn to_end<const N: usize, M: Method<N>, R: Rhs<N>>(
    method: M,
    rhs: R,
    t0: f64,
    y0: SVector<f64, N>,
    t_end: f64,
    opts: &Options<N>,
) -> Result<Solution<N>, IntegrateError> {
    let mut stepper = Stepper::new(method, rhs, t0, y0, t_end, opts)?;
    while stepper.step()? {}
    Ok(Solution {
        t: stepper.t(),
        y: *stepper.y(),
        stats: stepper.stats(),
    })
}

/// [`integrate`] for a right-hand side that can fail.
pub fn integrate_fallible<const N: usize, M, F>(
    method: M,
    f: F,
    t0: f64,
    y0: SVector<f64, N>,
    t_end: f64,
    opts: &Options<N>,
) -> Result<Solution<N>, IntegrateError>
where
    M: Method<N>,
    F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, RhsError>,
{
    to_end(method, Fallible::new(f), t0, y0, t_end, opts)
}

/// Integrate until the first sign change of `g` in `direction`, or `t_end` if there is none.
/// Returns the event (if found) and the statistics.
#[allow(clippy::too_many_arguments)]
pub fn integrate_to_event<const N: usize, M, F, G>(
    method: M,
    f: F,
    t0: f64,
    y0: SVector<f64, N>,
    t_end: f64,
    opts: &Options<N>,
    g: G,
    direction: Direction,
) -> Result<(Option<Event<N>>, Stats), IntegrateError>
where
    M: Method<N>,
    F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
    G: FnMut(f64, &SVector<f64, N>) -> f64,
{
    let mut stepper = Stepper::new(method, Plain::new(f), t0, y0, t_end, opts)?;
    let mut crossing = Crossing::new(g, direction);
    let event = next_event(&mut stepper, &mut crossing)?;
    Ok((event, stepper.stats()))
}
