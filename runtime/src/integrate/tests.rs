//! Tests of the integrators on problems with known answers.

// Reference values keep the digits as published by Hairer, Nørsett & Wanner.
#![allow(clippy::excessive_precision)]

use super::*;
use nalgebra::{SVector, Vector1, Vector2, Vector4};

/// Arenstorf orbit (Hairer, Nørsett & Wanner, Solving ODEs I, eq. II.0.1).
fn arenstorf(_t: f64, y: &Vector4<f64>) -> Vector4<f64> {
    let mu = 0.012277471;
    let mup = 1.0 - mu;
    let d1 = ((y[0] + mu).powi(2) + y[1].powi(2)).powf(1.5);
    let d2 = ((y[0] - mup).powi(2) + y[1].powi(2)).powf(1.5);
    Vector4::new(
        y[2],
        y[3],
        y[0] + 2.0 * y[3] - mup * (y[0] + mu) / d1 - mu * (y[0] - mup) / d2,
        y[1] - 2.0 * y[2] - mup * y[1] / d1 - mu * y[1] / d2,
    )
}

const ARENSTORF_Y0: [f64; 4] = [0.994, 0.0, 0.0, -2.00158510637908252240537862224];
const ARENSTORF_T: f64 = 17.0652165601579625588917206249;

fn oscillator(_t: f64, y: &Vector2<f64>) -> Vector2<f64> {
    Vector2::new(y[1], -y[0])
}

#[test]
fn dop853_closes_the_arenstorf_orbit() {
    let y0 = Vector4::from(ARENSTORF_Y0);
    let opts = Options::new(1e-14, 1e-14);
    let sol = integrate(Dop853::default(), arenstorf, 0.0, y0, ARENSTORF_T, &opts).unwrap();
    let err = (sol.y - y0).norm();
    assert!(err < 1e-9, "closure error {err:e}");
    // Hairer's counter: 12 evaluations per trial step, plus f(t0) and one for HINIT.
    let s = sol.stats;
    assert_eq!(s.evaluations, 12 * (s.accepted + s.rejected) + 2);
}

/// The README's integrator table (`cargo test -p kane-runtime arenstorf_table -- --nocapture`
/// prints it): one period of the Arenstorf orbit at rtol = atol = 1e-10, 1e-12, 1e-14; the
/// closure error must fall as the tolerance tightens (DOP853 down to rounding, where it levels).
#[test]
fn arenstorf_table() {
    let y0 = Vector4::from(ARENSTORF_Y0);
    let mut previous = [f64::INFINITY; 2];
    println!(
        "| tol | DOP853 closure | steps acc./rej. | RHS evals | DOPRI5 closure | steps acc./rej. |"
    );
    for tol in [1e-10, 1e-12, 1e-14] {
        let opts = Options::new(tol, tol);
        let a = integrate(Dop853::default(), arenstorf, 0.0, y0, ARENSTORF_T, &opts).unwrap();
        let ea = (a.y - y0).norm();
        assert!(ea < previous[0], "DOP853 at {tol:e}: {ea:e}");
        previous[0] = ea;
        let dopri = if tol > 1e-13 {
            let b = integrate(Dopri5::default(), arenstorf, 0.0, y0, ARENSTORF_T, &opts).unwrap();
            let eb = (b.y - y0).norm();
            assert!(eb < previous[1], "DOPRI5 at {tol:e}: {eb:e}");
            previous[1] = eb;
            format!("{eb:.1e} | {} / {}", b.stats.accepted, b.stats.rejected)
        } else {
            " | ".into()
        };
        println!(
            "| {tol:.0e} | {ea:.1e} | {} / {} | {} | {dopri} |",
            a.stats.accepted, a.stats.rejected, a.stats.evaluations
        );
    }
}

#[test]
fn dopri5_closes_the_arenstorf_orbit_at_its_tolerance() {
    let y0 = Vector4::from(ARENSTORF_Y0);
    let opts = Options::new(1e-10, 1e-10);
    let sol = integrate(Dopri5::default(), arenstorf, 0.0, y0, ARENSTORF_T, &opts).unwrap();
    let err = (sol.y - y0).norm();
    assert!(err < 1e-5, "closure error {err:e}");
    assert!(sol.stats.accepted > 100);
}

/// Global error of a fixed-step run of y' = -2 t y^2, y(0) = 1 (y = 1/(1 + t^2)) to t = 2.
fn fixed_step_error<M: Method<1>>(method: M, h: f64) -> f64 {
    let opts = Options::new(1e6, 1e6).h_initial(h).h_max(h);
    let f = |t: f64, y: &Vector1<f64>| Vector1::new(-2.0 * t * y[0] * y[0]);
    let sol = integrate(method, f, 0.0, Vector1::new(1.0), 2.0, &opts).unwrap();
    assert_eq!(sol.stats.rejected, 0);
    (sol.y[0] - 0.2).abs()
}

#[test]
fn dop853_converges_with_order_8() {
    let (e1, e2) = (
        fixed_step_error(Dop853::default(), 0.25),
        fixed_step_error(Dop853::default(), 0.125),
    );
    let order = (e1 / e2).log2();
    println!("order {order:.1} ({e1:.2e} at h, {e2:.2e} at h/2)");
    assert!(
        (7.5..8.8).contains(&order),
        "order {order} ({e1:e}, {e2:e})"
    );
}

#[test]
fn dopri5_converges_with_order_5() {
    let (e1, e2) = (
        fixed_step_error(Dopri5::default(), 0.025),
        fixed_step_error(Dopri5::default(), 0.0125),
    );
    let order = (e1 / e2).log2();
    println!("order {order:.1} ({e1:.2e} at h, {e2:.2e} at h/2)");
    assert!(
        (4.6..5.5).contains(&order),
        "order {order} ({e1:e}, {e2:e})"
    );
}

/// Largest error of the dense output at step midpoints and quarter points against cos, -sin.
fn dense_error<M: Method<2>>(method: M, tol: f64) -> f64 {
    let opts = Options::new(tol, tol);
    let y0 = Vector2::new(1.0, 0.0);
    let mut st = Stepper::new(method, Plain::new(oscillator), 0.0, y0, 10.0, &opts).unwrap();
    let mut worst: f64 = 0.0;
    while st.step().unwrap() {
        let d = st.dense().unwrap();
        for frac in [0.25, 0.5, 0.75] {
            let t = d.t_start() + frac * (d.t_end() - d.t_start());
            let y = d.eval(t);
            worst = worst.max((y - Vector2::new(t.cos(), -t.sin())).norm());
        }
    }
    worst
}

#[test]
fn dense_output_is_accurate_inside_steps() {
    let e8 = dense_error(Dop853::default(), 1e-12);
    assert!(e8 < 1e-10, "DOP853 dense error {e8:e}");
    let e5 = dense_error(Dopri5::default(), 1e-9);
    assert!(e5 < 1e-6, "DOPRI5 dense error {e5:e}");
}

#[test]
fn events_are_located_with_direction() {
    let opts = Options::new(1e-12, 1e-12);
    let y0 = Vector2::new(1.0, 0.0);
    let mut st = Stepper::new(
        Dop853::default(),
        Plain::new(oscillator),
        0.0,
        y0,
        7.0,
        &opts,
    )
    .unwrap();
    let mut up = Crossing::new(|_t: f64, y: &Vector2<f64>| y[0], Direction::Increasing);
    let e = next_event(&mut st, &mut up)
        .unwrap()
        .expect("an upward crossing");
    assert!(
        (e.t - 1.5 * std::f64::consts::PI).abs() < 1e-11,
        "t = {}",
        e.t
    );
    assert!(e.y[0].abs() < 1e-11);
    let (first, _) = integrate_to_event(
        Dopri5::default(),
        oscillator,
        0.0,
        y0,
        7.0,
        &Options::new(1e-10, 1e-10),
        |_t, y| y[0],
        Direction::Either,
    )
    .unwrap();
    let t = first.expect("a crossing").t;
    assert!((t - std::f64::consts::FRAC_PI_2).abs() < 1e-8, "t = {t}");
}

#[test]
fn integrates_backwards_with_per_component_tolerances() {
    let rtol = Tolerance::PerComponent(SVector::<f64, 2>::new(1e-12, 1e-10));
    let opts = Options::new(rtol, 1e-12);
    let y0 = Vector2::new(1.0, 0.0);
    let sol = integrate(Dop853::default(), oscillator, 0.0, y0, -5.0, &opts).unwrap();
    assert_eq!(sol.t, -5.0);
    assert!((sol.y - Vector2::new(5f64.cos(), 5f64.sin())).norm() < 1e-9);
}

#[test]
fn blow_up_is_a_step_size_underflow() {
    let f = |_t: f64, y: &Vector1<f64>| Vector1::new(y[0] * y[0]);
    let err = integrate(
        Dop853::default(),
        f,
        0.0,
        Vector1::new(1.0),
        2.0,
        &Options::new(1e-10, 1e-10),
    )
    .unwrap_err();
    assert!(
        matches!(err, IntegrateError::StepSizeUnderflow { t, .. } if (t - 1.0).abs() < 1e-3)
            || matches!(err, IntegrateError::NonFinite { .. }),
        "{err}"
    );
}

#[test]
fn nan_right_hand_side_is_non_finite() {
    let f = |t: f64, y: &Vector1<f64>| Vector1::new(if t > 0.5 { f64::NAN } else { y[0] });
    let err = integrate(
        Dopri5::default(),
        f,
        0.0,
        Vector1::new(1.0),
        1.0,
        &Options::new(1e-8, 1e-8),
    )
    .unwrap_err();
    assert!(
        matches!(err, IntegrateError::NonFinite { t } if t <= 0.5 + 1e-9),
        "{err}"
    );
}

#[test]
fn step_budget_is_enforced() {
    let opts = Options::new(1e-12, 1e-12).max_steps(10);
    let err = integrate(
        Dop853::default(),
        oscillator,
        0.0,
        Vector2::new(1.0, 0.0),
        100.0,
        &opts,
    )
    .unwrap_err();
    assert!(
        matches!(err, IntegrateError::TooManySteps { max_steps: 10, .. }),
        "{err}"
    );
}

#[test]
fn rhs_errors_and_bad_input_are_reported() {
    let f = |t: f64, y: &Vector1<f64>| -> Result<Vector1<f64>, RhsError> {
        if t > 0.3 {
            Err("outside the model".into())
        } else {
            Ok(*y)
        }
    };
    let opts = Options::new(1e-8, 1e-8);
    let err =
        integrate_fallible(Dop853::default(), f, 0.0, Vector1::new(1.0), 1.0, &opts).unwrap_err();
    assert!(matches!(err, IntegrateError::Rhs { .. }), "{err}");
    assert!(err.to_string().contains("outside the model"));
    let bad = Options::new(-1.0, 1e-8);
    let err = integrate(
        Dop853::default(),
        oscillator,
        0.0,
        Vector2::new(1.0, 0.0),
        1.0,
        &bad,
    )
    .unwrap_err();
    assert!(matches!(err, IntegrateError::InvalidInput(_)), "{err}");
    let nan = Vector2::new(f64::NAN, 0.0);
    let err = integrate(
        Dop853::default(),
        oscillator,
        0.0,
        nan,
        1.0,
        &Options::new(1e-8, 1e-8),
    )
    .unwrap_err();
    assert!(matches!(err, IntegrateError::InvalidInput(_)), "{err}");
}
