//! The parameter-only values computed once (`constants`, `derivatives_prepared`,
//! `derivatives_into`): the same numbers as `derivatives`, bit for bit, over random states and parameters; stale after a
//! parameter changes, as documented; and what they take out of the evaluation.

use kane_models::{RigidBody, TwoBody};
use kane_runtime::nalgebra::{SVector, Vector3};
use kane_runtime::{KaneModel, Loads};
use kane_tests::sample::Sample;

/// A two-body spacecraft with random positive masses and inertias and random offsets.
fn random_two_body(s: &mut Sample) -> TwoBody {
    let mut m = TwoBody::default();
    for name in <TwoBody as KaneModel<8, 7, 2>>::PARAMETERS {
        let value = match *name {
            "omega" => 2.6653e-6,
            n if n.starts_with('s') || n.starts_with('j') => s.range(-5.0, 5.0),
            _ => s.range(1.0, 900.0),
        };
        assert!(m.set_parameter(name, value));
    }
    m
}

fn random_state(s: &mut Sample) -> (SVector<f64, 8>, SVector<f64, 7>, Loads<2>) {
    let e = s.euler_parameters();
    let q = SVector::<f64, 8>::from([e[0], e[1], e[2], e[3], s.range(-3.0, 3.0), 10.0, -5.0, 2.0]);
    let u =
        SVector::<f64, 7>::from_fn(|i, _| s.range(-0.1, 0.1) * if i == 3 { 100.0 } else { 1.0 });
    let v = |s: &mut Sample| Vector3::from(s.vec3(1e-3));
    let loads = Loads {
        force: [v(s), v(s)],
        torque: [v(s), v(s)],
        joint: [],
    };
    (q, u, loads)
}

#[test]
fn prepared_evaluation_is_the_evaluation_bit_for_bit() {
    let mut s = Sample::new(17);
    for _ in 0..50 {
        let model = random_two_body(&mut s);
        let constants = model.constants();
        let (q, u, loads) = random_state(&mut s);
        let plain = model.derivatives(&q, &u, |_| loads);
        let prepared = model.derivatives_prepared(&constants, &q, &u, |_| loads);
        assert_eq!(plain, prepared);
        // Into one array (with room after it, which stays as it was): the same bits.
        let mut out = [f64::NAN; 18];
        model.derivatives_into(&constants, &q, &u, |_| loads, &mut out);
        let (qd, ud) = prepared;
        for (k, want) in qd.iter().chain(ud.iter()).enumerate() {
            assert_eq!(out[k].to_bits(), want.to_bits(), "output {k}");
        }
        assert!(out[15..].iter().all(|x| x.is_nan()));
    }
}

#[test]
fn constants_follow_the_parameters_they_were_computed_from() {
    let mut s = Sample::new(5);
    let mut model = random_two_body(&mut s);
    let (q, u, loads) = random_state(&mut s);
    let stale = model.constants();
    assert!(model.set_parameter("m_r", 2.0 * model.parameter("m_r").unwrap()));
    let fresh = model.constants();
    let now = model.derivatives(&q, &u, |_| loads);
    assert_eq!(model.derivatives_prepared(&fresh, &q, &u, |_| loads), now);
    assert_ne!(model.derivatives_prepared(&stale, &q, &u, |_| loads), now);
}

#[test]
fn the_rigid_body_divides_only_when_preparing() {
    // Its mass matrix is diagonal and constant: u' = w / (i1, i2, i3, m, m, m). The four
    // reciprocals are parameter-only, so they move to the constants.
    let ops = <RigidBody as KaneModel<7, 6, 1>>::OPERATIONS;
    assert_eq!(ops.derivatives.div, 0);
    assert_eq!(ops.constants.div, 4);
}
