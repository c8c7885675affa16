//! The stability analyses against physics (issue 9, items 3-5): the coupled state-transition
//! matrix against central differences of whole coupled trajectories, the coupled monodromy's
//! reference block against the CR3BP monodromy, the linearized equilibrium at L1 and L2 against
//! the gravity-gradient attitude equations derived here by hand, and a periodic attitude
//! motion checked by plain integration.

use kane_models::{ReactionWheels, RigidBody, TwoBody};
use kane_runtime::attitude::{dcm_from_321, euler_parameters_from_dcm};
use kane_runtime::constants::{omega_rad_s, t_star_s, L_STAR_M, MU};
use kane_runtime::coupled::{CoupledSystem, CoupledTolerances, ReferenceSource};
use kane_runtime::cr3bp::{halo_orbit, Branch, Cr3bp, Dynamics, LibrationPoint, LinearModes};
use kane_runtime::integrate::{integrate, Dop853, Options};
use kane_runtime::loads::Environment;
use kane_runtime::nalgebra::{DMatrix, Matrix3, SMatrix, SVector};
use kane_runtime::stability::equilibrium::{linearize, Linearization};
use kane_runtime::stability::map::{inertias_from_ratios, AttitudeModes};
use kane_runtime::stability::periodic::{periodic_attitude, ShootingOptions};
use kane_runtime::stability::rest::find_rest;
use kane_runtime::stability::stm::{monodromy, propagate};
use kane_runtime::KaneModel;

use super::bodies::{mass_mean, wheel_spacecraft};

type Sys = CoupledSystem<RigidBody, 7, 6, 1>;

fn body(i: [f64; 3]) -> RigidBody {
    RigidBody {
        omega: omega_rad_s(),
        m: 100.0,
        i1: i[0],
        i2: i[1],
        i3: i[2],
    }
}

/// The paper's V.I body (kg m^2).
const V1: [f64; 3] = [7.083, 11.333, 12.417];

fn tight() -> CoupledTolerances {
    CoupledTolerances {
        rtol: 1e-13,
        reference: 1e-15,
        attitude: 1e-14,
        translation: 1e-7,
    }
}

/// The coupled state at `t1` from `y0` by plain integration of `CoupledSystem::rhs`.
fn fly(system: &Sys, y0: &SVector<f64, 19>, t1: f64) -> SVector<f64, 19> {
    let opts = Options {
        tol: tight().per_component::<7, 6, 19>(&system.root),
        ..Options::new(1e-13, 1e-13).max_steps(1_000_000)
    };
    integrate(
        Dop853::default(),
        |t, y| system.rhs(t, y),
        0.0,
        *y0,
        t1,
        &opts,
    )
    .unwrap()
    .y
}

/// Typical size of each slot's variation, to compare entries of different units: 1 for the
/// reference (nondimensional) and the Euler parameters, 1/t* for rates, L* for delta, L*/t*
/// for velocities.
fn slot_scale(i: usize) -> f64 {
    let ts = t_star_s();
    match i {
        0..=9 => 1.0,
        10..=12 => L_STAR_M,
        13..=15 => 1.0 / ts,
        _ => L_STAR_M / ts,
    }
}

/// max |D (a - b) D^-1| / max |D a D^-1| with D = diag(1 / scale).
fn scaled_error(a: &SMatrix<f64, 19, 19>, b: &SMatrix<f64, 19, 19>) -> f64 {
    let s = |m: &SMatrix<f64, 19, 19>| {
        SMatrix::<f64, 19, 19>::from_fn(|i, j| m[(i, j)] * slot_scale(j) / slot_scale(i))
    };
    s(&(a - b)).amax() / s(a).amax()
}

fn halo_system(az_km: f64) -> (Sys, kane_runtime::cr3bp::PeriodicOrbit) {
    let orbit = halo_orbit(
        &Cr3bp::default(),
        LibrationPoint::L1,
        Branch::Northern,
        az_km,
    )
    .unwrap();
    let system = CoupledSystem::new(
        body(V1),
        Environment::default(),
        ReferenceSource::Integrated(orbit.dynamics),
    )
    .unwrap();
    (system, orbit)
}

/// The STM of a perturbed tumbling body with an offset from O, over a quarter revolution of the
/// Az = 5000 km halo, against central differences of 19 pairs of whole coupled trajectories.
///
/// Tolerance 1e-7 of the largest scaled entry: the steps are 1e-6 of each slot's scale, so
/// the differences' truncation is ~1e-12 and their rounding (integration at rtol 1e-13 divided
/// by the step) at most ~1e-7; the STM itself is integrated at rtol 1e-13. Measured 1.4e-9.
/// Leaving out the coupling du'/d(reference) or the translation's effect on the attitude moves
/// the affected entries by more than 1e-1 of the largest (asserted below).
#[test]
fn coupled_stm_matches_differences_of_whole_trajectories() {
    let (system, orbit) = halo_system(5000.0);
    let eps = euler_parameters_from_dcm(&dcm_from_321([0.3, -0.2, 0.1]));
    let mut q = SVector::<f64, 7>::zeros();
    let mut u = SVector::<f64, 6>::zeros();
    q.fixed_rows_mut::<4>(0).copy_from_slice(&eps);
    q.fixed_rows_mut::<3>(4)
        .copy_from_slice(&[2.0e3, -1.0e3, 5.0e2]);
    let w = omega_rad_s();
    u.copy_from_slice(&[0.5 * w, -w, 2.0 * w, 1e-3, -2e-3, 5e-4]);
    let y0 = system.join::<19>(&orbit.state0, &q, &u).unwrap();
    let t1 = 0.25 * orbit.period * t_star_s();
    let sol = propagate::<RigidBody, 7, 6, 1, 19, 380>(&system, 0.0, &y0, t1, &tight()).unwrap();
    assert!((sol.y - fly(&system, &y0, t1)).amax() < 1e-6);
    let mut fd = SMatrix::<f64, 19, 19>::zeros();
    for j in 0..19 {
        let h = 1e-6 * slot_scale(j);
        let (mut yp, mut ym) = (y0, y0);
        yp[j] += h;
        ym[j] -= h;
        fd.set_column(
            j,
            &((fly(&system, &yp, t1) - fly(&system, &ym, t1)) / (2.0 * h)),
        );
    }
    let err = scaled_error(&sol.stm, &fd);
    println!("coupled STM vs central differences: {err:.2e} of the largest scaled entry");
    assert!(err < 1e-7, "STM error {err:e}");
    // The blocks the test is sensitive to are not negligible: d attitude / d reference and
    // d attitude / d translation.
    let scaled =
        SMatrix::<f64, 19, 19>::from_fn(|i, j| sol.stm[(i, j)] * slot_scale(j) / slot_scale(i));
    let block = |rows: [usize; 2], cols: [usize; 2]| {
        let mut m = 0.0f64;
        for i in rows[0]..rows[1] {
            for j in cols[0]..cols[1] {
                m = m.max(scaled[(i, j)].abs());
            }
        }
        m / scaled.amax()
    };
    for rows in [[6, 10], [13, 16]] {
        let (r, t) = (block(rows, [0, 6]), block(rows, [10, 13]));
        println!("attitude rows {rows:?}: reference columns {r:.1e}, translation columns {t:.1e}");
    }
    for rows in [[6, 10], [13, 16]] {
        assert!(block(rows, [0, 6]) > 1e-1 && block(rows, [10, 13]) > 1e-1);
    }
}

/// One period of the Az = 5000 km halo: the coupled monodromy's reference block is the CR3BP
/// monodromy of `cr3bp::orbit` (nondimensional, computed in nondimensional time by its own
/// variational equations), the reference rows do not feel the spacecraft, and the halo's
/// largest multiplier is among the coupled multipliers.
///
/// Tolerance 1e-8 of the largest entry: both are integrated at rtol ~1e-13 over a period in
/// which perturbations grow by ~1e3, so each is good to ~1e-10 of the largest entry.
#[test]
fn reference_block_of_the_coupled_monodromy_is_the_cr3bp_monodromy() {
    let (system, orbit) = halo_system(5000.0);
    let mut q = SVector::<f64, 7>::zeros();
    q[3] = 1.0;
    let u = SVector::<f64, 6>::zeros();
    let y0 = system.join::<19>(&orbit.state0, &q, &u).unwrap();
    let m =
        monodromy::<RigidBody, 7, 6, 1, 19, 380>(&system, &y0, orbit.period * t_star_s(), &tight())
            .unwrap();
    let phi = m.solution.stm;
    let reference = phi.fixed_view::<6, 6>(0, 0).into_owned();
    let err = (reference - orbit.monodromy).amax() / orbit.monodromy.amax();
    println!("reference block vs CR3BP monodromy: {err:.2e} of the largest entry");
    assert!(err < 1e-8, "monodromy error {err:e}");
    assert_eq!(phi.fixed_view::<6, 13>(0, 6).amax(), 0.0);
    let halo_max = orbit.eigenvalues[0];
    let coupled_max = m.eigenvalues[0];
    println!("largest multiplier: halo {halo_max}, coupled {coupled_max}");
    assert!((halo_max - coupled_max).norm() < 1e-9 * halo_max.norm());
}

/// c2 = (1 - mu)/d^3 + mu/r^3 at a collinear point (nondimensional).
fn c2(point: LibrationPoint) -> f64 {
    let x = point.position(&Cr3bp::default())[0];
    (1.0 - MU) / (x + MU).abs().powi(3) + MU / (x - 1.0 + MU).abs().powi(3)
}

/// The linearized attitude equations of a rigid body at rest at a collinear point, principal
/// axes along a, derived by hand, in (theta1, theta2, theta3, omega1, omega2, omega3) with
/// theta the small rotation of b from a (C_ab = 1 + [theta x]) and omega = omega^{ab} (SI).
///
/// Derivation. omega^{nb} = omega + C_ba Omega a3 = (w1 - Omega th2, w2 + Omega th1,
/// Omega + w3). Both primaries lie on the a1 axis, so the gravity-gradient torque
/// sum_P 3 GM_P/R_P^3 (R^ x I R^) is 3 c2 Omega^2 (a1 x I a1) with a1 = C_ba e1 =
/// (1, -th3, th2) in b: to first order (0, (I1 - I3) th2, (I1 - I2) th3) times 3 c2 Omega^2
/// (GM/L*^3 = Omega^2; the centrifugal part of the CR3BP Hessian, U = diag(1 + 2c2, 1 - c2,
/// -c2), is not a torque: it is the omega^{nb} x I omega^{nb} term). Euler's equations
/// I W' + W x I W = M, linearized with theta' = omega, k1 = (I3 - I2)/I1, k2 = (I3 - I1)/I2:
///   w1' = (1 - k1) Omega w2 - k1 Omega^2 th1
///   w2' = (k2 - 1) Omega w1 - (1 + 3 c2) k2 Omega^2 th2
///   w3' = -3 c2 Omega^2 (I2 - I1)/I3 th3
/// (the circular-orbit roll-yaw and pitch equations with the Kepler factor 3 n^2 replaced by
/// 3 c2 Omega^2).
fn analytic_attitude(i: [f64; 3], c2: f64) -> DMatrix<f64> {
    let w = omega_rad_s();
    let (k1, k2) = ((i[2] - i[1]) / i[0], (i[2] - i[0]) / i[1]);
    let mut a = DMatrix::zeros(6, 6);
    for k in 0..3 {
        a[(k, 3 + k)] = 1.0;
    }
    a[(3, 4)] = (1.0 - k1) * w;
    a[(3, 0)] = -k1 * w * w;
    a[(4, 3)] = (k2 - 1.0) * w;
    a[(4, 1)] = -(1.0 + 3.0 * c2) * k2 * w * w;
    a[(5, 2)] = -3.0 * c2 * w * w * (i[1] - i[0]) / i[2];
    a
}

fn linearized(i: [f64; 3], point: LibrationPoint) -> Linearization {
    let system = CoupledSystem::new(
        body(i),
        Environment::default(),
        ReferenceSource::Integrated(Dynamics::natural(Cr3bp::default())),
    )
    .unwrap();
    let mut q = SVector::<f64, 7>::zeros();
    q[3] = 1.0;
    linearize(&system, point, &q, &SVector::zeros()).unwrap()
}

/// Tolerance 1e-9 of the largest entry: both matrices are a few hundred roundings from exact;
/// the Moon's gravity gradient alone (c2 without the Earth's 1.6 of 5.1) or a sign slip in a
/// gyroscopic term is off by 1e-1 or more.
#[test]
fn equilibrium_linearization_matches_the_analytic_attitude_equations() {
    let bodies = [
        V1,
        [10.0, 12.0, 20.0],
        [20.0, 12.0, 10.0],
        [12.0, 20.0, 10.0],
        [5.0, 8.0, 11.0],
    ];
    for point in [LibrationPoint::L1, LibrationPoint::L2] {
        for i in bodies {
            let lin = linearized(i, point);
            // Compared in (theta, omega t*), where every entry is of order one.
            let ts = t_star_s();
            let nd = |m: &DMatrix<f64>| {
                let unit = |k: usize| if k < 3 { 1.0 } else { 1.0 / ts };
                DMatrix::from_fn(6, 6, |r, c| m[(r, c)] * unit(c) / unit(r) * ts)
            };
            let model = nd(&lin.attitude());
            let analytic = nd(&analytic_attitude(i, c2(point)));
            let err = (&model - &analytic).amax() / analytic.amax();
            println!("{point} {i:?}: attitude block vs analytic {err:.1e}");
            assert!(err < 1e-9, "{point} {i:?}: {err:e}\n{model}\n{analytic}");
            // B: a torque accelerates omega by I^-1 (body axes).
            for (k, ik) in i.iter().enumerate() {
                let b = lin.b[(7 + k, 3 + k)];
                assert!((b - 1.0 / ik).abs() < 1e-12 / ik, "B torque {k}: {b}");
            }
        }
    }
}

/// The stacked rods of V.II (a 100 kg rod on each side of the joint, 10 m apart, the rotor's
/// axis along a3) at rest at L1 with the rotor turning at `spin` rad/s relative to the bus.
fn rods_linearized(spin: f64) -> Result<Linearization, kane_runtime::stability::StabilityError> {
    rotor_linearized(spin, 1.0)
}

/// The same with the rotor's r2 inertia `ratio` times its r1 (1: balanced).
fn rotor_linearized(
    spin: f64,
    ratio: f64,
) -> Result<Linearization, kane_runtime::stability::StabilityError> {
    let transverse = 833.5833333333334;
    let rods = TwoBody {
        omega: omega_rad_s(),
        m_b: 100.0,
        m_r: 100.0,
        ib1: transverse,
        ib2: transverse,
        ib3: 0.5,
        ir1: transverse,
        ir2: transverse * ratio,
        ir3: 0.5,
        s3: 5.0,
        j3: 5.0,
        ..TwoBody::default()
    };
    let system = CoupledSystem::new(
        rods,
        Environment::default(),
        ReferenceSource::Integrated(Dynamics::natural(Cr3bp::default())),
    )?;
    let mut q = SVector::<f64, 8>::zeros();
    q[3] = 1.0;
    let mut u = SVector::<f64, 7>::zeros();
    u[3] = spin;
    linearize(&system, LibrationPoint::L1, &q, &u)
}

/// A spinning rotor is a gyrostat: the rods with the rotor at 10 rad/s against the attitude
/// equations of `analytic_attitude` for the composite about its center of mass (I1 = I2 =
/// 2 x 833.58 + 50 kg x (10 m)^2, I3 = 0.5 + 0.5 kg m^2) with the rotor's momentum h = ir3
/// beta' along b3 added by hand: I w' + w x (I w + h b3) = M adds -h/I1 (w2 + Omega th1) to
/// w1' and h/I2 (w1 - Omega th2) to w2' (omega^{nb} as there); beta is left out (the motion
/// does not depend on it) and beta'' = -w3' is zero to first order, as is w3' for this
/// axisymmetric composite. Tolerance 1e-10 of the largest entry (7e-13 found): the center of
/// mass is at O (delta = 0 is G* there, docs/MODEL.md §4), and the bodies' point-mass pull
/// beyond the tidal terms that the hand derivation keeps is of relative size 5 m / 58 000 km
/// = 9e-8 at most; a sign slip in h, or the inertia about B* in place of the center of mass,
/// is off by order one. Without the spin the rods are unstable, with it stable (paper V.II,
/// spin stabilisation).
#[test]
fn a_spinning_rotor_is_a_gyrostat_and_stabilises_the_rods() {
    let (spin, ir3, transverse) = (10.0, 0.5, 833.5833333333334);
    let lin = rods_linearized(spin).unwrap();
    assert_eq!(lin.spinning, [4], "beta spins");
    let it = 2.0 * transverse + 50.0 * 100.0;
    let i = [it, it, 1.0];
    let w = omega_rad_s();
    let h = ir3 * spin;
    let rigid = analytic_attitude(i, c2(LibrationPoint::L1));
    let mut analytic = DMatrix::zeros(7, 7);
    analytic.view_mut((0, 0), (6, 6)).copy_from(&rigid);
    analytic[(3, 4)] -= h / i[0];
    analytic[(3, 0)] -= h / i[0] * w;
    analytic[(4, 3)] += h / i[1];
    analytic[(4, 1)] -= h / i[1] * w;
    let ts = t_star_s();
    let unit = |k: usize| if k < 3 { 1.0 } else { 1.0 / ts };
    let nd = |m: &DMatrix<f64>| DMatrix::from_fn(7, 7, |r, c| m[(r, c)] * unit(c) / unit(r) * ts);
    let (model, analytic) = (nd(&lin.attitude()), nd(&analytic));
    let err = (&model - &analytic).amax() / analytic.amax();
    println!("rods at 10 rad/s: attitude block vs the gyrostat's {err:.1e}");
    assert!(err < 1e-10, "{err:e}\n{model}\n{analytic}");
    assert!(lin.attitude_spectrum().unwrap().stable);
    let still = rods_linearized(0.0).unwrap();
    assert!(still.spinning.is_empty());
    assert!(!still.attitude_spectrum().unwrap().stable);
}

/// An unbalanced rotor cannot spin steadily: spinning about its axis it feels no torque from its
/// imbalance, but the linearized motion about that spin depends on beta (the transverse rates
/// meet different inertias), so with r2's inertia 1% above r1's the error names beta. A part in
/// 1e12, about what a user's figures round to, still counts as balanced (the rotor's row changes
/// by 2e-7 of its largest entry; by 2e-4 at a part in 1e9, the rods' transverse inertia being
/// 1 700 times their axial one).
#[test]
fn an_unbalanced_rotor_does_not_spin_steadily() {
    let e = rotor_linearized(10.0, 1.01).unwrap_err().to_string();
    assert!(e.contains("`beta`") && e.contains("depends on it"), "{e}");
    if let Err(e) = rotor_linearized(10.0, 1.0 + 1e-12) {
        panic!("{e}");
    }
}

/// The inertia of all the bodies about their common center of mass, a components (kg m^2).
fn composite_inertia_in_a<
    M: KaneModel<NQ, NU, NB, NA>,
    const NQ: usize,
    const NU: usize,
    const NB: usize,
    const NA: usize,
>(
    model: &M,
    q: &SVector<f64, NQ>,
) -> Matrix3<f64> {
    let kin = model.kinematics(q, &SVector::zeros());
    let mass = model.mass_properties();
    let center = mass_mean(&kin, &mass, |k| k.position);
    kin.iter()
        .zip(&mass)
        .map(|(k, m)| {
            let r = k.position - center;
            k.dcm * m.inertia * k.dcm.transpose()
                + (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * m.mass
        })
        .sum()
}

/// The rest `find_rest` finds for the reaction-wheel spacecraft from 30, -20, 10 deg (3-2-1)
/// off `a`, against the condition for a rigid spacecraft at rest at a collinear point, derived
/// from mass properties alone: the gravity-gradient torque 3 c2 Omega^2 a1 x I a1 and the
/// frame's Omega^2 a3 x I a3 both vanish only when a1 and a3 are principal axes of the whole
/// spacecraft's inertia about its center of mass, so every product of inertia in a components
/// is zero. The wheels (3 kg at 0.4 m along each bus axis) tilt those axes from the bus's by
/// about 0.03 deg, so the products at the bus's own alignment are about 1e-2 kg m^2 (1e-4 of the
/// largest moment). At the rest they are 4e-11 of it, bound 1e-9: the model's gravity is each
/// primary's whole point-mass pull on each body, whose terms beyond the tidal (second-order)
/// ones add torques of relative size up to r / d = 0.4 m / 58 000 km = 7e-9 (the wheels' reach
/// over the Moon's distance), which the condition leaves out.
#[test]
fn the_wheel_spacecraft_rests_with_its_whole_principal_axes_along_a() {
    let wheels = ReactionWheels {
        omega: omega_rad_s(),
        ..wheel_spacecraft()
    };
    let system = CoupledSystem::new(
        wheels,
        Environment::default(),
        ReferenceSource::Integrated(Dynamics::natural(Cr3bp::default())),
    )
    .unwrap();
    let products = |q: &SVector<f64, 10>| {
        let i = composite_inertia_in_a(&wheels, q);
        (
            i[(0, 1)].abs().max(i[(0, 2)].abs()).max(i[(1, 2)].abs()),
            i.amax(),
        )
    };
    let mut aligned = SVector::<f64, 10>::zeros();
    aligned[3] = 1.0;
    let (off, _) = products(&aligned);
    assert!(off > 1e-3, "the wheels tilt the principal axes: {off:e}");
    let start =
        euler_parameters_from_dcm(&dcm_from_321([30.0_f64, -20.0, 10.0].map(f64::to_radians)));
    let mut q = aligned;
    q.fixed_rows_mut::<4>(0).copy_from_slice(&start);
    let rest = find_rest(&system, LibrationPoint::L1, &q, &SVector::zeros()).unwrap();
    let (off, largest) = products(&rest.q);
    println!(
        "wheels: rest in {} steps, accelerations {:.1e} Omega^2, products {off:.1e} of {largest:.1} kg m^2",
        rest.steps, rest.residual
    );
    assert!(off < 1e-9 * largest, "{off:e}");
    // It is an equilibrium of `linearize` there.
    linearize(&system, LibrationPoint::L1, &rest.q, &SVector::zeros()).unwrap();
}

/// A bus with a panel on a hinge whose spring's rest angle is 0.5 rad, stiff (50 N m/rad).
#[kane_runtime::kane_model(
    reference = rotating(axis = 3, rate = omega),
    root = floating(Bus, orientation = euler_parameters, angular = [w1, w2, w3], linear = [v1, v2, v3]),
    body(Bus, mass = 400.0, inertia = diag(90.0, 110.0, 130.0)),
    body(Panel, mass = 15.0, inertia = diag(5.0, 5.2, 0.3)),
    joint(revolute(Bus -> Panel, axis = 1, angle = hinge, speed = w_h, spring = 50.0, rest = 0.5,
        at = [0.0, 0.7, 0.0], to_child = [0.0, 1.0, 0.0])),
)]
struct SprungPanel {
    omega: f64,
}

/// A stiff spring held away from zero rounds at k/I times its angle, 1e-6 Omega^2 here, far
/// above an absolute 1e-9: Newton's method reaches the rest all the same (each row over the
/// size of its terms), and `linearize` takes it.
#[test]
fn a_stiff_spring_held_off_zero_rests_and_linearizes() {
    let system = CoupledSystem::new(
        SprungPanel {
            omega: omega_rad_s(),
        },
        Environment::default(),
        ReferenceSource::Integrated(Dynamics::natural(Cr3bp::default())),
    )
    .unwrap();
    let mut q = SVector::<f64, 8>::zeros();
    q[3] = 1.0;
    let rest = find_rest(&system, LibrationPoint::L1, &q, &SVector::zeros()).unwrap();
    println!(
        "sprung panel: rest in {} steps, hinge {:.9} rad",
        rest.steps, rest.q[4]
    );
    assert!(
        (rest.q[4] - 0.5).abs() < 1e-3,
        "the hinge rests near its spring's rest angle"
    );
    linearize(&system, LibrationPoint::L1, &rest.q, &SVector::zeros()).unwrap();
}

/// The whole reduced linearization's spectrum is the attitude's plus the translation's, and
/// the translation's is the CR3BP's about the point (`cr3bp::linear`): +-lambda, +-i omega_p,
/// +-i omega_v, over t*.
#[test]
fn translation_modes_of_the_equilibrium_are_the_libration_point_modes() {
    for point in [LibrationPoint::L1, LibrationPoint::L2] {
        let lin = linearized(V1, point);
        let modes = LinearModes::new(&Cr3bp::default(), point).unwrap();
        let ts = t_star_s();
        let all = lin.spectrum().unwrap();
        let attitude = lin.attitude_spectrum().unwrap();
        // +-lambda real, +-i omega_p and +-i omega_v imaginary: each of the six by its real and
        // imaginary parts (a modulus alone would take a real +-omega for an oscillation).
        let (l, wp, wv) = (modes.lambda / ts, modes.omega_p / ts, modes.omega_v / ts);
        let expected = [
            (l, 0.0),
            (-l, 0.0),
            (0.0, wp),
            (0.0, -wp),
            (0.0, wv),
            (0.0, -wv),
        ];
        for (re, im) in expected {
            let scale = re.abs().max(im.abs());
            let found = all
                .eigenvalues
                .iter()
                .any(|e| (e.re - re).abs() < 1e-8 * scale && (e.im - im).abs() < 1e-8 * scale);
            assert!(
                found,
                "{point}: eigenvalue {re:e} + {im:e} i missing from {:?}",
                all.eigenvalues
            );
        }
        assert_eq!(all.eigenvalues.len(), 12);
        assert_eq!(attitude.eigenvalues.len(), 6);
        assert!((all.max_real - modes.lambda / ts).abs() < 1e-8 * modes.lambda / ts);
    }
}

/// Pitch and roll-yaw stability from the model over a grid of inertia ratios at L1 and L2,
/// against the analytic conditions of the equations above: pitch stable iff k2 > k1; roll-yaw
/// iff with B = 1 + 3 c2 k2 + k1 k2 and C = (1 + 3 c2) k1 k2: B > 0, C > 0, B^2 > 4C (the
/// characteristic polynomial s^4 + B s^2 + C, s in units of Omega). Cells within 1e-6 of a
/// boundary are skipped.
#[test]
fn stability_over_the_inertia_ratio_plane_matches_the_analytic_conditions() {
    let n = 11;
    for point in [LibrationPoint::L1, LibrationPoint::L2] {
        let c = c2(point);
        let (mut checked, mut stable) = (0, 0);
        for a in 0..n {
            for b in 0..n {
                let k1 = -0.95 + 1.9 * a as f64 / (n - 1) as f64;
                let k2 = -0.93 + 1.9 * b as f64 / (n - 1) as f64;
                let i = inertias_from_ratios(k1, k2, 10.0).unwrap();
                let modes = AttitudeModes::of(&linearized(i, point)).unwrap();
                let bb = 1.0 + 3.0 * c * k2 + k1 * k2;
                let cc = (1.0 + 3.0 * c) * k1 * k2;
                let margins = [k2 - k1, bb, cc, bb * bb - 4.0 * cc];
                if margins.iter().any(|m| m.abs() < 1e-6) {
                    continue;
                }
                let pitch = k2 > k1;
                let roll_yaw = bb > 0.0 && cc > 0.0 && bb * bb > 4.0 * cc;
                assert_eq!(modes.pitch.stable, pitch, "{point} pitch at ({k1}, {k2})");
                assert_eq!(
                    modes.roll_yaw.stable, roll_yaw,
                    "{point} roll-yaw at ({k1}, {k2})"
                );
                assert_eq!(modes.all.stable, pitch && roll_yaw);
                checked += 1;
                stable += usize::from(pitch && roll_yaw);
            }
        }
        assert!(checked > 100 && stable > 10 && stable < checked - 10);
    }
}

/// The periodic attitude motion about the Az = 500 km halo, checked without the shooting's own
/// machinery: integrated plainly over one period it repeats (attitude to 1e-8 rad, rates to
/// 1e-8 Omega, the shooting converging to 1e-9 at rtol 1e-12); its multipliers come in
/// reciprocal pairs with product 1 (the attitude flow is Hamiltonian, periodic coordinates);
/// the largest is the growth of a small perturbation along its eigenvector over one period
/// (plain integration, 1e-4 relative: the perturbation is 1e-7, so the second-order terms are
/// ~1e-6 of the first-order ones, and the integration's noise is ~1e-13/1e-7; measured 4e-6).
#[test]
fn periodic_attitude_repeats_and_its_multipliers_are_those_of_the_flow() {
    let (system, orbit) = halo_system(500.0);
    let mut q = SVector::<f64, 7>::zeros();
    q[3] = 1.0;
    let u = SVector::<f64, 6>::zeros();
    let opts = ShootingOptions::default();
    let sol =
        periodic_attitude::<RigidBody, 7, 6, 1, 19, 380>(&system, &orbit, (&q, &u), &opts).unwrap();
    let t1 = sol.period_s;
    let y0 = system.join::<19>(&orbit.state0, &sol.q, &sol.u).unwrap();
    let y1 = fly(&system, &y0, t1);
    let w = omega_rad_s();
    let (e0, e1) = (y0.fixed_rows::<4>(6), y1.fixed_rows::<4>(6));
    let attitude_error = 2.0 * (e1 - e0).norm().min((e1 + e0).norm());
    let rate_error = (y1.fixed_rows::<3>(13) - y0.fixed_rows::<3>(13)).amax() / w;
    println!(
        "Az 500: {} iterations, attitude closes to {attitude_error:.1e} rad, rates to {rate_error:.1e} Omega; multipliers {:?}",
        sol.iterations, sol.multipliers
    );
    assert!(attitude_error < 1e-8 && rate_error < 1e-8);
    assert_eq!(sol.multipliers.len(), 6);
    assert_eq!(sol.unstable_multipliers(), 1);
    let product: kane_runtime::nalgebra::Complex<f64> = sol.multipliers.iter().product();
    assert!((product.re - 1.0).abs() < 1e-8 && product.im.abs() < 1e-8);
    for m in &sol.multipliers {
        let inverse = sol
            .multipliers
            .iter()
            .any(|n| (m * n - 1.0).norm() < 1e-7 || (m * n.conj() - 1.0).norm() < 1e-7);
        assert!(inverse, "multiplier {m} has no reciprocal partner");
    }
    // The dominant (real) multiplier against a perturbed plain integration, in the chart
    // scaled to (theta, omega t*).
    let lead = sol.multipliers[0];
    assert!(lead.im.abs() < 1e-9 && lead.norm() > 1.0);
    let ts = t_star_s();
    let scale = |k: usize| if k < 3 { 1.0 } else { ts };
    let m = DMatrix::from_fn(6, 6, |i, j| sol.monodromy[(i, j)] * scale(i) / scale(j));
    let shifted = &m - DMatrix::identity(6, 6) * lead.re;
    let svd = shifted.svd(true, true);
    let smallest = svd.singular_values.imin();
    let v = svd.v_t.unwrap().row(smallest).transpose();
    let h = 1e-7;
    let e0 = [sol.q[0], sol.q[1], sol.q[2], sol.q[3]];
    let e = kane_runtime::stability::chart::chart_basis(&e0);
    let mut yp = y0;
    for r in 0..4 {
        yp[6 + r] += h * (0..3).map(|k| e[(r, k)] * v[k]).sum::<f64>();
    }
    for k in 0..3 {
        yp[13 + k] += h * v[3 + k] / ts;
    }
    let d = fly(&system, &yp, t1) - y1;
    let e1 = [y1[6], y1[7], y1[8], y1[9]];
    let sign = if (0..4).map(|k| e0[k] * e1[k]).sum::<f64>() < 0.0 {
        -1.0
    } else {
        1.0
    };
    let grown = DMatrix::from_fn(6, 1, |k, _| {
        if k < 3 {
            sign * 4.0 * (0..4).map(|r| e[(r, k)] * d[6 + r]).sum::<f64>()
        } else {
            d[13 + k - 3] * ts
        }
    });
    let predicted = &v * (h * lead.re);
    let rel = (&grown - &predicted).norm() / predicted.norm();
    println!("dominant multiplier {lead}: perturbation growth matches to {rel:.1e}");
    assert!(rel < 1e-4, "growth {rel:e}");
}

/// The Floquet classification against nonlinear flight: about the Az = 500 km halo, a generic
/// 1e-4 perturbation (rad, and rad per t*) of the two-turn periodic attitude (all multipliers on
/// the unit circle) stays within 10 times its size over 8 periods (measured 2.2), while the same
/// perturbation of the one-turn periodic attitude from rest (multiplier -2.55) grows beyond 100
/// times (2.55^8 = 1.8e3 along the unstable direction; measured 1868).
#[test]
fn stable_and_unstable_periodic_attitudes_fly_as_their_multipliers_say() {
    let (system, orbit) = halo_system(500.0);
    let w = omega_rad_s();
    let opts = ShootingOptions::default();
    let period = orbit.period * t_star_s();
    let mut growth = Vec::new();
    for pitch_rate in [4.8, 0.0] {
        let mut q = SVector::<f64, 7>::zeros();
        q[3] = 1.0;
        let mut u = SVector::<f64, 6>::zeros();
        u[2] = pitch_rate * w;
        let sol =
            periodic_attitude::<RigidBody, 7, 6, 1, 19, 380>(&system, &orbit, (&q, &u), &opts)
                .unwrap();
        let y0 = system.join::<19>(&orbit.state0, &sol.q, &sol.u).unwrap();
        // A generic perturbation: 1e-4 rad about each body axis, 1e-4 Omega in each rate.
        let mut y = y0;
        let e = kane_runtime::stability::chart::chart_basis(&[y0[6], y0[7], y0[8], y0[9]]);
        for r in 0..4 {
            y[6 + r] += 1e-4 * (e[(r, 0)] + e[(r, 1)] + e[(r, 2)]);
        }
        for k in 0..3 {
            y[13 + k] += 1e-4 * w;
        }
        let size = |y: &SVector<f64, 19>| {
            let (e, e0) = (y.fixed_rows::<4>(6), y0.fixed_rows::<4>(6));
            let de = (e - e0).norm().min((e + e0).norm());
            de.max((y.fixed_rows::<3>(13) - y0.fixed_rows::<3>(13)).amax() / w)
        };
        let start = size(&y);
        let mut largest = 0.0f64;
        for _ in 0..8 {
            y = fly(&system, &y, period);
            // The halo itself is unstable (multiplier ~1e3), so the reference restarts each
            // period from its periodic state; the attitude does not act on it.
            y.fixed_rows_mut::<6>(0).copy_from(&orbit.state0);
            largest = largest.max(size(&y) / start);
        }
        println!(
            "pitch-rate guess {pitch_rate}: {} unstable multipliers, perturbation grew at most {largest:.1}x in 8 periods",
            sol.unstable_multipliers()
        );
        growth.push((sol.unstable_multipliers(), largest));
    }
    assert_eq!(growth[0].0, 0);
    assert!(growth[0].1 < 10.0, "stable branch grew {}x", growth[0].1);
    assert_eq!(growth[1].0, 1);
    assert!(
        growth[1].1 > 100.0,
        "unstable branch grew only {}x",
        growth[1].1
    );
}
