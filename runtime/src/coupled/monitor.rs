//! Monitors of a coupled run: quantities that expose integration error.
//!
//! - the Euler parameters' norm error | |eps| - 1 | (the constraint is not enforced), the
//!   largest of the root's and the spherical joints';
//! - the reference's Jacobi constant (natural references only);
//! - the coupled system's Jacobi integral
//!   `J = T - Omega a3 . H + V`, with T the kinetic energy and H the angular momentum about the
//!   barycenter, both inertial, and V the Earth and Moon potential of the bodies (point masses,
//!   plus MacCullagh's second-order term when the gravity-gradient torque is applied) plus the
//!   joint springs' potential, also split into the reference point's part and the
//!   spacecraft's own ([`CoupledSystem::coupled_jacobi_parts`]). In the rotating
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

    /// The coupled Jacobi integral J (J) at a sample, if the system is conservative: the sum of
    /// [`Self::coupled_jacobi_parts`].
    pub fn coupled_jacobi(&self, s: &Sample<NQ, NU>) -> Option<f64> {
        self.coupled_jacobi_parts(s).map(|p| p.orbit + p.spacecraft)
    }

    /// J split into the reference point's part M J_O and the spacecraft's own part J - M J_O,
    /// each formed without the other's magnitude, if the system is conservative.
    ///
    /// With r = r^O + rho and v = v^O + nu for every body (inertial velocities, a components),
    /// J_O = |v^O|^2 / 2 - Omega a3 . (r^O x v^O) - sum GM / |d| (d = r^O - r_P) is the reference
    /// point's Jacobi energy per unit mass and M the total mass; the spacecraft's part collects
    /// everything else: m v^O . nu + m |nu|^2 / 2 + omega . I omega / 2, minus Omega a3 . (m
    /// (r^O x nu + rho x v^O + rho x nu) + C I omega), plus m GM (1/|d| - 1/|r|) of each primary
    /// formed as m GM rho . (2 d + rho) / (|d| |r| (|d| + |r|)) (no cancellation), MacCullagh's
    /// term (with the gravity-gradient torque) and the springs. J_O is conserved by a natural
    /// reference; J - M J_O then is too, and the reference's own integration error, which moves
    /// M J_O by ~1e-13 of 3e8 J, enters it only through the bodies' velocities relative to O
    /// (nu against v^O: 1e-4 and less). Where it resolves the attitude, joints and springs,
    /// which J itself (one unit in the last place of 3.3e8 J is 6e-8 J) cannot, and where not:
    /// - it also holds the first-order terms of G*'s motion relative to O (M v^O . nu_G and the
    ///   tidal potential: 2.7e3 J at |delta| = 36 km), so away from O its drift follows the
    ///   translation's integration error (`atol_translation`);
    /// - with the gravity-gradient torque, the model applies the second-order potential as a
    ///   torque only, and the omitted force's work gives it a floor that tolerances do not
    ///   lower: 2e-9 J for the rigid body about the Az = 70 000 km halo, 4e-9 J for the paper's
    ///   rods about Az = 500 km, 2.6e-7 J for them about Az = 50 000 km;
    /// - under point-mass gravity alone, near O, it is conserved to integration error (tumbling
    ///   rods: 3e-9 J of a 1.7e-2 J part at rtol 1e-12; test
    ///   `the_spacecraft_part_of_the_jacobi_integral_exposes_its_attitude_dynamics`).
    pub fn coupled_jacobi_parts(&self, s: &Sample<NQ, NU>) -> Option<JacobiParts> {
        if !self.is_conservative() {
            return None;
        }
        let w = self.model.frame_angular_velocity();
        let r_o = Vector3::new(s.reference[0], s.reference[1], s.reference[2]) * L_STAR_M;
        let v_o = Vector3::new(s.reference[3], s.reference[4], s.reference[5])
            * (L_STAR_M / t_star_s())
            + w.cross(&r_o);
        let primaries = primaries();
        let j_o = 0.5 * v_o.norm_squared()
            - w.dot(&r_o.cross(&v_o))
            - primaries
                .iter()
                .map(|(r_p, gm)| gm / (r_o - r_p).norm())
                .sum::<f64>();
        let mut total_mass = 0.0;
        let mut own = 0.0;
        for (k, mp) in self.model.kinematics(&s.q, &s.u).iter().zip(&self.mass) {
            let (rho, nu) = (k.position, k.dcm * k.velocity);
            let i_w = mp.inertia * k.angular_velocity;
            let m = mp.mass;
            total_mass += m;
            own += m * v_o.dot(&nu)
                + 0.5 * m * nu.norm_squared()
                + 0.5 * k.angular_velocity.dot(&i_w)
                - w.dot(&(m * (r_o.cross(&nu) + rho.cross(&v_o) + rho.cross(&nu)) + k.dcm * i_w));
            for (r_p, gm) in &primaries {
                let d = r_o - r_p;
                let r = d + rho;
                let (nd, nr) = (d.norm(), r.norm());
                own += m * gm * rho.dot(&(2.0 * d + rho)) / (nd * nr * (nd + nr));
                if self.environment.gravity_gradient {
                    let d_b = k.dcm.transpose() * r / nr;
                    own += -gm / (2.0 * nr * nr * nr)
                        * (mp.inertia.trace() - 3.0 * d_b.dot(&(mp.inertia * d_b)));
                }
            }
        }
        Some(JacobiParts {
            orbit: total_mass * j_o,
            spacecraft: own + self.model.spring_energy(&s.q),
        })
    }
}

/// The coupled Jacobi integral in two parts (J), see
/// [`CoupledSystem::coupled_jacobi_parts`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JacobiParts {
    /// M J_O: the total mass times the reference point's Jacobi energy per unit mass.
    pub orbit: f64,
    /// J - M J_O: the spacecraft's motion relative to O, its rotation, its tidal and
    /// MacCullagh potential and its springs.
    pub spacecraft: f64,
}
