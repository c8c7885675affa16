//! Stage 4 of the macro: Kane's equations of a checked [`Model`], built on the expression graph.
//!
//! The structure follows `docs/DERIVATION.md`:
//! - every body's vectors are kept in the body's own frame; frame changes are explicit rotations;
//! - angular velocity, velocity and the acceleration remainders (accelerations with every u'
//!   set to zero) are built body by body out from the root:
//!   `a_child = a_J + alpha x j + omega x (omega x j)`, `a_J = a_parent + alpha_p x s +
//!   omega_p x (omega_p x s)` (+ joint terms);
//! - partial velocities are the exact coefficients of the speeds in those velocities;
//! - `A_kl = sum_i m_i v_ik . v_il + w_ik . I_i . w_il` and
//!   `w_k = sum_i v_ik . (F_i - m_i a_i) + w_ik . (M_i - I_i . alpha_i - omega_i x I_i . omega_i)`.
//!
//! Velocities and accelerations of centers of mass are relative to the reference point O in the
//! variational (Encke) sense of docs/MODEL.md §4: `v_i = d^n/dt r^{i*/O}` and
//! `a_i = a^{i*} - a^O`, so the load input `F_i` is the force on body i minus `m_i a^O`.

use crate::expr::{Graph, Id, Rational, Symbol, SymbolKind};
use crate::frames::{FrameId, FrameTree, Mat3, Rotation, Vec3, Vector};
use crate::model::{Inertia, JointAxis, JointKind, Model, Mount, Reference, Root, Turn, ValueRef};
use crate::solve::ldlt_solve;

/// What the generated code reports about each body (docs/MODEL.md §4).
#[derive(Clone, Copy, Debug)]
pub struct BodyKinematics {
    /// r^{i*/O}, a-frame components (m).
    pub position: Vec3,
    /// C_ai, `[v]_a = C_ai [v]_i`.
    pub dcm: Mat3,
    /// omega^{n i}, i-frame components (rad/s).
    pub angular_velocity: Vec3,
    /// d^n/dt r^{i*/O}, i-frame components (m/s).
    pub velocity: Vec3,
}

/// Kane's equations of one model, as graph ids.
pub struct Equations {
    /// The expression graph that holds every id below.
    pub graph: Graph,
    /// Kinematic differential equations q' = f(q, u).
    pub qdot: Vec<Id>,
    /// Kane's generalized mass matrix A(q), symmetric, row-major.
    pub mass_matrix: Vec<Vec<Id>>,
    /// w(q, u, loads).
    pub forcing: Vec<Id>,
    /// u' = A^-1 w by an LDL^T factorisation unrolled for A's zero pattern.
    pub udot: Vec<Id>,
    /// What the loads need of each body, in [`Model::bodies`] order.
    pub kinematics: Vec<BodyKinematics>,
    /// Mass of each body (kg), in [`Model::bodies`] order.
    pub masses: Vec<Id>,
    /// Inertia matrix of each body about its center of mass (kg m^2, body-frame components), in
    /// [`Model::bodies`] order.
    pub inertias: Vec<Mat3>,
    /// Partial velocities `v_ik = ∂v_i/∂u_k` of each body's center of mass, root-body frame
    /// components, indexed `[body][speed]` (dimensionless for a linear speed, m/rad for an
    /// angular one).
    pub partial_velocities: Vec<Vec<Vec3>>,
    /// Number of joint actuator inputs (their symbols are [`actuator_symbol`]).
    pub actuators: usize,
    /// The joint springs' potential energy, sum of `k (q - rest)^2 / 2` (J).
    pub spring_energy: Id,
    /// Partial angular velocities `w_ik = ∂omega^{n i}/∂u_k` of each body, in its own frame,
    /// indexed `[body][speed]` (dimensionless for an angular speed, zero for a linear one).
    pub partial_angular_velocities: Vec<Vec<Vec3>>,
}

impl Equations {
    /// Calls `f` on every expression id the equations hold (to read or replace them).
    pub fn visit_roots(&mut self, f: &mut dyn FnMut(&mut Id)) {
        let ids = self.qdot.iter_mut().chain(self.forcing.iter_mut());
        let ids = ids
            .chain(self.udot.iter_mut())
            .chain(self.masses.iter_mut());
        for id in ids.chain(self.mass_matrix.iter_mut().flatten()) {
            f(id);
        }
        for k in &mut self.kinematics {
            let vectors = [&mut k.position, &mut k.angular_velocity, &mut k.velocity];
            for id in vectors
                .into_iter()
                .flatten()
                .chain(k.dcm.iter_mut().flatten())
            {
                f(id);
            }
        }
        for id in self.inertias.iter_mut().flatten().flatten() {
            f(id);
        }
        let partials = self.partial_velocities.iter_mut();
        for v in partials.chain(self.partial_angular_velocities.iter_mut()) {
            for id in v.iter_mut().flatten() {
                f(id);
            }
        }
        f(&mut self.spring_energy);
    }
}

/// Symbols for the load inputs of body `b`: force components 0..3, torque components 3..6.
pub fn load_symbol(body: usize, component: usize) -> Symbol {
    Symbol::new(SymbolKind::Input, 6 * body + component)
}

/// The symbol of actuator input `a` of a model with `bodies` bodies: after every body load.
pub fn actuator_symbol(bodies: usize, a: usize) -> Symbol {
    Symbol::new(SymbolKind::Input, 6 * bodies + a)
}

/// Per-body state while walking the tree: angular quantities in the body's own frame (where
/// its inertia is constant), translational ones (`velocity`, `accel`, and `position` =
/// r^{i*/root*}) in the root body's frame, the paper's common basis (Section IV).
#[derive(Clone, Copy)]
struct State {
    frame: FrameId,
    omega: Vec3,
    alpha: Vec3,
    velocity: Vec3,
    accel: Vec3,
    position: Vec3,
}

struct Builder<'m> {
    model: &'m Model,
    g: Graph,
    frames: FrameTree,
    q: Vec<Id>,
    u: Vec<Id>,
}

impl Builder<'_> {
    fn value(&mut self, v: ValueRef) -> Id {
        match v {
            ValueRef::Number(r) => self.g.num(r),
            ValueRef::Param(i) => {
                let name = self.model.params[i].to_string();
                self.g.symbol(Symbol::new(SymbolKind::Param, i), &name)
            }
            ValueRef::Constant(i) => self
                .g
                .symbol(Symbol::new(SymbolKind::Constant, i), &format!("c{i}")),
        }
    }

    /// A mounting's rotation; `Identity` when there is none or it folds to the identity.
    fn mount(&mut self, mount: Option<&Mount>) -> Rotation {
        let m = match mount {
            None => return Rotation::Identity,
            Some(Mount::Matrix(m)) => (**m).map(|row| self.values(row)),
            Some(Mount::Turns(turns)) => {
                let mut m = Rotation::Identity.matrix(&mut self.g);
                for t in turns {
                    let r = match *t {
                        Turn::Param { axis, angle } => {
                            let x = self.value(ValueRef::Param(angle));
                            Rotation::about_axis(&mut self.g, axis, x)
                        }
                        Turn::Fixed { axis, cos, sin } => Rotation::Axis {
                            axis,
                            cos: self.value(cos),
                            sin: self.value(sin),
                        },
                    };
                    let r = r.matrix(&mut self.g);
                    m = self.g.mat_mul(&m, &r);
                }
                m
            }
        };
        let identity = Rotation::Identity.matrix(&mut self.g);
        if m == identity {
            Rotation::Identity
        } else {
            Rotation::Matrix(m)
        }
    }

    /// A joint's unit axis in its joint frame.
    fn joint_axis(&mut self, axis: JointAxis) -> Vec3 {
        match axis {
            JointAxis::Index(k) => self.g.unit(k),
            JointAxis::Vector { n, normalize } => {
                let n = self.values(n);
                if normalize {
                    let n2 = self.g.dot(n, n);
                    let len = self.g.sqrt(n2);
                    let inv = self.g.powi(len, -1);
                    self.g.vscale(inv, n)
                } else {
                    n
                }
            }
        }
    }

    fn values<const N: usize>(&mut self, v: [ValueRef; N]) -> [Id; N] {
        v.map(|x| self.value(x))
    }

    fn inertia(&mut self, inertia: Inertia) -> Mat3 {
        match inertia {
            Inertia::Diag(d) => {
                let [a, b, c] = self.values(d);
                let z = self.g.zero();
                [[a, z, z], [z, b, z], [z, z, c]]
            }
            Inertia::Full(f) => {
                let [i11, i22, i33, i12, i23, i13] = self.values(f);
                [[i11, i12, i13], [i12, i22, i23], [i13, i23, i33]]
            }
        }
    }

    fn cross(&mut self, a: Vec3, b: Vec3) -> Vec3 {
        self.g.cross(a, b)
    }

    fn add(&mut self, a: Vec3, b: Vec3) -> Vec3 {
        self.g.vadd(a, b)
    }

    /// `omega x (omega x r)`.
    fn centripetal(&mut self, omega: Vec3, r: Vec3) -> Vec3 {
        let w_r = self.cross(omega, r);
        self.cross(omega, w_r)
    }

    /// Components in frame `to` of a vector given in frame `from`.
    fn in_frame(&mut self, from: FrameId, v: Vec3, to: FrameId) -> Vec3 {
        self.frames
            .express(&mut self.g, Vector { frame: from, c: v }, to)
            .c
    }

    fn child_components(&mut self, frame: FrameId, parent: FrameId, v: Vec3) -> Vec3 {
        self.frames
            .express(
                &mut self.g,
                Vector {
                    frame: parent,
                    c: v,
                },
                frame,
            )
            .c
    }

    fn root_state(&mut self, a: FrameId, omega_na: Vec3) -> State {
        let m = self.model;
        let name = m.bodies[m.root_body].name.clone();
        match m.root {
            Root::Floating {
                orientation,
                angular,
                linear,
                ..
            } => {
                let e = orientation.map(|i| self.q[i]);
                let frame = self.frames.add(&name, a, Rotation::Quaternion(e));
                let w = angular.map(|i| self.u[i]);
                let v = linear.map(|i| self.u[i]);
                // omega^{n b} = Omega a_k + omega^{a b}; since a_k is fixed in a, its b-frame
                // components change at -omega^{a b} x a_k, so the remainder of alpha^{n b} is
                // Omega a_k x omega^{a b}.
                let omega_b = self.child_components(frame, a, omega_na);
                let omega = self.add(w, omega_b);
                let alpha = self.cross(omega_b, w);
                // d^n/dt v = (u5', u6', u7') + omega^{n b} x v.
                let accel = self.cross(omega, v);
                let position = self.g.vec_zero();
                State {
                    frame,
                    omega,
                    alpha,
                    velocity: v,
                    accel,
                    position,
                }
            }
            Root::Fixed => {
                let frame = self.frames.add(&name, a, Rotation::Identity);
                let zero = self.g.vec_zero();
                State {
                    frame,
                    omega: omega_na,
                    alpha: zero,
                    velocity: zero,
                    accel: zero,
                    position: zero,
                }
            }
        }
    }

    /// The child of joint `joint`. Frames: the parent's, the joint frame J fixed in it
    /// (`frame`), the moving frame J' (turned by the joint), the child's (`child_frame`,
    /// fixed in J'); the identity rotations of undeclared mountings cost nothing.
    fn child_state(&mut self, joint: usize, parent: State, root_frame: FrameId) -> State {
        let m = self.model;
        let j = &m.joints[joint];
        let name = m.bodies[j.child].name.clone();
        let s = self.values(j.at);
        let to_child = self.values(j.to_child);
        let mount = self.mount(j.frame.as_ref());
        let joint_frame = self.frames.add(&format!("{name}.J"), parent.frame, mount);
        // The motion of J' relative to J; the axis (J components, the same in J'); the joint
        // rate vector (J' components for a rotation, J components for a slide); the slide.
        let (motion, rate, displacement) = match j.kind {
            JointKind::Revolute {
                axis,
                coordinate,
                speed,
            } => {
                let q = self.q[coordinate];
                let rotation = match axis {
                    JointAxis::Index(k) => Rotation::about_axis(&mut self.g, k, q),
                    JointAxis::Vector { .. } => {
                        let n = self.joint_axis(axis);
                        Rotation::about_vector(&mut self.g, n, q)
                    }
                };
                let n = self.joint_axis(axis);
                (rotation, Some(self.g.vscale(self.u[speed], n)), None)
            }
            JointKind::Prismatic {
                axis,
                coordinate,
                speed,
            } => {
                let n = self.joint_axis(axis);
                let rate = self.g.vscale(self.u[speed], n);
                let d = self.g.vscale(self.q[coordinate], n);
                (Rotation::Identity, Some(rate), Some(d))
            }
            JointKind::Spherical {
                orientation,
                angular,
            } => {
                let e = orientation.map(|i| self.q[i]);
                let rotation = Rotation::euler_parameters(&mut self.g, e);
                (rotation, Some(angular.map(|i| self.u[i])), None)
            }
            JointKind::Weld => (Rotation::Identity, None, None),
        };
        let moving = self.frames.add(&format!("{name}.J'"), joint_frame, motion);
        let child_mount = self.mount(j.child_frame.as_ref());
        let frame = self.frames.add(&name, moving, child_mount);
        let rotates = matches!(
            j.kind,
            JointKind::Revolute { .. } | JointKind::Spherical { .. }
        );
        let slide_rate = match (rate, displacement) {
            (Some(r), Some(_)) => Some(self.in_frame(joint_frame, r, parent.frame)),
            _ => None,
        };

        // Joint point relative to the parent's center of mass, parent frame.
        let r_j = match displacement {
            Some(d) => {
                let d = self.in_frame(joint_frame, d, parent.frame);
                self.add(s, d)
            }
            None => s,
        };

        // Angular velocity and angular acceleration remainder, in J', then the child frame.
        let omega_p = self.child_components(moving, parent.frame, parent.omega);
        let alpha_p = self.child_components(moving, parent.frame, parent.alpha);
        let (omega, alpha) = match rate {
            Some(rate) if rotates => {
                let omega = self.add(omega_p, rate);
                let gyro = self.cross(omega_p, rate);
                (omega, self.add(alpha_p, gyro))
            }
            _ => (omega_p, alpha_p),
        };
        let omega = self.in_frame(moving, omega, frame);
        let alpha = self.in_frame(moving, alpha, frame);

        // Joint point velocity and acceleration remainder: the parent's terms are formed in the
        // parent frame and added in the root frame, where the root's speeds are unit vectors.
        let mut dv = self.cross(parent.omega, r_j);
        let a_r = self.cross(parent.alpha, r_j);
        let cent = self.centripetal(parent.omega, r_j);
        let mut da = self.add(a_r, cent);
        if let Some(slide) = slide_rate {
            dv = self.add(dv, slide);
            let coriolis = self.cross(parent.omega, slide);
            let two = self.g.int(2);
            let coriolis = self.g.vscale(two, coriolis);
            da = self.add(da, coriolis);
        }
        let dv = self.in_frame(parent.frame, dv, root_frame);
        let da = self.in_frame(parent.frame, da, root_frame);
        let v_j = self.add(parent.velocity, dv);
        let a_j = self.add(parent.accel, da);

        // Child center of mass: child-frame terms, then into the root frame.
        let w_j = self.cross(omega, to_child);
        let al_j = self.cross(alpha, to_child);
        let cent = self.centripetal(omega, to_child);
        let ac = self.add(al_j, cent);
        let w_j = self.in_frame(frame, w_j, root_frame);
        let ac = self.in_frame(frame, ac, root_frame);
        let velocity = self.add(v_j, w_j);
        let accel = self.add(a_j, ac);

        // Position relative to the root's center of mass, root frame.
        let r_j_root = self
            .frames
            .express(
                &mut self.g,
                Vector {
                    frame: parent.frame,
                    c: r_j,
                },
                root_frame,
            )
            .c;
        let j_root = self
            .frames
            .express(&mut self.g, Vector { frame, c: to_child }, root_frame)
            .c;
        let position = self.add(parent.position, r_j_root);
        let position = self.add(position, j_root);
        State {
            frame,
            omega,
            alpha,
            velocity,
            accel,
            position,
        }
    }
}

/// Euler-parameter rates from the angular speeds in the turning frame's own components
/// (docs/MODEL.md §3, paper eqs. 11-13): e1' = (w1 e4 - w2 e3 + w3 e2) / 2, ...
fn euler_parameter_rates(g: &mut Graph, e: [Id; 4], w: Vec3) -> [Id; 4] {
    let [e1, e2, e3, e4] = e;
    let [w1, w2, w3] = w;
    let half = Rational::new(1, 2);
    let mut kde = |terms: [(Id, Id, i128); 3]| {
        let prods: Vec<(Id, Rational)> = terms
            .iter()
            .map(|&(w, e, s)| (g.mul(w, e), half.mul(Rational::integer(s))))
            .collect();
        g.linear_combination(&prods)
    };
    [
        kde([(w1, e4, 1), (w2, e3, -1), (w3, e2, 1)]),
        kde([(w1, e3, 1), (w2, e4, 1), (w3, e1, -1)]),
        kde([(w1, e2, -1), (w2, e1, 1), (w3, e4, 1)]),
        kde([(w1, e1, -1), (w2, e2, -1), (w3, e3, -1)]),
    ]
}

/// An internal inconsistency (never a user error: analysis guarantees a valid tree).
#[derive(Debug)]
pub struct DerivationError(pub String);

/// Partial velocities and partial angular velocities of every body: `[body][speed]`, each a
/// vector in the root frame (velocities) and the body's frame (angular velocities).
type Partials = (Vec<Vec<Vec3>>, Vec<Vec<Vec3>>);

impl Builder<'_> {
    /// omega^{n a}, a-frame components.
    fn frame_rate(&mut self) -> Vec3 {
        match self.model.reference {
            Reference::Inertial => self.g.vec_zero(),
            Reference::Rotating { axis, rate } => {
                let rate = self.value(rate);
                let e = self.g.unit(axis);
                self.g.vscale(rate, e)
            }
        }
    }

    /// Kinematics of every body, body by body out from the root.
    fn body_states(&mut self, a: FrameId, omega_na: Vec3) -> Result<Vec<State>, DerivationError> {
        let model = self.model;
        let mut states: Vec<Option<State>> = vec![None; model.bodies.len()];
        let root = self.root_state(a, omega_na);
        let root_frame = root.frame;
        states[model.root_body] = Some(root);
        for &body in &model.order[1..] {
            let joint = model.parent_joint[body]
                .ok_or_else(|| DerivationError(format!("body {body} has no parent")))?;
            let parent = states[model.joints[joint].parent].ok_or_else(|| {
                DerivationError("tree order puts a child before its parent".into())
            })?;
            states[body] = Some(self.child_state(joint, parent, root_frame));
        }
        Ok(states
            .into_iter()
            .map(|s| s.expect("every body reached"))
            .collect())
    }

    /// Partial velocities: the exact coefficients of the speeds.
    fn partials(&mut self, states: &[State]) -> Result<Partials, DerivationError> {
        let nu = self.model.u_names.len();
        let speeds: Vec<Symbol> = (0..nu).map(|i| Symbol::new(SymbolKind::Speed, i)).collect();
        let mut pv = Vec::with_capacity(states.len());
        let mut pw = Vec::with_capacity(states.len());
        for s in states {
            let mut v_k = vec![self.g.vec_zero(); nu];
            let mut w_k = vec![self.g.vec_zero(); nu];
            for c in 0..3 {
                let (vc, _) = self
                    .g
                    .linear_in(s.velocity[c], &speeds)
                    .map_err(not_linear)?;
                let (wc, _) = self.g.linear_in(s.omega[c], &speeds).map_err(not_linear)?;
                for k in 0..nu {
                    v_k[k][c] = vc[k];
                    w_k[k][c] = wc[k];
                }
            }
            pv.push(v_k);
            pw.push(w_k);
        }
        Ok((pv, pw))
    }

    /// `A_kl = sum_i m_i v_ik . v_il + w_ik . I_i . w_il`, symmetric.
    fn mass_matrix(
        &mut self,
        (pv, pw): &Partials,
        masses: &[Id],
        inertias: &[Mat3],
    ) -> Vec<Vec<Id>> {
        let g = &mut self.g;
        let nu = self.model.u_names.len();
        let mut a = vec![vec![g.zero(); nu]; nu];
        for k in 0..nu {
            for l in k..nu {
                let mut parts = Vec::new();
                for i in 0..masses.len() {
                    let vv = g.dot(pv[i][k], pv[i][l]);
                    parts.push(g.mul(masses[i], vv));
                    let iw = g.mat_vec(&inertias[i], pw[i][l]);
                    parts.push(g.dot(pw[i][k], iw));
                }
                let s = g.sum(&parts);
                a[k][l] = s;
                a[l][k] = s;
            }
        }
        a
    }

    /// `w_k = sum_i v_ik . (F_i - m_i a_i) + w_ik . (M_i - I_i alpha_i - omega_i x I_i omega_i)`,
    /// with the loads as input symbols in each body's frame.
    fn forcing(
        &mut self,
        states: &[State],
        (pv, pw): &Partials,
        masses: &[Id],
        inertias: &[Mat3],
        root_frame: FrameId,
    ) -> Vec<Id> {
        let model = self.model;
        let g = &mut self.g;
        let mut force_minus_inertia = Vec::with_capacity(states.len());
        let mut torque_minus_inertia = Vec::with_capacity(states.len());
        for (i, s) in states.iter().enumerate() {
            let f: Vec3 = std::array::from_fn(|c| {
                let name = format!("F_{}_{}", model.bodies[i].name, c + 1);
                g.symbol(load_symbol(i, c), &name)
            });
            let m: Vec3 = std::array::from_fn(|c| {
                let name = format!("M_{}_{}", model.bodies[i].name, c + 1);
                g.symbol(load_symbol(i, c + 3), &name)
            });
            let f_root = self
                .frames
                .express(
                    g,
                    Vector {
                        frame: s.frame,
                        c: f,
                    },
                    root_frame,
                )
                .c;
            let ma = g.vscale(masses[i], s.accel);
            force_minus_inertia.push(g.vsub(f_root, ma));
            let i_alpha = g.mat_vec(&inertias[i], s.alpha);
            let i_omega = g.mat_vec(&inertias[i], s.omega);
            let gyro = g.cross(s.omega, i_omega);
            let t = g.vsub(m, i_alpha);
            torque_minus_inertia.push(g.vsub(t, gyro));
        }
        (0..model.u_names.len())
            .map(|k| {
                let mut parts = Vec::new();
                for i in 0..states.len() {
                    parts.push(g.dot(pv[i][k], force_minus_inertia[i]));
                    parts.push(g.dot(pw[i][k], torque_minus_inertia[i]));
                }
                g.sum(&parts)
            })
            .collect()
    }

    /// The system's center of mass relative to the root's (root frame) and 1 / total mass.
    fn center_of_mass(&mut self, states: &[State], masses: &[Id]) -> (Vec3, Id) {
        let g = &mut self.g;
        let total_mass = g.sum(masses);
        let weighted: Vec<Vec3> = (0..states.len())
            .map(|i| g.vscale(masses[i], states[i].position))
            .collect();
        let mut com = g.vec_zero();
        for w in weighted {
            com = g.vadd(com, w);
        }
        let inv_mass = g.powi(total_mass, -1);
        (g.vscale(inv_mass, com), inv_mass)
    }

    /// Kinematic differential equations q' = f(q, u), and delta (a components) for a floating
    /// root.
    fn kinematic_equations(
        &mut self,
        states: &[State],
        masses: &[Id],
        inv_mass: Id,
        frames: (FrameId, FrameId),
        omega_na: Vec3,
    ) -> (Vec<Id>, Option<Vec3>) {
        let (a, root_frame) = frames;
        let model = self.model;
        let g = &mut self.g;
        let mut qdot = vec![g.zero(); model.q_names.len()];
        let mut position_a = None;
        if let Root::Floating {
            orientation,
            angular,
            position,
            ..
        } = model.root
        {
            let e = orientation.map(|i| self.q[i]);
            let w = angular.map(|i| self.u[i]);
            let rates = euler_parameter_rates(g, e, w);
            for (k, r) in orientation.iter().zip(rates) {
                qdot[*k] = r;
            }
            // d^a/dt delta = C_ab v^{G*/O} - omega^{n a} x delta, v^{G*/O} = sum m_i v_i / m_t.
            let mut v_g = g.vec_zero();
            for (i, s) in states.iter().enumerate() {
                let mv = g.vscale(masses[i], s.velocity);
                v_g = g.vadd(v_g, mv);
            }
            let v_g = g.vscale(inv_mass, v_g);
            let v_g_a = self
                .frames
                .express(
                    g,
                    Vector {
                        frame: root_frame,
                        c: v_g,
                    },
                    a,
                )
                .c;
            let delta = position.map(|i| self.q[i]);
            let transport = g.cross(omega_na, delta);
            let rate = g.vsub(v_g_a, transport);
            for c in 0..3 {
                qdot[position[c]] = rate[c];
            }
            position_a = Some(delta);
        }
        for j in &model.joints {
            if let Some((coordinate, speed)) = j.kind.single_axis() {
                qdot[coordinate] = self.u[speed];
            }
            if let JointKind::Spherical {
                orientation,
                angular,
            } = j.kind
            {
                let e = orientation.map(|i| self.q[i]);
                let w = angular.map(|i| self.u[i]);
                let rates = euler_parameter_rates(&mut self.g, e, w);
                for (k, r) in orientation.iter().zip(rates) {
                    qdot[*k] = r;
                }
            }
        }
        (qdot, position_a)
    }

    /// Adds each joint's spring, damper and actuator to the forcing of its speed:
    /// `-k (q - rest) - c u + T`. The joint's speed is its coordinate's rate and its partial
    /// (angular) velocity is the joint axis on the child less the same on the parent, so the
    /// generalized active force of an internal torque (or force) pair `T` along the axis is
    /// exactly `T` (docs/MODEL.md §4).
    ///
    /// Returns the springs' potential energy.
    fn joint_forces(&mut self, forcing: &mut [Id]) -> Id {
        let model = self.model;
        let mut energy = Vec::new();
        for j in &model.joints {
            let Some((coordinate, speed)) = j.kind.single_axis() else {
                continue;
            };
            let f = j.forces;
            let mut parts = vec![forcing[speed]];
            if let Some(k) = f.spring {
                let k = self.value(k);
                let rest = self.value(f.rest);
                let stretch = self.g.sub(self.q[coordinate], rest);
                let p = self.g.mul(k, stretch);
                parts.push(self.g.neg(p));
                let e = self.g.mul(p, stretch);
                energy.push(self.g.scale(e, Rational::new(1, 2)));
            }
            if let Some(c) = f.damper {
                let c = self.value(c);
                let p = self.g.mul(c, self.u[speed]);
                parts.push(self.g.neg(p));
            }
            if let Some(a) = f.actuator {
                let name = format!("T_{}", model.actuators[a]);
                let input = self.g.symbol(actuator_symbol(model.bodies.len(), a), &name);
                parts.push(input);
            }
            forcing[speed] = self.g.sum(&parts);
        }
        self.g.sum(&energy)
    }

    /// What the loads need of each body (docs/MODEL.md §4).
    fn load_kinematics(
        &mut self,
        states: &[State],
        com: Vec3,
        position_a: Option<Vec3>,
        (a, root_frame): (FrameId, FrameId),
    ) -> Vec<BodyKinematics> {
        let g = &mut self.g;
        let mut kinematics = Vec::with_capacity(states.len());
        for s in states {
            let rel = match position_a {
                // r^{i*/O} = delta + r^{i*/G*}
                Some(_) => g.vsub(s.position, com),
                // Fixed root: its center of mass is O.
                None => s.position,
            };
            // By the matrix: the body's direction cosines below share its entries.
            let rel_a = self
                .frames
                .express_by(
                    g,
                    Vector {
                        frame: root_frame,
                        c: rel,
                    },
                    a,
                    true,
                )
                .c;
            let position = match position_a {
                Some(delta) => g.vadd(delta, rel_a),
                None => rel_a,
            };
            let dcm = self.frames.dcm(g, a, s.frame);
            let velocity = self
                .frames
                .express(
                    g,
                    Vector {
                        frame: root_frame,
                        c: s.velocity,
                    },
                    s.frame,
                )
                .c;
            kinematics.push(BodyKinematics {
                position,
                dcm,
                angular_velocity: s.omega,
                velocity,
            });
        }
        kinematics
    }
}

/// Derives Kane's equations for a checked model: body kinematics out from the root, partial
/// velocities, A and w, the kinematic equations, the loads' kinematics, and the LDL^T solve.
pub fn derive(model: &Model) -> Result<Equations, DerivationError> {
    let mut g = Graph::new();
    let q: Vec<Id> = model
        .q_names
        .iter()
        .enumerate()
        .map(|(i, n)| g.symbol(Symbol::new(SymbolKind::Coordinate, i), n))
        .collect();
    let u: Vec<Id> = model
        .u_names
        .iter()
        .enumerate()
        .map(|(i, n)| g.symbol(Symbol::new(SymbolKind::Speed, i), n))
        .collect();
    let mut b = Builder {
        model,
        g,
        frames: FrameTree::new(),
        q,
        u,
    };
    let a = b.frames.add_root("a");
    let omega_na = b.frame_rate();
    let states = b.body_states(a, omega_na)?;
    let root_frame = states[model.root_body].frame;
    let masses: Vec<Id> = model.bodies.iter().map(|body| b.value(body.mass)).collect();
    let inertias: Vec<Mat3> = model
        .bodies
        .iter()
        .map(|body| b.inertia(body.inertia))
        .collect();
    let partials = b.partials(&states)?;
    let mass_matrix = b.mass_matrix(&partials, &masses, &inertias);
    let mut forcing = b.forcing(&states, &partials, &masses, &inertias, root_frame);
    let spring_energy = b.joint_forces(&mut forcing);
    let (com, inv_mass) = b.center_of_mass(&states, &masses);
    let (qdot, position_a) =
        b.kinematic_equations(&states, &masses, inv_mass, (a, root_frame), omega_na);
    let kinematics = b.load_kinematics(&states, com, position_a, (a, root_frame));
    let udot = ldlt_solve(&mut b.g, &mass_matrix, &forcing);
    let (pv, pw) = partials;
    let mut eq = Equations {
        graph: b.g,
        qdot,
        mass_matrix,
        forcing,
        udot,
        kinematics,
        masses,
        inertias,
        partial_velocities: pv,
        partial_angular_velocities: pw,
        actuators: model.actuators.len(),
        spring_energy,
    };
    crate::factor::factor_equations(&mut eq);
    crate::distribute::distribute_pivots(&mut eq);
    Ok(eq)
}

fn not_linear(e: crate::expr::NotLinear) -> DerivationError {
    DerivationError(format!("a velocity is not linear in speed {:?}", e.speed))
}
