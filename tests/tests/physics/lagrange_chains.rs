//! Kane's equations of revolute trees against Lagrange's equations formed independently by
//! exact differentiation of the kinetic energy (kane_tests::lagrange): a 5-link chain on a
//! fixed base, a floating 5-body chain, the two_body model, and a floating tree with mounted
//! joint frames (tilted hinges given by a vector, by literal and by parameter angles, a
//! rotated weld, a spherical payload, two slides), all in a rotating frame; and the coupled
//! right-hand side of two_body, with gravity and gravity gradient, against Lagrange's equations
//! with those loads written out.

use kane_models::TwoBody;
use kane_runtime::nalgebra::{Matrix3, SVector, Vector3};
use kane_runtime::{kane_model, KaneModel, Loads};
use kane_tests::lagrange::{identity, AppliedLoads, Link, Motion, Tree};
use kane_tests::rotation::{elementary, euler_parameters_from_dcm, mat_mul, mat_t_vec, M3};
use kane_tests::sample::Sample;

/// Both formulations are exact up to rounding (a few hundred operations each, condition of
/// the mass matrix ~1e3), so they agree far below this.
const TOL: f64 = 1e-10;

#[kane_model(
    reference = rotating(axis = 3, rate = omega),
    root = fixed(B0),
    body(B0, mass = 1.0, inertia = diag(1.0, 1.0, 1.0)),
    body(B1, mass = m1, inertia = diag(0.3, 0.4, 0.5)),
    body(B2, mass = 2.0, inertia = diag(0.6, 0.2, 0.7)),
    body(B3, mass = 1.5, inertia = full(0.5, 0.45, 0.3, 0.0, 0.0, 0.0)),
    body(B4, mass = 0.8, inertia = diag(0.1, 0.2, 0.25)),
    body(B5, mass = 1.2, inertia = diag(0.4, 0.3, 0.2)),
    joint(revolute(B0 -> B1, axis = 1, angle = q1, speed = u1, at = [0.1, 0.0, 0.2], to_child = [0.0, 0.5, 0.0])),
    joint(revolute(B1 -> B2, axis = 2, angle = q2, speed = u2, at = [0.0, 0.5, 0.1], to_child = [0.3, 0.0, -0.1])),
    joint(revolute(B2 -> B3, axis = 3, angle = q3, speed = u3, at = [0.3, 0.1, 0.0], to_child = [0.4, 0.0, 0.0])),
    joint(revolute(B3 -> B4, axis = 1, angle = q4, speed = u4, at = [0.4, 0.0, 0.05], to_child = [0.0, 0.2, 0.3])),
    joint(revolute(B4 -> B5, axis = 2, angle = q5, speed = u5, at = [0.0, 0.2, 0.3], to_child = [-0.2, 0.1, 0.4])),
)]
struct FixedChain {
    omega: f64,
    m1: f64,
}

#[kane_model(
    reference = rotating(axis = 3, rate = omega),
    root = floating(B0, orientation = euler_parameters, angular = [w1, w2, w3], linear = [v1, v2, v3]),
    body(B0, mass = 3.0, inertia = diag(1.0, 1.5, 2.0)),
    body(B1, mass = 1.0, inertia = diag(0.3, 0.4, 0.5)),
    body(B2, mass = 2.0, inertia = diag(0.6, 0.2, 0.7)),
    body(B3, mass = 1.5, inertia = diag(0.5, 0.45, 0.3)),
    body(B4, mass = 0.8, inertia = diag(0.1, 0.2, 0.25)),
    joint(revolute(B0 -> B1, axis = 3, angle = b1, speed = ub1, at = [0.0, 0.0, 1.0], to_child = [0.1, 0.0, 0.5])),
    joint(revolute(B1 -> B2, axis = 1, angle = b2, speed = ub2, at = [0.0, 0.2, 0.5], to_child = [0.0, 0.3, 0.0])),
    joint(revolute(B2 -> B3, axis = 2, angle = b3, speed = ub3, at = [0.1, 0.3, 0.0], to_child = [0.0, 0.0, 0.4])),
    joint(revolute(B0 -> B4, axis = 2, angle = b4, speed = ub4, at = [0.5, 0.0, -0.5], to_child = [0.3, 0.0, 0.0])),
)]
struct FloatingTree {
    omega: f64,
}

fn fixed_tree(omega: f64, m1: f64) -> Tree {
    let l = Link::revolute;
    Tree {
        floating: false,
        omega,
        masses: vec![1.0, m1, 2.0, 1.5, 0.8, 1.2],
        inertias: vec![
            [1.0; 3],
            [0.3, 0.4, 0.5],
            [0.6, 0.2, 0.7],
            [0.5, 0.45, 0.3],
            [0.1, 0.2, 0.25],
            [0.4, 0.3, 0.2],
        ],
        links: vec![
            l(0, 0, [0.1, 0.0, 0.2], [0.0, 0.5, 0.0]),
            l(1, 1, [0.0, 0.5, 0.1], [0.3, 0.0, -0.1]),
            l(2, 2, [0.3, 0.1, 0.0], [0.4, 0.0, 0.0]),
            l(3, 0, [0.4, 0.0, 0.05], [0.0, 0.2, 0.3]),
            l(4, 1, [0.0, 0.2, 0.3], [-0.2, 0.1, 0.4]),
        ],
    }
}

fn floating_tree(omega: f64) -> Tree {
    let l = Link::revolute;
    Tree {
        floating: true,
        omega,
        masses: vec![3.0, 1.0, 2.0, 1.5, 0.8],
        inertias: vec![
            [1.0, 1.5, 2.0],
            [0.3, 0.4, 0.5],
            [0.6, 0.2, 0.7],
            [0.5, 0.45, 0.3],
            [0.1, 0.2, 0.25],
        ],
        links: vec![
            l(0, 2, [0.0, 0.0, 1.0], [0.1, 0.0, 0.5]),
            l(1, 0, [0.0, 0.2, 0.5], [0.0, 0.3, 0.0]),
            l(2, 1, [0.1, 0.3, 0.0], [0.0, 0.0, 0.4]),
            l(0, 1, [0.5, 0.0, -0.5], [0.3, 0.0, 0.0]),
        ],
    }
}

fn random_loads(rng: &mut Sample, n: usize) -> AppliedLoads {
    AppliedLoads {
        force_a: (0..n).map(|_| rng.vec3(2.0)).collect(),
        torque_body: (0..n).map(|_| rng.vec3(0.5)).collect(),
    }
}

/// Kane's state (q, u) and body-frame loads from a Lagrange state.
fn kane_state(
    tree: &Tree,
    x: &[f64],
    xd: &[f64],
    applied: &AppliedLoads,
) -> (Vec<f64>, Vec<f64>, Vec<[f64; 3]>) {
    let conf = tree.configuration(x);
    let mut q = Vec::new();
    if tree.floating {
        q.extend(euler_parameters_from_dcm(&conf[0].0));
    }
    for (l, at) in tree.links.iter().zip(tree.offsets()) {
        match l.motion {
            Motion::Spherical => q.extend(euler_parameters_from_dcm(
                &l.motion.rotation(&x[at..at + 3]),
            )),
            m => q.extend(&x[at..at + m.dof()]),
        }
    }
    if tree.floating {
        let mt: f64 = tree.masses.iter().sum();
        q.extend((0..3).map(|k| {
            conf.iter()
                .zip(&tree.masses)
                .map(|((_, p), m)| m * p[k])
                .sum::<f64>()
                / mt
        }));
    }
    let u = tree.kane_speeds(x, xd);
    let force_body = conf
        .iter()
        .zip(&applied.force_a)
        .map(|((r, _), f)| mat_t_vec(r, *f))
        .collect();
    (q, u, force_body)
}

fn random_lagrange_state(rng: &mut Sample, tree: &Tree) -> (Vec<f64>, Vec<f64>) {
    let n = tree.dof();
    let mut x: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
    if tree.floating {
        for v in x.iter_mut().take(3) {
            *v *= 50.0;
        }
    }
    let xd: Vec<f64> = (0..n).map(|_| rng.range(-0.8, 0.8)).collect();
    (x, xd)
}

/// The largest difference of Kane's u' from Lagrange's over ten random states and loads,
/// relative to the largest |u'| of each state, with the state where it occurs.
fn worst_error<const NQ: usize, const NU: usize, const NB: usize, M: KaneModel<NQ, NU, NB>>(
    model: &M,
    tree: &Tree,
    seed: u64,
) -> (f64, String) {
    let mut rng = Sample::new(seed);
    let mut worst = (0.0, String::new());
    for case in 0..10 {
        let (x, xd) = random_lagrange_state(&mut rng, tree);
        let applied = random_loads(&mut rng, NB);
        let xdd = tree.accelerations(&x, &xd, &applied);
        let want = tree.kane_udot(&x, &xd, &xdd);
        let (q, u, fb) = kane_state(tree, &x, &xd, &applied);
        let loads = Loads {
            force: std::array::from_fn(|i| Vector3::from(fb[i])),
            torque: std::array::from_fn(|i| Vector3::from(applied.torque_body[i])),
            joint: [],
        };
        let (_, udot) = model.derivatives(
            &SVector::from_column_slice(&q),
            &SVector::from_column_slice(&u),
            |_| loads,
        );
        let scale = want.iter().fold(0.0f64, |s, x| s.max(x.abs()));
        for (k, (a, b)) in udot.iter().zip(&want).enumerate() {
            let e = (a - b).abs() / scale;
            if e > worst.0 {
                worst = (e, format!("case {case}: u'{k} kane {a} lagrange {b}"));
            }
        }
    }
    worst
}

fn check<const NQ: usize, const NU: usize, const NB: usize, M: KaneModel<NQ, NU, NB>>(
    model: &M,
    tree: &Tree,
    seed: u64,
    what: &str,
) {
    let (worst, at) = worst_error(model, tree, seed);
    assert!(worst <= TOL, "{what}: {worst:e} at {at}");
}

#[test]
fn a_gram_of_mass_off_fails_the_comparison() {
    // The negative control: the Kane model with one body 1 g heavier than the Lagrange tree's.
    let (worst, _) = worst_error(
        &FixedChain {
            omega: 0.3,
            m1: 1.701,
        },
        &fixed_tree(0.3, 1.7),
        1,
    );
    assert!(worst > 1e3 * TOL, "{worst:e}");
}

#[test]
fn fixed_base_five_link_chain_matches_lagrange() {
    for omega in [0.0, 0.3] {
        check(
            &FixedChain { omega, m1: 1.7 },
            &fixed_tree(omega, 1.7),
            1,
            &format!("fixed chain omega {omega}"),
        );
    }
}

#[test]
fn floating_five_body_tree_matches_lagrange() {
    for omega in [0.0, 0.2] {
        check(
            &FloatingTree { omega },
            &floating_tree(omega),
            2,
            &format!("floating tree omega {omega}"),
        );
    }
}

/// two_body with offsets in every direction at frame rate `omega`, and the same bodies as a
/// Lagrange tree.
fn two_body_and_tree(omega: f64) -> (TwoBody, Tree) {
    let model = TwoBody {
        omega,
        m_b: 100.0,
        m_r: 40.0,
        ib1: 30.0,
        ib2: 35.0,
        ib3: 12.0,
        ir1: 8.0,
        ir2: 9.0,
        ir3: 4.0,
        s1: 0.1,
        s2: -0.2,
        s3: 1.5,
        j1: 0.05,
        j2: 0.1,
        j3: 0.8,
    };
    let tree = Tree {
        floating: true,
        omega,
        masses: vec![100.0, 40.0],
        inertias: vec![[30.0, 35.0, 12.0], [8.0, 9.0, 4.0]],
        links: vec![Link::revolute(0, 2, [0.1, -0.2, 1.5], [0.05, 0.1, 0.8])],
    };
    (model, tree)
}

#[test]
fn two_body_matches_lagrange() {
    let (model, tree) = two_body_and_tree(0.1);
    check(&model, &tree, 3, "two_body");
}

#[kane_model(
    reference = rotating(axis = 3, rate = omega),
    root = floating(B0, orientation = euler_parameters, angular = [w1, w2, w3], linear = [v1, v2, v3]),
    body(B0, mass = 3.0, inertia = diag(1.0, 1.5, 2.0)),
    body(B1, mass = 1.0, inertia = diag(0.3, 0.4, 0.5)),
    body(B2, mass = 2.0, inertia = diag(0.6, 0.2, 0.7)),
    body(B3, mass = 1.5, inertia = diag(0.5, 0.45, 0.3)),
    body(B4, mass = 0.8, inertia = diag(0.1, 0.2, 0.25)),
    body(B5, mass = 0.6, inertia = diag(0.2, 0.15, 0.1)),
    body(B6, mass = 0.7, inertia = diag(0.12, 0.3, 0.22)),
    body(B7, mass = 0.9, inertia = diag(0.15, 0.25, 0.2)),
    body(B8, mass = 0.5, inertia = diag(0.08, 0.06, 0.1)),
    // A hinge along a literal unit vector (exact: 0.6, 0.8).
    joint(revolute(B0 -> B1, axis = [0.0, 0.6, 0.8], angle = b1, speed = ub1,
        at = [0.0, 0.0, 1.0], to_child = [0.1, 0.0, 0.5])),
    // A hinge about axis 2 of a joint frame turned by literal angles, the child's frame turned
    // again relative to the moving joint frame.
    joint(revolute(B1 -> B2, axis = 2, angle = b2, speed = ub2,
        frame = [rotate(3, deg(30)), rotate(1, deg(-20))], child_frame = rotate(2, deg(90)),
        at = [0.0, 0.2, 0.5], to_child = [0.0, 0.3, 0.1])),
    // A rotated weld: frame and child frame, a literal angle in radians.
    joint(weld(B0 -> B3, frame = rotate(1, deg(35)), child_frame = [rotate(3, 0.4)],
        at = [0.5, 0.0, -0.5], to_child = [0.3, 0.1, 0.0])),
    // A spherical payload in a tilted joint frame.
    joint(spherical(B2 -> B4, orientation = euler_parameters(f1, f2, f3, f4),
        angular = [x1, x2, x3], frame = rotate(2, deg(15)),
        at = [0.1, 0.3, 0.0], to_child = [0.0, 0.0, 0.4])),
    // A hinge along a non-rational unit vector (folded constants) in a frame turned by a
    // parameter angle.
    joint(revolute(B0 -> B5, axis = [1.0, 1.0, 0.0], angle = b5, speed = ub5,
        frame = rotate(3, tilt), at = [-0.4, 0.2, 0.1], to_child = [0.0, -0.3, 0.2])),
    // A hinge along a parameter vector, normalised at run time.
    joint(revolute(B3 -> B6, axis = [n1, n2, 0.5], angle = b6, speed = ub6,
        at = [0.2, -0.1, 0.3], to_child = [0.25, 0.0, -0.1])),
    // A slide along axis 1 of a turned joint frame, on a moving body, its child turned again.
    joint(prismatic(B2 -> B7, axis = 1, displacement = d7, speed = ud7,
        frame = rotate(2, deg(25)), child_frame = rotate(3, deg(40)),
        at = [0.1, -0.2, 0.3], to_child = [0.05, 0.1, 0.0])),
    // A slide along a literal unit vector of the root's frame.
    joint(prismatic(B0 -> B8, axis = [0.0, 0.6, 0.8], displacement = d8, speed = ud8,
        at = [0.3, 0.4, -0.2], to_child = [0.0, 0.2, 0.1])),
)]
struct MountedTree {
    omega: f64,
    tilt: f64,
    n1: f64,
    n2: f64,
}

fn turns(t: &[(usize, f64)]) -> M3<f64> {
    t.iter()
        .fold(identity(), |m, &(k, x)| mat_mul(&m, &elementary(k, x)))
}

fn unit(v: [f64; 3]) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|x| x / n)
}

fn mounted_tree(omega: f64, tilt: f64, n1: f64, n2: f64) -> Tree {
    let d = f64::to_radians;
    let link = |parent, motion, mount, child_frame, s, j| Link {
        parent,
        motion,
        mount,
        child_frame,
        s,
        j,
    };
    Tree {
        floating: true,
        omega,
        masses: vec![3.0, 1.0, 2.0, 1.5, 0.8, 0.6, 0.7, 0.9, 0.5],
        inertias: vec![
            [1.0, 1.5, 2.0],
            [0.3, 0.4, 0.5],
            [0.6, 0.2, 0.7],
            [0.5, 0.45, 0.3],
            [0.1, 0.2, 0.25],
            [0.2, 0.15, 0.1],
            [0.12, 0.3, 0.22],
            [0.15, 0.25, 0.2],
            [0.08, 0.06, 0.1],
        ],
        links: vec![
            link(
                0,
                Motion::Vector([0.0, 0.6, 0.8]),
                identity(),
                identity(),
                [0.0, 0.0, 1.0],
                [0.1, 0.0, 0.5],
            ),
            link(
                1,
                Motion::Axis(1),
                turns(&[(2, d(30.0)), (0, d(-20.0))]),
                turns(&[(1, d(90.0))]),
                [0.0, 0.2, 0.5],
                [0.0, 0.3, 0.1],
            ),
            link(
                0,
                Motion::Weld,
                turns(&[(0, d(35.0))]),
                turns(&[(2, 0.4)]),
                [0.5, 0.0, -0.5],
                [0.3, 0.1, 0.0],
            ),
            link(
                2,
                Motion::Spherical,
                turns(&[(1, d(15.0))]),
                identity(),
                [0.1, 0.3, 0.0],
                [0.0, 0.0, 0.4],
            ),
            link(
                0,
                Motion::Vector(unit([1.0, 1.0, 0.0])),
                turns(&[(2, tilt)]),
                identity(),
                [-0.4, 0.2, 0.1],
                [0.0, -0.3, 0.2],
            ),
            link(
                3,
                Motion::Vector(unit([n1, n2, 0.5])),
                identity(),
                identity(),
                [0.2, -0.1, 0.3],
                [0.25, 0.0, -0.1],
            ),
            link(
                2,
                Motion::Slide([1.0, 0.0, 0.0]),
                turns(&[(1, d(25.0))]),
                turns(&[(2, d(40.0))]),
                [0.1, -0.2, 0.3],
                [0.05, 0.1, 0.0],
            ),
            link(
                0,
                Motion::Slide([0.0, 0.6, 0.8]),
                identity(),
                identity(),
                [0.3, 0.4, -0.2],
                [0.0, 0.2, 0.1],
            ),
        ],
    }
}

#[test]
fn mounted_frames_and_a_spherical_payload_match_lagrange() {
    for (omega, tilt, n1, n2) in [(0.0, 0.3, 0.2, -0.7), (0.2, -1.1, 1.3, 0.4)] {
        check(
            &MountedTree {
                omega,
                tilt,
                n1,
                n2,
            },
            &mounted_tree(omega, tilt, n1, n2),
            4,
            &format!("mounted tree omega {omega} tilt {tilt}"),
        );
    }
}

/// The coupled right-hand side of two_body (`CoupledSystem::rhs`: the generated equations, Encke
/// gravity of Earth and Moon on each body, the gravity-gradient torque) against Lagrange's
/// equations with those loads written out here: on each body the point-mass gravity difference
/// m_i (g(r^O + p_i) - g(r^O)) of both primaries and MacCullagh's torque
/// 3 GM / |R|^5 R x (I R) in body axes. Slow rates (1e-6 rad/s) keep the gravity-gradient and
/// frame terms at the size of the gyroscopic ones, so each part shows; dropping the torque from
/// the Lagrange side must fail the comparison (checked).
#[test]
fn coupled_two_body_right_hand_side_matches_lagrange_with_gravity_written_out() {
    use kane_runtime::constants::{omega_rad_s, L_STAR_M};
    use kane_runtime::coupled::{CoupledSystem, ReferenceSource};
    use kane_runtime::cr3bp::{Cr3bp, Dynamics, State};
    use kane_runtime::loads::gravity::encke_difference;
    use kane_runtime::loads::{primaries, Environment};

    let omega = omega_rad_s();
    let (model, tree) = two_body_and_tree(omega);
    let environment = Environment {
        gravity_gradient: true,
        sail: None,
    };
    let system = CoupledSystem::new(
        model,
        environment,
        ReferenceSource::Integrated(Dynamics::natural(Cr3bp::default())),
    )
    .unwrap();
    let mut rng = Sample::new(12);
    for case in 0..5 {
        let reference = State::from(rng.near_l1());
        let (mut x, xd) = random_lagrange_state(&mut rng, &tree);
        for v in x.iter_mut().take(3) {
            *v *= 200.0; // B* up to 10 km from O
        }
        let xd: Vec<f64> = xd.iter().map(|v| v * 1e-6).collect();
        let r_o = Vector3::new(reference[0], reference[1], reference[2]) * L_STAR_M;
        // g(r^O + p) - g(r^O) of both primaries, by Battin's form (`encke_difference`, itself
        // checked against double-double evaluation): a plain f64 difference of the two
        // accelerations would carry an absolute error of ~1e-18 m/s^2 per body, which the
        // bodies' differential pull (1e-11 m/s^2 across the 1.5 m between them, the force part of
        // the gravity gradient) turns into 2e-8 of the rotational rows.
        let gravity_difference = |p: Vector3<f64>| -> Vector3<f64> {
            primaries()
                .iter()
                .map(|(r_p, gm)| encke_difference(*gm, r_o - r_p, p))
                .sum()
        };
        let conf = tree.configuration(&x);
        let loads = |torques: bool| AppliedLoads {
            force_a: conf
                .iter()
                .zip(&tree.masses)
                .map(|((_, p), m)| (*m * gravity_difference(Vector3::from(*p))).into())
                .collect(),
            torque_body: conf
                .iter()
                .zip(&tree.inertias)
                .map(|((c, p), i)| {
                    let c = Matrix3::from_fn(|a, b| c[a][b]);
                    let inertia = Matrix3::from_diagonal(&Vector3::from(*i));
                    let torque: Vector3<f64> = primaries()
                        .iter()
                        .map(|(r_p, gm)| {
                            let r = c.transpose() * (r_o + Vector3::from(*p) - r_p);
                            3.0 * gm / r.norm().powi(5) * r.cross(&(inertia * r))
                        })
                        .sum();
                    if torques {
                        torque.into()
                    } else {
                        [0.0; 3]
                    }
                })
                .collect(),
        };
        let (q, u, _) = kane_state(&tree, &x, &xd, &loads(true));
        let y = system
            .join::<21>(
                &reference,
                &SVector::from_column_slice(&q),
                &SVector::from_column_slice(&u),
            )
            .unwrap();
        let got = system.rhs(0.0, &y).fixed_rows::<7>(6 + 8).into_owned();
        // Rotational rows (the root's and the joint's) and translational rows have their own
        // scales (~1e-12 rad/s^2 against ~1e-6 m/s^2): each compared with its own.
        let error = |applied: &AppliedLoads| {
            let xdd = tree.accelerations(&x, &xd, applied);
            let want = tree.kane_udot(&x, &xd, &xdd);
            let part = |rows: std::ops::Range<usize>| {
                let scale = rows.clone().fold(0.0f64, |s, k| s.max(want[k].abs()));
                rows.map(|k| (got[k] - want[k]).abs() / scale)
                    .fold(0.0f64, f64::max)
            };
            part(0..4).max(part(4..7))
        };
        let with = error(&loads(true));
        let without = error(&loads(false));
        println!(
            "case {case}: coupled u' vs Lagrange {with:.1e}; without the torque {without:.1e}"
        );
        // Both exact up to rounding; the rotational rows are ~1e-5 of the translational ones
        // (1e-11 against 1e-6 rad/s^2 and m/s^2), whose rounding the mass matrix couples in:
        // 1e-10 of each row block (measured 3e-12 .. 1.6e-11 at these 10 km offsets, growing
        // with them as the tidal forces do).
        assert!(with < 1e-10, "case {case}: {with:e}");
        assert!(
            without > 1e-3,
            "case {case}: the torque does not show ({without:e})"
        );
    }
}
