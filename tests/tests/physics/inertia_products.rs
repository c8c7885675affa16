//! Products of inertia (`full(..)`) against an independent construction of the same mass
//! distribution: principal inertias `diag(..)` turned by a mounting (`child_frame`). The rotated
//! model's inertia matrices are C D C^T with C from rotation matrices written here by hand, so a
//! product of inertia in the wrong slot or with the wrong sign in the generated equations (or a
//! mounting turned the wrong way) makes the two models' u' differ by O(1).
//!
//! - `Mounted`: a root B of unit principal inertias with a welded K at its center whose
//!   principal axes are turned by C_K, and a hinged P whose principal axes are turned by C_P
//!   in its joint's moving frame.
//! - `Full`: the same two bodies with their inertia matrices given by entries: the root's
//!   1 + C_K D_K C_K^T (K's mass added to the root's, both centers coincide) and P's
//!   C_P D_P C_P^T.

use kane_runtime::nalgebra::{Matrix3, SVector, Vector3};
use kane_runtime::{kane_model, KaneModel, Loads};
use kane_tests::sample::Sample;

#[kane_model(
    reference = rotating(axis = 3, rate = omega),
    root = floating(B, orientation = euler_parameters, angular = [u1, u2, u3], linear = [u5, u6, u7]),
    body(B, mass = 3.0, inertia = diag(1.0, 1.0, 1.0)),
    body(K, mass = 4.0, inertia = diag(2.0, 3.0, 4.5)),
    body(P, mass = 1.5, inertia = diag(0.3, 0.8, 1.2)),
    joint(weld(B -> K,
        child_frame = [rotate(1, deg(30)), rotate(2, deg(40)), rotate(3, deg(-25))],
        at = [0.0, 0.0, 0.0], to_child = [0.0, 0.0, 0.0])),
    joint(revolute(B -> P, axis = 3, angle = a, speed = w,
        child_frame = [rotate(3, deg(45)), rotate(2, deg(30)), rotate(1, deg(-20))],
        at = [0.3, -0.2, 0.5], to_child = [0.0, 0.0, 0.0])),
)]
struct Mounted {
    omega: f64,
}

#[kane_model(
    reference = rotating(axis = 3, rate = omega),
    root = floating(B, orientation = euler_parameters, angular = [u1, u2, u3], linear = [u5, u6, u7]),
    body(B, mass = 7.0, inertia = full(b11, b22, b33, b12, b23, b13)),
    body(P, mass = 1.5, inertia = full(p11, p22, p33, p12, p23, p13)),
    joint(revolute(B -> P, axis = 3, angle = a, speed = w,
        at = [0.3, -0.2, 0.5], to_child = [0.0, 0.0, 0.0])),
)]
struct Full {
    omega: f64,
    b11: f64,
    b22: f64,
    b33: f64,
    b12: f64,
    b23: f64,
    b13: f64,
    p11: f64,
    p22: f64,
    p33: f64,
    p12: f64,
    p23: f64,
    p13: f64,
}

/// The right-handed turn by `x` rad about axis `k` (1, 2, 3): [v]_before = R [v]_after.
fn turn(k: usize, x: f64) -> Matrix3<f64> {
    let (c, s) = (x.cos(), x.sin());
    match k {
        1 => Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
        2 => Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
        _ => Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
    }
}

/// C D C^T for a body-fixed sequence of turns (axis, degrees) and principal inertias D.
fn turned(turns: &[(usize, f64)], principal: [f64; 3]) -> Matrix3<f64> {
    let c = turns
        .iter()
        .fold(Matrix3::<f64>::identity(), |c, &(k, deg)| {
            c * turn(k, deg.to_radians())
        });
    c * Matrix3::from_diagonal(&Vector3::from(principal)) * c.transpose()
}

#[test]
fn products_of_inertia_agree_with_turned_principal_axes() {
    let omega = 2.66e-6;
    let root = Matrix3::identity() + turned(&[(1, 30.0), (2, 40.0), (3, -25.0)], [2.0, 3.0, 4.5]);
    let panel = turned(&[(3, 45.0), (2, 30.0), (1, -20.0)], [0.3, 0.8, 1.2]);
    // Every product is well away from zero and from the others' magnitudes (the root's
    // -0.32, -0.44, 1.14; the panel's -0.17, 0.34, 0.18), so a slot swapped or a sign flipped
    // shows.
    for m in [&root, &panel] {
        let p = [m[(0, 1)], m[(1, 2)], m[(0, 2)]];
        for (a, b) in [(0, 1), (1, 2), (0, 2)] {
            assert!(
                p[a].abs() > 0.1 && (p[a].abs() - p[b].abs()).abs() > 0.01,
                "{m}"
            );
        }
    }
    let full = Full {
        omega,
        b11: root[(0, 0)],
        b22: root[(1, 1)],
        b33: root[(2, 2)],
        b12: root[(0, 1)],
        b23: root[(1, 2)],
        b13: root[(0, 2)],
        p11: panel[(0, 0)],
        p22: panel[(1, 1)],
        p33: panel[(2, 2)],
        p12: panel[(0, 1)],
        p23: panel[(1, 2)],
        p13: panel[(0, 2)],
    };
    let mounted = Mounted { omega };
    let mut rng = Sample::new(41);
    for _ in 0..20 {
        // Euler parameters, the position of B relative to O and the hinge angle.
        let mut q = SVector::<f64, 8>::from_fn(|_, _| rng.range(-3.0, 3.0));
        let e = rng.euler_parameters();
        for (k, &slot) in Full::FLOATING_ROOT.unwrap().orientation.iter().enumerate() {
            q[slot] = e[k];
        }
        let u = SVector::<f64, 7>::from_fn(|_, _| rng.range(-1.0, 1.0));
        // Loads on the root only (its frame is the same in both models).
        let force = Vector3::from_fn(|_, _| rng.range(-2.0, 2.0));
        let torque = Vector3::from_fn(|_, _| rng.range(-2.0, 2.0));
        let (qa, ua) = mounted.derivatives(&q, &u, |_| Loads {
            force: [force, Vector3::zeros(), Vector3::zeros()],
            torque: [torque, Vector3::zeros(), Vector3::zeros()],
            joint: [],
        });
        let (qb, ub) = full.derivatives(&q, &u, |_| Loads {
            force: [force, Vector3::zeros()],
            torque: [torque, Vector3::zeros()],
            joint: [],
        });
        assert_eq!(qa, qb, "q' is kinematics alone");
        // Both are a few hundred roundings of O(1) values: 1e-12 relative to the largest.
        let scale = ua.amax().max(1.0);
        assert!(
            (ua - ub).amax() < 1e-12 * scale,
            "u' mounted {ua} vs full {ub}"
        );
    }
}
