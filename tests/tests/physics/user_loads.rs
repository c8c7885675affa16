//! User load sources against physics: a PD attitude controller against the damped oscillator
//! it must be for small errors, and reaction wheels exchanging momentum with the bus while the
//! total angular momentum stays what it was.

use std::sync::Arc;

use kane_models::{ReactionWheels, RigidBody, TwoBody};
use kane_runtime::attitude::{dcm_from_euler_parameters, euler_parameters_from_dcm, r1, r3};
use kane_runtime::constants::omega_rad_s;
use kane_runtime::control::pd::{PdAttitude, PdLaw, WheelPd};
use kane_runtime::coupled::{
    run, CoupledSystem, CoupledTolerances, InitialConditions, ReferenceSource, RunOptions,
};
use kane_runtime::cr3bp::{halo_orbit, Branch, Cr3bp, LibrationPoint, PeriodicOrbit};
use kane_runtime::integrate::{integrate, Dop853, Options};
use kane_runtime::loads::user::{LoadContext, LoadSource, LoadsMut, ModelInfo};
use kane_runtime::loads::Environment;
use kane_runtime::model::Loads;
use kane_runtime::nalgebra::{SVector, Vector3};
use kane_runtime::KaneModel;

use super::bodies::{mass_mean, wheel_spacecraft};

const IDENTITY: [f64; 4] = [0.0, 0.0, 0.0, 1.0];

fn rigid_body() -> RigidBody {
    RigidBody {
        omega: omega_rad_s(),
        m: 100.0,
        i1: 7.083,
        i2: 11.333,
        i3: 12.417,
    }
}

/// The L1 halo of Az = 5000 km and `model` about it in `environment` with `sources`.
fn about_the_l1_halo<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
    model: M,
    environment: Environment,
    sources: Vec<Arc<dyn LoadSource>>,
) -> (PeriodicOrbit, CoupledSystem<M, NQ, NU, NB, NA>)
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    let orbit = halo_orbit(
        &Cr3bp::default(),
        LibrationPoint::L1,
        Branch::Northern,
        5000.0,
    )
    .unwrap();
    let reference = ReferenceSource::Integrated(orbit.dynamics);
    let system = CoupledSystem::new(model, environment, reference)
        .unwrap()
        .with_user_loads(sources);
    (orbit, system)
}

/// The V.I rigid body about the L1 halo of Az = 5000 km with `controller`, gravity and
/// gravity gradient.
fn about_the_halo(
    controller: Arc<dyn LoadSource>,
) -> (PeriodicOrbit, CoupledSystem<RigidBody, 7, 6, 1>) {
    about_the_l1_halo(rigid_body(), Environment::default(), vec![controller])
}

/// The V.I rigid body about the L1 halo of Az = 5000 km with `controller`, from `orientation`
/// at rest in `a`, sampled every 10 s for `seconds`: (t, q, u) samples.
fn fly_controlled(
    orientation: [f64; 4],
    controller: Arc<dyn LoadSource>,
    seconds: f64,
) -> Vec<(f64, SVector<f64, 7>, SVector<f64, 6>)> {
    let (orbit, system) = about_the_halo(controller);
    let root = RigidBody::FLOATING_ROOT.unwrap();
    let (q, u) = InitialConditions {
        orientation,
        ..InitialConditions::default()
    }
    .state(system.model(), &root, SVector::zeros(), SVector::zeros());
    let y0 = system.join::<19>(&orbit.state0, &q, &u).unwrap();
    let opts = RunOptions {
        t0: 0.0,
        t_end: seconds,
        tolerances: CoupledTolerances {
            rtol: 1e-12,
            ..CoupledTolerances::default()
        }
        .per_component::<7, 6, 19>(&root),
        output_times: (0..=(seconds / 10.0) as usize)
            .map(|k| k as f64 * 10.0)
            .collect(),
        max_delta_m: None,
        rectify_above_m: None,
        max_steps: 1_000_000,
        interrupt: None,
    };
    let r = run(&system, y0, &opts, &mut |_| {}).unwrap();
    r.samples.iter().map(|s| (s.t, s.q, s.u)).collect()
}

#[test]
fn a_pd_controller_is_the_damped_oscillator_for_small_errors() {
    let info = ModelInfo::of::<RigidBody, 7, 6, 1, 0>();
    let (i1, zeta, kp): (f64, f64, f64) = (7.083, 0.5, 0.01);
    let kd = 2.0 * zeta * (kp * i1).sqrt();
    let law = PdLaw::new(&info, kp, kd, IDENTITY, Vector3::zeros()).unwrap();
    let pd = Arc::new(PdAttitude::new(&info, law).unwrap());
    // 1 deg about b1 (a principal axis), at rest in `a`.
    let theta0 = 1f64.to_radians();
    let start = euler_parameters_from_dcm(&r1(theta0));
    let samples = fly_controlled(start, pd, 600.0);
    let wn = (kp / i1).sqrt();
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let mut worst: f64 = 0.0;
    for (t, q, _) in &samples {
        let e = [q[0], q[1], q[2], q[3]];
        // The angle about b1: 2 e1 = 2 sin(theta/2).
        let theta = 2.0 * (e[0] / (e[0] * e[0] + e[3] * e[3]).sqrt()).asin();
        let want = theta0
            * (-zeta * wn * t).exp()
            * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin());
        worst = worst.max((theta - want).abs() / theta0);
        // Nothing couples out of the b1 axis beyond the frame's rate and the gravity gradient.
        assert!(e[1].abs() < 1e-6 && e[2].abs() < 1e-6, "t = {t}: {e:?}");
    }
    eprintln!("PD against the oscillator: worst {worst:e} of theta0");
    // The law is 2 sin(theta/2) rather than theta (1.3e-5 relative at 1 deg, cubic in the
    // angle, so about 4e-6 over the decaying response) and the frame turns at Omega =
    // 2.7e-6 rad/s against wn = 0.038 rad/s; measured 5.0e-6 of theta0, bound 2e-5.
    assert!(worst < 2e-5, "worst {worst:e}");
}

#[test]
fn a_pd_controller_brings_a_large_error_to_the_target() {
    let info = ModelInfo::of::<RigidBody, 7, 6, 1, 0>();
    let target = euler_parameters_from_dcm(&r3(0.4));
    let law = PdLaw::new(&info, 0.05, 0.8, target, Vector3::zeros()).unwrap();
    let pd = Arc::new(PdAttitude::new(&info, law).unwrap());
    // 120 deg from the target about a skew axis.
    let start = euler_parameters_from_dcm(
        &(r3(0.4) * kane_runtime::attitude::dcm_from_321([2.0, 0.5, -0.3])),
    );
    let samples = fly_controlled(start, pd, 2000.0);
    let (first, last) = (samples.first().unwrap(), samples.last().unwrap());
    assert!(law.error_deg(first.1.as_slice()) > 100.0);
    let final_error = law.error_deg(last.1.as_slice());
    let final_rate = Vector3::new(last.2[0], last.2[1], last.2[2]).norm();
    eprintln!("after 2000 s: {final_error:e} deg, {final_rate:e} rad/s");
    assert!(final_error < 1e-3, "{final_error} deg");
    assert!(final_rate < 1e-5, "{final_rate} rad/s");
}

/// Total angular momentum about G*, `a` components (N m s), with `a` inertial (omega = 0).
fn angular_momentum(
    model: &ReactionWheels,
    q: &SVector<f64, 10>,
    u: &SVector<f64, 9>,
) -> Vector3<f64> {
    let k = model.kinematics(q, u);
    let m = model.mass_properties();
    let rg = mass_mean(&k, &m, |k| k.position);
    let vg = mass_mean(&k, &m, |k| k.dcm * k.velocity);
    k.iter()
        .zip(&m)
        .map(|(k, b)| {
            k.dcm * (b.inertia * k.angular_velocity)
                + (k.position - rg).cross(&(k.dcm * k.velocity - vg)) * b.mass
        })
        .sum()
}

#[test]
fn reaction_wheels_turn_the_bus_and_keep_the_total_angular_momentum() {
    let model = wheel_spacecraft();
    let info = ModelInfo::of::<ReactionWheels, 10, 9, 4, 3>();
    let law = PdLaw::new(&info, 0.2, 3.0, IDENTITY, Vector3::zeros()).unwrap();
    let wheels = WheelPd::new(&info, law).unwrap();
    let mass = model.mass_properties();
    let root = ReactionWheels::FLOATING_ROOT.unwrap();
    // The bus 20 deg off its target, tumbling slowly; wheels at rest relative to it.
    let (q0, u0) = InitialConditions {
        orientation: euler_parameters_from_dcm(&kane_runtime::attitude::dcm_from_321([
            0.2, -0.25, 0.1,
        ])),
        angular_velocity: Vector3::new(0.002, -0.001, 0.003),
        ..InitialConditions::default()
    }
    .state(&model, &root, SVector::zeros(), SVector::zeros());
    let reference = kane_runtime::cr3bp::State::zeros();
    let rhs = |_t: f64, y: &SVector<f64, 19>| {
        let q: SVector<f64, 10> = y.fixed_rows::<10>(0).into_owned();
        let u: SVector<f64, 9> = y.fixed_rows::<9>(10).into_owned();
        let (qd, ud) = model.derivatives(&q, &u, |k| {
            let mut l = Loads::zero();
            let ctx = LoadContext {
                t: 0.0,
                reference: &reference,
                q: q.as_slice(),
                u: u.as_slice(),
                kinematics: k,
                mass: &mass,
            };
            wheels.add(&ctx, &mut LoadsMut::of(&mut l));
            l
        });
        let mut out = SVector::<f64, 19>::zeros();
        out.fixed_rows_mut::<10>(0).copy_from(&qd);
        out.fixed_rows_mut::<9>(10).copy_from(&ud);
        out
    };
    let mut y = SVector::<f64, 19>::zeros();
    y.fixed_rows_mut::<10>(0).copy_from(&q0);
    y.fixed_rows_mut::<9>(10).copy_from(&u0);
    let h0 = angular_momentum(&model, &q0, &u0);
    let opts = Options::new(1e-12, 1e-12);
    let mut worst: f64 = 0.0;
    let mut t = 0.0;
    for _ in 0..60 {
        y = integrate(Dop853::default(), rhs, t, y, t + 10.0, &opts)
            .unwrap()
            .y;
        t += 10.0;
        let q: SVector<f64, 10> = y.fixed_rows::<10>(0).into_owned();
        let u: SVector<f64, 9> = y.fixed_rows::<9>(10).into_owned();
        worst = worst.max((angular_momentum(&model, &q, &u) - h0).norm() / h0.norm());
    }
    let q: SVector<f64, 10> = y.fixed_rows::<10>(0).into_owned();
    let u: SVector<f64, 9> = y.fixed_rows::<9>(10).into_owned();
    eprintln!(
        "wheels: |H - H0| / |H0| <= {worst:e}; bus error after 600 s {} deg",
        law.error_deg(q.as_slice())
    );
    // The motor torques (the joints' actuator inputs) are internal: H changes only by
    // integration error and rounding (rtol 1e-12; measured 3e-15).
    assert!(worst < 1e-12, "{worst:e}");
    // The bus has come to its target and to rest, its momentum now in the wheels.
    assert!(law.error_deg(q.as_slice()) < 0.01);
    let bus_rates = Vector3::new(u[0], u[1], u[2]).norm();
    assert!(bus_rates < 1e-5, "{bus_rates}");
    let c = dcm_from_euler_parameters(&[q[0], q[1], q[2], q[3]]);
    let k = model.kinematics(&q, &u);
    let wheel_h: Vector3<f64> = (1..4)
        .map(|w| c * (mass[w].inertia * k[w].angular_velocity))
        .sum();
    assert!(
        (wheel_h - h0).norm() < 1e-3 * h0.norm(),
        "{wheel_h} vs {h0}"
    );
}

#[test]
fn controllers_check_what_they_are_given() {
    let info = ModelInfo::of::<RigidBody, 7, 6, 1, 0>();
    assert!(PdLaw::new(&info, -1.0, 1.0, IDENTITY, Vector3::zeros()).is_err());
    assert!(PdLaw::new(&info, 1.0, f64::NAN, IDENTITY, Vector3::zeros()).is_err());
    assert!(PdLaw::new(&info, 1.0, 1.0, [0.0, 0.0, 0.0, 2.0], Vector3::zeros()).is_err());
    let law = PdLaw::new(&info, 1.0, 1.0, IDENTITY, Vector3::zeros()).unwrap();
    // A rigid body has no wheels.
    let e = WheelPd::new(&info, law).unwrap_err();
    assert!(e.contains("has no reaction wheel"), "{e}");
    // A wheel on a tilted axis is not about the root's axes: an error, not a wrong torque.
    let tilted = ModelInfo::of::<TiltedWheel, 8, 7, 2, 1>();
    let law = PdLaw::new(&tilted, 1.0, 1.0, IDENTITY, Vector3::zeros()).unwrap();
    let e = WheelPd::new(&tilted, law).unwrap_err();
    assert!(e.contains("wheel `W` of model `TiltedWheel`"), "{e}");
    // A revolute joint without an actuator is no wheel: two_body's rotor is not driven...
    let two_body = ModelInfo::of::<TwoBody, 8, 7, 2, 0>();
    let law = PdLaw::new(&two_body, 1.0, 1.0, IDENTITY, Vector3::zeros()).unwrap();
    let e = WheelPd::new(&two_body, law).unwrap_err();
    assert!(e.contains("model `TwoBody` has no reaction wheel"), "{e}");
    // ...and a hinged panel beside a motor-driven wheel is left alone.
    let panel = ModelInfo::of::<PanelAndWheel, 9, 8, 3, 1>();
    let law = PdLaw::new(&panel, 1.0, 1.0, IDENTITY, Vector3::zeros()).unwrap();
    let wheels = WheelPd::new(&panel, law).unwrap();
    assert_eq!(wheels.wheel_names().collect::<Vec<_>>(), ["W"]);
    let wheels = ModelInfo::of::<ReactionWheels, 10, 9, 4, 3>();
    assert_eq!(wheels.actuator("m2"), Ok(1));
    let e = wheels.actuator("m4").unwrap_err();
    assert!(
        e.contains("no actuator input `m4` (inputs: m1, m2, m3)"),
        "{e}"
    );
}

/// A constant motor torque (N m) on one actuator input.
struct ConstantMotor {
    input: usize,
    torque: f64,
}

impl LoadSource for ConstantMotor {
    fn name(&self) -> &str {
        "constant_motor"
    }

    fn add(&self, _ctx: &LoadContext, loads: &mut LoadsMut) {
        loads.joint[self.input] += self.torque;
    }
}

#[test]
fn a_motor_torque_accelerates_wheel_and_bus_by_the_torque_over_their_inertias() {
    // The wheels at B* (d = 0), so that every body turns about the system's center of mass.
    let p = ReactionWheels {
        omega: omega_rad_s(),
        d: 0.0,
        ..wheel_spacecraft()
    };
    let info = ModelInfo::of::<ReactionWheels, 10, 9, 4, 3>();
    let torque = 0.05;
    let motor = ConstantMotor {
        input: info.actuator("m3").unwrap(),
        torque,
    };
    let environment = Environment {
        gravity_gradient: false,
        sail: None,
    };
    let (orbit, system) = about_the_l1_halo(p, environment, vec![Arc::new(motor)]);
    // Aligned with `a` and at rest in inertial space (omega^{ab} = -Omega a3), wheels at rest
    // relative to the bus: no gyroscopic term, only the motor acts.
    let mut q = SVector::<f64, 10>::zeros();
    q[3] = 1.0;
    let mut u = SVector::<f64, 9>::zeros();
    u[2] = -omega_rad_s();
    let y = system.join::<25>(&orbit.state0, &q, &u).unwrap();
    let ud = system.rhs(0.0, &y).fixed_rows::<9>(16).into_owned();
    // The motor torques W3 by +m about b3, and the bus with W1 and W2 (each j_transverse about
    // b3) by -m.
    let carrier = p.ib3 + 2.0 * p.j_transverse;
    let bus = -torque / carrier;
    let wheel = torque / p.j_axial;
    eprintln!(
        "constant motor: bus {:e} (want {bus:e}), wheel {:e} (want {wheel:e}) rad/s^2",
        ud[2],
        ud[2] + ud[5]
    );
    assert!((ud[2] - bus).abs() < 1e-12 * bus.abs(), "{}", ud[2]);
    // The wheel's inertial acceleration: the bus's plus its own relative to the bus.
    assert!((ud[2] + ud[5] - wheel).abs() < 1e-12 * wheel, "{}", ud[5]);
    for k in [0, 1, 3, 4, 6, 7, 8] {
        assert!(ud[k].abs() < 1e-12, "u'[{k}] = {:e}", ud[k]);
    }
}

#[kane_runtime::kane_model(
    reference = rotating(axis = 3, rate = omega),
    root = floating(B, orientation = euler_parameters, angular = [u1, u2, u3], linear = [u5, u6, u7]),
    body(B, mass = 100.0, inertia = diag(10.0, 12.0, 14.0)),
    body(W, mass = 2.0, inertia = diag(0.1, 0.05, 0.05)),
    joint(revolute(B -> W, axis = 1, angle = a, speed = w, frame = rotate(3, deg(30)),
        actuator = m, at = [0.0, 0.0, 0.0], to_child = [0.0, 0.0, 0.0])),
)]
struct TiltedWheel {
    omega: f64,
}

/// A bus with a spring-held hinged panel (no motor) and one motor-driven wheel.
#[kane_runtime::kane_model(
    reference = rotating(axis = 3, rate = omega),
    root = floating(B, orientation = euler_parameters, angular = [u1, u2, u3], linear = [u5, u6, u7]),
    body(B, mass = 100.0, inertia = diag(10.0, 12.0, 14.0)),
    body(P, mass = 5.0, inertia = diag(0.5, 0.1, 0.5)),
    body(W, mass = 2.0, inertia = diag(0.05, 0.05, 0.1)),
    joint(revolute(B -> P, axis = 1, angle = h, speed = wh, spring = 2.0, damper = 0.5,
        at = [0.0, 0.8, 0.0], to_child = [0.0, 0.5, 0.0])),
    joint(revolute(B -> W, axis = 3, angle = a, speed = w, actuator = m,
        at = [0.0, 0.0, 0.0], to_child = [0.0, 0.0, 0.0])),
)]
struct PanelAndWheel {
    omega: f64,
}

/// The largest difference between a column of the coupled Jacobian's du'/d(q, u) at (q, u)
/// and central differences of the whole right-hand side, relative to the column's norm or, for
/// a column a thousand times smaller than the largest (the wheel rates' gyroscopic terms), to
/// a thousandth of the largest. Steps 1e-6: truncation 1e-12 against rounding 1e-10.
fn jacobian_against_differences<
    M: KaneModel<NQ, NU, NB, NA>,
    const NQ: usize,
    const NU: usize,
    const NB: usize,
    const NA: usize,
    const NX: usize,
>(
    system: &CoupledSystem<M, NQ, NU, NB, NA>,
    reference: &kane_runtime::cr3bp::State,
    q: &SVector<f64, NQ>,
    u: &SVector<f64, NU>,
) -> f64 {
    let t = 1000.0;
    let (_, _, jac, _) = system.derivatives_with_jacobian(t, reference, q, u);
    let udot = |q: &SVector<f64, NQ>, u: &SVector<f64, NU>| {
        let y = system.join::<NX>(reference, q, u).unwrap();
        system.rhs(t, &y).fixed_rows::<NU>(6 + NQ).into_owned()
    };
    let h = 1e-6;
    let columns: Vec<_> = (0..NQ + NU)
        .map(|j| {
            let (mut qp, mut up, mut qm, mut um) = (*q, *u, *q, *u);
            let an = if j < NQ {
                qp[j] += h;
                qm[j] -= h;
                jac.udot_q.column(j).into_owned()
            } else {
                up[j - NQ] += h;
                um[j - NQ] -= h;
                jac.udot_u.column(j - NQ).into_owned()
            };
            let fd = (udot(&qp, &up) - udot(&qm, &um)) / (2.0 * h);
            ((fd - an).norm(), an.norm())
        })
        .collect();
    let floor = 1e-3 * columns.iter().map(|c| c.1).fold(0.0, f64::max);
    columns
        .iter()
        .map(|(error, norm)| error / norm.max(floor))
        .fold(0.0, f64::max)
}

#[test]
fn the_coupled_jacobian_includes_the_user_loads() {
    let info = ModelInfo::of::<RigidBody, 7, 6, 1, 0>();
    let law = PdLaw::new(&info, 0.3, 1.1, IDENTITY, Vector3::new(0.01, 0.0, -0.02)).unwrap();
    let (orbit, system) = about_the_halo(Arc::new(PdAttitude::new(&info, law).unwrap()));
    let e = euler_parameters_from_dcm(&kane_runtime::attitude::dcm_from_321([0.3, -0.2, 0.5]));
    let q = SVector::<f64, 7>::from_column_slice(&[e[0], e[1], e[2], e[3], 120.0, -40.0, 7.0]);
    let u = SVector::<f64, 6>::from_column_slice(&[0.02, -0.01, 0.03, 0.1, -0.2, 0.05]);
    let worst = jacobian_against_differences::<_, 7, 6, 1, 0, 19>(&system, &orbit.state0, &q, &u);
    eprintln!("user-load Jacobian against differences: {worst:e}");
    assert!(worst < 1e-7, "{worst:e}");
}

#[test]
fn the_coupled_jacobian_includes_the_motor_inputs() {
    let model = ReactionWheels {
        omega: omega_rad_s(),
        ..wheel_spacecraft()
    };
    let info = ModelInfo::of::<ReactionWheels, 10, 9, 4, 3>();
    let law = PdLaw::new(&info, 0.2, 3.0, IDENTITY, Vector3::new(0.0, 0.01, 0.0)).unwrap();
    let wheels = Arc::new(WheelPd::new(&info, law).unwrap());
    let (orbit, system) = about_the_l1_halo(model, Environment::default(), vec![wheels]);
    let e = euler_parameters_from_dcm(&kane_runtime::attitude::dcm_from_321([0.3, -0.2, 0.5]));
    let q = SVector::<f64, 10>::from_column_slice(&[
        e[0], e[1], e[2], e[3], 0.4, -1.0, 2.0, 120.0, -40.0, 7.0,
    ]);
    let u =
        SVector::<f64, 9>::from_column_slice(&[0.02, -0.01, 0.03, 0.5, -0.3, 0.1, 0.1, -0.2, 0.05]);
    let worst = jacobian_against_differences::<_, 10, 9, 4, 3, 25>(&system, &orbit.state0, &q, &u);
    eprintln!("motor-input Jacobian against differences: {worst:e}");
    assert!(worst < 1e-7, "{worst:e}");
}
