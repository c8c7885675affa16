//! The coupled simulation against physics, through the runtime's own API (no scenario files,
//! no command line): the coupled Jacobi integral, mass-scale invariance, and a rigid body's
//! attitude against an independent attitude-only integration, and a spherical payload flown
//! from Rust.

use kane_models::{RigidBody, TwoBody};
use kane_runtime::attitude::{dcm_from_321, dcm_from_323, euler_parameters_from_dcm};
use kane_runtime::constants::{gm_earth_m3_s2, gm_moon_m3_s2, omega_rad_s, t_star_s, L_STAR_M, MU};
use kane_runtime::coupled::{
    run, CoupledSystem, CoupledTolerances, InitialConditions, ReferenceSource, RunOptions,
    RunResult,
};
use kane_runtime::cr3bp::{halo_orbit, Branch, Cr3bp, LibrationPoint};
use kane_runtime::loads::Environment;
use kane_runtime::nalgebra::{SVector, Vector3};
use kane_runtime::KaneModel;
use kane_tests::rk4;
use kane_tests::rotation::{cross, dcm_from_euler_parameters, mat_t_vec};

/// A finished coupled run and its system.
struct Flight<M: KaneModel<NQ, NU, NB>, const NQ: usize, const NU: usize, const NB: usize> {
    system: CoupledSystem<M, NQ, NU, NB>,
    result: RunResult<NQ, NU>,
}

/// Flies `model` from `orientation` (at rest in a, G* at O moving with it) about the northern
/// L1 halo of `az_km` for `revolutions`, gravity and gravity gradient, 20 samples.
fn fly<M, const NQ: usize, const NU: usize, const NB: usize, const NX: usize>(
    model: M,
    orientation: [f64; 4],
    az_km: f64,
    revolutions: f64,
    rtol: f64,
) -> Flight<M, NQ, NU, NB>
where
    M: KaneModel<NQ, NU, NB>,
{
    let initial = InitialConditions {
        orientation,
        ..InitialConditions::default()
    };
    fly_in::<M, NQ, NU, NB, NX>(
        Environment::default(),
        model,
        initial,
        az_km,
        revolutions,
        rtol,
    )
}

/// [`fly`] in `environment` from `initial`.
fn fly_in<M, const NQ: usize, const NU: usize, const NB: usize, const NX: usize>(
    environment: Environment,
    model: M,
    initial: InitialConditions,
    az_km: f64,
    revolutions: f64,
    rtol: f64,
) -> Flight<M, NQ, NU, NB>
where
    M: KaneModel<NQ, NU, NB>,
{
    let orbit = halo_orbit(
        &Cr3bp::default(),
        LibrationPoint::L1,
        Branch::Northern,
        az_km,
    )
    .unwrap();
    let system = CoupledSystem::new(
        model,
        environment,
        ReferenceSource::Integrated(orbit.dynamics),
    )
    .unwrap();
    let root = M::FLOATING_ROOT.unwrap();
    let (q, u) = initial.state(system.model(), &root, SVector::zeros(), SVector::zeros());
    let y0 = system.join::<NX>(&orbit.state0, &q, &u).unwrap();
    let t_end = revolutions * orbit.period * t_star_s();
    let tolerances = CoupledTolerances {
        rtol,
        ..CoupledTolerances::default()
    };
    let opts = RunOptions {
        t0: 0.0,
        t_end,
        tolerances: tolerances.per_component::<NQ, NU, NX>(&root),
        output_times: (0..=20).map(|k| t_end * k as f64 / 20.0).collect(),
        max_delta_m: None,
        rectify_above_m: None,
        max_steps: 10_000_000,
        interrupt: None,
    };
    let result = run(&system, y0, &opts, &mut |_| {}).unwrap();
    Flight { system, result }
}

fn rods() -> TwoBody {
    TwoBody::stacked_rods(omega_rad_s())
}

/// The paper's V.II initial attitude: nutation zeta = 5 deg (3-2-3).
fn nutation_5_deg() -> [f64; 4] {
    euler_parameters_from_dcm(&dcm_from_323([0.0, 5f64.to_radians(), 0.0]))
}

#[test]
fn coupled_jacobi_integral_is_conserved_to_integrator_tolerance() {
    // Rods with gravity and gravity gradient about a natural halo: J is an integral. Its drift
    // falls with the tolerance (integration error, not a modelling error).
    let drift = |rtol: f64| {
        let f = fly::<_, 8, 7, 2, 21>(rods(), nutation_5_deg(), 500.0, 0.5, rtol);
        let j0 = f.system.coupled_jacobi(&f.result.samples[0]).unwrap();
        f.result
            .samples
            .iter()
            .map(|s| ((f.system.coupled_jacobi(s).unwrap() - j0) / j0.abs()).abs())
            .fold(0.0, f64::max)
    };
    let (coarse, fine) = (drift(1e-8), drift(1e-11));
    assert!(fine < 1e-12, "J drift at rtol 1e-11: {fine:e}");
    assert!(
        fine < coarse,
        "drift shrinks with the tolerance: {coarse:e} -> {fine:e}"
    );
}

#[test]
fn the_spacecraft_part_of_the_jacobi_integral_exposes_its_attitude_dynamics() {
    // J itself is the orbit's to 1e-19 (3.3e8 J against the rods' rotation), so its drift
    // cannot show an error in the attitude equations; its spacecraft part J - M J_O (monitor
    // docs) is formed without the orbit's magnitude. Tumbling rods (0.002 rad/s, 2e-3 J of
    // rotation) with gravity only, whose loads are the gradient of the point-mass potential:
    // the part is then conserved to integration error, falling with the tolerance. With the
    // gravity-gradient torque it is not, by the work of the MacCullagh force the model omits
    // (4e-9 J for these rods, `CoupledSystem::coupled_jacobi_parts`), so that case is left out.
    let point_masses = Environment {
        gravity_gradient: false,
        ..Environment::default()
    };
    let initial = InitialConditions {
        orientation: nutation_5_deg(),
        angular_velocity: Vector3::new(0.002, -0.001, 0.0015),
        ..InitialConditions::default()
    };
    let drift = |rtol: f64| {
        let f = fly_in::<_, 8, 7, 2, 21>(point_masses, rods(), initial, 500.0, 0.25, rtol);
        let own = |s| f.system.coupled_jacobi_parts(s).unwrap().spacecraft;
        let j0 = own(&f.result.samples[0]);
        let worst = f
            .result
            .samples
            .iter()
            .map(|s| (own(s) - j0).abs())
            .fold(0.0, f64::max);
        (worst, j0)
    };
    let (coarse, _) = drift(1e-9);
    let (fine, j0) = drift(1e-12);
    eprintln!("spacecraft part {j0:e} J: drift {coarse:e} J at rtol 1e-9, {fine:e} J at 1e-12");
    // Measured: 8.0e-7 J at rtol 1e-9, 3.0e-9 J at 1e-12 of a 1.7e-2 J part (a 1% error in
    // a gyroscopic term would be ~3e-5 J, and would not fall with the tolerance).
    assert!(
        fine < coarse / 100.0,
        "falls with the tolerance: {coarse:e} -> {fine:e}"
    );
    assert!(fine < 1e-6 * j0.abs(), "{fine:e} of {j0:e}");
}

#[test]
fn attitude_and_orbit_response_do_not_depend_on_the_mass_scale() {
    let mut heavy = rods();
    for p in ["m_b", "m_r", "ib1", "ib2", "ib3", "ir1", "ir2", "ir3"] {
        let v = heavy.parameter(p).unwrap();
        heavy.set_parameter(p, 25.0 * v);
    }
    let a = fly::<_, 8, 7, 2, 21>(rods(), nutation_5_deg(), 500.0, 0.2, 1e-10)
        .result
        .last;
    let b = fly::<_, 8, 7, 2, 21>(heavy, nutation_5_deg(), 500.0, 0.2, 1e-10)
        .result
        .last;
    // Euler parameters and joint angle: both runs at rtol 1e-10 see the same equations.
    for i in 0..5 {
        assert!(
            (a.q[i] - b.q[i]).abs() < 1e-9,
            "q[{i}]: {} vs {}",
            a.q[i],
            b.q[i]
        );
    }
    let delta = |q: &SVector<f64, 8>| Vector3::new(q[5], q[6], q[7]);
    let (da, db) = (delta(&a.q), delta(&b.q));
    assert!(
        (da - db).norm() <= 1e-7 * da.norm(),
        "delta: {da:?} vs {db:?}"
    );
}

/// Euler's equations with gravity-gradient torque along the reference, written independently:
/// state (e1..e4, omega^{ab} in b) and the nondimensional reference, fixed-step RK4.
fn attitude_only(
    inertia: [f64; 3],
    e0: [f64; 4],
    az_km: f64,
    seconds: f64,
    steps: usize,
) -> [f64; 4] {
    let orbit = halo_orbit(
        &Cr3bp::default(),
        LibrationPoint::L1,
        Branch::Northern,
        az_km,
    )
    .unwrap();
    let cr3bp = Cr3bp::default();
    let (ts, omega) = (t_star_s(), omega_rad_s());
    let mut x0 = e0.to_vec();
    x0.extend([0.0; 3]);
    x0.extend(orbit.state0.iter());
    let mut f = |_: f64, x: &[f64]| -> Vec<f64> {
        let e = [x[0], x[1], x[2], x[3]];
        let w = [x[4], x[5], x[6]];
        let c = dcm_from_euler_parameters(e);
        let a3 = [c[2][0], c[2][1], c[2][2]];
        let wn: [f64; 3] = std::array::from_fn(|k| w[k] + omega * a3[k]);
        let r_o = [x[7] * L_STAR_M, x[8] * L_STAR_M, x[9] * L_STAR_M];
        let mut torque = [0.0; 3];
        for (px, gm) in [
            (-MU * L_STAR_M, gm_earth_m3_s2()),
            ((1.0 - MU) * L_STAR_M, gm_moon_m3_s2()),
        ] {
            let rb = mat_t_vec(&c, [r_o[0] - px, r_o[1], r_o[2]]);
            let n = (rb[0] * rb[0] + rb[1] * rb[1] + rb[2] * rb[2]).sqrt();
            let ir = std::array::from_fn(|k| inertia[k] * rb[k]);
            let m = cross(rb, ir);
            for k in 0..3 {
                torque[k] += 3.0 * gm / n.powi(5) * m[k];
            }
        }
        let iw: [f64; 3] = std::array::from_fn(|k| inertia[k] * wn[k]);
        let gyro = cross(wn, iw);
        let a3_rate = cross(a3, w);
        let mut out = vec![
            0.5 * (w[0] * e[3] - w[1] * e[2] + w[2] * e[1]),
            0.5 * (w[0] * e[2] + w[1] * e[3] - w[2] * e[0]),
            0.5 * (-w[0] * e[1] + w[1] * e[0] + w[2] * e[3]),
            -0.5 * (w[0] * e[0] + w[1] * e[1] + w[2] * e[2]),
        ];
        for k in 0..3 {
            out.push((torque[k] - gyro[k]) / inertia[k] - omega * a3_rate[k]);
        }
        let s = kane_runtime::nalgebra::Vector6::from_column_slice(&x[7..13]);
        out.extend((cr3bp.rhs(&s, &kane_runtime::nalgebra::Vector3::zeros()) / ts).iter());
        out
    };
    let x = rk4::integrate(
        &mut f,
        &x0,
        0.0,
        seconds / steps as f64,
        steps,
        &mut |_, _| {},
    );
    [x[0], x[1], x[2], x[3]]
}

#[test]
fn rigid_body_attitude_matches_an_attitude_only_integration() {
    let body = RigidBody {
        omega: omega_rad_s(),
        m: 100.0,
        i1: 7.083,
        i2: 11.333,
        i3: 12.417,
    };
    let e0 = euler_parameters_from_dcm(&dcm_from_321([5f64.to_radians(); 3]));
    let f = fly::<_, 7, 6, 1, 19>(body, e0, 5000.0, 0.25, 1e-10);
    let last = &f.result.last;
    let want = attitude_only([7.083, 11.333, 12.417], e0, 5000.0, last.t, 20_000);
    for (k, w) in want.iter().enumerate() {
        // Both at integrator precision over 0.25 rev (RK4 with 12.9 s steps: ~1e-11).
        assert!(
            (last.q[k] - w).abs() < 1e-8,
            "e{}: {} vs {w}",
            k + 1,
            last.q[k],
        );
    }
    for k in 4..7 {
        assert_eq!(
            last.q[k], 0.0,
            "a single body's center of mass stays on the reference"
        );
    }
}

#[kane_runtime::kane_model(
    reference = rotating(axis = 3, rate = omega),
    root = floating(Bus, orientation = euler_parameters, angular = [w1, w2, w3], linear = [v1, v2, v3]),
    body(Bus, mass = 500.0, inertia = diag(200.0, 260.0, 230.0)),
    body(Payload, mass = 20.0, inertia = diag(1.0, 1.6, 0.8)),
    joint(spherical(Bus -> Payload, orientation = euler_parameters(p1, p2, p3, p4),
        angular = [x1, x2, x3], frame = rotate(2, deg(30)),
        at = [0.0, 0.0, 1.0], to_child = [0.1, 0.0, 0.3])),
)]
struct GimballedPayload {
    omega: f64,
}

#[test]
fn a_spherical_payload_flies_in_the_coupled_simulation() {
    // The payload turned 20 deg about its 3-axis and spinning relative to the bus: the coupled
    // run integrates its Euler parameters like the root's; J stays an integral (its drift is
    // integration error at rtol 1e-11) and both sets of Euler parameters stay unit.
    let orbit = halo_orbit(
        &Cr3bp::default(),
        LibrationPoint::L1,
        Branch::Northern,
        5000.0,
    )
    .unwrap();
    let system = CoupledSystem::new(
        GimballedPayload {
            omega: omega_rad_s(),
        },
        Environment::default(),
        ReferenceSource::Integrated(orbit.dynamics),
    )
    .unwrap();
    let root = GimballedPayload::FLOATING_ROOT.unwrap();
    let half = 10f64.to_radians();
    let mut joint_q = SVector::<f64, 11>::zeros();
    joint_q[6] = half.sin();
    joint_q[7] = half.cos();
    let mut joint_u = SVector::<f64, 9>::zeros();
    joint_u[3] = 0.01;
    joint_u[5] = -0.02;
    let (q, u) = InitialConditions::default().state(system.model(), &root, joint_q, joint_u);
    let y0 = system.join::<26>(&orbit.state0, &q, &u).unwrap();
    let t_end = 0.01 * orbit.period * t_star_s();
    let tolerances = CoupledTolerances {
        rtol: 1e-11,
        ..CoupledTolerances::default()
    };
    let opts = RunOptions {
        t0: 0.0,
        t_end,
        tolerances: tolerances.per_component::<11, 9, 26>(&root),
        output_times: (0..=20).map(|k| t_end * k as f64 / 20.0).collect(),
        max_delta_m: None,
        rectify_above_m: None,
        max_steps: 10_000_000,
        interrupt: None,
    };
    let result = run(&system, y0, &opts, &mut |_| {}).unwrap();
    let j0 = system.coupled_jacobi(&result.samples[0]).unwrap();
    for s in &result.samples {
        let drift = ((system.coupled_jacobi(s).unwrap() - j0) / j0.abs()).abs();
        assert!(drift < 1e-12, "J drift {drift:e}");
        for first in [0, 4] {
            let n: f64 = (first..first + 4).map(|i| s.q[i] * s.q[i]).sum();
            assert!(
                (n.sqrt() - 1.0).abs() < 1e-9,
                "Euler parameters at {first}: {n}"
            );
        }
    }
    // The payload has turned relative to the bus.
    let last = result.samples.last().unwrap();
    assert!((last.q[7] - joint_q[7]).abs() > 1e-3);
}
