//! Stage 2 of the macro: give meaning to the attribute's syntax, construct by construct
//! (reference, root, body, joint). Names are not resolved here; that is [`super::analyse`].
//!
//! One mistake, one error: a construct with a broken part is still declared, with a
//! placeholder for that part, so the rest of the model is checked against what the user meant
//! (a body whose `mass` is missing still exists for the joints that name it). A misspelt key
//! or keyword close to a known one is reported with the suggestion and then read as it.

use proc_macro2::Span;
use syn::Ident;

use super::suggest;
use super::syntax::{Arg, Attribute, Term};
use crate::ctxt::Ctxt;
use crate::expr::Rational;

/// A numeric value in a declaration: a parameter (struct field) or a literal.
#[derive(Clone, Debug)]
pub enum Value {
    /// A parameter: an identifier that names an `f64` field of the struct (resolved in
    /// [`super::analyse`]).
    Param(Ident),
    /// A numeric literal such as `0.0` or `-1.5e-2`, kept exact, with its span.
    Number(Rational, Span),
    /// Placeholder for a value whose mistake is already reported.
    Error,
}

/// A body axis 1, 2 or 3, stored 0-based.
#[derive(Clone, Copy, Debug)]
pub struct Axis {
    /// The axis, 0-based: 0, 1, 2 for the written `1`, `2`, `3`.
    pub index: usize,
    /// Where the axis is written, for errors.
    pub span: Span,
}

/// The `reference = ..` argument: the frame `a` and how it moves relative to inertial space
/// (docs/MODEL.md §2). `ReferenceDecl::Inertial` when the argument is absent.
#[derive(Debug)]
pub enum ReferenceDecl {
    /// `reference = inertial`: `a` is the inertial frame `n`.
    Inertial,
    /// `reference = rotating(axis = k, rate = v)`: `a` turns at the constant rate `v` (rad/s)
    /// about its axis `k` relative to inertial space, omega^{n a} = v a_k.
    Rotating {
        /// `axis = 1|2|3`: the axis of `a` it turns about.
        axis: Axis,
        /// `rate = v`: the constant rate (rad/s), a parameter or a literal.
        rate: Value,
    },
}

/// The `root = ..` argument: how the root body moves relative to `a` and the reference point O.
// Parsed once per model: the size difference between variants does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
pub enum RootDecl {
    /// `root = floating(B, orientation = .., angular = [..], linear = [..], position = [..])`:
    /// Euler parameters of the root body relative to the reference frame, body-frame angular
    /// speeds of omega^{a b}, body-frame components of the inertial derivative of the root's
    /// position relative to the reference point, and a-frame components of the system center of
    /// mass relative to that point (docs/MODEL.md §4).
    /// A list is `None` when its mistake is already reported.
    Floating {
        /// The root body's name, the first positional argument of `floating(B, ..)`.
        body: Ident,
        /// `orientation = euler_parameters(e1, e2, e3, e4)`: the names of the four coordinates
        /// (dimensionless, `e4` the scalar part, docs/MODEL.md §3); `euler_parameters` alone means
        /// `e1..e4`.
        orientation: Option<[Ident; 4]>,
        /// `angular = [u1, u2, u3]`: the names of the speeds omega^{a b} in root-body components
        /// (rad/s).
        angular: Option<[Ident; 3]>,
        /// `linear = [u5, u6, u7]`: the names of the speeds d^n/dt r^{B*/O} in root-body components
        /// (m/s).
        linear: Option<[Ident; 3]>,
        /// `position = [g1, g2, g3]`: the names of the coordinates r^{G*/O} in `a` components (m);
        /// `g1, g2, g3` when the key is absent.
        position: Option<[Ident; 3]>,
    },
    /// `root = fixed(B)`: the root body is fixed in the reference frame, its center of mass at
    /// the reference point.
    Fixed {
        /// The root body's name, `B` of `fixed(B)`.
        body: Ident,
    },
}

/// The `inertia = ..` key of `body(..)`: `diag(I1, I2, I3)` or
/// `full(I11, I22, I33, I12, I23, I13)`, in kg m^2.
#[derive(Debug)]
pub enum InertiaDecl {
    /// `diag(I1, I2, I3)`: principal moments about the body's center of mass, in its own frame.
    Diag([Value; 3]),
    /// `full(I11, I22, I33, I12, I23, I13)`: the inertia matrix entries (I12 = -∫ x y dm, minus
    /// the product of inertia), about the center of mass in the body's own frame.
    Full([Value; 6]),
    /// Placeholder for an inertia whose mistake is already reported, with the entries that
    /// could be read (their names are still resolved).
    Broken(Vec<Value>),
}

/// One `body(Name, mass = v, inertia = ..)` declaration.
#[derive(Debug)]
pub struct BodyDecl {
    /// The body's name, the positional argument; it also names the body's frame.
    pub name: Ident,
    /// `mass = v`: the body's mass (kg); [`Value::Error`] if missing or broken.
    pub mass: Value,
    /// `inertia = diag(..) | full(..)`: the inertia about the body's center of mass in its own axes
    /// (kg m^2).
    pub inertia: InertiaDecl,
}

/// The `axis = ..` of a revolute or prismatic joint, in the joint frame.
#[derive(Debug)]
pub enum AxisDecl {
    /// `axis = 1|2|3`.
    Index(Axis),
    /// `axis = [x, y, z]`: a direction (normalised; not zero).
    Vector([Value; 3]),
}

/// An angle of a mounting turn.
#[derive(Debug)]
pub enum AngleDecl {
    /// A parameter or a literal in radians.
    Radians(Value),
    /// `deg(x)`: a literal in degrees.
    Degrees(Rational),
}

/// One `rotate(axis, angle)` of a mounting.
#[derive(Debug)]
pub struct TurnDecl {
    /// The axis of the frame before the turn.
    pub axis: Axis,
    /// The angle, right-handed about it.
    pub angle: AngleDecl,
}

/// `frame = ..` or `child_frame = ..`: `rotate(k, x)` or a list of them, successive
/// body-fixed turns (each about an axis of the frame the previous turns produced).
pub type MountDecl = Vec<TurnDecl>;

/// `spring = k, rest = q0, damper = c, actuator = name` of a revolute or prismatic joint.
#[derive(Debug, Default)]
pub struct JointForcesDecl {
    /// `spring = k`: stiffness (N m/rad or N/m).
    pub spring: Option<Value>,
    /// `rest = q0`: the spring's rest coordinate (rad or m); 0 when absent.
    pub rest: Option<Value>,
    /// `damper = c`: viscous coefficient (N m s/rad or N s/m).
    pub damper: Option<Value>,
    /// `actuator = name`: the name of the joint's run-time input (N m or N).
    pub actuator: Option<Ident>,
}

#[derive(Debug)]
/// A coordinate or speed name is `None` when its mistake is already reported.
pub enum JointKindDecl {
    /// `revolute(P -> C, axis, angle, speed, at, to_child)`: rotation of the child about an axis
    /// fixed in the joint frame and the child's.
    Revolute {
        /// `axis = 1|2|3` or `[x, y, z]`: the axis, in the joint frame.
        axis: AxisDecl,
        /// `angle = name`: the name of the joint coordinate (rad), the child's right-handed turn
        /// about `axis`.
        angle: Option<Ident>,
        /// `speed = name`: the name of the joint speed, the angle's rate (rad/s).
        speed: Option<Ident>,
    },
    /// `prismatic(P -> C, axis, displacement, speed, at, to_child)`: translation of the joint
    /// point along a parent axis; the child keeps the parent's orientation.
    Prismatic {
        /// `axis = 1|2|3` or `[x, y, z]`: the joint-frame axis the joint point slides along.
        axis: AxisDecl,
        /// `displacement = name`: the name of the joint coordinate (m), the joint point's offset
        /// from `at` along `axis`.
        displacement: Option<Ident>,
        /// `speed = name`: the name of the joint speed, the displacement's rate (m/s).
        speed: Option<Ident>,
    },
    /// `spherical(P -> C, orientation, angular, at, to_child)`: the child turns freely about
    /// the joint point.
    Spherical {
        /// `orientation = euler_parameters(f1, f2, f3, f4)`: the child's frame relative to the
        /// joint frame.
        orientation: Option<[Ident; 4]>,
        /// `angular = [w1, w2, w3]`: omega of the child relative to the parent, child-frame
        /// components (rad/s).
        angular: Option<[Ident; 3]>,
    },
    /// `weld(P -> C, at, to_child)`: the child is rigidly attached (with the parent's
    /// orientation unless `frame` or `child_frame` turn it).
    Weld,
    /// Placeholder for a joint of an unknown kind (already reported): only its ends are known,
    /// so the tree is still checked.
    Unknown,
}

/// One `joint(kind(Parent -> Child, ..))` declaration, `kind` one of `revolute`, `prismatic`,
/// `weld`.
#[derive(Debug)]
pub struct JointDecl {
    /// The joint kind's keyword as written (`revolute`, `prismatic`, `weld` or an unknown one), for
    /// errors.
    pub keyword: Ident,
    /// The kind of joint and its keys.
    pub kind: JointKindDecl,
    /// `Parent` of `Parent -> Child`.
    pub parent: Ident,
    /// `Child` of `Parent -> Child`.
    pub child: Ident,
    /// `at = [x, y, z]`: joint point relative to the parent's center of mass, parent-frame
    /// components (m).
    pub at: [Value; 3],
    /// `to_child = [x, y, z]`: child's center of mass relative to the joint point, child-frame
    /// components (m).
    pub to_child: [Value; 3],
    /// `frame = ..`: the joint frame relative to the parent's.
    pub frame: Option<MountDecl>,
    /// `child_frame = ..`: the child's frame relative to the joint's moving frame.
    pub child_frame: Option<MountDecl>,
    /// Spring, damper and actuator.
    pub forces: JointForcesDecl,
}

/// Everything the attribute declares.
#[derive(Debug)]
pub struct Declarations {
    /// `reference = ..`; `inertial` when absent.
    pub reference: ReferenceDecl,
    /// `root = ..`; `None` when it is absent or could not be read (the error is already reported).
    pub root: Option<RootDecl>,
    /// Every `body(..)`, in declaration order.
    pub bodies: Vec<BodyDecl>,
    /// Every `joint(..)`, in declaration order.
    pub joints: Vec<JointDecl>,
    /// `jacobian = false`: no symbolic Jacobian (central differences instead); default true.
    pub jacobian: bool,
}

/// Keyed arguments of one call, checked against the keys that call accepts.
struct Keys<'a> {
    call: &'a Ident,
    meant: String,
    /// What a missing key is reported about, and where (the call itself by default).
    subject: Option<(String, Span)>,
    /// (the known key, the key as written, its value): a close misspelling of a known key that
    /// is not given otherwise stands for it, after its error.
    found: Vec<(&'static str, &'a Ident, &'a Term)>,
    positional: Vec<&'a Term>,
}

impl<'a> Keys<'a> {
    /// The keys of the call `call`, read as `meant` (its name, or the name it is a misspelling
    /// of, for messages).
    fn new(
        cx: &mut Ctxt,
        call: &'a Ident,
        meant: &str,
        args: &'a [Arg],
        known: &[&'static str],
    ) -> Keys<'a> {
        let mut keys = Keys::unchecked(call, meant, args);
        for arg in args {
            let Some(key) = &arg.key else { continue };
            let written = key.to_string();
            if let Some(k) = known.iter().copied().find(|k| *k == written) {
                match keys.found.iter().position(|(f, _, _)| *f == k) {
                    // A misspelling stood for this key; the key itself wins.
                    Some(i) if keys.found[i].1 != k => keys.found[i] = (k, key, &arg.value),
                    Some(_) => cx.error_spanned(key, format!("duplicate `{key}` for `{meant}`")),
                    None => keys.found.push((k, key, &arg.value)),
                }
                continue;
            }
            let hint = if known.is_empty() {
                format!("; `{meant}` takes no keys")
            } else {
                suggest::hint(&written, known, 6, |l| {
                    format!("; expected {}", suggest::either(l))
                })
            };
            cx.error_spanned(key, format!("unknown key `{key}` for `{meant}`{hint}"));
            let meant = suggest::closest(&written, known.iter().copied())
                .and_then(|m| known.iter().copied().find(|k| *k == m));
            if let Some(k) = meant {
                if !keys.found.iter().any(|(f, _, _)| *f == k) {
                    keys.found.push((k, key, &arg.value));
                }
            }
        }
        keys
    }

    /// Only the positional arguments (for a call whose keys are not known).
    fn unchecked(call: &'a Ident, meant: &str, args: &'a [Arg]) -> Keys<'a> {
        Keys {
            call,
            meant: meant.to_string(),
            subject: None,
            found: Vec::new(),
            positional: args
                .iter()
                .filter(|a| a.key.is_none())
                .map(|a| &a.value)
                .collect(),
        }
    }

    fn get(&self, key: &str) -> Option<&'a Term> {
        self.found
            .iter()
            .find(|(k, _, _)| *k == key)
            .map(|(_, _, t)| *t)
    }

    /// Where `key` is written, if it is given.
    fn key(&self, key: &str) -> Option<&'a Ident> {
        self.found
            .iter()
            .find(|(k, _, _)| *k == key)
            .map(|(_, i, _)| *i)
    }

    fn require(&self, cx: &mut Ctxt, key: &str) -> Option<&'a Term> {
        let t = self.get(key);
        if t.is_none() {
            match &self.subject {
                Some((what, span)) => cx.error_at(*span, format!("{what} needs `{key} = ...`")),
                None => {
                    cx.error_spanned(self.call, format!("`{}` needs `{key} = ...`", self.meant))
                }
            }
        }
        t
    }

    /// The positional arguments, which must number exactly `n`.
    fn positional(&self, cx: &mut Ctxt, n: usize, what: &str) -> Option<&[&'a Term]> {
        if self.positional.len() == n {
            Some(&self.positional)
        } else {
            let at = self
                .positional
                .get(n)
                .map_or(self.call.span(), |t| t.span());
            cx.error_at(at, format!("`{}` takes {what} first", self.meant));
            None
        }
    }
}

/// Which of `kinds` the keyword `name` is: itself, or the close one the user meant after
/// reporting the misspelling. `None` (reported) if it is none of them.
fn kind(cx: &mut Ctxt, name: &Ident, kinds: &[&'static str], what: &str) -> Option<&'static str> {
    let written = name.to_string();
    if let Some(k) = kinds.iter().copied().find(|k| *k == written) {
        return Some(k);
    }
    let hint = suggest::hint(&written, kinds, 6, |l| {
        format!("; expected {}", suggest::either(l))
    });
    cx.error_spanned(name, format!("unknown {what} `{name}`{hint}"));
    let meant = suggest::closest(&written, kinds.iter().copied())?;
    kinds.iter().copied().find(|k| *k == meant)
}

fn ident<'a>(cx: &mut Ctxt, term: &'a Term, what: &str) -> Option<&'a Ident> {
    match term {
        Term::Ident(i) => Some(i),
        other => {
            cx.error_at(
                other.span(),
                format!("expected {what}, found {}", other.describe()),
            );
            None
        }
    }
}

fn value(cx: &mut Ctxt, term: &Term) -> Value {
    match term {
        Term::Ident(i) => Value::Param(i.clone()),
        Term::Number { value, span } => Value::Number(*value, *span),
        other => {
            cx.error_at(
                other.span(),
                format!(
                    "expected a parameter name or a number, found {}",
                    other.describe()
                ),
            );
            Value::Error
        }
    }
}

fn list<'a, const N: usize>(cx: &mut Ctxt, term: &'a Term, what: &str) -> Option<[&'a Term; N]> {
    match term {
        Term::List { items, span } => {
            match <[&Term; N]>::try_from(items.iter().collect::<Vec<_>>()) {
                Ok(a) => Some(a),
                Err(_) => {
                    cx.error_at(*span, format!("expected {N} {what}, found {}", items.len()));
                    None
                }
            }
        }
        other => {
            cx.error_at(
                other.span(),
                format!("expected a list of {N} {what}, found {}", other.describe()),
            );
            None
        }
    }
}

fn ident_list<const N: usize>(cx: &mut Ctxt, term: &Term, what: &str) -> Option<[Ident; N]> {
    let items = list::<N>(cx, term, what)?;
    let idents: Vec<Ident> = items
        .iter()
        .filter_map(|t| ident(cx, t, "a name").cloned())
        .collect();
    <[Ident; N]>::try_from(idents).ok()
}

fn value_list<const N: usize>(cx: &mut Ctxt, term: &Term) -> [Value; N] {
    match list::<N>(cx, term, "components") {
        Some(items) => items.map(|t| value(cx, t)),
        None => std::array::from_fn(|_| Value::Error),
    }
}

/// Placeholder for an axis whose mistake is already reported.
fn no_axis(span: Span) -> Axis {
    Axis { index: 2, span }
}

fn axis(cx: &mut Ctxt, term: &Term) -> Axis {
    match term {
        Term::Number { value, span } if value.is_integer() && (1..=3).contains(&value.num()) => {
            Axis {
                index: value.num() as usize - 1,
                span: *span,
            }
        }
        other => {
            cx.error_at(other.span(), "axis must be 1, 2 or 3");
            no_axis(other.span())
        }
    }
}

/// `axis = 1|2|3` or `axis = [x, y, z]` of a joint; a literal zero vector is an error.
fn joint_axis(cx: &mut Ctxt, term: &Term) -> AxisDecl {
    match term {
        Term::List { span, .. } => {
            let v = value_list::<3>(cx, term);
            let zero = v
                .iter()
                .all(|x| matches!(x, Value::Number(r, _) if r.is_zero()));
            if zero {
                cx.error_at(*span, "the axis vector is zero; give a direction");
            }
            AxisDecl::Vector(v)
        }
        Term::Number { .. } => AxisDecl::Index(axis(cx, term)),
        other => {
            cx.error_at(
                other.span(),
                "axis must be 1, 2, 3 or a direction `[x, y, z]`",
            );
            AxisDecl::Index(no_axis(other.span()))
        }
    }
}

/// A mounting turn's angle: a parameter or a number (rad), or `deg(number)`.
fn angle(cx: &mut Ctxt, term: &Term) -> AngleDecl {
    let Term::Call { name, args } = term else {
        return AngleDecl::Radians(value(cx, term));
    };
    if kind(cx, name, &["deg"], "angle unit").is_none() {
        return AngleDecl::Radians(Value::Error);
    }
    let keys = Keys::new(cx, name, "deg", args, &[]);
    match keys.positional(cx, 1, "one number, the angle in degrees") {
        Some([Term::Number { value, .. }]) => AngleDecl::Degrees(*value),
        Some([other]) => {
            cx.error_at(
                other.span(),
                format!(
                    "`deg` takes a number, found {} (parameter angles are in radians)",
                    other.describe()
                ),
            );
            AngleDecl::Radians(Value::Error)
        }
        _ => AngleDecl::Radians(Value::Error),
    }
}

/// `rotate(axis, angle)`; `None` when broken (reported).
fn turn(cx: &mut Ctxt, term: &Term) -> Option<TurnDecl> {
    let (name, args) = call(cx, term, "`rotate(axis, angle)`")?;
    kind(cx, name, &["rotate"], "rotation")?;
    let keys = Keys::new(cx, name, "rotate", args, &[]);
    let pos = keys.positional(cx, 2, "an axis (1, 2 or 3) and an angle")?;
    let axis = axis(cx, pos[0]);
    Some(TurnDecl {
        axis,
        angle: angle(cx, pos[1]),
    })
}

/// `frame = rotate(..)` or `frame = [rotate(..), ..]`; broken turns are left out (reported).
fn mount(cx: &mut Ctxt, term: &Term) -> MountDecl {
    match term {
        Term::List { items, span } => {
            if items.is_empty() {
                cx.error_at(*span, "expected at least one `rotate(axis, angle)`");
            }
            items.iter().filter_map(|t| turn(cx, t)).collect()
        }
        other => turn(cx, other).into_iter().collect(),
    }
}

fn call<'a>(cx: &mut Ctxt, term: &'a Term, what: &str) -> Option<(&'a Ident, &'a [Arg])> {
    match term {
        Term::Call { name, args } => Some((name, args)),
        Term::Ident(name) => Some((name, &[])),
        other => {
            cx.error_at(
                other.span(),
                format!("expected {what}, found {}", other.describe()),
            );
            None
        }
    }
}

/// The reference frame; an inertial placeholder when it cannot be read (reported).
fn reference(cx: &mut Ctxt, term: &Term) -> ReferenceDecl {
    let Some((name, args)) = call(cx, term, "`inertial` or `rotating(axis = .., rate = ..)`")
    else {
        return ReferenceDecl::Inertial;
    };
    match kind(cx, name, &["inertial", "rotating"], "reference frame") {
        Some("rotating") => {
            let keys = Keys::new(cx, name, "rotating", args, &["axis", "rate"]);
            keys.positional(cx, 0, "only `axis = ..` and `rate = ..`");
            let axis = keys
                .require(cx, "axis")
                .map_or(no_axis(name.span()), |t| axis(cx, t));
            let rate = keys
                .require(cx, "rate")
                .map_or(Value::Error, |t| value(cx, t));
            ReferenceDecl::Rotating { axis, rate }
        }
        Some(_) => {
            Keys::new(cx, name, "inertial", args, &[]).positional(cx, 0, "no arguments");
            ReferenceDecl::Inertial
        }
        None => ReferenceDecl::Inertial,
    }
}

fn default_names<const N: usize>(prefix: &str, span: Span) -> [Ident; N] {
    std::array::from_fn(|i| Ident::new(&format!("{prefix}{}", i + 1), span))
}

/// `euler_parameters` or `euler_parameters(e1, e2, e3, e4)`.
fn euler_parameters(cx: &mut Ctxt, term: &Term) -> Option<[Ident; 4]> {
    let (name, args) = call(cx, term, "`euler_parameters`")?;
    kind(cx, name, &["euler_parameters"], "orientation")?;
    if args.is_empty() {
        return Some(default_names::<4>("e", name.span()));
    }
    let mut names = Vec::new();
    let mut ok = true;
    for a in args {
        if let Some(k) = &a.key {
            cx.error_spanned(k, "expected the four Euler parameter names");
            ok = false;
        } else if let Some(i) = ident(cx, &a.value, "a coordinate name") {
            names.push(i.clone());
        } else {
            ok = false;
        }
    }
    if !ok {
        return None;
    }
    let n = names.len();
    match <[Ident; 4]>::try_from(names) {
        Ok(n) => Some(n),
        Err(_) => {
            cx.error_spanned(
                name,
                format!("`euler_parameters` takes four names (e1, e2, e3, e4), found {n}"),
            );
            None
        }
    }
}

fn root(cx: &mut Ctxt, term: &Term) -> Option<RootDecl> {
    let (name, args) = call(cx, term, "`floating(..)` or `fixed(..)`")?;
    match kind(cx, name, &["floating", "fixed"], "root")? {
        "fixed" => {
            let keys = Keys::new(cx, name, "fixed", args, &[]);
            let pos = keys.positional(cx, 1, "the root body's name")?;
            Some(RootDecl::Fixed {
                body: ident(cx, pos[0], "a body name")?.clone(),
            })
        }
        _ => {
            let keys = Keys::new(
                cx,
                name,
                "floating",
                args,
                &["orientation", "angular", "linear", "position"],
            );
            let body = keys
                .positional(cx, 1, "the root body's name")
                .and_then(|p| ident(cx, p[0], "a body name").cloned());
            let orientation = keys
                .require(cx, "orientation")
                .and_then(|t| euler_parameters(cx, t));
            let angular = keys
                .require(cx, "angular")
                .and_then(|t| ident_list::<3>(cx, t, "speed names"));
            let linear = keys
                .require(cx, "linear")
                .and_then(|t| ident_list::<3>(cx, t, "speed names"));
            let position = match keys.get("position") {
                Some(t) => ident_list::<3>(cx, t, "coordinate names"),
                None => Some(default_names::<3>("g", name.span())),
            };
            Some(RootDecl::Floating {
                body: body?,
                orientation,
                angular,
                linear,
                position,
            })
        }
    }
}

fn inertia(cx: &mut Ctxt, term: &Term) -> InertiaDecl {
    let Some((name, args)) = call(cx, term, "`diag(..)` or `full(..)`") else {
        return InertiaDecl::Broken(Vec::new());
    };
    let values: Vec<Value> = args
        .iter()
        .map(|a| {
            if let Some(k) = &a.key {
                cx.error_spanned(k, "inertia entries are positional");
            }
            value(cx, &a.value)
        })
        .collect();
    let n = values.len();
    match kind(cx, name, &["diag", "full"], "inertia") {
        Some("diag") => match <[Value; 3]>::try_from(values) {
            Ok(v) => InertiaDecl::Diag(v),
            Err(values) => {
                cx.error_spanned(
                    name,
                    format!("`diag` takes the three principal moments (I1, I2, I3), found {n}"),
                );
                InertiaDecl::Broken(values)
            }
        },
        Some(_) => match <[Value; 6]>::try_from(values) {
            Ok(v) => InertiaDecl::Full(v),
            Err(values) => {
                cx.error_spanned(
                    name,
                    format!("`full` takes six entries (I11, I22, I33, I12, I23, I13), found {n}"),
                );
                InertiaDecl::Broken(values)
            }
        },
        None => InertiaDecl::Broken(values),
    }
}

/// A body; declared whenever its name can be read, with placeholders for broken keys.
fn body(cx: &mut Ctxt, name: &Ident, args: &[Arg]) -> Option<BodyDecl> {
    let mut keys = Keys::new(cx, name, "body", args, &["mass", "inertia"]);
    let body = keys
        .positional(cx, 1, "the body's name")
        .and_then(|p| ident(cx, p[0], "a body name").cloned());
    if let Some(b) = &body {
        keys.subject = Some((format!("body `{b}`"), b.span()));
    }
    let mass = keys
        .require(cx, "mass")
        .map_or(Value::Error, |t| value(cx, t));
    let inertia = keys
        .require(cx, "inertia")
        .map_or(InertiaDecl::Broken(Vec::new()), |t| inertia(cx, t));
    Some(BodyDecl {
        name: body?,
        mass,
        inertia,
    })
}

/// The keys of each joint kind.
fn joint_keys(kind: &str) -> &'static [&'static str] {
    match kind {
        "revolute" => &[
            "axis",
            "angle",
            "speed",
            "at",
            "to_child",
            "frame",
            "child_frame",
            "spring",
            "rest",
            "damper",
            "actuator",
        ],
        "prismatic" => &[
            "axis",
            "displacement",
            "speed",
            "at",
            "to_child",
            "frame",
            "child_frame",
            "spring",
            "rest",
            "damper",
            "actuator",
        ],
        "spherical" => &["orientation", "angular", "at", "to_child", "frame"],
        _ => &["at", "to_child", "frame", "child_frame"],
    }
}

/// `spring`, `rest`, `damper` and `actuator` of a revolute or prismatic joint.
fn joint_forces(cx: &mut Ctxt, keys: &Keys) -> JointForcesDecl {
    let opt = |cx: &mut Ctxt, key: &str| keys.get(key).map(|t| value(cx, t));
    let forces = JointForcesDecl {
        spring: opt(cx, "spring"),
        rest: opt(cx, "rest"),
        damper: opt(cx, "damper"),
        actuator: keys
            .get("actuator")
            .and_then(|t| ident(cx, t, "an input name").cloned()),
    };
    if let (Some(rest), None) = (keys.key("rest"), &forces.spring) {
        cx.error_spanned(
            rest,
            "`rest` is the rest position of a spring: add `spring = ..`",
        );
    }
    forces
}

/// A joint; declared whenever its ends can be read, with placeholders for broken keys (and
/// for the whole joint when its kind is unknown).
fn joint(cx: &mut Ctxt, name: &Ident, args: &[Arg]) -> Option<JointDecl> {
    let keys = Keys::new(cx, name, "joint", args, &[]);
    let pos = keys.positional(cx, 1, "one joint such as `revolute(A -> B, ..)`")?;
    let (keyword, jargs) = call(
        cx,
        pos[0],
        "`revolute(..)`, `prismatic(..)`, `spherical(..)` or `weld(..)`",
    )?;
    let kinds = ["revolute", "prismatic", "spherical", "weld"];
    let Some(joint_kind) = kind(cx, keyword, &kinds, "joint") else {
        // Unknown kind: its keys mean nothing, but its ends still place the child in the tree.
        let keys = Keys::unchecked(keyword, "joint", jargs);
        let Some(Term::Arrow { from, to }) = keys.positional.first() else {
            return None;
        };
        return Some(JointDecl {
            keyword: keyword.clone(),
            kind: JointKindDecl::Unknown,
            parent: from.clone(),
            child: to.clone(),
            at: std::array::from_fn(|_| Value::Error),
            to_child: std::array::from_fn(|_| Value::Error),
            frame: None,
            child_frame: None,
            forces: JointForcesDecl::default(),
        });
    };
    let mut keys = Keys::new(cx, keyword, joint_kind, jargs, joint_keys(joint_kind));
    let ends = keys
        .positional(cx, 1, "`Parent -> Child`")
        .and_then(|p| match p[0] {
            Term::Arrow { from, to } => Some((from.clone(), to.clone())),
            other => {
                cx.error_at(other.span(), "expected `Parent -> Child`");
                None
            }
        });
    if let Some((from, to)) = &ends {
        keys.subject = Some((format!("joint `{from} -> {to}`"), keyword.span()));
    }
    let keys = keys;
    let offsets = |cx: &mut Ctxt, key: &str| match keys.require(cx, key) {
        Some(t) => value_list::<3>(cx, t),
        None => std::array::from_fn(|_| Value::Error),
    };
    let at = offsets(cx, "at");
    let to_child = offsets(cx, "to_child");
    let frame = keys.get("frame").map(|t| mount(cx, t));
    let child_frame = keys.get("child_frame").map(|t| mount(cx, t));
    let named = |cx: &mut Ctxt, key: &str, what: &str| {
        keys.require(cx, key)
            .and_then(|t| ident(cx, t, what).cloned())
    };
    let axis_of = |cx: &mut Ctxt| {
        keys.require(cx, "axis")
            .map_or(AxisDecl::Index(no_axis(keyword.span())), |t| {
                joint_axis(cx, t)
            })
    };
    let mut forces = JointForcesDecl::default();
    let kind = match joint_kind {
        "revolute" => {
            let kind = JointKindDecl::Revolute {
                axis: axis_of(cx),
                angle: named(cx, "angle", "a coordinate name"),
                speed: named(cx, "speed", "a speed name"),
            };
            forces = joint_forces(cx, &keys);
            kind
        }
        "prismatic" => {
            let kind = JointKindDecl::Prismatic {
                axis: axis_of(cx),
                displacement: named(cx, "displacement", "a coordinate name"),
                speed: named(cx, "speed", "a speed name"),
            };
            forces = joint_forces(cx, &keys);
            kind
        }
        "spherical" => JointKindDecl::Spherical {
            orientation: keys
                .require(cx, "orientation")
                .and_then(|t| euler_parameters(cx, t)),
            angular: keys
                .require(cx, "angular")
                .and_then(|t| ident_list::<3>(cx, t, "speed names")),
        },
        _ => JointKindDecl::Weld,
    };
    let (parent, child) = ends?;
    Some(JointDecl {
        keyword: keyword.clone(),
        kind,
        parent,
        child,
        at,
        to_child,
        frame,
        child_frame,
        forces,
    })
}

const TOP_KEYS: &[&str] = &["reference", "root", "jacobian"];
const TOP_CALLS: &[&str] = &["body", "joint"];
const EXPECTED: &str =
    "expected `reference = ..`, `root = ..`, `jacobian = ..`, `body(..)` or `joint(..)`";

/// Interprets the attribute. Errors go to `cx`; what could be understood is returned.
pub fn declarations(cx: &mut Ctxt, attr: &Attribute) -> Declarations {
    let mut reference_decl: Option<ReferenceDecl> = None;
    let mut root_decl: Option<RootDecl> = None;
    let mut bodies = Vec::new();
    let mut joints = Vec::new();
    let mut seen_reference = false;
    let mut seen_root = false;
    let mut jacobian: Option<bool> = None;
    for arg in &attr.args {
        match (&arg.key, &arg.value) {
            (Some(key), term) => {
                let written = key.to_string();
                let meant = match TOP_KEYS.iter().copied().find(|k| *k == written) {
                    Some(k) => Some(k),
                    None => {
                        let hint = suggest::closest(&written, TOP_KEYS.iter().copied())
                            .map_or(format!("; {EXPECTED}"), |c| {
                                format!("; did you mean `{c}`?")
                            });
                        cx.error_spanned(key, format!("unknown key `{key}`{hint}"));
                        suggest::closest(&written, TOP_KEYS.iter().copied())
                            .and_then(|m| TOP_KEYS.iter().copied().find(|k| *k == m))
                    }
                };
                match meant {
                    Some("reference") => {
                        if std::mem::replace(&mut seen_reference, true) {
                            cx.error_spanned(key, "duplicate `reference`");
                        } else {
                            reference_decl = Some(reference(cx, term));
                        }
                    }
                    Some("jacobian") => {
                        let value = match term {
                            Term::Ident(v) if v == "true" => Some(true),
                            Term::Ident(v) if v == "false" => Some(false),
                            other => {
                                cx.error_at(other.span(), "expected `true` or `false`");
                                None
                            }
                        };
                        if jacobian.is_some() {
                            cx.error_spanned(key, "duplicate `jacobian`");
                        } else {
                            jacobian = value.or(Some(true));
                        }
                    }
                    Some(_) => {
                        if std::mem::replace(&mut seen_root, true) {
                            cx.error_spanned(key, "duplicate `root`");
                        } else {
                            root_decl = root(cx, term);
                        }
                    }
                    None => {}
                }
            }
            (None, Term::Call { name, args }) => {
                let written = name.to_string();
                let meant = match TOP_CALLS.iter().copied().find(|k| *k == written) {
                    Some(k) => Some(k),
                    None => {
                        let hint = suggest::closest(&written, TOP_CALLS.iter().copied())
                            .map_or(format!("; {EXPECTED}"), |c| {
                                format!("; did you mean `{c}(..)`?")
                            });
                        cx.error_spanned(name, format!("unknown declaration `{name}`{hint}"));
                        suggest::closest(&written, TOP_CALLS.iter().copied())
                            .and_then(|m| TOP_CALLS.iter().copied().find(|k| *k == m))
                    }
                };
                match meant {
                    Some("body") => bodies.extend(body(cx, name, args)),
                    Some(_) => joints.extend(joint(cx, name, args)),
                    None => {}
                }
            }
            (None, other) => cx.error_at(other.span(), EXPECTED),
        }
    }
    if !seen_root {
        cx.error_at(
            Span::call_site(),
            "the model needs `root = floating(..)` or `root = fixed(..)`",
        );
    }
    Declarations {
        reference: reference_decl.unwrap_or(ReferenceDecl::Inertial),
        root: root_decl,
        bodies,
        joints,
        jacobian: jacobian.unwrap_or(true),
    }
}
