//! The model language of `#[kane_model]`: syntax, declarations, and the analysed [`Model`].

pub mod analyse;
pub mod declare;
pub use kane_names as suggest;
pub mod syntax;

use syn::Ident;

use crate::expr::Rational;

/// A parameter (index into [`Model::params`]), an exact literal, or a constant folded at
/// compile time that no rational holds exactly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ValueRef {
    /// A parameter: index into [`Model::params`].
    Param(usize),
    /// An exact numeric literal.
    Number(Rational),
    /// A constant computed from literals (the cosine of a literal angle, a component of a
    /// normalised literal axis): index into [`Model::constants`].
    Constant(usize),
}

/// One turn of a mounting rotation: about a frame axis by an angle.
#[derive(Clone, Copy, Debug)]
pub enum Turn {
    /// By a parameter angle (rad): cos and sin are evaluated at run time.
    Param {
        /// The axis, 0-based, of the frame before the turn.
        axis: usize,
        /// The angle: index into [`Model::params`] (rad).
        angle: usize,
    },
    /// By a literal angle, folded: its cosine and sine, exact for multiples of 90 degrees.
    Fixed {
        /// The axis, 0-based, of the frame before the turn.
        axis: usize,
        /// cos(angle).
        cos: ValueRef,
        /// sin(angle).
        sin: ValueRef,
    },
}

/// A constant orientation `C_from_to` from `frame = ..` or `child_frame = ..`: successive
/// body-fixed turns, `C = R_a1(x1) R_a2(x2) ...` (docs/MODEL.md §2).
#[derive(Clone, Debug)]
pub enum Mount {
    /// Every angle a literal: the product folded into one matrix at compile time, row-major.
    Matrix(Box<[[ValueRef; 3]; 3]>),
    /// Some angle a parameter: the turns, multiplied out symbolically.
    Turns(Vec<Turn>),
}

/// The axis of a revolute or prismatic joint, in its joint frame.
#[derive(Clone, Copy, Debug)]
pub enum JointAxis {
    /// `axis = 1 | 2 | 3`: a frame axis, 0-based.
    Index(usize),
    /// `axis = [x, y, z]`: a unit vector (literal components are normalised at compile
    /// time; `normalize` when some component is a parameter, normalised at run time).
    Vector {
        /// The components in the joint frame.
        n: [ValueRef; 3],
        /// Whether the generated code divides by |n| (some component is a parameter).
        normalize: bool,
    },
}

/// A linear spring and damper on a revolute or prismatic joint's coordinate:
/// generalized force `-k (q - rest) - c u` on the joint's speed.
#[derive(Clone, Copy, Debug)]
pub struct JointForces {
    /// `spring = k` (N m/rad or N/m); `None` for no spring.
    pub spring: Option<ValueRef>,
    /// `rest = q0`, the spring's rest angle (rad) or length (m); 0 when not given.
    pub rest: ValueRef,
    /// `damper = c` (N m s/rad or N s/m); `None` for no damper.
    pub damper: Option<ValueRef>,
    /// `actuator = name`: index into [`Model::actuators`] of the joint's run-time input.
    pub actuator: Option<usize>,
}

/// A body's inertia about its center of mass in its own frame (kg m^2), from
/// `inertia = diag(..)` or `inertia = full(..)`.
#[derive(Clone, Copy, Debug)]
pub enum Inertia {
    /// `diag(I1, I2, I3)`: principal moments (kg m^2) about the center of mass, body-frame axes.
    Diag([ValueRef; 3]),
    /// `full(I11, I22, I33, I12, I23, I13)`: entries of the inertia matrix about the center of
    /// mass, body-frame axes (kg m^2; I12 = -∫ x y dm).
    Full([ValueRef; 6]),
}

/// A body, from `body(Name, mass = v, inertia = ..)`.
#[derive(Clone, Debug)]
pub struct Body {
    /// The body's name as declared (also its frame's name).
    pub name: String,
    /// `mass = v`: the body's mass (kg).
    pub mass: ValueRef,
    /// Inertia about the center of mass, body-frame axes (kg m^2).
    pub inertia: Inertia,
}

/// How a joint places its child relative to its parent (docs/MODEL.md §2).
#[derive(Clone, Copy, Debug)]
pub enum JointKind {
    /// `revolute(P -> C, ..)`: child turned by coordinate `coordinate` (rad) about the axis
    /// `axis` of the joint frame; its rate is speed `speed`.
    Revolute {
        /// The axis, in the joint frame.
        axis: JointAxis,
        /// The joint angle: index into q (rad).
        coordinate: usize,
        /// The joint rate: index into u (rad/s).
        speed: usize,
    },
    /// `prismatic(P -> C, ..)`: joint point displaced by coordinate `coordinate` (m) from `at`
    /// along parent axis `axis`; the child's frame stays parallel to the parent's.
    Prismatic {
        /// The joint-frame axis the joint point slides along.
        axis: JointAxis,
        /// The joint displacement: index into q (m).
        coordinate: usize,
        /// The joint rate: index into u (m/s).
        speed: usize,
    },
    /// `spherical(P -> C, ..)`: the child turns freely about the joint point.
    Spherical {
        /// Euler parameters of the child's frame relative to the joint frame: indices into q
        /// (scalar last).
        orientation: [usize; 4],
        /// omega of the child relative to the parent, child-frame components: indices into u
        /// (rad/s).
        angular: [usize; 3],
    },
    /// `weld(..)`: the child is fixed to the parent; no coordinate or speed.
    Weld,
}

impl JointKind {
    /// A revolute or prismatic joint's coordinate (index into q) and speed (index into u), the
    /// slots its spring, damper and actuator act on; `None` for the others.
    pub fn single_axis(&self) -> Option<(usize, usize)> {
        match *self {
            JointKind::Revolute {
                coordinate, speed, ..
            }
            | JointKind::Prismatic {
                coordinate, speed, ..
            } => Some((coordinate, speed)),
            _ => None,
        }
    }
}

/// A joint between two bodies, from `joint(kind(Parent -> Child, ..))`.
#[derive(Clone, Debug)]
pub struct Joint {
    /// The kind of joint, with its axis, coordinate and speed.
    pub kind: JointKind,
    /// The parent body: index into [`Model::bodies`].
    pub parent: usize,
    /// The child body: index into [`Model::bodies`].
    pub child: usize,
    /// `at = [..]`: joint point relative to the parent's center of mass, parent frame (m).
    pub at: [ValueRef; 3],
    /// `to_child = [..]`: child's center of mass relative to the joint point, child frame (m).
    pub to_child: [ValueRef; 3],
    /// `frame = ..`: the joint frame J relative to the parent's, `C_PJ`; `None`: parallel.
    pub frame: Option<Mount>,
    /// `child_frame = ..`: the child's frame relative to the joint's moving frame; `None`:
    /// parallel.
    pub child_frame: Option<Mount>,
    /// Spring, damper and actuator (revolute and prismatic joints only).
    pub forces: JointForces,
}

/// The reference frame `a` and its motion relative to the inertial frame `n`, from
/// `reference = ..` (docs/MODEL.md §2).
#[derive(Clone, Copy, Debug)]
pub enum Reference {
    /// `a` is inertial (`reference = inertial`, or no `reference`).
    Inertial,
    /// `reference = rotating(axis = k, rate = v)`: the reference frame turns at the constant rate
    /// `rate` (rad/s) about its axis `axis` (0-based) relative to inertial space.
    Rotating {
        /// The axis of `a` it turns about, 0-based.
        axis: usize,
        /// The rate (rad/s), a parameter or a literal.
        rate: ValueRef,
    },
}

/// How the root body moves relative to `a`, from `root = ..`.
#[derive(Clone, Copy, Debug)]
pub enum Root {
    /// `root = floating(B, ..)`: indices into q (orientation, position) and u (angular,
    /// linear), docs/MODEL.md §4.
    Floating {
        /// The Euler parameters `(e1, e2, e3, e4)` of the root's frame relative to `a`: indices
        /// into q (dimensionless, `e4` the scalar part, docs/MODEL.md §3).
        orientation: [usize; 4],
        /// omega^{a b} in root-body components: indices into u (rad/s).
        angular: [usize; 3],
        /// d^n/dt r^{B*/O} in root-body components: indices into u (m/s).
        linear: [usize; 3],
        /// r^{G*/O}, the system center of mass relative to O in `a` components: indices into q (m).
        position: [usize; 3],
    },
    /// `root = fixed(B)`: the root is fixed in `a`, its center of mass at O; it has no coordinates
    /// or speeds of its own.
    Fixed,
}

/// A checked model: a tree of bodies, every name resolved.
#[derive(Clone, Debug)]
pub struct Model {
    /// The struct's name.
    pub ident: Ident,
    /// Every named field of the struct (parameters and `#[kane(skip)]` fields), in order.
    pub fields: Vec<Ident>,
    /// Parameter fields in declaration order.
    pub params: Vec<Ident>,
    /// Parameters (indices into `params`) that no declaration uses; the macro warns about them.
    pub unused_params: Vec<usize>,
    /// The frame `a` and its motion.
    pub reference: Reference,
    /// The root body: index into [`Model::bodies`].
    pub root_body: usize,
    /// How the root moves: its coordinates and speeds in q and u.
    pub root: Root,
    /// The bodies in declaration order.
    pub bodies: Vec<Body>,
    /// The joints that fit the tree, in declaration order.
    pub joints: Vec<Joint>,
    /// For each body, the joint whose child it is (`None` for the root).
    pub parent_joint: Vec<Option<usize>>,
    /// Bodies with parents before children, the root first.
    pub order: Vec<usize>,
    /// Names of the generalized coordinates in q order: orientation, joint coordinates in
    /// declaration order, position.
    pub q_names: Vec<String>,
    /// Names of the generalized speeds in u order: angular, joint speeds in declaration order,
    /// linear.
    pub u_names: Vec<String>,
    /// Constants folded from literals ([`ValueRef::Constant`]).
    pub constants: Vec<f64>,
    /// Names of the joint actuator inputs, in declaration order.
    pub actuators: Vec<String>,
    /// Whether `derivatives_with_jacobian` is derived symbolically (the default) or, with
    /// `jacobian = false`, taken by central differences at run time.
    pub symbolic_jacobian: bool,
}
