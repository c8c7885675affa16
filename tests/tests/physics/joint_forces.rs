//! Joint springs, dampers and actuator inputs against physics that does not come from kane:
//! the closed-form damped oscillator (a prismatic mass on a tilted axis, a hinged panel about a
//! tilted axis of a mounted frame, both on a fixed base), the energy balance of a floating
//! spacecraft with sprung and damped joints (the energy lost equals the integral of the dampers'
//! power; with springs only, energy is conserved), and an actuator input against the equivalent
//! pair of body loads it stands for.

use kane_runtime::nalgebra::{Matrix3, SVector, Vector3};
use kane_runtime::{kane_model, KaneModel, Loads};
use kane_tests::rk4;
use kane_tests::sample::Sample;

#[kane_model(
    root = fixed(Base),
    body(Base, mass = 10.0, inertia = diag(1.0, 1.0, 1.0)),
    body(Mass, mass = 2.0, inertia = diag(0.1, 0.2, 0.3)),
    joint(prismatic(Base -> Mass, axis = [0.0, 0.6, 0.8], displacement = x, speed = v,
        spring = 50.0, rest = 0.2, damper = 1.5,
        at = [0.3, 0.0, 0.0], to_child = [0.0, 0.1, 0.0])),
)]
struct SpringMass {}

#[kane_model(
    root = fixed(Bus),
    body(Bus, mass = 100.0, inertia = diag(10.0, 10.0, 10.0)),
    body(Panel, mass = 3.0, inertia = diag(0.4, 0.9, 1.2)),
    joint(revolute(Bus -> Panel, axis = [1.0, 1.0, 0.0], angle = theta, speed = w,
        spring = k, rest = theta0, damper = c, frame = rotate(3, deg(10)),
        at = [0.0, 0.8, 0.0], to_child = [0.0, 1.25, 0.2])),
)]
struct HingedPanel {
    k: f64,
    theta0: f64,
    c: f64,
}

/// Integrates a one-coordinate model from `rest + a` at rest with RK4 and compares it with the
/// closed form of `inertia y'' + c y' + k y = 0` at every step, then measures the damped
/// frequency and the damping ratio from the upward zero crossings of y = q - rest.
///
/// Tolerances: with omega_n h = 5e-3 RK4's global error is at most of order
/// (omega_n h)^4 omega_n t, 1e-8 of the amplitude over the run, and measures 4e-11; the
/// trajectory must agree to 1e-9 (a 1e-7 error in k or c is 1e-7 omega_n t, 4e-6 here). The
/// crossings are located by linear
/// interpolation between steps (relative error about (omega h)^2 / 8 = 3e-6 in the speed at a
/// crossing), so the measured frequency must agree to 1e-6 and the damping ratio to 1e-4.
fn oscillator(
    what: &str,
    f: &dyn Fn(f64, f64) -> f64,
    (inertia, k, c, rest): (f64, f64, f64, f64),
) {
    let a = 0.3;
    let wn = (k / inertia).sqrt();
    let zeta = c / (2.0 * (k * inertia).sqrt());
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let sigma = zeta * wn;
    let exact = |t: f64| a * (-sigma * t).exp() * ((wd * t).cos() + sigma / wd * (wd * t).sin());
    let h = 5e-3 / wn;
    let steps = (6.0 * std::f64::consts::TAU / wd / h) as usize;
    let mut worst = 0.0f64;
    let mut prev = (0.0, a, 0.0);
    let mut crossings: Vec<(f64, f64)> = Vec::new();
    rk4::integrate(
        &mut |_, x| vec![x[1], f(x[0], x[1])],
        &[rest + a, 0.0],
        0.0,
        h,
        steps,
        &mut |t, x| {
            let y = x[0] - rest;
            worst = worst.max((y - exact(t)).abs() / a);
            let (t0, y0, v0) = prev;
            if y0 < 0.0 && y >= 0.0 {
                let s = -y0 / (y - y0);
                crossings.push((t0 + s * h, v0 + s * (x[1] - v0)));
            }
            prev = (t, y, x[1]);
        },
    );
    assert!(
        worst < 1e-9,
        "{what}: trajectory off the closed form by {worst:e}"
    );
    assert!(
        crossings.len() >= 5,
        "{what}: {} crossings",
        crossings.len()
    );
    let n = crossings.len() - 1;
    let period = (crossings[n].0 - crossings[0].0) / n as f64;
    let decay = (crossings[0].1 / crossings[n].1).ln() / (crossings[n].0 - crossings[0].0);
    let wd_measured = std::f64::consts::TAU / period;
    let zeta_measured = decay / (wd_measured * wd_measured + decay * decay).sqrt();
    println!(
        "{what}: omega_d {wd_measured:.9} (sqrt(k/I) sqrt(1 - zeta^2) = {wd:.9}), zeta \
         {zeta_measured:.7} (c / (2 sqrt(k I)) = {zeta:.7}), trajectory {worst:.1e}"
    );
    assert!((wd_measured / wd - 1.0).abs() < 1e-6, "{what}: omega_d");
    assert!((zeta_measured / zeta - 1.0).abs() < 1e-4, "{what}: zeta");
}

#[test]
fn a_prismatic_spring_and_damper_make_the_damped_oscillator() {
    let model = SpringMass {};
    let f = |x: f64, v: f64| {
        let (q, u) = (SVector::from([x]), SVector::from([v]));
        model.derivatives(&q, &u, |_| Loads::zero()).1[0]
    };
    oscillator("prismatic", &f, (2.0, 50.0, 1.5, 0.2));
}

#[test]
fn a_hinge_spring_and_damper_make_the_damped_oscillator() {
    let model = HingedPanel {
        k: 20.0,
        theta0: -0.4,
        c: 0.8,
    };
    let f = |x: f64, v: f64| {
        let (q, u) = (SVector::from([x]), SVector::from([v]));
        model.derivatives(&q, &u, |_| Loads::zero()).1[0]
    };
    // Inertia about the hinge line (unit n = (1, 1, 0)/sqrt 2 in the panel's frame, through
    // the joint point): n . I n + m (|r|^2 - (r . n)^2), r = to_child.
    let n = Vector3::new(1.0, 1.0, 0.0).normalize();
    let r = Vector3::<f64>::new(0.0, 1.25, 0.2);
    let i_c = Matrix3::from_diagonal(&Vector3::new(0.4, 0.9, 1.2));
    let inertia = n.dot(&(i_c * n)) + 3.0 * (r.norm_squared() - r.dot(&n).powi(2_i32));
    oscillator("revolute", &f, (inertia, 20.0, 0.8, -0.4));
}

#[kane_model(
    root = floating(Bus, orientation = euler_parameters, angular = [w1, w2, w3], linear = [v1, v2, v3]),
    body(Bus, mass = 50.0, inertia = full(20.0, 25.0, 30.0, -1.0, 0.5, 0.3)),
    body(P1, mass = 4.0, inertia = diag(1.0, 0.3, 1.2)),
    body(P2, mass = 4.0, inertia = diag(1.0, 0.3, 1.2)),
    body(Boom, mass = 2.0, inertia = diag(0.5, 0.5, 0.01)),
    joint(revolute(Bus -> P1, axis = 1, angle = t1, speed = s1, spring = 30.0, rest = 0.1,
        damper = c, frame = rotate(3, deg(15)), at = [0.0, 0.8, 0.0], to_child = [0.0, 1.25, 0.0])),
    joint(revolute(Bus -> P2, axis = [1.0, 0.0, 0.2], angle = t2, speed = s2, spring = 25.0,
        damper = c, at = [0.0, -0.8, 0.0], to_child = [0.0, -1.25, 0.0])),
    joint(prismatic(Bus -> Boom, axis = 3, displacement = ext, speed = vext, spring = 40.0,
        rest = 0.5, damper = c, at = [0.0, 0.0, 0.9], to_child = [0.0, 0.0, 1.0])),
)]
struct Sprung {
    c: f64,
}

/// Kinetic energy (about the inertial origin O, the frame `a` inertial) plus the springs'.
fn energy(model: &Sprung, q: &SVector<f64, 10>, u: &SVector<f64, 9>) -> f64 {
    let kin = model.kinematics(q, u);
    let mp = model.mass_properties();
    let kinetic: f64 = kin
        .iter()
        .zip(&mp)
        .map(|(k, p)| {
            0.5 * p.mass * k.velocity.norm_squared()
                + 0.5 * k.angular_velocity.dot(&(p.inertia * k.angular_velocity))
        })
        .sum();
    let springs = 0.5 * 30.0 * (q[4] - 0.1).powi(2)
        + 0.5 * 25.0 * q[5].powi(2)
        + 0.5 * 40.0 * (q[6] - 0.5).powi(2);
    // The generated potential agrees with the one written out here.
    assert!((model.spring_energy(q) - springs).abs() <= 1e-14 * springs.max(1.0));
    kinetic + springs
}

/// Integrates the floating sprung spacecraft for 10 s with RK4 (h = 1e-3 s, omega h < 1e-2
/// for its fastest mode) alongside the dampers' dissipated energy, returning the largest
/// |E(t) + D(t) - E(0)| / E(0) and D at the end over E(0).
fn energy_balance(c: f64) -> (f64, f64) {
    let model = Sprung { c };
    let mut q0 = vec![0.1, -0.05, 0.2, 0.0, 0.4, -0.3, 0.7, 0.0, 0.0, 0.0];
    let n = (q0[..4].iter().map(|e| e * e).sum::<f64>() + 1.0).sqrt();
    q0[3] = 1.0;
    for e in &mut q0[..4] {
        *e /= n;
    }
    let u0 = [0.02, -0.01, 0.05, 0.3, -0.2, 0.1, 0.01, 0.0, -0.02];
    let split = |x: &[f64]| {
        (
            SVector::<f64, 10>::from_column_slice(&x[..10]),
            SVector::<f64, 9>::from_column_slice(&x[10..19]),
        )
    };
    let mut x0 = q0.clone();
    x0.extend(u0);
    x0.push(0.0);
    let (q, u) = split(&x0);
    let e0 = energy(&model, &q, &u);
    let mut worst = 0.0f64;
    let end = rk4::integrate(
        &mut |_, x| {
            let (q, u) = split(x);
            let (qd, ud) = model.derivatives(&q, &u, |_| Loads::zero());
            let power = c * (u[3] * u[3] + u[4] * u[4] + u[5] * u[5]);
            qd.iter().chain(ud.iter()).copied().chain([power]).collect()
        },
        &x0,
        0.0,
        1e-3,
        10_000,
        &mut |_, x| {
            let (q, u) = split(x);
            worst = worst.max((energy(&model, &q, &u) + x[19] - e0).abs() / e0);
        },
    );
    (worst, end[19] / e0)
}

#[test]
fn dampers_dissipate_exactly_the_energy_lost_and_springs_conserve_it() {
    // RK4's error in E + D is of order (omega h)^4 per unit time, measured 4e-13 without and
    // 3e-12 with dampers; 1e-10 leaves margin, while a spring or damper force off by 1e-6
    // breaks the balance at about 1e-6.
    let (conservative, _) = energy_balance(0.0);
    let (balance, dissipated) = energy_balance(2.0);
    println!(
        "springs only: |E - E0| / E0 <= {conservative:.1e}; dampers: |E + D - E0| / E0 <= \
         {balance:.1e}, D / E0 = {dissipated:.3}"
    );
    assert!(conservative < 1e-10, "energy drift {conservative:e}");
    assert!(balance < 1e-10, "energy balance off by {balance:e}");
    assert!(dissipated > 0.1, "the dampers dissipated only {dissipated}");
}

#[kane_model(
    root = floating(Bus, orientation = euler_parameters, angular = [w1, w2, w3], linear = [v1, v2, v3]),
    body(Bus, mass = 50.0, inertia = diag(20.0, 25.0, 30.0)),
    body(Wheel, mass = 4.0, inertia = diag(1.0, 0.3, 1.2)),
    body(Slider, mass = 2.0, inertia = diag(0.5, 0.4, 0.1)),
    joint(revolute(Bus -> Wheel, axis = 1, angle = t1, speed = s1, actuator = motor,
        frame = rotate(3, deg(30)), child_frame = rotate(2, deg(40)),
        at = [0.2, 0.5, 0.1], to_child = [0.1, 0.3, 0.0])),
    joint(prismatic(Bus -> Slider, axis = [0.0, 0.6, 0.8], displacement = d, speed = vd,
        actuator = push, at = [0.1, 0.0, 0.9], to_child = [0.05, 0.0, 0.3])),
)]
struct Actuated {}

#[test]
fn actuator_inputs_equal_the_pairs_of_body_loads_they_stand_for() {
    let model = Actuated {};
    assert_eq!(Actuated::ACTUATORS, ["motor", "push"]);
    assert_eq!(Actuated::JOINTS[0].actuator, Some(0));
    assert_eq!(Actuated::JOINTS[1].actuator, Some(1));
    let mut rng = Sample::new(21);
    let deg = f64::to_radians;
    // The motor's axis: e1 of the joint frame, turned by R3(30 deg) in the bus, by R2(40 deg)^T
    // into the wheel's frame. The slide's: (0, 0.6, 0.8) in the bus and the slider.
    let n_bus = Vector3::new(deg(30.0).cos(), deg(30.0).sin(), 0.0);
    let n_wheel = Vector3::new(deg(40.0).cos(), 0.0, deg(40.0).sin());
    let n_slide = Vector3::new(0.0, 0.6, 0.8);
    let (at, to_child) = (Vector3::new(0.1, 0.0, 0.9), Vector3::new(0.05, 0.0, 0.3));
    for _ in 0..10 {
        let e = rng.euler_parameters();
        let mut q = SVector::<f64, 9>::from_fn(|_, _| rng.range(-1.0, 1.0));
        q.fixed_rows_mut::<4>(0).copy_from_slice(&e);
        let u = SVector::<f64, 8>::from_fn(|_, _| rng.range(-1.0, 1.0));
        let (torque, force) = (rng.range(-2.0, 2.0), rng.range(-5.0, 5.0));
        let mut inputs = Loads::<3, 2>::zero();
        inputs.joint = [torque, force];
        let (_, by_inputs) = model.derivatives(&q, &u, |_| inputs);
        // The same as body loads: the motor's torque on the wheel and its reaction on the bus;
        // the slide's force on the slider at the joint point and its reaction on the bus at the
        // same point r_J = at + d n from the bus's center of mass.
        let mut pairs = Loads::<3, 2>::zero();
        pairs.torque[1] = torque * n_wheel;
        pairs.torque[0] = -torque * n_bus;
        let f = force * n_slide;
        let r_j = at + q[5] * n_slide;
        pairs.force[2] = f;
        pairs.torque[2] = (-to_child).cross(&f);
        pairs.force[0] = -f;
        pairs.torque[0] += r_j.cross(&-f);
        let (_, by_pairs) = model.derivatives(&q, &u, |_| pairs);
        // Both are the same arithmetic up to rounding in a well-conditioned A (u' of order 1).
        let err = (by_inputs - by_pairs).amax() / by_pairs.amax();
        assert!(err < 1e-12, "actuators vs body loads: {err:e}");
    }
}
