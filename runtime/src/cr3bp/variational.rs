//! The reference dynamics with its forcing, and the variational equations.
//!
//! Packed layouts (nondimensional, rotating frame):
//! - [`Stm`] (42): state s (6), then the state-transition matrix Phi = d s(t) / d s(t0)
//!   column-major (36), with Phi' = A(t) Phi, A the Jacobian of the vector field;
//! - [`StmAc`] (48): as [`Stm`] plus psi = d s(t) / d a_c (6), psi' = A psi + d f / d a_c.

use super::dynamics::{Cr3bp, State};
use super::forcing::Forcing;
use nalgebra::{Matrix6, SVector, Vector6};

/// State plus state-transition matrix.
pub type Stm = SVector<f64, 42>;
/// State, state-transition matrix and sensitivity to the sail's a_c.
pub type StmAc = SVector<f64, 48>;

/// CR3BP with an applied acceleration: the reference spacecraft's equations of motion.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Dynamics {
    /// The three-body system.
    pub model: Cr3bp,
    /// The applied acceleration.
    pub forcing: Forcing,
}

impl Dynamics {
    /// Natural motion in `model`.
    pub fn natural(model: Cr3bp) -> Self {
        Self {
            model,
            forcing: Forcing::None,
        }
    }

    /// s' at time `t`.
    #[inline]
    pub fn rhs(&self, t: f64, s: &State) -> State {
        self.model.rhs(s, &self.forcing.at(t))
    }

    /// The derivative of the packed state and STM.
    pub fn stm_rhs(&self, t: f64, y: &Stm) -> Stm {
        let mut out = Stm::zeros();
        self.variational_into(t, y.as_slice(), out.as_mut_slice());
        out
    }

    /// The derivative of the packed state, STM and a_c sensitivity.
    pub fn stm_ac_rhs(&self, t: f64, y: &StmAc) -> StmAc {
        let mut out = StmAc::zeros();
        self.variational_into(t, &y.as_slice()[..42], &mut out.as_mut_slice()[..42]);
        let s = State::from_column_slice(&y.as_slice()[..6]);
        let psi = Vector6::from_column_slice(&y.as_slice()[42..]);
        let a = self.model.jacobian(&s);
        let mut dpsi = a * psi;
        let da = self.forcing.d_dac(t);
        for i in 0..3 {
            dpsi[3 + i] += da[i];
        }
        out.as_mut_slice()[42..].copy_from_slice(dpsi.as_slice());
        out
    }

    /// Shared core: state derivative and Phi' = A Phi from a 42-long slice into another.
    fn variational_into(&self, t: f64, y: &[f64], out: &mut [f64]) {
        let s = State::from_column_slice(&y[..6]);
        let phi = Matrix6::from_column_slice(&y[6..42]);
        out[..6].copy_from_slice(self.rhs(t, &s).as_slice());
        out[6..42].copy_from_slice((self.model.jacobian(&s) * phi).as_slice());
    }
}

/// Pack a state with the identity STM (and zero sensitivity) as initial condition.
pub fn stm_initial<const N: usize>(s: &State) -> SVector<f64, N> {
    let mut y = SVector::<f64, N>::zeros();
    y.as_mut_slice()[..6].copy_from_slice(s.as_slice());
    for i in 0..6 {
        y[6 + 7 * i] = 1.0;
    }
    y
}

/// The state part of a packed vector.
pub fn state_of<const N: usize>(y: &SVector<f64, N>) -> State {
    State::from_column_slice(&y.as_slice()[..6])
}

/// The STM part of a packed vector.
pub fn stm_of<const N: usize>(y: &SVector<f64, N>) -> Matrix6<f64> {
    Matrix6::from_column_slice(&y.as_slice()[6..42])
}

/// The a_c sensitivity of a packed [`StmAc`].
pub fn dac_of(y: &StmAc) -> Vector6<f64> {
    Vector6::from_column_slice(&y.as_slice()[42..])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cr3bp::forcing::Sail;
    use crate::integrate::{integrate, Dop853, Options};

    fn propagate(dynamics: &Dynamics, s0: &State, t: f64) -> State {
        let opts = Options::new(1e-13, 1e-13);
        integrate(
            Dop853::default(),
            |t, s| dynamics.rhs(t, s),
            0.0,
            *s0,
            t,
            &opts,
        )
        .unwrap()
        .y
    }

    #[test]
    fn stm_and_ac_sensitivity_match_finite_differences() {
        let ac = 0.02;
        let dynamics = Dynamics {
            model: Cr3bp::default(),
            forcing: Forcing::Sail(Sail::reference(ac)),
        };
        let s0 = State::new(1.17, 0.0, 0.01, 0.0, -0.18, 0.0);
        let t = 1.5;
        let opts = Options::new(1e-13, 1e-13);
        let y = integrate(
            Dop853::default(),
            |t, y| dynamics.stm_ac_rhs(t, y),
            0.0,
            stm_initial::<48>(&s0),
            t,
            &opts,
        )
        .unwrap()
        .y;
        assert!((state_of(&y) - propagate(&dynamics, &s0, t)).norm() < 1e-11);
        let phi = stm_of(&y);
        let h = 1e-6;
        for k in 0..6 {
            let mut sp = s0;
            let mut sm = s0;
            sp[k] += h;
            sm[k] -= h;
            let fd = (propagate(&dynamics, &sp, t) - propagate(&dynamics, &sm, t)) / (2.0 * h);
            let rel = (fd - phi.column(k)).norm() / phi.column(k).norm();
            assert!(rel < 1e-6, "STM column {k}: relative error {rel:e}");
        }
        let with_ac = |ac: f64| Dynamics {
            forcing: Forcing::Sail(Sail::reference(ac)),
            ..dynamics
        };
        let hac = 1e-5;
        let fd = (propagate(&with_ac(ac + hac), &s0, t) - propagate(&with_ac(ac - hac), &s0, t))
            / (2.0 * hac);
        let rel = (fd - dac_of(&y)).norm() / fd.norm();
        assert!(rel < 1e-6, "a_c sensitivity: relative error {rel:e}");
    }
}
