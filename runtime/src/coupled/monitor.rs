//! Monitors of a coupled run: quantities that expose integration error.
//!
//! - the Euler parameters' norm error | |eps| - 1 | (the constraint is not enforced), the
//!   largest of the root's and the spherical joints';
//! - the reference's Jacobi constant (natural references only);
//! - the coupled system's Jacobi integral
//!   `J = T - Omega a3 . H + V`, with T the kinetic energy and H the angular momentum about the
//!   barycenter, both inertial, and V the Earth and Moon potential of the bodies to second order
//!   (point masses plus MacCullagh's term) plus the joint springs' potential. In the rotating
//!   frame the potential does not depend
//!   on time, so J is an integral of the motion (the Jacobi constant of the whole spacecraft)
//!   whenever the loads are gravity and gravity gradient about a natural reference and no joint
//!   damper acts. The model
//!   applies the second-order term as a torque only, not as a force on the center of mass; the
//!   work of that omitted force changes J by about (I / (m R^2)) ~ 1e-16 relative, far below
//!   integration error.

use nalgebra::{SVector, Vector3};

use super::simulate::Sample;
use super::system::CoupledSystem;
use crate::constants::{t_star_s, L_STAR_M};
use crate::cr3bp::{Forcing, State};
use crate::loads::primaries;
use crate::model::{FloatingRoot, JointInfo, JointType, KaneModel};

/// The largest | |eps| - 1 | of the Euler parameters in `q`: the root's and those of every
/// spherical joint in `joints`.
pub fn euler_norm_error<const NQ: usize>(
    root: &FloatingRoot,
    joints: &[JointInfo],
    q: &SVector<f64, NQ>,
) -> f64 {
    let error = |slots: [usize; 4]| {
        let n2: f64 = slots.iter().map(|&i| q[i] * q[i]).sum();
        (n2.sqrt() - 1.0).abs()
    };
    joints
        .iter()
        .filter(|j| j.kind == JointType::Spherical)
        .filter_map(|j| j.coordinate)
        .map(|c| error([c, c + 1, c + 2, c + 3]))
        .fold(error(root.orientation), f64::max)
}

impl<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>
    CoupledSystem<M, NQ, NU, NB, NA>
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    /// The Jacobi constant of the reference state, if the reference is natural.
    pub fn reference_jacobi(&self, reference: &State) -> Option<f64> {
        let d = self.reference.dynamics();
        matches!(d.forcing, Forcing::None).then(|| d.model.jacobi(reference))
    }

    /// Whether the coupled system has the Jacobi integral (no sail, no user loads, natural
    /// reference, no joint damping).
    pub fn is_conservative(&self) -> bool {
        self.environment.sail.is_none()
            && self.user_loads.is_empty()
            && matches!(self.reference.dynamics().forcing, Forcing::None)
            && !self.model.has_damping()
    }

    /// The coupled Jacobi integral J (J) at a sample, if the system is conservative.
    pub fn coupled_jacobi(&self, s: &Sample<NQ, NU>) -> Option<f64> {
        if !self.is_conservative() {
            return None;
        }
        let w = self.model.frame_angular_velocity();
        let r_o = Vector3::new(s.reference[0], s.reference[1], s.reference[2]) * L_STAR_M;
        let v_o = Vector3::new(s.reference[3], s.reference[4], s.reference[5])
            * (L_STAR_M / t_star_s())
            + w.cross(&r_o);
        let mut t = 0.0;
        let mut h = Vector3::zeros();
        let mut v = 0.0;
        for (k, mp) in self.model.kinematics(&s.q, &s.u).iter().zip(&self.mass) {
            let r = r_o + k.position;
            let v_abs = v_o + k.dcm * k.velocity;
            let i_w = mp.inertia * k.angular_velocity;
            t += 0.5 * mp.mass * v_abs.norm_squared() + 0.5 * k.angular_velocity.dot(&i_w);
            h += mp.mass * r.cross(&v_abs) + k.dcm * i_w;
            for (r_p, gm) in primaries() {
                let d = r - r_p;
                let n = d.norm();
                let d_b = k.dcm.transpose() * d / n;
                let trace = mp.inertia.trace();
                v += -gm * mp.mass / n
                    - gm / (2.0 * n * n * n) * (trace - 3.0 * d_b.dot(&(mp.inertia * d_b)));
            }
        }
        Some(t - w.dot(&h) + v + self.model.spring_energy(&s.q))
    }
}
