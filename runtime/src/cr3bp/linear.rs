//! Linear modes about a collinear libration point (Szebehely 1967; Richardson 1980).
//!
//! With c2 = (1 - mu)/d^3 + mu/r^3 at the point, the linearised motion is
//! xi'' - 2 eta' - (1 + 2 c2) xi = 0, eta'' + 2 xi' + (c2 - 1) eta = 0, zeta'' + c2 zeta = 0:
//! a saddle (rate `lambda`) times an in-plane centre (frequency `omega_p`) times a vertical centre
//! (frequency `omega_v`). Frequencies are nondimensional (rad per t*).

use super::dynamics::Cr3bp;
use super::libration::LibrationPoint;

/// Linear modes about a collinear point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearModes {
    /// c2 = (1 - mu)/d^3 + mu/r^3 at the point.
    pub c2: f64,
    /// In-plane (Lyapunov) frequency.
    pub omega_p: f64,
    /// Vertical frequency sqrt(c2).
    pub omega_v: f64,
    /// Real eigenvalue of the saddle.
    pub lambda: f64,
    /// Ratio eta-amplitude / xi-amplitude of the in-plane oscillation,
    /// kappa = (omega_p^2 + 1 + 2 c2) / (2 omega_p).
    pub kappa: f64,
}

impl LinearModes {
    /// The modes about a collinear point (None for L4, L5).
    pub fn new(model: &Cr3bp, point: LibrationPoint) -> Option<Self> {
        if !point.is_collinear() {
            return None;
        }
        let x = point.position(model)[0];
        let mu = model.mu;
        let c2 = (1.0 - mu) / (x + mu).abs().powi(3) + mu / (x - 1.0 + mu).abs().powi(3);
        let disc = (9.0 * c2 * c2 - 8.0 * c2).sqrt();
        let omega_p = ((2.0 - c2 + disc) / 2.0).sqrt();
        let lambda = ((c2 - 2.0 + disc) / 2.0).sqrt();
        Some(Self {
            c2,
            omega_p,
            omega_v: c2.sqrt(),
            lambda,
            kappa: (omega_p * omega_p + 1.0 + 2.0 * c2) / (2.0 * omega_p),
        })
    }

    /// Period of the in-plane oscillation, 2 pi / omega_p.
    pub fn in_plane_period(&self) -> f64 {
        std::f64::consts::TAU / self.omega_p
    }

    /// Period of the vertical oscillation, 2 pi / omega_v.
    pub fn vertical_period(&self) -> f64 {
        std::f64::consts::TAU / self.omega_v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cr3bp::dynamics::State;
    use nalgebra::Complex;

    #[test]
    fn modes_are_eigenvalues_of_the_jacobian() {
        let m = Cr3bp::default();
        for p in [LibrationPoint::L1, LibrationPoint::L2, LibrationPoint::L3] {
            let modes = LinearModes::new(&m, p).unwrap();
            let r = p.position(&m);
            let j = m.jacobian(&State::new(r[0], 0.0, 0.0, 0.0, 0.0, 0.0));
            let eig = j.complex_eigenvalues();
            for want in [
                Complex::new(modes.lambda, 0.0),
                Complex::new(0.0, modes.omega_p),
                Complex::new(0.0, modes.omega_v),
            ] {
                let best = eig
                    .iter()
                    .map(|e| (e - want).norm())
                    .fold(f64::MAX, f64::min);
                assert!(best < 1e-10, "{p}: eigenvalue {want} missing from {eig}");
            }
        }
        assert!(LinearModes::new(&m, LibrationPoint::L4).is_none());
    }
}
