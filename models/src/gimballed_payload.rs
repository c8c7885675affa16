//! A bus with a payload on a spherical joint (9 degrees of freedom): a gimballed instrument,
//! free to turn about its gimbal point in every direction.

use kane_runtime::kane_model;

/// Bus B and payload P, whose gimbal point is at `d` from B* along b3 and whose center of mass
/// is at `h` from the gimbal point along p3.
///
/// q = (e1, e2, e3, e4, f1, f2, f3, f4, g1, g2, g3): Euler parameters of b relative to a, of p
/// relative to b (scalar last), and delta = r^{G*/O} in a components (m).
/// u = (u1, u2, u3, x1, x2, x3, u5, u6, u7): omega^{a b} in b (rad/s), omega^{b p} in p
/// (rad/s), and d^n/dt r^{B*/O} in b (m/s).
#[kane_model(
    reference = rotating(axis = 3, rate = omega),
    root = floating(B,
        orientation = euler_parameters(e1, e2, e3, e4),
        angular = [u1, u2, u3],
        linear = [u5, u6, u7],
        position = [g1, g2, g3]),
    body(B, mass = m_b, inertia = diag(ib1, ib2, ib3)),
    body(P, mass = m_p, inertia = diag(ip1, ip2, ip3)),
    joint(spherical(B -> P, orientation = euler_parameters(f1, f2, f3, f4),
        angular = [x1, x2, x3], at = [0.0, 0.0, d], to_child = [0.0, 0.0, h])),
)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GimballedPayload {
    /// Rotation rate Omega of the a-frame relative to inertial space (rad/s).
    pub omega: f64,
    /// Mass of the bus (kg).
    pub m_b: f64,
    /// Principal moment of inertia of B about B* along b1 (kg m^2).
    pub ib1: f64,
    /// Principal moment of inertia of B about B* along b2 (kg m^2).
    pub ib2: f64,
    /// Principal moment of inertia of B about B* along b3 (kg m^2).
    pub ib3: f64,
    /// Mass of the payload (kg).
    pub m_p: f64,
    /// Principal moment of inertia of P about P* along p1 (kg m^2).
    pub ip1: f64,
    /// Principal moment of inertia of P about P* along p2 (kg m^2).
    pub ip2: f64,
    /// Principal moment of inertia of P about P* along p3 (kg m^2).
    pub ip3: f64,
    /// Distance of the gimbal point from B* along b3 (m).
    pub d: f64,
    /// Distance of P* from the gimbal point along p3 (m).
    pub h: f64,
}
