//! A bus with three reaction wheels along its axes (9 degrees of freedom): the wheels are
//! bodies on revolute joints of the bus, each driven by its joint's motor, an actuator input
//! that a load source supplies (`kane_runtime::control::pd::WheelPd`).

use kane_runtime::kane_model;

/// Bus B with wheels W1, W2, W3 spinning about b1, b2, b3, each at `d` from B* along its axis.
///
/// q = (e1, e2, e3, e4, a1, a2, a3, g1, g2, g3): Euler parameters of b relative to a, the
/// wheel angles relative to the bus (rad), and delta = r^{G*/O} in a components (m).
/// u = (u1, u2, u3, w1, w2, w3, u5, u6, u7): omega^{a b} in b (rad/s), the wheel rates relative
/// to the bus (rad/s), and d^n/dt r^{B*/O} in b (m/s).
/// Actuator inputs (m1, m2, m3): the motor torque on each wheel about its axis (N m), its
/// reaction on the bus.
#[kane_model(
    reference = rotating(axis = 3, rate = omega),
    root = floating(B,
        orientation = euler_parameters(e1, e2, e3, e4),
        angular = [u1, u2, u3],
        linear = [u5, u6, u7],
        position = [g1, g2, g3]),
    body(B, mass = m_b, inertia = diag(ib1, ib2, ib3)),
    body(W1, mass = m_w, inertia = diag(j_axial, j_transverse, j_transverse)),
    body(W2, mass = m_w, inertia = diag(j_transverse, j_axial, j_transverse)),
    body(W3, mass = m_w, inertia = diag(j_transverse, j_transverse, j_axial)),
    joint(revolute(B -> W1, axis = 1, angle = a1, speed = w1, actuator = m1,
        at = [d, 0.0, 0.0], to_child = [0.0, 0.0, 0.0])),
    joint(revolute(B -> W2, axis = 2, angle = a2, speed = w2, actuator = m2,
        at = [0.0, d, 0.0], to_child = [0.0, 0.0, 0.0])),
    joint(revolute(B -> W3, axis = 3, angle = a3, speed = w3, actuator = m3,
        at = [0.0, 0.0, d], to_child = [0.0, 0.0, 0.0])),
)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReactionWheels {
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
    /// Mass of each wheel (kg).
    pub m_w: f64,
    /// Moment of inertia of a wheel about its spin axis (kg m^2).
    pub j_axial: f64,
    /// Moment of inertia of a wheel about a transverse axis through its center (kg m^2).
    pub j_transverse: f64,
    /// Distance of each wheel's center from B* along its axis (m).
    pub d: f64,
}
