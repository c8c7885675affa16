//! DOPRI5: the Dormand-Prince 5(4) pair with Shampine's 4th-order continuous extension.
//!
//! Coefficients: J. R. Dormand, P. J. Prince, "A family of embedded Runge-Kutta formulae",
//! J. Comput. Appl. Math. 6 (1980); dense output from L. F. Shampine, "Some practical Runge-Kutta
//! formulas", Math. Comp. 46 (1986); both as in Hairer's `dopri5.f` (Hairer, Nørsett & Wanner,
//! *Solving ODEs I*, Section II.5 and II.6; subroutines DOPCOR and CONTD5).

use super::error::RhsError;
use super::method::{DenseOutput, Method, Rhs, Trial};
use super::tolerance::Tolerances;
use nalgebra::SVector;

const STAGES: usize = 7;

/// Nodes c_i.
const C: [f64; STAGES] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];

/// Stage coefficients a_ij; row 6 holds the 5th-order weights b_i (first-same-as-last).
const A: [[f64; STAGES]; STAGES] = [
    [0.0; STAGES],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
        0.0,
    ],
];

/// Error coefficients e_i = b_i - b*_i (`dopri5.f`: E1..E7).
const E: [f64; STAGES] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// Dense-output coefficients (`dopri5.f`: D1..D7).
const D: [f64; STAGES] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// The DOPRI5 pair; holds its 7 stage vectors so stepping allocates nothing.
#[derive(Clone)]
pub struct Dopri5<const N: usize> {
    k: [SVector<f64, N>; STAGES],
}

impl<const N: usize> Default for Dopri5<N> {
    fn default() -> Self {
        Self {
            k: [SVector::zeros(); STAGES],
        }
    }
}

impl<const N: usize> Dopri5<N> {
    /// sum_j w_j k_j.
    #[inline]
    fn combine(&self, w: &[f64]) -> SVector<f64, N> {
        let mut acc = SVector::<f64, N>::zeros();
        for (j, &a) in w.iter().enumerate() {
            if a != 0.0 {
                acc.axpy(a, &self.k[j], 1.0);
            }
        }
        acc
    }
}

/// The 4th-order continuous extension of one DOPRI5 step (`dopri5.f`: CONTD5).
#[derive(Debug, Clone)]
pub struct Dopri5Dense<const N: usize> {
    t0: f64,
    h: f64,
    r: [SVector<f64, N>; 5],
}

impl<const N: usize> DenseOutput<N> for Dopri5Dense<N> {
    fn t_start(&self) -> f64 {
        self.t0
    }
    fn t_end(&self) -> f64 {
        self.t0 + self.h
    }
    fn eval(&self, t: f64) -> SVector<f64, N> {
        let s = (t - self.t0) / self.h;
        let s1 = 1.0 - s;
        let r = &self.r;
        r[0] + (r[1] + (r[2] + (r[3] + r[4] * s1) * s) * s1) * s
    }
}

impl<const N: usize> Method<N> for Dopri5<N> {
    type Dense = Dopri5Dense<N>;
    const ERROR_EXPONENT: f64 = 0.2 - 0.04 * 0.75;
    const BETA: f64 = 0.04;
    const FAC_MIN: f64 = 0.2;
    const FAC_MAX: f64 = 10.0;
    const ORDER: i32 = 5;

    fn trial<R: Rhs<N>>(
        &mut self,
        rhs: &mut R,
        t: f64,
        y: &SVector<f64, N>,
        f0: &SVector<f64, N>,
        h: f64,
        tol: &Tolerances<N>,
    ) -> Result<Trial<N>, RhsError> {
        self.k[0] = *f0;
        for s in 1..STAGES - 1 {
            let ys = y + self.combine(&A[s][..s]) * h;
            rhs.eval(t + C[s] * h, &ys, &mut self.k[s])?;
        }
        let y_new = y + self.combine(&A[STAGES - 1]) * h;
        rhs.eval(t + h, &y_new, &mut self.k[STAGES - 1])?;
        let f_new = self.k[STAGES - 1];
        let e = self.combine(&E) * h;
        let sum: f64 = (0..N)
            .map(|i| (e[i] / tol.weight(i, y[i], y_new[i])).powi(2))
            .sum();
        let err = (sum / N as f64).sqrt();
        Ok(Trial { y_new, f_new, err })
    }

    fn dense<R: Rhs<N>>(
        &mut self,
        _rhs: &mut R,
        t: f64,
        y: &SVector<f64, N>,
        f0: &SVector<f64, N>,
        h: f64,
        y_new: &SVector<f64, N>,
        f_new: &SVector<f64, N>,
    ) -> Result<Dopri5Dense<N>, RhsError> {
        let dy = y_new - y;
        let bspl = f0 * h - dy;
        let r3 = dy - f_new * h - bspl;
        let r4 = self.combine(&D) * h;
        Ok(Dopri5Dense {
            t0: t,
            h,
            r: [*y, dy, bspl, r3, r4],
        })
    }
}
