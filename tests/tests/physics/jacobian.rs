//! The generated Jacobians (`KaneModel::derivatives_with_jacobian`) against 8th-order central
//! differences of the generated values, at random states and parameters: dq'/d(q, u),
//! du'/d(q, u) at fixed loads, the body kinematics' Jacobian, du'/d(loads), and a
//! state-dependent load whose Jacobian is chained through the kinematics' Jacobian. For
//! rigid_body, two_body, locked_two_body, a floating 5-body chain with a prismatic joint, and
//! a floating tree with mounted joint frames, a spherical joint, springs, dampers and actuator
//! inputs (du'/d(actuators) too, and a state-dependent actuator input chained).
//! Then the coupled system's d(q', u')/d(q, u, reference) with the environment's loads
//! (`runtime::loads::jacobian` chained through the generated kinematics Jacobian) against
//! central differences of `CoupledSystem::rhs`.

// Index loops over (row, column, body) mirror the matrix formulas.
#![allow(clippy::needless_range_loop)]

use kane_models::{LockedTwoBody, RigidBody, TwoBody};
use kane_runtime::constants::{omega_rad_s, t_star_s};
use kane_runtime::coupled::{CoupledSystem, ReferenceSource};
use kane_runtime::cr3bp::{sunlight_direction, Cr3bp, Dynamics, Sail};
use kane_runtime::loads::{Environment, SailEnvironment};
use kane_runtime::nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use kane_runtime::{
    kane_model, BodyKinematics, JointType, KaneModel, KinematicsJacobian, Loads, LoadsJacobian,
};
use kane_tests::sample::Sample;

/// Relative to the largest entry of the Jacobian row (or the value, if larger). The 8th-order
/// central difference with h = 1e-2 has a truncation error of order h^8 |f^(9)| / 630 ~ 1e-19
/// and a rounding error of order 1.6 eps |f| / h ~ 4e-14 relative, so agreement to 1e-8 leaves
/// five orders of margin while any wrong entry (a missing term, a sign) is off by O(1).
const TOL: f64 = 1e-8;
const H: f64 = 1e-2;

#[kane_model(
    reference = rotating(axis = 3, rate = omega),
    root = floating(B0, orientation = euler_parameters, angular = [w1, w2, w3], linear = [v1, v2, v3]),
    body(B0, mass = 3.0, inertia = full(1.0, 1.5, 2.0, 0.1, 0.05, -0.02)),
    body(B1, mass = m1, inertia = diag(0.3, 0.4, 0.5)),
    body(B2, mass = 2.0, inertia = diag(0.6, 0.2, 0.7)),
    body(B3, mass = 1.5, inertia = diag(0.5, 0.45, 0.3)),
    body(B4, mass = 0.8, inertia = diag(0.1, 0.2, 0.25)),
    joint(revolute(B0 -> B1, axis = 3, angle = b1, speed = ub1, at = [0.0, 0.0, 1.0], to_child = [0.1, 0.0, 0.5])),
    joint(revolute(B1 -> B2, axis = 1, angle = b2, speed = ub2, at = [0.0, 0.2, 0.5], to_child = [0.0, 0.3, 0.0])),
    joint(prismatic(B2 -> B3, axis = 2, displacement = d3, speed = ud3, at = [0.1, 0.3, 0.0], to_child = [0.0, 0.0, 0.4])),
    joint(revolute(B3 -> B4, axis = 2, angle = b4, speed = ub4, at = [0.5, 0.0, -0.5], to_child = [0.3, 0.0, 0.0])),
)]
struct FiveBodyChain {
    omega: f64,
    m1: f64,
}

#[kane_model(
    reference = rotating(axis = 3, rate = omega),
    root = floating(B0, orientation = euler_parameters, angular = [w1, w2, w3], linear = [v1, v2, v3]),
    body(B0, mass = 3.0, inertia = full(1.0, 1.5, 2.0, 0.1, 0.05, -0.02)),
    body(B1, mass = m1, inertia = diag(0.3, 0.4, 0.5)),
    body(B2, mass = 2.0, inertia = diag(0.6, 0.2, 0.7)),
    body(B3, mass = 1.5, inertia = diag(0.5, 0.45, 0.3)),
    body(B4, mass = 0.8, inertia = diag(0.1, 0.2, 0.25)),
    joint(revolute(B0 -> B1, axis = [0.0, 0.6, 0.8], angle = b1, speed = ub1,
        spring = k1, rest = r1, damper = c1, actuator = tau1,
        frame = [rotate(3, deg(30)), rotate(1, tilt)],
        at = [0.0, 0.0, 1.0], to_child = [0.1, 0.0, 0.5])),
    joint(prismatic(B1 -> B2, axis = [1.0, 1.0, 0.0], displacement = d2, speed = ud2,
        spring = 3.0, rest = -0.25, damper = 0.5, actuator = f2,
        child_frame = rotate(2, deg(20)),
        at = [0.0, 0.2, 0.5], to_child = [0.0, 0.3, 0.0])),
    joint(spherical(B0 -> B3, orientation = euler_parameters(f1, f2e, f3, f4),
        angular = [x1, x2, x3], frame = rotate(1, deg(45)),
        at = [0.1, 0.3, 0.0], to_child = [0.0, 0.0, 0.4])),
    joint(revolute(B3 -> B4, axis = 2, angle = b4, speed = ub4, spring = k4,
        at = [0.5, 0.0, -0.5], to_child = [0.3, 0.0, 0.0])),
)]
struct SprungTree {
    omega: f64,
    m1: f64,
    k1: f64,
    r1: f64,
    c1: f64,
    tilt: f64,
    k4: f64,
}

/// Weights of the 8th-order central first derivative at offsets 1..=4 (antisymmetric).
const W8: [f64; 4] = [4.0 / 5.0, -1.0 / 5.0, 4.0 / 105.0, -1.0 / 280.0];

/// d f / d x_k at x by the 8th-order central difference, for a vector-valued f.
fn central<const N: usize, const M: usize>(
    f: &dyn Fn(&SVector<f64, N>) -> SVector<f64, M>,
    x: &SVector<f64, N>,
    k: usize,
) -> SVector<f64, M> {
    let mut d = SVector::<f64, M>::zeros();
    for (j, w) in W8.iter().enumerate() {
        let s = (j + 1) as f64 * H;
        let (mut xp, mut xm) = (*x, *x);
        xp[k] += s;
        xm[k] -= s;
        d += (f(&xp) - f(&xm)) * (*w / H);
    }
    d
}

/// Worst error of `jac` (M x N, column k = d/dx_k) against central differences of `f`,
/// relative to each row's scale; asserts it is below TOL.
fn check_block<const N: usize, const M: usize>(
    what: &str,
    f: &dyn Fn(&SVector<f64, N>) -> SVector<f64, M>,
    x: &SVector<f64, N>,
    jac: &SMatrix<f64, M, N>,
    row_scale: &SVector<f64, M>,
) -> f64 {
    let mut worst = 0.0f64;
    for k in 0..N {
        let fd = central(f, x, k);
        for i in 0..M {
            let err = (fd[i] - jac[(i, k)]).abs() / row_scale[i].max(1e-300);
            assert!(
                err < TOL,
                "{what}[{i}][{k}]: generated {:e}, differences {:e}, relative {err:e}",
                jac[(i, k)],
                fd[i]
            );
            worst = worst.max(err);
        }
    }
    worst
}

/// Every parameter random in [0.5, 1.5) (masses and inertias positive, so A stays SPD).
fn random_model<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
    rng: &mut Sample,
) -> M
where
    M: KaneModel<NQ, NU, NB, NA> + Default,
{
    let mut m = M::default();
    for p in M::PARAMETERS {
        assert!(m.set_parameter(p, rng.range(0.5, 1.5)));
    }
    m
}

fn random_state<
    const NQ: usize,
    const NU: usize,
    const NB: usize,
    const NA: usize,
    M: KaneModel<NQ, NU, NB, NA>,
>(
    rng: &mut Sample,
) -> (SVector<f64, NQ>, SVector<f64, NU>) {
    let mut q = SVector::<f64, NQ>::from_fn(|_, _| rng.range(-1.0, 1.0));
    if let Some(root) = M::FLOATING_ROOT {
        let e = rng.euler_parameters();
        for (k, &i) in root.orientation.iter().enumerate() {
            q[i] = e[k];
        }
    }
    for j in M::JOINTS {
        if j.kind == JointType::Spherical {
            let e = rng.euler_parameters();
            let first = j.coordinate.expect("a spherical joint has coordinates");
            for (k, x) in e.iter().enumerate() {
                q[first + k] = *x;
            }
        }
    }
    let u = SVector::<f64, NU>::from_fn(|_, _| rng.range(-1.0, 1.0));
    (q, u)
}

fn random_loads<const NB: usize, const NA: usize>(rng: &mut Sample) -> Loads<NB, NA> {
    let mut l = Loads::zero();
    for b in 0..NB {
        l.force[b] = Vector3::from(rng.vec3(2.0));
        l.torque[b] = Vector3::from(rng.vec3(0.5));
    }
    for a in 0..NA {
        l.joint[a] = rng.range(-1.0, 1.0);
    }
    l
}

/// A state-dependent load with a hand-written Jacobian in terms of the kinematics' Jacobian:
/// F = k1 C_ai^T r + k2 v, M = k3 omega x (C_ai^T a) for a fixed a-frame vector a, and
/// actuator input a = k1 omega_{c}[c] of body c = a mod NB, component a mod 3.
struct SyntheticLoad {
    k: [f64; 3],
    a: Vector3<f64>,
}

impl SyntheticLoad {
    fn loads<const NB: usize, const NA: usize>(&self, kin: &[BodyKinematics; NB]) -> Loads<NB, NA> {
        let mut l = Loads::zero();
        for a in 0..NA {
            l.joint[a] = self.k[0] * kin[a % NB].angular_velocity[a % 3];
        }
        for b in 0..NB {
            let c_t = kin[b].dcm.transpose();
            l.force[b] = self.k[0] * c_t * kin[b].position + self.k[1] * kin[b].velocity;
            l.torque[b] = self.k[2] * kin[b].angular_velocity.cross(&(c_t * self.a));
        }
        l
    }

    fn jacobian<const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
        &self,
        kin: &[BodyKinematics; NB],
        jac: &[KinematicsJacobian<NQ, NU>; NB],
    ) -> LoadsJacobian<NQ, NU, NB, NA> {
        let mut out = LoadsJacobian::<NQ, NU, NB, NA>::zero();
        for a in 0..NA {
            let j = &jac[a % NB];
            out.joint_q
                .set_row(a, &(self.k[0] * j.angular_velocity_q.row(a % 3)));
            out.joint_u
                .set_row(a, &(self.k[0] * j.angular_velocity_u.row(a % 3)));
        }
        for b in 0..NB {
            let (k, j) = (&kin[b], &jac[b]);
            let c_t: Matrix3<f64> = k.dcm.transpose();
            let s = c_t * self.a;
            for i in 0..NQ {
                let dc_t = j.dcm_q[i].transpose();
                let dr = j.position_q.column(i).into_owned();
                let f =
                    self.k[0] * (dc_t * k.position + c_t * dr) + self.k[1] * j.velocity_q.column(i);
                out.force_q[b].set_column(i, &f);
                let dw = j.angular_velocity_q.column(i).into_owned();
                let m = self.k[2] * (dw.cross(&s) + k.angular_velocity.cross(&(dc_t * self.a)));
                out.torque_q[b].set_column(i, &m);
            }
            for i in 0..NU {
                let f = self.k[1] * j.velocity_u.column(i);
                out.force_u[b].set_column(i, &f);
                let dw = j.angular_velocity_u.column(i).into_owned();
                out.torque_u[b].set_column(i, &(self.k[2] * dw.cross(&s)));
            }
        }
        out
    }
}

/// Row scales: the largest entry of each row of [jq jq2] and the value itself.
fn scales<const M: usize, const A: usize, const B: usize>(
    a: &SMatrix<f64, M, A>,
    b: &SMatrix<f64, M, B>,
    value: &SVector<f64, M>,
) -> SVector<f64, M> {
    SVector::from_fn(|i, _| {
        let ra = a.row(i).amax();
        let rb = b.row(i).amax();
        ra.max(rb).max(value[i].abs())
    })
}

/// The values of two generated functions of the same expressions: equal up to the roundings of
/// the multiply-adds the compiler fuses differently in each (fp-contract, .cargo/config.toml),
/// 1e-14 of the vector's largest entry (a few units in the last place after the solve).
fn same_to_rounding(a: &[f64], b: &[f64], what: &str) {
    let scale = a
        .iter()
        .chain(b)
        .fold(f64::MIN_POSITIVE, |m, x| m.max(x.abs()));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= 1e-14 * scale,
            "{what}[{i}]: {x} against {y}"
        );
    }
}

fn check_model<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
    seed: u64,
    states: usize,
) where
    M: KaneModel<NQ, NU, NB, NA> + Default,
{
    let mut rng = Sample::new(seed);
    let mut worst = [0.0f64; 6];
    for _ in 0..states {
        let model: M = random_model::<M, NQ, NU, NB, NA>(&mut rng);
        let (q, u) = random_state::<NQ, NU, NB, NA, M>(&mut rng);
        let loads = random_loads::<NB, NA>(&mut rng);

        // 1. Fixed loads: dq'/d(q, u), du'/d(q, u).
        let (qd, ud, jac) = model.derivatives_with_jacobian(&q, &u, |_, _| (loads, None));
        let (qd0, ud0) = model.derivatives(&q, &u, |_| loads);
        same_to_rounding(qd.as_slice(), qd0.as_slice(), "q' of derivatives()");
        same_to_rounding(ud.as_slice(), ud0.as_slice(), "u' of derivatives()");
        let sq = scales(&jac.qdot_q, &jac.qdot_u, &qd);
        let su = scales(&jac.udot_q, &jac.udot_u, &ud);
        let f_qq = |x: &SVector<f64, NQ>| model.derivatives(x, &u, |_| loads).0;
        let f_qu = |x: &SVector<f64, NU>| model.derivatives(&q, x, |_| loads).0;
        let f_uq = |x: &SVector<f64, NQ>| model.derivatives(x, &u, |_| loads).1;
        let f_uu = |x: &SVector<f64, NU>| model.derivatives(&q, x, |_| loads).1;
        worst[0] = worst[0].max(check_block("qdot_q", &f_qq, &q, &jac.qdot_q, &sq));
        worst[0] = worst[0].max(check_block("qdot_u", &f_qu, &u, &jac.qdot_u, &sq));
        worst[1] = worst[1].max(check_block("udot_q", &f_uq, &q, &jac.udot_q, &su));
        worst[1] = worst[1].max(check_block("udot_u", &f_uu, &u, &jac.udot_u, &su));

        // 2. du'/d(loads): u' is affine in the loads.
        let mut l6 = SVector::<f64, 6>::zeros();
        for b in 0..NB {
            for c in 0..3 {
                l6[c] = loads.force[b][c];
                l6[c + 3] = loads.torque[b][c];
            }
            let with = |x: &SVector<f64, 6>| {
                let mut l = loads;
                l.force[b] = Vector3::new(x[0], x[1], x[2]);
                l.torque[b] = Vector3::new(x[3], x[4], x[5]);
                model.derivatives(&q, &u, |_| l).1
            };
            let mut jl = SMatrix::<f64, NU, 6>::zeros();
            jl.fixed_columns_mut::<3>(0).copy_from(&jac.udot_force[b]);
            jl.fixed_columns_mut::<3>(3).copy_from(&jac.udot_torque[b]);
            let s = SVector::<f64, NU>::from_fn(|i, _| jl.row(i).amax());
            worst[2] = worst[2].max(check_block("udot_loads", &with, &l6, &jl, &s));
        }
        if NA > 0 {
            let inputs = SVector::<f64, NA>::from(loads.joint);
            let with = |x: &SVector<f64, NA>| {
                let mut l = loads;
                l.joint = std::array::from_fn(|a| x[a]);
                model.derivatives(&q, &u, |_| l).1
            };
            let s = SVector::<f64, NU>::from_fn(|i, _| jac.udot_joint.row(i).amax());
            worst[2] = worst[2].max(check_block(
                "udot_joint",
                &with,
                &inputs,
                &jac.udot_joint,
                &s,
            ));
        }

        // 3. The kinematics' Jacobian.
        let (_, _, _) = model.derivatives_with_jacobian(&q, &u, |kin, kjac| {
            for b in 0..NB {
                let flat = |k: &BodyKinematics| {
                    let mut v = SVector::<f64, 18>::zeros();
                    v.fixed_rows_mut::<3>(0).copy_from(&k.position);
                    for r in 0..3 {
                        for c in 0..3 {
                            v[3 + 3 * r + c] = k.dcm[(r, c)];
                        }
                    }
                    v.fixed_rows_mut::<3>(12).copy_from(&k.angular_velocity);
                    v.fixed_rows_mut::<3>(15).copy_from(&k.velocity);
                    v
                };
                let j = &kjac[b];
                let mut jq = SMatrix::<f64, 18, NQ>::zeros();
                jq.fixed_rows_mut::<3>(0).copy_from(&j.position_q);
                for i in 0..NQ {
                    for r in 0..3 {
                        for c in 0..3 {
                            jq[(3 + 3 * r + c, i)] = j.dcm_q[i][(r, c)];
                        }
                    }
                }
                jq.fixed_rows_mut::<3>(12).copy_from(&j.angular_velocity_q);
                jq.fixed_rows_mut::<3>(15).copy_from(&j.velocity_q);
                let mut ju = SMatrix::<f64, 18, NU>::zeros();
                ju.fixed_rows_mut::<3>(12).copy_from(&j.angular_velocity_u);
                ju.fixed_rows_mut::<3>(15).copy_from(&j.velocity_u);
                let value = flat(&kin[b]);
                let s = scales(&jq, &ju, &value);
                let fq = |x: &SVector<f64, NQ>| flat(&model.kinematics(x, &u)[b]);
                let fu = |x: &SVector<f64, NU>| flat(&model.kinematics(&q, x)[b]);
                worst[3] = worst[3].max(check_block("kinematics_q", &fq, &q, &jq, &s));
                worst[3] = worst[3].max(check_block("kinematics_u", &fu, &u, &ju, &s));
            }
            (loads, None)
        });

        // 4. A state-dependent load chained through the kinematics' Jacobian.
        let synthetic = SyntheticLoad {
            k: [
                rng.range(0.5, 2.0),
                rng.range(0.5, 2.0),
                rng.range(0.5, 2.0),
            ],
            a: Vector3::from(rng.vec3(1.0)),
        };
        let (_, ud, jac) = model.derivatives_with_jacobian(&q, &u, |kin, kjac| {
            (synthetic.loads(kin), Some(synthetic.jacobian(kin, kjac)))
        });
        let su = scales(&jac.udot_q, &jac.udot_u, &ud);
        let gq = |x: &SVector<f64, NQ>| model.derivatives(x, &u, |k| synthetic.loads(k)).1;
        let gu = |x: &SVector<f64, NU>| model.derivatives(&q, x, |k| synthetic.loads(k)).1;
        worst[4] = worst[4].max(check_block("chained_udot_q", &gq, &q, &jac.udot_q, &su));
        worst[4] = worst[4].max(check_block("chained_udot_u", &gu, &u, &jac.udot_u, &su));
    }
    println!(
        "{}: worst relative error q' {:.1e}, u' {:.1e}, loads {:.1e}, kinematics {:.1e}, chained {:.1e}; OPERATIONS derivatives {}, jacobian {}",
        M::NAME,
        worst[0],
        worst[1],
        worst[2],
        worst[3],
        worst[4],
        M::OPERATIONS.derivatives.total(),
        M::OPERATIONS.jacobian.total(),
    );
}

#[test]
fn rigid_body_jacobian_matches_central_differences() {
    check_model::<RigidBody, 7, 6, 1, 0>(11, 10);
}

#[test]
fn two_body_jacobian_matches_central_differences() {
    check_model::<TwoBody, 8, 7, 2, 0>(12, 10);
}

#[test]
fn locked_two_body_jacobian_matches_central_differences() {
    check_model::<LockedTwoBody, 7, 6, 2, 0>(13, 10);
}

#[test]
fn five_body_chain_jacobian_matches_central_differences() {
    check_model::<FiveBodyChain, 11, 10, 5, 0>(14, 5);
}

#[test]
fn sprung_mounted_tree_jacobian_matches_central_differences() {
    check_model::<SprungTree, 14, 12, 5, 2>(15, 5);
}

/// The coupled Jacobian at random states about a fixed reference point near L1, with Encke
/// gravity, gravity gradient and the two-sided sail (less a reference sail), against central
/// differences of `CoupledSystem::rhs` over the q, u and reference slots of the state.
fn check_coupled<M, const NQ: usize, const NU: usize, const NB: usize, const NX: usize>(
    model: M,
    seed: u64,
    states: usize,
) where
    M: KaneModel<NQ, NU, NB>,
{
    let environment = Environment {
        gravity_gradient: true,
        sail: Some(SailEnvironment {
            ac: 0.01,
            reference: None,
        }),
    };
    let mut system = CoupledSystem::new(
        model,
        environment,
        ReferenceSource::Integrated(Dynamics::natural(Cr3bp::default())),
    )
    .unwrap();
    system.environment.sail = Some(SailEnvironment {
        ac: 0.01,
        reference: Some(Sail::reference(0.01)),
    });
    let root = M::FLOATING_ROOT.unwrap();
    let mut rng = Sample::new(seed);
    let mut worst = [0.0f64; 4];
    let mut checked = 0;
    while checked < states {
        let reference = SVector::<f64, 6>::from(rng.near_l1());
        // Spacecraft rates (0.01 rad/s): u' is then a sum of terms of similar size, so its
        // rounding error, which the differences divide by the step, stays near eps |u'|.
        let (mut q, u) = random_state::<NQ, NU, NB, 0, M>(&mut rng);
        let mut u = u * 0.01;
        for k in 0..3 {
            q[root.position[k]] = rng.range(-200.0, 200.0); // m
            u[root.linear[k]] = rng.range(-0.1, 0.1); // m/s
        }
        let t = rng.range(0.0, 1.0e6);
        // The two-sided sail force (l . n) |l . n| n is only once differentiable where a sail
        // is edge-on to the Sun (l . n = 0), so a stencil across that kink is not accurate:
        // such states are skipped.
        let l = sunlight_direction(t / t_star_s());
        let edge_on = system
            .model()
            .kinematics(&q, &u)
            .iter()
            .any(|k| l.dot(&k.dcm.column(0)).abs() < 0.2);
        if edge_on {
            continue;
        }
        checked += 1;
        let (qd, ud, jac, _) = system.derivatives_with_jacobian(t, &reference, &q, &u);
        let y: SVector<f64, NX> = system.join(&reference, &q, &u).unwrap();
        let rhs = system.rhs(t, &y);
        same_to_rounding(&rhs.as_slice()[6..6 + NQ], qd.as_slice(), "q' of rhs()");
        same_to_rounding(
            &rhs.as_slice()[6 + NQ..6 + NQ + NU],
            ud.as_slice(),
            "u' of rhs()",
        );
        let su = scales(&jac.udot_q, &jac.udot_u, &ud);
        let fq = |x: &SVector<f64, NQ>| {
            let y: SVector<f64, NX> = system.join(&reference, x, &u).unwrap();
            system.rhs(t, &y).fixed_rows::<NU>(6 + NQ).into_owned()
        };
        let fu = |x: &SVector<f64, NU>| {
            let y: SVector<f64, NX> = system.join(&reference, &q, x).unwrap();
            system.rhs(t, &y).fixed_rows::<NU>(6 + NQ).into_owned()
        };
        worst[0] = worst[0].max(check_block("coupled udot_q", &fq, &q, &jac.udot_q, &su));
        worst[1] = worst[1].max(check_block("coupled udot_u", &fu, &u, &jac.udot_u, &su));
        // q' rows: the kinematics, which the coupled system takes from the model unchanged.
        let sq = scales(&jac.qdot_q, &jac.qdot_u, &qd);
        let gq = |x: &SVector<f64, NQ>| {
            let y: SVector<f64, NX> = system.join(&reference, x, &u).unwrap();
            system.rhs(t, &y).fixed_rows::<NQ>(6).into_owned()
        };
        let gu = |x: &SVector<f64, NU>| {
            let y: SVector<f64, NX> = system.join(&reference, &q, x).unwrap();
            system.rhs(t, &y).fixed_rows::<NQ>(6).into_owned()
        };
        worst[3] = worst[3].max(check_block("coupled qdot_q", &gq, &q, &jac.qdot_q, &sq));
        worst[3] = worst[3].max(check_block("coupled qdot_u", &gu, &u, &jac.qdot_u, &sq));
        // The reference: the step is scaled by 0.1 (1e-3, 380 km: the loads change by
        // 1e-5 relative over it, far above their rounding, while (h / |d|)^8 stays below
        // 1e-12 even for the Moon), and the check is made with the
        // body at rest in a, where u' comes from the loads alone: with the body turning, the
        // gyroscopic part of u' (independent of the reference) would bury the 1e-14 rad/s^2
        // per unit reference sensitivity in its rounding error divided by the step.
        let u = SVector::<f64, NU>::zeros();
        let (_, _, _, ud_ref) = system.derivatives_with_jacobian(t, &reference, &q, &u);
        let fr = |x: &SVector<f64, 6>| {
            let x = reference + x * 0.1;
            let y: SVector<f64, NX> = system.join(&x, &q, &u).unwrap();
            system.rhs(t, &y).fixed_rows::<NU>(6 + NQ).into_owned()
        };
        // Relative to the largest entry of the block, not of each row: about a symmetry axis
        // the gravity-gradient torque is zero up to the rounding of r_b x (I r_b) (terms of
        // order k |r|^2 I that cancel), and so is that row's sensitivity, which the
        // differences cannot resolve.
        let sr = SVector::<f64, NU>::from_element((ud_ref * 0.1).amax());
        worst[2] = worst[2].max(check_block(
            "coupled udot_reference",
            &fr,
            &SVector::zeros(),
            &(ud_ref * 0.1),
            &sr,
        ));
    }
    println!(
        "coupled {}: worst relative error du'/dq {:.1e}, du'/du {:.1e}, du'/dreference {:.1e}, dq'/d(q, u) {:.1e}",
        M::NAME,
        worst[0],
        worst[1],
        worst[2],
        worst[3]
    );
}

#[test]
fn coupled_rigid_body_jacobian_matches_central_differences_of_the_rhs() {
    let mut m = RigidBody::default();
    for (p, v) in [("m", 100.0), ("i1", 7.083), ("i2", 11.333), ("i3", 12.417)] {
        assert!(m.set_parameter(p, v));
    }
    m.omega = omega_rad_s();
    check_coupled::<RigidBody, 7, 6, 1, 19>(m, 21, 5);
}

#[test]
fn coupled_two_body_jacobian_matches_central_differences_of_the_rhs() {
    let mut m = TwoBody::stacked_rods(omega_rad_s());
    m.s1 = 0.01;
    m.j2 = -0.02;
    check_coupled::<TwoBody, 8, 7, 2, 21>(m, 22, 5);
}

#[test]
fn coupled_locked_two_body_jacobian_matches_central_differences_of_the_rhs() {
    let m = LockedTwoBody::from(TwoBody::stacked_rods(omega_rad_s()));
    check_coupled::<LockedTwoBody, 7, 6, 2, 19>(m, 23, 5);
}
