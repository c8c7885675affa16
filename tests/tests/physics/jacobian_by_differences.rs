//! `jacobian = false`: the Jacobian by central differences of the generated functions, against
//! the symbolic one of the same model.

use kane_models::TwoBody;
use kane_runtime::nalgebra::{SMatrix, SVector, Vector3};
use kane_runtime::{kane_model, KaneModel, Loads, LoadsJacobian};

/// The paper's two-body spacecraft again, without the symbolic Jacobian.
#[kane_model(
    reference = rotating(axis = 3, rate = omega),
    root = floating(B,
        orientation = euler_parameters(e1, e2, e3, e4),
        angular = [u1, u2, u3],
        linear = [u5, u6, u7],
        position = [g1, g2, g3]),
    jacobian = false,
    body(B, mass = m_b, inertia = diag(ib1, ib2, ib3)),
    body(R, mass = m_r, inertia = diag(ir1, ir2, ir3)),
    joint(revolute(B -> R, axis = 3, angle = beta, speed = u4,
        at = [s1, s2, s3], to_child = [j1, j2, j3])),
)]
#[derive(Clone, Copy, Debug, PartialEq)]
struct TwoBodyByDifferences {
    omega: f64,
    m_b: f64,
    m_r: f64,
    ib1: f64,
    ib2: f64,
    ib3: f64,
    ir1: f64,
    ir2: f64,
    ir3: f64,
    s1: f64,
    s2: f64,
    s3: f64,
    j1: f64,
    j2: f64,
    j3: f64,
}

#[test]
fn differences_agree_with_the_symbolic_jacobian() {
    let p = [
        ("omega", 2.66e-6),
        ("m_b", 100.0),
        ("m_r", 80.0),
        ("ib1", 833.6),
        ("ib2", 820.0),
        ("ib3", 12.5),
        ("ir1", 640.0),
        ("ir2", 655.0),
        ("ir3", 3.2),
        ("s1", 0.1),
        ("s2", -0.05),
        ("s3", 5.0),
        ("j1", 0.01),
        ("j2", 0.02),
        ("j3", 5.0),
    ];
    let (mut symbolic, mut differences) = (TwoBody::default(), TwoBodyByDifferences::default());
    for (k, v) in p {
        assert!(symbolic.set_parameter(k, v) && differences.set_parameter(k, v));
    }
    assert_eq!(TwoBodyByDifferences::OPERATIONS.jacobian.total(), 0);
    let n = (0.1f64 * 0.1 + 0.2 * 0.2 + 0.3 * 0.3 + 0.9 * 0.9).sqrt();
    let q = SVector::<f64, 8>::from_column_slice(&[
        0.1 / n,
        -0.2 / n,
        0.3 / n,
        0.9 / n,
        0.7,
        120.0,
        -30.0,
        4.0,
    ]);
    let u = SVector::<f64, 7>::from_column_slice(&[0.01, -0.02, 0.03, 5.0, 0.2, -0.1, 0.05]);
    // Loads that depend on the state: a force along each body's b1 proportional to its
    // position's x, with that dependence's Jacobian through the kinematics.
    let loads = |k: &[kane_runtime::BodyKinematics; 2],
                 kj: &[kane_runtime::KinematicsJacobian<8, 7>; 2]| {
        let mut l = Loads::<2>::zero();
        let mut lj = LoadsJacobian::<8, 7, 2>::zero();
        for b in 0..2 {
            l.force[b] = Vector3::new(0.3 * k[b].position.x, 0.0, 0.0);
            l.torque[b] = Vector3::new(0.0, 0.02, -0.01);
            let row: SMatrix<f64, 1, 8> = kj[b].position_q.row(0) * 0.3;
            lj.force_q[b].set_row(0, &row);
        }
        (l, Some(lj))
    };
    let (qd_s, ud_s, js) = symbolic.derivatives_with_jacobian(&q, &u, loads);
    let (qd_d, ud_d, jd) = differences.derivatives_with_jacobian(&q, &u, loads);
    assert!((qd_s - qd_d).norm() <= 1e-14 * qd_s.norm());
    assert!((ud_s - ud_d).norm() <= 1e-12 * ud_s.norm());
    let rel = |a: f64, b: f64| a / b.max(1e-12);
    let blocks = [
        rel((js.qdot_q - jd.qdot_q).norm(), js.qdot_q.norm()),
        rel((js.qdot_u - jd.qdot_u).norm(), js.qdot_u.norm()),
        rel((js.udot_q - jd.udot_q).norm(), js.udot_q.norm()),
        rel((js.udot_u - jd.udot_u).norm(), js.udot_u.norm()),
        rel(
            (js.udot_force[1] - jd.udot_force[1]).norm(),
            js.udot_force[1].norm(),
        ),
        rel(
            (js.udot_torque[0] - jd.udot_torque[0]).norm(),
            js.udot_torque[0].norm(),
        ),
    ];
    eprintln!("differences against the symbolic Jacobian, per block: {blocks:?}");
    // Central differences with relative steps 1e-6: truncation ~1e-12 and rounding ~1e-10
    // relative; the loads' blocks are differences of an affine map (rounding only).
    assert!(blocks.iter().all(|&e| e < 1e-7), "{blocks:?}");
}
