//! Two user load sources (see [`crate::loads::user`]): a PD attitude controller that torques the
//! floating root directly, and the same law realised by reaction wheels.
//!
//! The law (root-frame components, SI): with C_tb the root's attitude relative to the target
//! attitude (both relative to `a`) and (e, e4) its Euler parameters (e4 >= 0), the attitude
//! error is 2 e (about theta n for a rotation theta about n, exactly 2 sin(theta/2) n), and
//!
//! `T = -kp 2 e - kd (omega^{ab} - omega_target)`,
//!
//! kp in N m/rad, kd in N m s/rad. For small errors about a principal axis of moment I this is
//! the oscillator I theta'' + kd theta' + kp theta = 0 (natural frequency sqrt(kp / I),
//! damping ratio kd / (2 sqrt(kp I))); the frame's own rate (2.7e-6 rad/s) and the gravity
//! gradient (~1e-12 rad/s^2 per kg m^2) are small disturbances to it.

use nalgebra::{Matrix3, Vector3};

use crate::attitude::{dcm_from_euler_parameters, euler_parameters_from_dcm};
use crate::loads::user::{LoadContext, LoadSource, LoadsMut, ModelInfo};
use crate::model::{JointAxis, JointType};

/// The PD law on the floating root of a model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PdLaw {
    /// Proportional gain (N m/rad).
    pub kp: f64,
    /// Derivative gain (N m s/rad).
    pub kd: f64,
    /// C_at: the target attitude relative to `a`.
    pub target: Matrix3<f64>,
    /// omega^{ab} wanted, root-frame components (rad/s).
    pub target_rates: Vector3<f64>,
    orientation: [usize; 4],
    angular: [usize; 3],
}

impl PdLaw {
    /// The law for the floating root of `info`; gains must be finite and not negative, the
    /// target unit Euler parameters relative to `a`.
    pub fn new(
        info: &ModelInfo,
        kp: f64,
        kd: f64,
        target: [f64; 4],
        target_rates: Vector3<f64>,
    ) -> Result<PdLaw, String> {
        let root = info
            .root
            .ok_or_else(|| format!("model `{}` has no floating root to control", info.name))?;
        for (name, g) in [("kp", kp), ("kd", kd)] {
            if !(g.is_finite() && g >= 0.0) {
                return Err(format!("{name} must be finite and not negative, found {g}"));
            }
        }
        let n = target.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !(n - 1.0).abs().lt(&1e-9) {
            return Err(format!(
                "the target Euler parameters must have unit norm, found |e| = {n}"
            ));
        }
        if !target_rates.iter().all(|w| w.is_finite()) {
            return Err("the target rates must be finite".into());
        }
        Ok(PdLaw {
            kp,
            kd,
            target: dcm_from_euler_parameters(&target),
            target_rates,
            orientation: root.orientation,
            angular: root.angular,
        })
    }

    /// The attitude error 2 e (rad, root frame) at coordinates `q`.
    pub fn error(&self, q: &[f64]) -> Vector3<f64> {
        let e = self.orientation.map(|i| q[i]);
        let c_tb = self.target.transpose() * dcm_from_euler_parameters(&e);
        let err = euler_parameters_from_dcm(&c_tb);
        Vector3::new(err[0], err[1], err[2]) * 2.0
    }

    /// The commanded torque on the root (N m, root frame) at `q`, `u`.
    pub fn torque(&self, q: &[f64], u: &[f64]) -> Vector3<f64> {
        let w = Vector3::from_fn(|i, _| u[self.angular[i]]);
        -self.kp * self.error(q) - self.kd * (w - self.target_rates)
    }

    /// The angle between the root's attitude and the target (deg).
    pub fn error_deg(&self, q: &[f64]) -> f64 {
        // |2 e| = 2 sin(theta / 2).
        2.0 * (0.5 * self.error(q).norm()).min(1.0).asin().to_degrees()
    }
}

/// The PD law applied as a torque on the root body (an ideal actuator: thrusters in pairs, a
/// magnetic torquer): external, so it changes the total angular momentum.
#[derive(Clone, Debug)]
pub struct PdAttitude {
    /// The law.
    pub law: PdLaw,
    body: usize,
}

impl PdAttitude {
    /// The controller on the root of `info`.
    pub fn new(info: &ModelInfo, law: PdLaw) -> Result<PdAttitude, String> {
        let root = info
            .root
            .ok_or_else(|| format!("model `{}` has no floating root to control", info.name))?;
        Ok(PdAttitude {
            law,
            body: root.body,
        })
    }
}

impl LoadSource for PdAttitude {
    fn name(&self) -> &str {
        "pd_attitude"
    }

    fn add(&self, ctx: &LoadContext, loads: &mut LoadsMut) {
        loads.torque[self.body] += self.law.torque(ctx.q, ctx.u);
    }

    fn outputs(&self, ctx: &LoadContext) -> Vec<(String, f64)> {
        let t = self.law.torque(ctx.q, ctx.u);
        vec![
            ("pointing_error_deg".into(), self.law.error_deg(ctx.q)),
            ("control_torque_x_Nm".into(), t.x),
            ("control_torque_y_Nm".into(), t.y),
            ("control_torque_z_Nm".into(), t.z),
        ]
    }
}

/// One reaction wheel: a body on a revolute joint of the root, driven by the joint's motor.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Wheel {
    body: usize,
    name: &'static str,
    /// Joint axis, 0-based, in the root's (and the wheel's) frame.
    axis: usize,
    /// The joint's actuator input in [`LoadsMut::joint`].
    input: usize,
}

/// The PD law realised by reaction wheels: every body on a revolute joint of the root with an
/// `actuator` is a wheel about its joint axis, the actuator its motor (revolute joints without
/// one, a hinged panel say, are not wheels and are left to their own laws); each motor torques its
/// wheel by m_k = -T . a_k about the axis (the generated equations apply the reaction -m_k a_k
/// to the root), so the root receives T projected on the wheel axes (all of T for three wheels
/// along the root's axes) and the total angular momentum is unchanged (the motor torques are
/// internal).
#[derive(Clone, Debug)]
pub struct WheelPd {
    /// The law.
    pub law: PdLaw,
    wheels: Vec<Wheel>,
}

impl WheelPd {
    /// The wheels of `info`: its root's revolute children whose joints have an actuator input.
    pub fn new(info: &ModelInfo, law: PdLaw) -> Result<WheelPd, String> {
        let root = info
            .root
            .ok_or_else(|| format!("model `{}` has no floating root to control", info.name))?;
        let mut wheels: Vec<Wheel> = Vec::new();
        let driven = info
            .joints
            .iter()
            .filter(|j| j.parent == root.body)
            .filter_map(|j| Some((j, j.actuator?)));
        for (j, input) in driven {
            match j.kind {
                JointType::Revolute {
                    axis: JointAxis::Frame(axis),
                } if !j.mounted => wheels.push(Wheel {
                    body: j.child,
                    name: info.body_names[j.child],
                    axis: axis - 1,
                    input,
                }),
                JointType::Revolute { .. } => {
                    return Err(format!(
                        "wheel `{}` of model `{}` turns about a mounted or vector axis; \
                         wheel_pd drives wheels about the root's own axes 1, 2, 3",
                        info.body_names[j.child], info.name
                    ))
                }
                _ => {}
            }
        }
        if wheels.is_empty() {
            return Err(format!(
                "model `{}` has no reaction wheel: a body on a revolute joint of its root whose \
                 joint declares `actuator = <name>` (its motor)",
                info.name
            ));
        }
        Ok(WheelPd { law, wheels })
    }

    /// The wheels' body names, in joint order.
    pub fn wheel_names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.wheels.iter().map(|w| w.name)
    }

    /// Motor torque of each wheel (N m about its axis) at `q`, `u`.
    fn motor_torques<'a>(&'a self, q: &[f64], u: &[f64]) -> impl Iterator<Item = f64> + 'a {
        let t = self.law.torque(q, u);
        self.wheels.iter().map(move |w| -t[w.axis])
    }
}

impl LoadSource for WheelPd {
    fn name(&self) -> &str {
        "wheel_pd"
    }

    fn add(&self, ctx: &LoadContext, loads: &mut LoadsMut) {
        for (w, m) in self.wheels.iter().zip(self.motor_torques(ctx.q, ctx.u)) {
            loads.joint[w.input] += m;
        }
    }

    fn outputs(&self, ctx: &LoadContext) -> Vec<(String, f64)> {
        let mut out = vec![("pointing_error_deg".into(), self.law.error_deg(ctx.q))];
        for (w, m) in self.wheels.iter().zip(self.motor_torques(ctx.q, ctx.u)) {
            // h = J omega^{n w} . a: the wheel's inertial angular momentum about its axis.
            let k = &ctx.kinematics[w.body];
            let j = ctx.mass[w.body].inertia[(w.axis, w.axis)];
            let name = w.name;
            out.push((
                format!("{name}_momentum_Nms"),
                j * k.angular_velocity[w.axis],
            ));
            out.push((format!("{name}_motor_torque_Nm"), m));
        }
        out
    }
}
