//! The Jacobian of a model by central differences of its generated functions, for models
//! declared with `jacobian = false` (big models, where the symbolic Jacobian would be most of
//! the generated code): what [`KaneModel::derivatives_with_jacobian`] returns for them.
//!
//! Steps are 1e-6 max(|x|, 1) per coordinate and speed (truncation h^2 ~ 1e-12 against
//! rounding eps/h ~ 1e-10 of the functions' size); the loads enter linearly, so their
//! derivative is taken with unit steps, exactly up to rounding. The loads closure is called
//! once, as for the symbolic Jacobian, with the kinematics' Jacobian by differences.

use nalgebra::{SMatrix, SVector, Vector3};

use crate::model::{BodyKinematics, Jacobian, KaneModel, KinematicsJacobian, Loads, LoadsJacobian};

/// Relative step of the central differences in q and u.
const STEP: f64 = 1e-6;

fn step(x: f64) -> f64 {
    STEP * x.abs().max(1.0)
}

/// u' = A(q)^-1 w(q, u, loads) (Cholesky; A is symmetric positive definite).
fn udot<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
    model: &M,
    q: &SVector<f64, NQ>,
    u: &SVector<f64, NU>,
    loads: &Loads<NB, NA>,
) -> SVector<f64, NU>
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    let w = model.forcing(q, u, loads);
    match model.mass_matrix(q).cholesky() {
        Some(c) => c.solve(&w),
        None => SVector::from_element(f64::NAN),
    }
}

/// Central difference of `f` along coordinate `j` of q (j < NQ) or speed `j - NQ` of u.
fn along<const NQ: usize, const NU: usize, T>(
    q: &SVector<f64, NQ>,
    u: &SVector<f64, NU>,
    j: usize,
    f: impl Fn(&SVector<f64, NQ>, &SVector<f64, NU>) -> T,
    diff: impl Fn(T, T, f64) -> T,
) -> T {
    let (mut qp, mut up, mut qm, mut um) = (*q, *u, *q, *u);
    let h = if j < NQ {
        let h = step(q[j]);
        qp[j] += h;
        qm[j] -= h;
        h
    } else {
        let h = step(u[j - NQ]);
        up[j - NQ] += h;
        um[j - NQ] -= h;
        h
    };
    diff(f(&qp, &up), f(&qm, &um), 2.0 * h)
}

/// The kinematics' Jacobian of every body by central differences.
fn kinematics_jacobian<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
    model: &M,
    q: &SVector<f64, NQ>,
    u: &SVector<f64, NU>,
) -> [KinematicsJacobian<NQ, NU>; NB]
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    let mut out: [KinematicsJacobian<NQ, NU>; NB] = [KinematicsJacobian {
        position_q: SMatrix::zeros(),
        dcm_q: [nalgebra::Matrix3::zeros(); NQ],
        angular_velocity_q: SMatrix::zeros(),
        angular_velocity_u: SMatrix::zeros(),
        velocity_q: SMatrix::zeros(),
        velocity_u: SMatrix::zeros(),
    }; NB];
    for j in 0..NQ + NU {
        let d: [BodyKinematics; NB] = along(
            q,
            u,
            j,
            |q, u| model.kinematics(q, u),
            |p, m, h| {
                std::array::from_fn(|b| BodyKinematics {
                    position: (p[b].position - m[b].position) / h,
                    dcm: (p[b].dcm - m[b].dcm) / h,
                    angular_velocity: (p[b].angular_velocity - m[b].angular_velocity) / h,
                    velocity: (p[b].velocity - m[b].velocity) / h,
                })
            },
        );
        for (k, db) in out.iter_mut().zip(&d) {
            if j < NQ {
                k.position_q.set_column(j, &db.position);
                k.dcm_q[j] = db.dcm;
                k.angular_velocity_q.set_column(j, &db.angular_velocity);
                k.velocity_q.set_column(j, &db.velocity);
            } else {
                k.angular_velocity_u
                    .set_column(j - NQ, &db.angular_velocity);
                k.velocity_u.set_column(j - NQ, &db.velocity);
            }
        }
    }
    out
}

/// q', u' and their Jacobian (the same blocks as the symbolic one, loads chained) by central
/// differences of `model`'s generated functions.
pub fn derivatives_with_jacobian<
    M,
    F,
    const NQ: usize,
    const NU: usize,
    const NB: usize,
    const NA: usize,
>(
    model: &M,
    q: &SVector<f64, NQ>,
    u: &SVector<f64, NU>,
    loads: F,
) -> (SVector<f64, NQ>, SVector<f64, NU>, Jacobian<NQ, NU, NB, NA>)
where
    M: KaneModel<NQ, NU, NB, NA>,
    F: FnOnce(
        &[BodyKinematics; NB],
        &[KinematicsJacobian<NQ, NU>; NB],
    ) -> (Loads<NB, NA>, Option<LoadsJacobian<NQ, NU, NB, NA>>),
{
    let kinematics = model.kinematics(q, u);
    let (l, lj) = loads(&kinematics, &kinematics_jacobian(model, q, u));
    let qd = model.qdot(q, u);
    let ud = udot(model, q, u, &l);
    let mut jac: Jacobian<NQ, NU, NB, NA> = Jacobian {
        qdot_q: SMatrix::zeros(),
        qdot_u: SMatrix::zeros(),
        udot_q: SMatrix::zeros(),
        udot_u: SMatrix::zeros(),
        udot_force: [SMatrix::zeros(); NB],
        udot_torque: [SMatrix::zeros(); NB],
        udot_joint: SMatrix::zeros(),
    };
    for j in 0..NQ + NU {
        let dq: SVector<f64, NQ> = along(q, u, j, |q, u| model.qdot(q, u), |p, m, h| (p - m) / h);
        let du: SVector<f64, NU> =
            along(q, u, j, |q, u| udot(model, q, u, &l), |p, m, h| (p - m) / h);
        if j < NQ {
            jac.qdot_q.set_column(j, &dq);
            jac.udot_q.set_column(j, &du);
        } else {
            jac.qdot_u.set_column(j - NQ, &dq);
            jac.udot_u.set_column(j - NQ, &du);
        }
    }
    // u' is affine in the loads: unit steps give its derivative exactly up to rounding.
    let response = |change: &dyn Fn(&mut Loads<NB, NA>, f64)| {
        let (mut p, mut m) = (l, l);
        change(&mut p, 1.0);
        change(&mut m, -1.0);
        (udot(model, q, u, &p) - udot(model, q, u, &m)) / 2.0
    };
    for b in 0..NB {
        for c in 0..3 {
            let e = Vector3::from_fn(|i, _| if i == c { 1.0 } else { 0.0 });
            jac.udot_force[b].set_column(c, &response(&|l, s| l.force[b] += e * s));
            jac.udot_torque[b].set_column(c, &response(&|l, s| l.torque[b] += e * s));
        }
    }
    for a in 0..NA {
        jac.udot_joint
            .set_column(a, &response(&|l, s| l.joint[a] += s));
    }
    if let Some(lj) = lj {
        for b in 0..NB {
            jac.udot_q += jac.udot_force[b] * lj.force_q[b] + jac.udot_torque[b] * lj.torque_q[b];
            jac.udot_u += jac.udot_force[b] * lj.force_u[b] + jac.udot_torque[b] * lj.torque_u[b];
        }
        jac.udot_q += jac.udot_joint * lj.joint_q;
        jac.udot_u += jac.udot_joint * lj.joint_u;
    }
    (qd, ud, jac)
}
