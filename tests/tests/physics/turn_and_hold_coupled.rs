//! Turn-and-hold on the coupled model against the paper's point-mass turn-and-hold model.
//!
//! A single rigid body with equal principal moments feels no gravity-gradient torque, and with
//! the hold's angular velocity (the sunlight frame's, constant in inertial space about a3) it
//! rotates uniformly with `l` forever: its sail normal stays fixed in `l`, and its center of
//! mass moves under point-mass gravity and the ideal sail exactly as the decoupled model's point
//! does. So the coupled segments must reproduce the decoupled propagation, and their
//! finite-difference sensitivities the decoupled variational equations.

use kane_models::{LockedTwoBody, RigidBody};
use kane_runtime::constants::{omega_rad_s, t_star_s, L_STAR_KM};
use kane_runtime::control::coupled::{gstar_state, hold_dcm, turn};
use kane_runtime::control::{
    CoupledSegments, FiniteDifferenceSteps, Hold, SegmentModel, TurnAndHold,
};
use kane_runtime::coupled::{CoupledSystem, CoupledTolerances, ReferenceSource};
use kane_runtime::cr3bp::{sail_orbit, Cr3bp, LibrationPoint, ReferenceTrajectory, State};
use kane_runtime::loads::{Environment, SailEnvironment};
use kane_runtime::nalgebra::{Matrix3, SVector, Vector3};
use kane_runtime::KaneModel;

const AC: f64 = 0.01;

fn sail_reference() -> ReferenceTrajectory {
    let orbit = sail_orbit(&Cr3bp::default(), LibrationPoint::L2, AC).unwrap();
    ReferenceTrajectory::periodic(&orbit).unwrap()
}

fn sail_environment() -> Environment {
    Environment {
        gravity_gradient: true,
        sail: Some(SailEnvironment {
            ac: AC,
            reference: None,
        }),
    }
}

fn spherical_body() -> RigidBody {
    RigidBody {
        omega: omega_rad_s(),
        m: 100.0,
        i1: 500.0,
        i2: 500.0,
        i3: 500.0,
    }
}

#[test]
fn coupled_segments_of_a_spherical_sail_reproduce_the_decoupled_model() {
    let reference = sail_reference();
    let period = reference.period().unwrap();
    let system = CoupledSystem::new(
        spherical_body(),
        sail_environment(),
        ReferenceSource::Stored(reference.clone()),
    )
    .unwrap();
    let root = RigidBody::FLOATING_ROOT.unwrap();
    let tolerances = CoupledTolerances {
        rtol: 1e-12,
        ..CoupledTolerances::default()
    }
    .per_component::<7, 6, 13>(&root);
    let segments = CoupledSegments {
        system: &system,
        reference: &reference,
        hold: Hold {
            rates_relative_to_l: Vector3::zeros(),
        },
        joints: (SVector::zeros(), SVector::zeros()),
        tolerances,
        max_steps: 1_000_000,
        steps: FiniteDifferenceSteps::default(),
        interrupt: None,
    };
    let (t0, t1) = (0.35 * period, 0.40 * period);
    let mut s0: State = reference.state(t0).unwrap();
    s0[0] += 100.0 / L_STAR_KM;
    s0[4] += 1e-4;
    let u = Vector3::new(0.8, 0.1, 0.55).normalize();
    let point = TurnAndHold::new(Cr3bp::default(), AC);

    let coupled = segments.propagate(&s0, t0, t1, &u, 0.0).unwrap();
    let decoupled = point.propagate(&s0, t0, t1, &u, 1e-13).unwrap();
    // Both integrate at tolerance 1e-12-1e-13; the coupled one integrates delta (Encke) about
    // O (measured: 9e-14). 1e-11 nondimensional is 4 mm.
    let gap = (coupled - decoupled).abs().max();
    eprintln!("end-state gap {gap:e}");
    assert!(gap < 1e-11, "coupled vs decoupled end state: {gap:e}");

    let arc_c = segments
        .propagate_variational(&s0, t0, t1, &u, 0.0)
        .unwrap();
    let arc_d = point.propagate_variational(&s0, t0, t1, &u, 1e-13).unwrap();
    // Central differences with steps 1e-6 (state) and 1e-4 (normal): truncation h^2 (1e-12,
    // 1e-8) and integration noise tol / h (1e-6, 1e-8) relative to entries of order 1, and a
    // few 1e-3 for the normal's columns (measured: 5e-11 and 9e-9). Bounds 1e-8 and 1e-6.
    let stm_err = (arc_c.stm - arc_d.stm).norm() / arc_d.stm.norm();
    assert!(stm_err < 1e-8, "STM relative error {stm_err:e}");
    // The coupled spacecraft's normal is b1, a unit vector: only the directions tangent to
    // the unit sphere change it. Compare there.
    let tangent = Matrix3::identity() - u * u.transpose();
    let du_c = arc_c.du * tangent;
    let du_d = arc_d.du * tangent;
    let du_err = (du_c - du_d).norm() / du_d.norm();
    eprintln!("STM {stm_err:e}, dU {du_err:e}");
    assert!(du_err < 1e-6, "d end / d U relative error {du_err:e}");
}

#[test]
fn a_turn_keeps_the_center_of_mass_and_sets_the_normal_and_the_hold_rates() {
    let reference = sail_reference();
    let period = reference.period().unwrap();
    // The paper's sail: two plates welded 7 m apart, so G* is 3.5 m from B*.
    let mut model = LockedTwoBody::default();
    for (name, value) in [
        ("omega", omega_rad_s()),
        ("m_b", 100.0),
        ("m_r", 100.0),
        ("ib1", 2041.7),
        ("ib2", 408.3),
        ("ib3", 1633.3),
        ("ir1", 2041.7),
        ("ir2", 408.3),
        ("ir3", 1633.3),
        ("s3", 3.5),
        ("j3", 3.5),
    ] {
        assert!(model.set_parameter(name, value), "{name}");
    }
    let system = CoupledSystem::new(
        model,
        sail_environment(),
        ReferenceSource::Integrated(*reference.dynamics()),
    )
    .unwrap();
    let t = 0.3 * period * t_star_s();
    let o = reference.state(0.3 * period).unwrap();
    // Some attitude, rates and offset before the turn.
    let mut q = SVector::<f64, 7>::zeros();
    let e = [0.1, -0.3, 0.2, (1.0f64 - 0.01 - 0.09 - 0.04).sqrt()];
    q.fixed_rows_mut::<4>(0).copy_from_slice(&e);
    q[4] = 2.0e5;
    q[5] = -1.0e5;
    q[6] = 3.0e4;
    let u = SVector::<f64, 6>::from_column_slice(&[0.05, -0.02, 0.1, 2.0, -1.0, 0.5]);
    let y = system.join::<19>(&o, &q, &u).unwrap();
    let hold = Hold {
        rates_relative_to_l: Vector3::new(0.1, 0.0, 0.0),
    };
    let normal = Vector3::new(0.7, -0.2, 0.6).normalize();
    let y2 = turn(&system, &hold, t, &y, &normal).unwrap();
    let (o1, q1, u1) = system.split(t, &y).unwrap();
    let (o2, q2, u2) = system.split(t, &y2).unwrap();
    assert_eq!(o1, o2);
    // G*'s position and velocity are those of before (rounding of m-scale numbers: 1e-15
    // relative of L*).
    let g1 = gstar_state(&system, &o1, &q1, &u1);
    let g2 = gstar_state(&system, &o2, &q2, &u2);
    assert!((g1 - g2).abs().max() < 1e-14, "{:e}", (g1 - g2).abs().max());
    // b1 along the commanded normal, in `a`: C_al U.
    let kin = system.model().kinematics(&q2, &u2);
    let b1 = kin[0].dcm.column(0).into_owned();
    let expected = hold_dcm(t / t_star_s(), &normal).column(0).into_owned();
    assert!((b1 - expected).norm() < 1e-14);
    let c_al = kane_runtime::control::sunlight_frame(t / t_star_s());
    assert!((b1 - c_al * normal).norm() < 1e-14);
    // omega^{ab} = omega^{al} + the hold's rates (root-frame components).
    let w_ab = Vector3::new(u2[0], u2[1], u2[2]);
    let w_al_b = hold_dcm(t / t_star_s(), &normal).transpose()
        * Vector3::new(
            0.0,
            0.0,
            -kane_runtime::constants::SUNLIGHT_RATE / t_star_s(),
        );
    assert!((w_ab - w_al_b - hold.rates_relative_to_l).norm() < 1e-15);
}
