//! Error tolerances: one scalar for every component, or one value per component.

use nalgebra::SVector;

/// A relative or absolute tolerance, either one value for all components or one per component
/// (useful when a state mixes nondimensional and SI quantities).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tolerance<const N: usize> {
    /// The same tolerance for every component.
    Scalar(f64),
    /// A tolerance per component.
    PerComponent(SVector<f64, N>),
}

impl<const N: usize> Tolerance<N> {
    /// The tolerance of component `i`.
    #[inline]
    pub fn get(&self, i: usize) -> f64 {
        match self {
            Tolerance::Scalar(v) => *v,
            Tolerance::PerComponent(v) => v[i],
        }
    }

    /// True if every value is finite and non-negative.
    pub fn is_valid(&self) -> bool {
        (0..N).all(|i| {
            let v = self.get(i);
            v.is_finite() && v >= 0.0
        })
    }
}

impl<const N: usize> From<f64> for Tolerance<N> {
    fn from(v: f64) -> Self {
        Tolerance::Scalar(v)
    }
}

impl<const N: usize> From<SVector<f64, N>> for Tolerance<N> {
    fn from(v: SVector<f64, N>) -> Self {
        Tolerance::PerComponent(v)
    }
}

/// The pair of tolerances that defines the error weights sc_i = atol_i + rtol_i max(|y_i|, |y_new_i|)
/// (Hairer's weighting).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances<const N: usize> {
    /// Relative tolerance.
    pub rtol: Tolerance<N>,
    /// Absolute tolerance, in the units of each component.
    pub atol: Tolerance<N>,
}

impl<const N: usize> Tolerances<N> {
    /// Error weight of component `i` for a step from `y` to `y_new`.
    #[inline]
    pub fn weight(&self, i: usize, y: f64, y_new: f64) -> f64 {
        self.atol.get(i) + self.rtol.get(i) * y.abs().max(y_new.abs())
    }

    /// True if both tolerances are valid and no weight can be zero for a zero state.
    pub fn is_valid(&self) -> bool {
        self.rtol.is_valid()
            && self.atol.is_valid()
            && (0..N).all(|i| self.atol.get(i) > 0.0 || self.rtol.get(i) > 0.0)
    }
}
