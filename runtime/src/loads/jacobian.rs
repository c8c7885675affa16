//! Jacobians of the loads of [`super::body_loads`]: with respect to each body's kinematics and
//! the reference state, and chained through a model's generated kinematics Jacobian to
//! d(loads)/d(q, u).
//!
//! Per primary P, with d = r^O - r_P, rho = r^{i*/O} (a frame, m), r = d + rho and the
//! gravity gradient G(r) = GM (3 r r^T / |r|^5 - I / |r|^3) (1/s^2):
//! - Encke gravity: d/d rho [g(r) - g(d)] = G(r); d/d r^O [g(r) - g(d)] = G(r) - G(d), formed
//!   without cancellation as GM [F / |r|^3 I + 3 / |r|^5 (d rho^T + rho d^T + rho rho^T -
//!   (q + F + q F) d d^T)], with Battin's q and F = (|r| / |d|)^3 - 1 of [`super::gravity`]
//!   (|r|^5 / |d|^5 - 1 = q + F + q F);
//! - gravity gradient, M = k r_b x (I r_b) with k = 3 GM / |r|^5 and r_b = C_ai^T r:
//!   dM/drho = k (skew(r_b) I - skew(I r_b)) C_ai^T - 5 M r^T / |r|^2 (k depends on |r| in
//!   a, C_ai enters through r_b only);
//! - the two-sided sail a = a_c (l . n) |l . n| n with n = C_ai e1:
//!   da/dn = a_c (2 |l . n| n l^T + (l . n) |l . n| I).
//!
//! Body-frame loads are F_b = C_ai^T F_a, so their derivatives with respect to an entry
//! `C_ai[r][c]` also pick up `e_c F_a[r]`. None of these loads depends on the angular
//! velocity or the velocity; those blocks are zero and kept so that the chain rule is general.

use nalgebra::{Matrix3, SMatrix, Vector3};

use crate::constants::L_STAR_M;
use crate::model::{BodyKinematics, KinematicsJacobian, Loads, LoadsJacobian, MassProperties};

use super::{Environment, LoadInstant};

/// Derivatives of one body's loads (force F_i - m_i a^O and torque M_i, both body-frame
/// components, as in [`Loads`]) with respect to that body's [`BodyKinematics`] and the
/// reference state.
///
/// A `_dcm` block has one column per entry of C_ai in row-major order (column `3 r + c` is
/// `d/dC_ai[r][c]`); the `_reference` blocks have one column per component of the
/// nondimensional CR3BP reference state (x, y, z, x', y', z').
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyLoadJacobian {
    /// dF/d r^{i*/O} (N/m; columns a-frame components).
    pub force_position: Matrix3<f64>,
    /// dF/dC_ai (N per unit direction cosine).
    pub force_dcm: SMatrix<f64, 3, 9>,
    /// dF/d omega^{n i} (N s; columns body-frame components). Zero for these loads.
    pub force_angular_velocity: Matrix3<f64>,
    /// dF/d (d^n/dt r^{i*/O}) (N s/m; columns body-frame components). Zero for these loads.
    pub force_velocity: Matrix3<f64>,
    /// dF/d(reference state) (N per nondimensional unit).
    pub force_reference: SMatrix<f64, 3, 6>,
    /// dM/d r^{i*/O} (N m/m; columns a-frame components).
    pub torque_position: Matrix3<f64>,
    /// dM/dC_ai (N m per unit direction cosine).
    pub torque_dcm: SMatrix<f64, 3, 9>,
    /// dM/d omega^{n i} (N m s). Zero for these loads.
    pub torque_angular_velocity: Matrix3<f64>,
    /// dM/d (d^n/dt r^{i*/O}) (N s). Zero for these loads.
    pub torque_velocity: Matrix3<f64>,
    /// dM/d(reference state) (N m per nondimensional unit).
    pub torque_reference: SMatrix<f64, 3, 6>,
}

impl BodyLoadJacobian {
    /// Every block zero.
    pub fn zero() -> Self {
        BodyLoadJacobian {
            force_position: Matrix3::zeros(),
            force_dcm: SMatrix::zeros(),
            force_angular_velocity: Matrix3::zeros(),
            force_velocity: Matrix3::zeros(),
            force_reference: SMatrix::zeros(),
            torque_position: Matrix3::zeros(),
            torque_dcm: SMatrix::zeros(),
            torque_angular_velocity: Matrix3::zeros(),
            torque_velocity: Matrix3::zeros(),
            torque_reference: SMatrix::zeros(),
        }
    }
}

/// The point-mass gravity gradient G(r) = GM (3 r r^T / |r|^5 - I / |r|^3) (1/s^2) for `gm`
/// in m^3/s^2 and `r` the point relative to the primary (m, any frame).
pub fn gravity_gradient_matrix(gm: f64, r: &Vector3<f64>) -> Matrix3<f64> {
    let r2 = r.norm_squared();
    let inv_r3 = 1.0 / (r2 * r2.sqrt());
    gm * inv_r3 * (3.0 / r2 * r * r.transpose() - Matrix3::identity())
}

/// G(d + rho) and G(d + rho) - G(d) (1/s^2), the latter without cancellation for small `rho`:
/// the derivatives of the Encke difference g(d + rho) - g(d) with respect to rho and to d.
/// `gm` in m^3/s^2, `d` the reference point relative to the primary and `rho` the offset (m).
pub fn encke_gradients(
    gm: f64,
    d: &Vector3<f64>,
    rho: &Vector3<f64>,
) -> (Matrix3<f64>, Matrix3<f64>) {
    let d2 = d.norm_squared();
    let q = rho.dot(&(2.0 * d + rho)) / d2;
    let s = 1.0 + q;
    let s_three_halves = s * s.sqrt();
    let f = q * (3.0 + 3.0 * q + q * q) / (1.0 + s_three_halves);
    let inv_r3 = 1.0 / (d2 * d2.sqrt() * s_three_halves);
    let inv_r5 = inv_r3 / (d2 * s);
    let r = d + rho;
    let g_r = gm * (3.0 * inv_r5 * r * r.transpose() - inv_r3 * Matrix3::identity());
    let cross = d * rho.transpose() + rho * d.transpose() + rho * rho.transpose();
    let difference = gm
        * (f * inv_r3 * Matrix3::identity()
            + 3.0 * inv_r5 * (cross - (q + f + q * f) * d * d.transpose()));
    (g_r, difference)
}

/// The skew matrix `skew(v)` with `skew(v) w = v x w`.
fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// The loads of [`super::body_loads`] (the same values, computed the same way, to the rounding of
/// multiply-adds the compiler fuses differently) and, per body,
/// their Jacobian with respect to the body's kinematics and the reference state. Arguments as
/// for [`super::body_loads`]: `t` in s, `reference` the nondimensional CR3BP state of O.
pub fn body_loads_with_jacobian<const NB: usize, const NA: usize>(
    t: f64,
    reference: &[f64; 6],
    kinematics: &[BodyKinematics; NB],
    mass: &[MassProperties; NB],
    environment: &Environment,
) -> (Loads<NB, NA>, [BodyLoadJacobian; NB]) {
    let mut loads = Loads::zero();
    let instant = LoadInstant::new(t, reference, environment);
    let mut out = [BodyLoadJacobian::zero(); NB];
    for i in 0..NB {
        let (k, mp, jac) = (&kinematics[i], &mass[i], &mut out[i]);
        let c = &k.dcm;
        let c_t = c.transpose();
        let rho = k.position;
        // a-frame force F_a and its derivatives with respect to rho, r^O and the normal n.
        let mut force_a = Vector3::zeros();
        let mut f_rho = Matrix3::zeros();
        let mut f_ro = Matrix3::zeros();
        let mut f_n = Matrix3::zeros();
        let mut t_rb_rho = Matrix3::zeros(); // dM/d rho through r_b = C^T r
        let mut t_dcm = SMatrix::<f64, 3, 9>::zeros();
        let mut torque_b = Vector3::zeros();
        for primary in &instant.primaries {
            let (gm, d) = (primary.gm(), primary.d());
            let offset = primary.at(rho);
            force_a += mp.mass * offset.gravity_difference;
            let (g_r, g_diff) = encke_gradients(gm, d, &rho);
            f_rho += mp.mass * g_r;
            f_ro += mp.mass * g_diff;
            if environment.gravity_gradient {
                let r_b = c_t * offset.r;
                let kf = offset.gradient_factor;
                let torque = super::gravity_gradient::torque_with_factor(kf, &r_b, &mp.inertia);
                torque_b += torque;
                // The factor depends on |r| in the a frame, not on r_b: C_ai enters through
                // r_b only (and need not be orthogonal off the unit sphere of the Euler
                // parameters), rho through both.
                let dm_drb = kf * (skew(&r_b) * mp.inertia - skew(&(mp.inertia * r_b)));
                t_rb_rho +=
                    dm_drb * c_t - 5.0 / offset.r.norm_squared() * torque * offset.r.transpose();
                // dr_b/dC[row][col] = e_col r[row].
                for row in 0..3 {
                    for col in 0..3 {
                        let v = dm_drb.column(col) * offset.r[row];
                        let mut target = t_dcm.column_mut(3 * row + col);
                        target += v;
                    }
                }
            }
        }
        if let Some(sail) = &instant.sail {
            let n = c.column(0).into_owned();
            let (l, scale) = (sail.sunlight(), sail.scale());
            let cos = l.dot(&n);
            force_a += mp.mass * sail.relative_acceleration(&n);
            f_n += mp.mass
                * scale
                * (2.0 * cos.abs() * n * l.transpose() + cos * cos.abs() * Matrix3::identity());
        }
        loads.force[i] = c_t * force_a;
        loads.torque[i] = torque_b;
        jac.force_position = c_t * f_rho;
        jac.torque_position = t_rb_rho;
        // F_b = C^T F_a(rho, n = C e1): dF_b/dC[row][col] = e_col F_a[row] + C^T dF_a/dC.
        for row in 0..3 {
            for col in 0..3 {
                let mut v = Vector3::zeros();
                v[col] = force_a[row];
                if col == 0 {
                    v += c_t * f_n.column(row);
                }
                jac.force_dcm.set_column(3 * row + col, &v);
            }
        }
        jac.torque_dcm = t_dcm;
        let f_ref = c_t * f_ro * L_STAR_M;
        let t_ref = t_rb_rho * L_STAR_M; // r_b depends on r^O exactly as on rho
        jac.force_reference
            .fixed_columns_mut::<3>(0)
            .copy_from(&f_ref);
        jac.torque_reference
            .fixed_columns_mut::<3>(0)
            .copy_from(&t_ref);
    }
    (loads, out)
}

/// d(loads)/d(q, u) from the loads' Jacobian with respect to the kinematics and a model's
/// generated kinematics Jacobian ([`crate::KaneModel::derivatives_with_jacobian`] hands it to
/// the loads closure), by the chain rule. The reference state is held fixed.
pub fn chain<const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
    loads: &[BodyLoadJacobian; NB],
    kinematics: &[KinematicsJacobian<NQ, NU>; NB],
) -> LoadsJacobian<NQ, NU, NB, NA> {
    let mut out = LoadsJacobian::<NQ, NU, NB, NA>::zero();
    for b in 0..NB {
        let (l, k) = (&loads[b], &kinematics[b]);
        // The environment's loads do not depend on omega and v: skip those products when
        // their blocks are zero (a comparison of 9 numbers against 3 (NQ + NU) products).
        let moving = l.force_angular_velocity != Matrix3::zeros()
            || l.force_velocity != Matrix3::zeros()
            || l.torque_angular_velocity != Matrix3::zeros()
            || l.torque_velocity != Matrix3::zeros();
        let mut f_q = l.force_position * k.position_q;
        let mut t_q = l.torque_position * k.position_q;
        if moving {
            f_q +=
                l.force_angular_velocity * k.angular_velocity_q + l.force_velocity * k.velocity_q;
            t_q +=
                l.torque_angular_velocity * k.angular_velocity_q + l.torque_velocity * k.velocity_q;
        }
        for j in 0..NQ {
            let dc = &k.dcm_q[j];
            let mut df = Vector3::zeros();
            let mut dt = Vector3::zeros();
            for row in 0..3 {
                for col in 0..3 {
                    let e = dc[(row, col)];
                    if e != 0.0 {
                        df += l.force_dcm.column(3 * row + col) * e;
                        dt += l.torque_dcm.column(3 * row + col) * e;
                    }
                }
            }
            let mut fc = f_q.column_mut(j);
            fc += df;
            let mut tc = t_q.column_mut(j);
            tc += dt;
        }
        out.force_q[b] = f_q;
        out.torque_q[b] = t_q;
        if moving {
            out.force_u[b] =
                l.force_angular_velocity * k.angular_velocity_u + l.force_velocity * k.velocity_u;
            out.torque_u[b] =
                l.torque_angular_velocity * k.angular_velocity_u + l.torque_velocity * k.velocity_u;
        }
    }
    out
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // (row, column) index arithmetic reads better
mod tests {
    use super::*;
    use crate::attitude::dcm_from_321;
    use crate::constants::{gm_earth_m3_s2, gm_moon_m3_s2};
    use crate::cr3bp::Sail;
    use crate::loads::gravity::encke_difference;
    use crate::loads::{body_loads, SailEnvironment};

    /// Weights of the 8th-order central first derivative at offsets 1..=4.
    const W8: [f64; 4] = [4.0 / 5.0, -1.0 / 5.0, 4.0 / 105.0, -1.0 / 280.0];

    /// Central difference of f along coordinate k of x with step h.
    fn central<const N: usize>(
        f: &dyn Fn(&[f64; N]) -> Vec<f64>,
        x: &[f64; N],
        k: usize,
        h: f64,
    ) -> Vec<f64> {
        let mut d = vec![0.0; f(x).len()];
        for (j, w) in W8.iter().enumerate() {
            let (mut xp, mut xm) = (*x, *x);
            xp[k] += (j + 1) as f64 * h;
            xm[k] -= (j + 1) as f64 * h;
            let (fp, fm) = (f(&xp), f(&xm));
            for i in 0..d.len() {
                d[i] += w * (fp[i] - fm[i]) / h;
            }
        }
        d
    }

    /// Worst error of `jac` (rows of outputs, column k = d/dx_k) against central differences,
    /// relative to the largest entry of each row. 1e-8: the differences are good to about
    /// 1e-12 here (steps chosen so the rounding error eps |f| / h stays there, and every
    /// function is smooth on scales far above the step), a wrong term is off by O(1).
    fn check<const N: usize>(
        what: &str,
        f: &dyn Fn(&[f64; N]) -> Vec<f64>,
        x: &[f64; N],
        h: &[f64; N],
        jac: &dyn Fn(usize, usize) -> f64,
    ) -> f64 {
        let m = f(x).len();
        let fd: Vec<Vec<f64>> = (0..N).map(|k| central(f, x, k, h[k])).collect();
        let mut worst = 0.0f64;
        for i in 0..m {
            let scale = (0..N).map(|k| jac(i, k).abs()).fold(0.0, f64::max);
            for k in 0..N {
                let err = (fd[k][i] - jac(i, k)).abs() / scale.max(1e-300);
                assert!(
                    err < 1e-8,
                    "{what}[{i}][{k}]: {:e} vs differences {:e} ({err:e})",
                    jac(i, k),
                    fd[k][i]
                );
                worst = worst.max(err);
            }
        }
        worst
    }

    #[test]
    fn encke_gradients_match_central_differences() {
        let r_o = Vector3::new(0.8369, 0.012, 0.05) * L_STAR_M;
        for (r_p, gm) in [
            (
                Vector3::new(-crate::constants::MU * L_STAR_M, 0.0, 0.0),
                gm_earth_m3_s2(),
            ),
            (
                Vector3::new((1.0 - crate::constants::MU) * L_STAR_M, 0.0, 0.0),
                gm_moon_m3_s2(),
            ),
        ] {
            let d = r_o - r_p;
            for size in [1.0, 1e3, 1e6] {
                let rho = Vector3::new(0.3, -0.8, 0.52).normalize() * size;
                let (g_r, g_diff) = encke_gradients(gm, &d, &rho);
                // Symmetric and equal to the plain gradient at r.
                let plain = gravity_gradient_matrix(gm, &(d + rho));
                assert!((g_r - plain).norm() < 1e-14 * plain.norm());
                assert!((g_diff - g_diff.transpose()).norm() <= 1e-14 * g_diff.norm());
                let x = [d.x, d.y, d.z, rho.x, rho.y, rho.z];
                let f = |x: &[f64; 6]| {
                    let d = Vector3::new(x[0], x[1], x[2]);
                    let rho = Vector3::new(x[3], x[4], x[5]);
                    encke_difference(gm, d, rho).as_slice().to_vec()
                };
                let h = [1e5; 6];
                check("d/d(d)", &f, &x, &h, &|i, k| {
                    if k < 3 {
                        g_diff[(i, k)]
                    } else {
                        g_r[(i, k - 3)]
                    }
                });
            }
        }
    }

    fn environment() -> Environment {
        Environment {
            gravity_gradient: true,
            sail: Some(SailEnvironment {
                ac: 0.01,
                reference: Some(Sail::reference(0.01)),
            }),
        }
    }

    fn setup() -> ([f64; 6], [BodyKinematics; 2], [MassProperties; 2]) {
        let reference = [1.12, 0.03, -0.04, 0.01, 0.2, 0.02];
        let kin = [
            BodyKinematics {
                position: Vector3::new(120.0, -40.0, 15.0),
                dcm: dcm_from_321([0.4, -0.3, 0.7]),
                angular_velocity: Vector3::new(0.01, 0.02, -0.03),
                velocity: Vector3::new(0.1, 0.0, -0.2),
            },
            BodyKinematics {
                position: Vector3::new(-3.0e5, 2.0e5, 1.0e4),
                dcm: dcm_from_321([-1.1, 0.5, 2.0]),
                angular_velocity: Vector3::zeros(),
                velocity: Vector3::zeros(),
            },
        ];
        let mass = [
            MassProperties {
                mass: 100.0,
                inertia: Matrix3::new(7.0, 0.3, -0.2, 0.3, 11.0, 0.1, -0.2, 0.1, 12.0),
            },
            MassProperties {
                mass: 50.0,
                inertia: Matrix3::from_diagonal(&Vector3::new(800.0, 400.0, 1200.0)),
            },
        ];
        (reference, kin, mass)
    }

    #[test]
    fn body_load_jacobian_matches_central_differences() {
        let (reference, kin, mass) = setup();
        let env = environment();
        let t = 2.0e5;
        let (loads, jac): (Loads<2>, _) =
            body_loads_with_jacobian(t, &reference, &kin, &mass, &env);
        let flat = |l: &Loads<2>, b: usize| {
            let mut v = l.force[b].as_slice().to_vec();
            v.extend(l.torque[b].as_slice());
            v
        };
        // The same arithmetic; the compiler may fuse different multiply-adds in the two
        // functions (fp-contract, .cargo/config.toml), so equal to a few roundings.
        let plain = body_loads(t, &reference, &kin, &mass, &env);
        for b in 0..2 {
            for (x, y) in flat(&loads, b).iter().zip(flat(&plain, b)) {
                assert!(
                    (x - y).abs() <= 8.0 * f64::EPSILON * x.abs(),
                    "body {b}: {x} {y}"
                );
            }
        }
        for b in 0..2 {
            let j = &jac[b];
            // Position (3) and the nine direction cosines (row-major).
            let k = &kin[b];
            let mut x = [0.0; 12];
            x[..3].copy_from_slice(k.position.as_slice());
            for r in 0..3 {
                for c in 0..3 {
                    x[3 + 3 * r + c] = k.dcm[(r, c)];
                }
            }
            let f = |x: &[f64; 12]| {
                let mut kin = kin;
                kin[b].position = Vector3::new(x[0], x[1], x[2]);
                kin[b].dcm = Matrix3::from_fn(|r, c| x[3 + 3 * r + c]);
                flat(&body_loads(t, &reference, &kin, &mass, &env), b)
            };
            let mut h = [1e-3; 12];
            h[..3].copy_from_slice(&[1e4; 3]);
            let worst = check("kinematics", &f, &x, &h, &|i, k| match (i < 3, k < 3) {
                (true, true) => j.force_position[(i, k)],
                (true, false) => j.force_dcm[(i, k - 3)],
                (false, true) => j.torque_position[(i - 3, k)],
                (false, false) => j.torque_dcm[(i - 3, k - 3)],
            });
            // The reference state (nondimensional).
            let g = |x: &[f64; 6]| flat(&body_loads(t, x, &kin, &mass, &env), b);
            let worst_ref = check("reference", &g, &reference, &[1e-4; 6], &|i, k| {
                if i < 3 {
                    j.force_reference[(i, k)]
                } else {
                    j.torque_reference[(i - 3, k)]
                }
            });
            println!("body {b}: kinematics {worst:.1e}, reference {worst_ref:.1e}");
            assert_eq!(j.force_angular_velocity, Matrix3::zeros());
            assert_eq!(j.torque_velocity, Matrix3::zeros());
        }
    }
}
