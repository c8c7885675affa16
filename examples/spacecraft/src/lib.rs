//! A five-body spacecraft, as a template for your own: a bus with products of inertia, two
//! solar panels on sprung and damped hinges, a boom on a sprung and damped prismatic joint and
//! a welded instrument tilted on its mount.
//!
//! Copy this crate, change the declaration and the numbers, and `cargo run --release --bin
//! my-kane -- run spacecraft.json --out out/` flies it (README, "Write your own spacecraft").

#![warn(missing_docs)]

use kane_runtime::kane_model;

/// Bus `Bus` (frame b), panels `PanelPlus` and `PanelMinus` on hinges along b1 at the +b2 and
/// -b2 faces (a positive hinge angle turns a panel right-handedly about +b1), a boom `Boom`
/// sliding along b3 out of the +b3 face, and a camera `Camera` welded to the +b1 face with its
/// frame turned -20 deg about b2 (its boresight c1 tilted toward +b3).
///
/// The hinges hold their panels with torsion springs `k_hinge` about the deployed position
/// (angle 0) and dampers `c_hinge`; the boom is held at its deployed position (extension 0) by
/// `k_boom` and `c_boom`. Each is a generalized force on its joint's speed,
/// `-k (q - rest) - c u` (docs/MODEL.md §4).
///
/// q = (e1..e4: Euler parameters of b relative to a; theta_p, theta_m: hinge angles (rad);
/// ext: boom extension (m); g1..g3: delta = r^{G*/O}, a components (m)).
/// u = (w1..w3: omega^{ab}, b components (rad/s); w_p, w_m: hinge rates (rad/s); v_ext:
/// extension rate (m/s); v1..v3: d^n/dt r^{Bus*/O}, b components (m/s)).
///
/// Geometry (all in metres, each vector in the frame named): the hinge lines sit 0.8 m from
/// the bus center along ±b2 and the panel centers 1.25 m beyond them; the boom's root is at
/// 0.9 m along b3 and its center 1 m further out; the camera is welded 0.6 m along b1 with its
/// center 0.1 m beyond.
#[kane_model(
    reference = rotating(axis = 3, rate = omega),
    root = floating(Bus,
        orientation = euler_parameters(e1, e2, e3, e4),
        angular = [w1, w2, w3],
        linear = [v1, v2, v3],
        position = [g1, g2, g3]),
    body(Bus, mass = m_bus, inertia = full(i11, i22, i33, i12, i23, i13)),
    body(PanelPlus, mass = m_panel, inertia = diag(ip1, ip2, ip3)),
    body(PanelMinus, mass = m_panel, inertia = diag(ip1, ip2, ip3)),
    body(Boom, mass = m_boom, inertia = diag(ir1, ir1, ir3)),
    body(Camera, mass = m_camera, inertia = diag(ic, ic, ic)),
    joint(revolute(Bus -> PanelPlus, axis = 1, angle = theta_p, speed = w_p,
        spring = k_hinge, damper = c_hinge,
        at = [0.0, 0.8, 0.0], to_child = [0.0, 1.25, 0.0])),
    joint(revolute(Bus -> PanelMinus, axis = 1, angle = theta_m, speed = w_m,
        spring = k_hinge, damper = c_hinge,
        at = [0.0, -0.8, 0.0], to_child = [0.0, -1.25, 0.0])),
    joint(prismatic(Bus -> Boom, axis = 3, displacement = ext, speed = v_ext,
        spring = k_boom, damper = c_boom,
        at = [0.0, 0.0, 0.9], to_child = [0.0, 0.0, 1.0])),
    joint(weld(Bus -> Camera, frame = rotate(2, deg(-20)),
        at = [0.6, 0.0, 0.0], to_child = [0.1, 0.0, 0.0])),
)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spacecraft {
    /// Rate of the a-frame relative to inertial space (rad/s); `kane` sets it to Omega.
    pub omega: f64,
    /// Bus mass (kg).
    pub m_bus: f64,
    /// Bus inertia-matrix entries about its center of mass, b axes (kg m^2). The off-diagonal
    /// entries are inertia-matrix entries: i12 = -∫ x y dm, not the product of inertia.
    pub i11: f64,
    /// See `i11`.
    pub i22: f64,
    /// See `i11`.
    pub i33: f64,
    /// See `i11` (-∫ x y dm).
    pub i12: f64,
    /// See `i11` (-∫ y z dm).
    pub i23: f64,
    /// See `i11` (-∫ x z dm).
    pub i13: f64,
    /// Mass of each panel (kg).
    pub m_panel: f64,
    /// Principal inertias of a panel about its center, along its own axes (kg m^2).
    pub ip1: f64,
    /// See `ip1`.
    pub ip2: f64,
    /// See `ip1`.
    pub ip3: f64,
    /// Boom mass (kg).
    pub m_boom: f64,
    /// Boom's transverse principal inertia about its center (kg m^2).
    pub ir1: f64,
    /// Boom's axial principal inertia (kg m^2).
    pub ir3: f64,
    /// Camera mass (kg).
    pub m_camera: f64,
    /// Camera's principal inertia, a small cube (kg m^2).
    pub ic: f64,
    /// Torsion stiffness of each panel hinge about the deployed angle (N m/rad).
    pub k_hinge: f64,
    /// Viscous damping of each panel hinge (N m s/rad).
    pub c_hinge: f64,
    /// Stiffness holding the boom at its deployed extension (N/m).
    pub k_boom: f64,
    /// Viscous damping of the boom's slide (N s/m).
    pub c_boom: f64,
}
