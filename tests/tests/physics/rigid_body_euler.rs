//! rigid_body's u' against Euler's and Newton's equations written by hand (docs/MODEL.md §4):
//! omega^{n b} = Omega a3 + omega^{a b}, I alpha + omega x I omega = M,
//! m (v' + omega^{n b} x v) = F, all in b components.

use kane_models::RigidBody;
use kane_runtime::nalgebra::{SVector, Vector3};
use kane_runtime::{KaneModel, Loads};
use kane_tests::rotation::{cross, dcm_from_euler_parameters};
use kane_tests::sample::Sample;

/// Relative agreement required of two evaluations of the same equations in double precision:
/// both are a few hundred roundings from the exact value, so 1e-10 leaves a wide margin.
const TOL: f64 = 1e-10;

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= TOL * scale
}

#[test]
fn udot_matches_eulers_equations() {
    let mut rng = Sample::new(11);
    for case in 0..50 {
        let body = RigidBody {
            omega: rng.range(-1e-3, 1e-3),
            m: rng.range(10.0, 500.0),
            i1: 7.083 * rng.range(0.5, 2.0),
            i2: 11.333 * rng.range(0.5, 2.0),
            i3: 12.417 * rng.range(0.5, 2.0),
        };
        let e = rng.euler_parameters();
        let g = rng.vec3(1e3);
        let w = rng.vec3(0.5);
        let v = rng.vec3(2.0);
        let q = SVector::<f64, 7>::from([e[0], e[1], e[2], e[3], g[0], g[1], g[2]]);
        let u = SVector::<f64, 6>::from([w[0], w[1], w[2], v[0], v[1], v[2]]);
        let f = rng.vec3(5.0);
        let m = rng.vec3(0.1);
        let loads = Loads {
            force: [Vector3::from(f)],
            torque: [Vector3::from(m)],
            joint: [],
        };
        let (qdot, udot) = body.derivatives(&q, &u, |_| loads);

        // By hand.
        let c = dcm_from_euler_parameters(e);
        let a3_in_b = [c[2][0], c[2][1], c[2][2]];
        let omega_nb: [f64; 3] = std::array::from_fn(|k| w[k] + body.omega * a3_in_b[k]);
        let inertia = [body.i1, body.i2, body.i3];
        let i_omega: [f64; 3] = std::array::from_fn(|k| inertia[k] * omega_nb[k]);
        let gyro = cross(omega_nb, i_omega);
        // d/dt [a3]_b = [a3]_b x omega^{a b}
        let a3_rate = cross(a3_in_b, w);
        let transport = cross(omega_nb, v);
        let mut want = [0.0; 6];
        for k in 0..3 {
            want[k] = (m[k] - gyro[k]) / inertia[k] - body.omega * a3_rate[k];
            want[3 + k] = f[k] / body.m - transport[k];
        }
        let scale = want.iter().fold(0.0f64, |s, x| s.max(x.abs()));
        for k in 0..6 {
            assert!(
                close(udot[k], want[k], scale),
                "case {case} u{k}: {} vs {}",
                udot[k],
                want[k]
            );
        }

        // Kinematic equations: docs/MODEL.md §3 and d^a/dt delta = C_ab v - Omega a3 x delta.
        let e_rate = [
            0.5 * (w[0] * e[3] - w[1] * e[2] + w[2] * e[1]),
            0.5 * (w[0] * e[2] + w[1] * e[3] - w[2] * e[0]),
            0.5 * (-w[0] * e[1] + w[1] * e[0] + w[2] * e[3]),
            -0.5 * (w[0] * e[0] + w[1] * e[1] + w[2] * e[2]),
        ];
        let cv: [f64; 3] =
            std::array::from_fn(|r| c[r][0] * v[0] + c[r][1] * v[1] + c[r][2] * v[2]);
        let g_rate = [cv[0] + body.omega * g[1], cv[1] - body.omega * g[0], cv[2]];
        for k in 0..4 {
            assert!(close(qdot[k], e_rate[k], 1.0), "case {case} e{k}");
        }
        for k in 0..3 {
            assert!(
                close(qdot[4 + k], g_rate[k], 1.0 + g_rate[k].abs()),
                "case {case} g{k}"
            );
        }
    }
}

#[test]
fn mass_matrix_and_forcing_are_the_split_of_udot() {
    let mut rng = Sample::new(5);
    let body = RigidBody {
        omega: 2.66e-6,
        m: 100.0,
        i1: 7.083,
        i2: 11.333,
        i3: 12.417,
    };
    let e = rng.euler_parameters();
    let q = SVector::<f64, 7>::from([e[0], e[1], e[2], e[3], 1.0, 2.0, 3.0]);
    let u = SVector::<f64, 6>::from([0.1, -0.2, 0.05, 1.0, 0.0, -1.0]);
    let loads = Loads {
        force: [Vector3::new(1.0, 2.0, 3.0)],
        torque: [Vector3::new(0.1, 0.0, -0.1)],
        joint: [],
    };
    let a = body.mass_matrix(&q);
    let w = body.forcing(&q, &u, &loads);
    let (_, udot) = body.derivatives(&q, &u, |_| loads);
    let residual = a * udot - w;
    assert!(residual.norm() <= TOL * w.norm(), "A u' - w = {residual}");
    assert!(
        (a - a.transpose()).norm() == 0.0,
        "A is symmetric by construction"
    );
}
