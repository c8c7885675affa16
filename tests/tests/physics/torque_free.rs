//! Torque-free two_body with a spinning, slightly unbalanced rotor: with no loads the system is
//! free in the frame translating with O, so its kinetic energy and its angular momentum about O
//! (in inertial axes) are constants of the motion. Integrated with fixed-step RK4; the drift
//! must be at the integrator's truncation level.

use kane_models::TwoBody;
use kane_runtime::nalgebra::{Matrix3, SVector, Vector3};
use kane_runtime::{KaneModel, Loads};
use kane_tests::rk4;

/// The paper's stacked rods with the rotor's center of mass 1 cm off the joint axis.
fn spacecraft(omega: f64) -> TwoBody {
    TwoBody {
        j1: 0.01,
        ..TwoBody::stacked_rods(omega)
    }
}

fn energy_and_momentum(
    model: &TwoBody,
    t: f64,
    q: &SVector<f64, 8>,
    u: &SVector<f64, 7>,
) -> (f64, Vector3<f64>) {
    let kin = model.kinematics(q, u);
    let mp = model.mass_properties();
    let mut energy = 0.0;
    let mut h_a = Vector3::zeros();
    for (k, m) in kin.iter().zip(&mp) {
        let i_w = m.inertia * k.angular_velocity;
        energy += 0.5 * m.mass * k.velocity.norm_squared() + 0.5 * k.angular_velocity.dot(&i_w);
        h_a += m.mass * k.position.cross(&(k.dcm * k.velocity)) + k.dcm * i_w;
    }
    // a-frame components to inertial components: the a-frame has turned by Omega t about a3.
    let (c, s) = ((model.omega * t).cos(), (model.omega * t).sin());
    let r3 = Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0);
    (energy, r3 * h_a)
}

fn run(omega: f64, spin: f64, h: f64, seconds: f64) -> (f64, f64) {
    let model = spacecraft(omega);
    let e = [0.1f64, -0.05, 0.2, 0.0];
    let n = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2] + 1.0f64).sqrt();
    let q0 = SVector::<f64, 8>::from([e[0] / n, e[1] / n, e[2] / n, 1.0 / n, 0.3, 1.0, -2.0, 0.5]);
    let u0 = SVector::<f64, 7>::from([0.01, -0.02, 0.005, spin, 0.1, -0.05, 0.02]);
    let mut x0 = q0.as_slice().to_vec();
    x0.extend(u0.as_slice());
    let (e0, h0) = energy_and_momentum(&model, 0.0, &q0, &u0);
    let mut max_de = 0.0f64;
    let mut max_dh = 0.0f64;
    let mut rhs = |_: f64, x: &[f64]| {
        let q = SVector::<f64, 8>::from_column_slice(&x[..8]);
        let u = SVector::<f64, 7>::from_column_slice(&x[8..]);
        let (qd, ud) = model.derivatives(&q, &u, |_| Loads::zero());
        let mut out = qd.as_slice().to_vec();
        out.extend(ud.as_slice());
        out
    };
    let mut observe = |t: f64, x: &[f64]| {
        let q = SVector::<f64, 8>::from_column_slice(&x[..8]);
        let u = SVector::<f64, 7>::from_column_slice(&x[8..]);
        let (e, h) = energy_and_momentum(&model, t, &q, &u);
        max_de = max_de.max(((e - e0) / e0).abs());
        max_dh = max_dh.max((h - h0).norm() / h0.norm());
    };
    let steps = (seconds / h).round() as usize;
    rk4::integrate(&mut rhs, &x0, 0.0, h, steps, &mut observe);
    (max_de, max_dh)
}

#[test]
fn spinning_two_body_conserves_energy_and_angular_momentum() {
    // 300 s with a 1 rad/s rotor; RK4 at h = 5 ms has a local error ~ (h w)^5 ~ 1e-12 per step.
    for omega in [2.6617e-6, 0.05] {
        let (de, dh) = run(omega, 1.0, 5e-3, 300.0);
        assert!(
            de < 1e-9 && dh < 1e-9,
            "omega {omega}: energy drift {de:e}, momentum drift {dh:e}"
        );
    }
}

#[test]
fn drift_is_fourth_order_truncation() {
    // At coarse steps the drift is RK4's truncation error: halving h divides it by about 16.
    // A modelling error (a non-conservative term) would not shrink with the step.
    let (de1, dh1) = run(0.05, 10.0, 0.02, 60.0);
    let (de2, dh2) = run(0.05, 10.0, 0.01, 60.0);
    assert!(de1 > 1e-10, "coarse run is truncation-dominated: {de1:e}");
    assert!(
        de1 / de2 > 10.0 && dh1 / dh2 > 10.0,
        "energy {de1:e} -> {de2:e}, momentum {dh1:e} -> {dh2:e}"
    );
}
