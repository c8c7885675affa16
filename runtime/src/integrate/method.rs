//! The interface between the step-size driver and an embedded Runge-Kutta pair.

use super::error::RhsError;
use super::tolerance::Tolerances;
use nalgebra::SVector;

/// A right-hand side y' = f(t, y) that counts its evaluations.
pub trait Rhs<const N: usize> {
    /// Evaluate f(t, y) into `out` (a stage buffer of the method, so nothing is copied).
    fn eval(
        &mut self,
        t: f64,
        y: &SVector<f64, N>,
        out: &mut SVector<f64, N>,
    ) -> Result<(), RhsError>;
    /// Number of evaluations so far.
    fn evaluations(&self) -> usize;
}

/// Defines a [`Rhs`] that wraps one kind of closure and counts its calls: the closure's bound
/// and how one call fills `out`.
macro_rules! closure_rhs {
    ($(#[$doc:meta])* $name:ident, [$($bound:tt)+], |$f:ident, $t:ident, $y:ident, $out:ident| $call:block) => {
        $(#[$doc])*
        pub struct $name<F> {
            f: F,
            count: usize,
        }

        impl<F> $name<F> {
            /// Wrap a closure.
            pub fn new(f: F) -> Self {
                Self { f, count: 0 }
            }
        }

        impl<const N: usize, F> Rhs<N> for $name<F>
        where
            F: $($bound)+,
        {
            #[inline]
            fn eval(
                &mut self,
                $t: f64,
                $y: &SVector<f64, N>,
                $out: &mut SVector<f64, N>,
            ) -> Result<(), RhsError> {
                self.count += 1;
                let $f = &mut self.f;
                $call
            }
            fn evaluations(&self) -> usize {
                self.count
            }
        }
    };
}

closure_rhs!(
    /// A plain closure `FnMut(t, &y) -> y'` as a [`Rhs`].
    Plain,
    [FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>],
    |f, t, y, out| {
        *out = f(t, y);
        Ok(())
    }
);

closure_rhs!(
    /// A closure `FnMut(t, &y, &mut y')` that writes the derivative in place (into the method's
    /// stage buffer, so nothing is copied), as a [`Rhs`].
    InPlace,
    [FnMut(f64, &SVector<f64, N>, &mut SVector<f64, N>)],
    |f, t, y, out| {
        f(t, y, out);
        Ok(())
    }
);

closure_rhs!(
    /// A fallible closure `FnMut(t, &y) -> Result<y', RhsError>` as a [`Rhs`].
    Fallible,
    [FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, RhsError>],
    |f, t, y, out| {
        *out = f(t, y)?;
        Ok(())
    }
);

/// A continuous extension of one accepted step, valid on `[t_start, t_end]` (or the reverse
/// interval when integrating backwards).
pub trait DenseOutput<const N: usize> {
    /// Time at the start of the step.
    fn t_start(&self) -> f64;
    /// Time at the end of the step.
    fn t_end(&self) -> f64;
    /// The interpolated state at `t` (meant for `t` inside the step; extrapolates outside).
    fn eval(&self, t: f64) -> SVector<f64, N>;
}

/// The result of one trial step.
pub struct Trial<const N: usize> {
    /// Proposed state at t + h.
    pub y_new: SVector<f64, N>,
    /// f(t + h, y_new) (first-same-as-last stage).
    pub f_new: SVector<f64, N>,
    /// Scaled error norm: the step is acceptable when it is at most 1.
    pub err: f64,
}

/// An embedded explicit Runge-Kutta pair with a continuous extension.
///
/// Implementations keep their stage vectors inside `self`, so a step allocates nothing.
pub trait Method<const N: usize>: Default {
    /// The continuous extension of an accepted step.
    type Dense: DenseOutput<N> + Clone;
    /// Exponent of the error in the step-size update, including the Lund stabilisation
    /// correction (Hairer's EXPO1).
    const ERROR_EXPONENT: f64;
    /// Lund stabilisation factor (Hairer's BETA).
    const BETA: f64;
    /// Smallest allowed ratio h_new / h (Hairer's FAC1).
    const FAC_MIN: f64;
    /// Largest allowed ratio h_new / h (Hairer's FAC2).
    const FAC_MAX: f64;
    /// Order used by the initial step guess (Hairer's IORD).
    const ORDER: i32;

    /// Take one trial step of size `h` from `(t, y)` where `f0 = f(t, y)`.
    fn trial<R: Rhs<N>>(
        &mut self,
        rhs: &mut R,
        t: f64,
        y: &SVector<f64, N>,
        f0: &SVector<f64, N>,
        h: f64,
        tol: &Tolerances<N>,
    ) -> Result<Trial<N>, RhsError>;

    /// The continuous extension of the last trial step, which must have been accepted.
    /// `y_new`, `f_new` are that trial's results. May evaluate the right-hand side.
    #[allow(clippy::too_many_arguments)]
    fn dense<R: Rhs<N>>(
        &mut self,
        rhs: &mut R,
        t: f64,
        y: &SVector<f64, N>,
        f0: &SVector<f64, N>,
        h: f64,
        y_new: &SVector<f64, N>,
        f_new: &SVector<f64, N>,
    ) -> Result<Self::Dense, RhsError>;
}
