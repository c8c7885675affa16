//! CR3BP equations of motion in the rotating frame `a` (docs/MODEL.md §5), nondimensional units
//! (length L*, time t*, so the rotation rate and GM are 1).
//!
//! State s = (x, y, z, x', y', z'): position of the spacecraft relative to the barycenter and its
//! velocity relative to the rotating frame, both in a components. Earth at (-mu, 0, 0), Moon at
//! (1 - mu, 0, 0).

use crate::constants::MU;
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// A CR3BP state (x, y, z, x', y', z'), nondimensional, rotating frame.
pub type State = Vector6<f64>;

/// The circular restricted three-body problem with mass parameter `mu`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cr3bp {
    /// Mass parameter mu = m_Moon / (m_Earth + m_Moon).
    pub mu: f64,
}

impl Default for Cr3bp {
    /// The Earth-Moon system of docs/MODEL.md §1.
    fn default() -> Self {
        Self { mu: MU }
    }
}

impl Cr3bp {
    /// A system with mass parameter `mu`.
    pub fn new(mu: f64) -> Self {
        Self { mu }
    }

    /// Positions of the two primaries (Earth, Moon) with their gravitational parameters.
    fn primaries(&self) -> [(Vector3<f64>, f64); 2] {
        [
            (Vector3::new(-self.mu, 0.0, 0.0), 1.0 - self.mu),
            (Vector3::new(1.0 - self.mu, 0.0, 0.0), self.mu),
        ]
    }

    /// Point-mass gravity of Earth and Moon at `r` (inertial acceleration, a components).
    #[inline]
    pub fn gravity(&self, r: &Vector3<f64>) -> Vector3<f64> {
        let [earth, moon] = self.primaries();
        let from = |(rp, gm): (Vector3<f64>, f64)| {
            let d = r - rp;
            -d * (gm / d.norm().powi(3))
        };
        // The sum from zero, as the iterator's was (the sign of a zero component).
        Vector3::zeros() + from(earth) + from(moon)
    }

    /// Gradient of [`Cr3bp::gravity`] with respect to position (symmetric 3x3).
    pub fn gravity_gradient(&self, r: &Vector3<f64>) -> Matrix3<f64> {
        self.primaries()
            .iter()
            .map(|(rp, gm)| {
                let d = r - rp;
                let n2 = d.norm_squared();
                let n = n2.sqrt();
                (d * d.transpose() * (3.0 / n2) - Matrix3::identity()) * (*gm / (n2 * n))
            })
            .sum()
    }

    /// Rotating-frame acceleration (x'', y'', z'') with an applied acceleration `applied`.
    #[inline]
    pub fn acceleration(&self, s: &State, applied: &Vector3<f64>) -> Vector3<f64> {
        let r = s.fixed_rows::<3>(0).into_owned();
        let g = self.gravity(&r);
        Vector3::new(
            2.0 * s[4] + s[0] + g[0] + applied[0],
            -2.0 * s[3] + s[1] + g[1] + applied[1],
            g[2] + applied[2],
        )
    }

    /// Time derivative of the state with an applied acceleration.
    #[inline]
    pub fn rhs(&self, s: &State, applied: &Vector3<f64>) -> State {
        let a = self.acceleration(s, applied);
        Vector6::new(s[3], s[4], s[5], a[0], a[1], a[2])
    }

    /// Jacobian of [`Cr3bp::rhs`] with respect to the state (the applied acceleration here is
    /// state-independent).
    pub fn jacobian(&self, s: &State) -> Matrix6<f64> {
        let r = s.fixed_rows::<3>(0).into_owned();
        let mut j = Matrix6::zeros();
        j.fixed_view_mut::<3, 3>(0, 3).fill_with_identity();
        let mut uxx = self.gravity_gradient(&r);
        uxx[(0, 0)] += 1.0;
        uxx[(1, 1)] += 1.0;
        j.fixed_view_mut::<3, 3>(3, 0).copy_from(&uxx);
        j[(3, 4)] = 2.0;
        j[(4, 3)] = -2.0;
        j
    }

    /// Jacobi constant C = x^2 + y^2 + 2(1-mu)/d + 2 mu/r - v^2.
    pub fn jacobi(&self, s: &State) -> f64 {
        let r = s.fixed_rows::<3>(0).into_owned();
        let [(re, ge), (rm, gm)] = self.primaries();
        let v2 = s.fixed_rows::<3>(3).norm_squared();
        s[0] * s[0] + s[1] * s[1] + 2.0 * ge / (r - re).norm() + 2.0 * gm / (r - rm).norm() - v2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobian_matches_finite_differences() {
        let m = Cr3bp::default();
        let s = State::new(0.83, 0.05, 0.02, 0.01, -0.1, 0.03);
        let j = m.jacobian(&s);
        let a = Vector3::new(1e-3, -2e-3, 3e-3);
        for k in 0..6 {
            let h = 1e-6;
            let mut sp = s;
            let mut sm = s;
            sp[k] += h;
            sm[k] -= h;
            let col = (m.rhs(&sp, &a) - m.rhs(&sm, &a)) / (2.0 * h);
            assert!((col - j.column(k)).norm() < 1e-7, "column {k}");
        }
    }

    #[test]
    fn jacobi_constant_is_conserved_by_the_vector_field() {
        // dC/dt = grad C . s' must vanish for natural motion.
        let m = Cr3bp::default();
        let s = State::new(1.1, 0.1, -0.05, 0.02, 0.1, -0.01);
        let f = m.rhs(&s, &Vector3::zeros());
        let h = 1e-6;
        let dc = (m.jacobi(&(s + f * h)) - m.jacobi(&(s - f * h))) / (2.0 * h);
        assert!(dc.abs() < 1e-9, "dC/dt = {dc:e}");
    }
}
