//! Stage 3 of the macro: resolve names and check that the declarations describe a tree of
//! rigid bodies with well-defined parameters, coordinates and speeds.
//!
//! Every mistake is reported once: values already reported as broken in [`super::declare`]
//! resolve to placeholders silently, a joint naming an unknown parent still attaches its child
//! (so the child is not also "not connected"), and a body cut off from the root is reported
//! only at the top of its branch.

use std::collections::HashMap;

use syn::{Fields, Ident, ItemStruct};

use super::declare::{
    AngleDecl, AxisDecl, Declarations, InertiaDecl, JointForcesDecl, JointKindDecl, MountDecl,
    ReferenceDecl, RootDecl, Value,
};
use super::suggest;
use super::{
    Body, Inertia, Joint, JointAxis, JointForces, JointKind, Model, Mount, Reference, Root, Turn,
    ValueRef,
};
use crate::ctxt::Ctxt;
use crate::expr::Rational;

/// Stands for a value whose mistake is already reported; the model is not built then.
const PLACEHOLDER: ValueRef = ValueRef::Number(Rational::ONE);

/// Unknown names list the known ones only when there are at most this many.
const LIST_AT_MOST: usize = 6;

/// The attribute that marks a struct field as not being a parameter.
pub const SKIP_ATTRIBUTE: &str = "kane";

/// Whether a field carries `#[kane(skip)]`.
pub fn is_skipped(cx: &mut Ctxt, field: &syn::Field) -> bool {
    let mut skip = false;
    for attr in &field.attrs {
        if attr.path().is_ident(SKIP_ATTRIBUTE) {
            let res = attr.parse_nested_meta(|meta| {
                if meta.path.is_ident("skip") {
                    skip = true;
                    Ok(())
                } else {
                    Err(meta.error("unknown kane field option; expected `skip`"))
                }
            });
            if let Err(e) = res {
                cx.push(e);
            }
        }
    }
    skip
}

fn is_f64(ty: &syn::Type) -> bool {
    matches!(ty, syn::Type::Path(p) if p.qself.is_none() && p.path.is_ident("f64"))
}

/// The struct's parameter fields: every named field not marked `#[kane(skip)]`, which must be
/// an `f64`.
/// Also returns the fields rejected for their type, so their uses are not reported again, and
/// the skipped fields.
fn parameters(cx: &mut Ctxt, item: &ItemStruct) -> (Vec<Ident>, Vec<Ident>, Vec<Ident>) {
    let Fields::Named(fields) = &item.fields else {
        cx.error_spanned(
            &item.ident,
            "a #[kane_model] struct needs named f64 fields for its parameters",
        );
        return (Vec::new(), Vec::new(), Vec::new());
    };
    let mut rejected = Vec::new();
    let mut skipped = Vec::new();
    let mut out = Vec::new();
    for field in &fields.named {
        if is_skipped(cx, field) {
            skipped.extend(field.ident.clone());
            continue;
        }
        let name = field.ident.clone().expect("named field");
        if is_f64(&field.ty) {
            out.push(name);
        } else {
            cx.error_spanned(
                &field.ty,
                format!("parameter `{name}` must be an `f64` field (mark it `#[kane(skip)]` if it is not a parameter)"),
            );
            rejected.push(name);
        }
    }
    (out, rejected, skipped)
}

/// Resolves names as they are declared, reporting clashes at their second use.
struct Names {
    params: Vec<Ident>,
    /// Whether some declaration uses each parameter.
    param_used: Vec<bool>,
    /// Fields already reported for not being `f64`.
    rejected: Vec<Ident>,
    /// Fields marked `#[kane(skip)]`.
    skipped: Vec<Ident>,
    /// Every coordinate and speed name, with what it is, for clash reports.
    used: HashMap<String, &'static str>,
    q: Vec<String>,
    u: Vec<String>,
    /// Constants folded from literals.
    constants: Vec<f64>,
    /// Joint actuator inputs.
    actuators: Vec<String>,
}

impl Names {
    fn value(&mut self, cx: &mut Ctxt, v: &Value) -> ValueRef {
        let name = match v {
            Value::Number(r, _) => return ValueRef::Number(*r),
            Value::Error => return PLACEHOLDER,
            Value::Param(name) => name,
        };
        if let Some(i) = self.params.iter().position(|p| p == name) {
            self.param_used[i] = true;
            return ValueRef::Param(i);
        }
        if self.rejected.contains(name) {
            return PLACEHOLDER;
        }
        if self.skipped.contains(name) {
            cx.error_spanned(
                name,
                format!("`{name}` is marked `#[kane(skip)]`, so it is not a parameter"),
            );
            return PLACEHOLDER;
        }
        let written = name.to_string();
        let known: Vec<String> = self.params.iter().map(Ident::to_string).collect();
        let known: Vec<&str> = known.iter().map(String::as_str).collect();
        let hint = suggest::hint(&written, &known, LIST_AT_MOST, |l| {
            format!(" (parameters: {})", suggest::all(l))
        });
        cx.error_spanned(
            name,
            format!("unknown parameter `{name}`: no f64 field of that name{hint}"),
        );
        PLACEHOLDER
    }

    /// A value computed from literals: exact when it is 0, 1 or -1, folded otherwise.
    fn folded(&mut self, x: f64) -> ValueRef {
        match x {
            0.0 => ValueRef::Number(Rational::ZERO),
            1.0 => ValueRef::Number(Rational::ONE),
            -1.0 => ValueRef::Number(Rational::MINUS_ONE),
            _ => {
                self.constants.push(x);
                ValueRef::Constant(self.constants.len() - 1)
            }
        }
    }

    fn values<const N: usize>(&mut self, cx: &mut Ctxt, v: &[Value; N]) -> [ValueRef; N] {
        v.each_ref().map(|x| self.value(cx, x))
    }

    fn claim(&mut self, cx: &mut Ctxt, name: &Ident, what: &'static str) {
        let key = name.to_string();
        if let Some(prev) = self.used.get(&key) {
            cx.error_spanned(
                name,
                format!("`{name}` is already used as a {prev}; each {what} needs its own name"),
            );
            return;
        }
        if self.params.iter().any(|p| p == name) {
            cx.error_spanned(
                name,
                format!("`{name}` is a parameter field; a {what} needs another name"),
            );
            return;
        }
        self.used.insert(key, what);
    }

    /// The index of a new coordinate; `name` is `None` when its mistake is already reported.
    fn coordinate(&mut self, cx: &mut Ctxt, name: Option<&Ident>) -> usize {
        let Some(name) = name else { return 0 };
        self.claim(cx, name, "coordinate");
        self.q.push(name.to_string());
        self.q.len() - 1
    }

    fn actuator(&mut self, cx: &mut Ctxt, name: Option<&Ident>) -> Option<usize> {
        let name = name?;
        self.claim(cx, name, "actuator input");
        self.actuators.push(name.to_string());
        Some(self.actuators.len() - 1)
    }

    fn speed(&mut self, cx: &mut Ctxt, name: Option<&Ident>) -> usize {
        let Some(name) = name else { return 0 };
        self.claim(cx, name, "speed");
        self.u.push(name.to_string());
        self.u.len() - 1
    }

    fn coordinates<const N: usize>(&mut self, cx: &mut Ctxt, n: &Option<[Ident; N]>) -> [usize; N] {
        match n {
            Some(n) => n.each_ref().map(|n| self.coordinate(cx, Some(n))),
            None => [0; N],
        }
    }

    fn speeds<const N: usize>(&mut self, cx: &mut Ctxt, n: &Option<[Ident; N]>) -> [usize; N] {
        match n {
            Some(n) => n.each_ref().map(|n| self.speed(cx, Some(n))),
            None => [0; N],
        }
    }
}

/// The declared bodies by name.
struct BodyTable<'a> {
    index: HashMap<String, usize>,
    names: Vec<&'a Ident>,
    bodies: Vec<Body>,
}

impl BodyTable<'_> {
    /// The body `name` refers to, and whether it is a guess: a misspelt name close to a
    /// declared one is reported with it and read as it.
    fn lookup(&self, cx: &mut Ctxt, name: &Ident) -> Option<(usize, bool)> {
        let written = name.to_string();
        if let Some(&i) = self.index.get(&written) {
            return Some((i, false));
        }
        let known: Vec<String> = self.names.iter().map(|b| b.to_string()).collect();
        let known: Vec<&str> = known.iter().map(String::as_str).collect();
        let hint = suggest::hint(&written, &known, LIST_AT_MOST, |l| {
            format!(" (bodies: {})", suggest::all(l))
        });
        cx.error_spanned(name, format!("unknown body `{name}`{hint}"));
        suggest::closest(&written, known.iter().copied())
            .and_then(|m| self.index.get(&m).map(|&i| (i, true)))
    }

    fn len(&self) -> usize {
        self.bodies.len()
    }
}

/// Each declared body, with placeholders for what is already reported broken.
fn bodies<'a>(cx: &mut Ctxt, names: &mut Names, decls: &'a Declarations) -> BodyTable<'a> {
    let mut table = BodyTable {
        index: HashMap::new(),
        names: Vec::new(),
        bodies: Vec::new(),
    };
    for b in &decls.bodies {
        let key = b.name.to_string();
        if table.index.contains_key(&key) {
            cx.error_spanned(&b.name, format!("duplicate body `{key}`"));
            continue;
        }
        let mass = names.value(cx, &b.mass);
        if let (ValueRef::Number(m), Value::Number(_, span)) = (&mass, &b.mass) {
            if m.is_zero() || m.is_negative() {
                cx.error_at(*span, "mass must be positive");
            }
        }
        let inertia = match &b.inertia {
            InertiaDecl::Diag(v) => Inertia::Diag(names.values(cx, v)),
            InertiaDecl::Full(v) => Inertia::Full(names.values(cx, v)),
            InertiaDecl::Broken(v) => {
                for x in v {
                    names.value(cx, x);
                }
                Inertia::Diag([PLACEHOLDER; 3])
            }
        };
        table.index.insert(key.clone(), table.bodies.len());
        table.names.push(&b.name);
        table.bodies.push(Body {
            name: key,
            mass,
            inertia,
        });
    }
    table
}

fn reference(cx: &mut Ctxt, names: &mut Names, decl: &ReferenceDecl) -> Reference {
    match decl {
        ReferenceDecl::Inertial => Reference::Inertial,
        ReferenceDecl::Rotating { axis, rate } => Reference::Rotating {
            axis: axis.index,
            rate: names.value(cx, rate),
        },
    }
}

/// The root's orientation coordinates and angular speeds, which come first in q and u; its
/// linear speeds and position, which come last, are filled in by [`root_translation`] after
/// the joints (docs/MODEL.md §4).
fn root_rotation(cx: &mut Ctxt, names: &mut Names, decl: Option<&RootDecl>) -> Root {
    match decl {
        None | Some(RootDecl::Fixed { .. }) => Root::Fixed,
        Some(RootDecl::Floating {
            orientation,
            angular,
            ..
        }) => Root::Floating {
            orientation: names.coordinates(cx, orientation),
            angular: names.speeds(cx, angular),
            linear: [0; 3],
            position: [0; 3],
        },
    }
}

fn root_translation(cx: &mut Ctxt, names: &mut Names, root: &mut Root, decl: Option<&RootDecl>) {
    if let (
        Root::Floating {
            linear, position, ..
        },
        Some(RootDecl::Floating {
            linear: l,
            position: p,
            ..
        }),
    ) = (root, decl)
    {
        *linear = names.speeds(cx, l);
        *position = names.coordinates(cx, p);
    }
}

/// The joints that fit the tree, with what the tree check needs to know about the others.
struct JointTable {
    joints: Vec<Joint>,
    /// For each body, the joint whose child it is.
    parent_joint: Vec<Option<usize>>,
    /// Bodies that are the child of some joint, even one with a mistake.
    attached: Vec<bool>,
    /// Bodies whose parent joint has a reported mistake that leaves its parent unknown: their
    /// connection to the root is not checked.
    excused: Vec<bool>,
}

/// A joint axis: a literal direction is normalised here (exactly when its length is rational).
fn joint_axis(cx: &mut Ctxt, names: &mut Names, axis: &AxisDecl) -> JointAxis {
    let v = match axis {
        AxisDecl::Index(a) => return JointAxis::Index(a.index),
        AxisDecl::Vector(v) => names.values(cx, v),
    };
    let literal: Option<Vec<Rational>> = v
        .iter()
        .map(|x| match x {
            ValueRef::Number(r) => Some(*r),
            _ => None,
        })
        .collect();
    let Some(literal) = literal else {
        return JointAxis::Vector {
            n: v,
            normalize: true,
        };
    };
    let norm2 = literal.iter().fold(Rational::ZERO, |s, r| s.add(r.mul(*r)));
    if norm2.is_zero() {
        // Reported where it is written.
        return JointAxis::Index(2);
    }
    let n: Vec<ValueRef> = match norm2.sqrt_exact().and_then(Rational::recip) {
        Some(inv) => literal
            .iter()
            .map(|r| ValueRef::Number(r.mul(inv)))
            .collect(),
        None => {
            let norm = norm2.to_f64().sqrt();
            literal
                .iter()
                .map(|r| names.folded(r.to_f64() / norm))
                .collect()
        }
    };
    JointAxis::Vector {
        n: [n[0], n[1], n[2]],
        normalize: false,
    }
}

/// `R_axis(x)` of docs/MODEL.md §3 from its cosine and sine.
fn elementary(axis: usize, c: f64, s: f64) -> [[f64; 3]; 3] {
    match axis {
        0 => [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]],
        1 => [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
        _ => [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
    }
}

/// Cosine and sine of a literal angle; exact for multiples of 90 degrees.
fn cos_sin(angle: &AngleDecl) -> Option<(f64, f64)> {
    let (degrees, radians) = match angle {
        AngleDecl::Degrees(d) => (*d, d.to_f64().to_radians()),
        AngleDecl::Radians(Value::Number(r, _)) if r.is_zero() => (Rational::ZERO, 0.0),
        AngleDecl::Radians(Value::Number(r, _)) => {
            return Some((r.to_f64().cos(), r.to_f64().sin()))
        }
        AngleDecl::Radians(Value::Error) => return Some((1.0, 0.0)),
        AngleDecl::Radians(Value::Param(_)) => return None,
    };
    let quarter = degrees.mul(Rational::new(1, 90));
    if quarter.is_integer() {
        return Some(match quarter.num().rem_euclid(4) {
            0 => (1.0, 0.0),
            1 => (0.0, 1.0),
            2 => (-1.0, 0.0),
            _ => (0.0, -1.0),
        });
    }
    Some((radians.cos(), radians.sin()))
}

/// A mounting: folded into one matrix when every angle is a literal.
fn mount(cx: &mut Ctxt, names: &mut Names, decl: &MountDecl) -> Mount {
    let literal: Option<Vec<(usize, (f64, f64))>> = decl
        .iter()
        .map(|t| cos_sin(&t.angle).map(|cs| (t.axis.index, cs)))
        .collect();
    if let Some(literal) = literal {
        let mut m = elementary(0, 1.0, 0.0);
        for (axis, (c, s)) in literal {
            let r = elementary(axis, c, s);
            m = std::array::from_fn(|i| {
                std::array::from_fn(|j| (0..3).map(|k| m[i][k] * r[k][j]).sum())
            });
        }
        return Mount::Matrix(Box::new(m.map(|row| row.map(|x| names.folded(x)))));
    }
    let turns = decl
        .iter()
        .map(|t| {
            let axis = t.axis.index;
            let angle = match (&t.angle, cos_sin(&t.angle)) {
                (AngleDecl::Radians(v), None) => names.value(cx, v),
                (_, Some((c, s))) => {
                    return Turn::Fixed {
                        axis,
                        cos: names.folded(c),
                        sin: names.folded(s),
                    }
                }
                // Degrees are literals.
                (AngleDecl::Degrees(_), None) => PLACEHOLDER,
            };
            match angle {
                ValueRef::Param(angle) => Turn::Param { axis, angle },
                // An unknown parameter (reported): a placeholder turn.
                _ => Turn::Fixed {
                    axis,
                    cos: PLACEHOLDER,
                    sin: PLACEHOLDER,
                },
            }
        })
        .collect();
    Mount::Turns(turns)
}

/// A spring's stiffness or a damper's coefficient (`what`): a spring stores energy and a damper
/// takes it out, so a negative number is a sign slip. (A parameter's sign is checked where it
/// is set.)
fn nonnegative(cx: &mut Ctxt, names: &mut Names, v: &Value, what: &str) -> ValueRef {
    let r = names.value(cx, v);
    if let (ValueRef::Number(x), Value::Number(_, span)) = (&r, v) {
        if x.is_negative() {
            cx.error_at(*span, format!("{what} must not be negative"));
        }
    }
    r
}

fn joint_forces(cx: &mut Ctxt, names: &mut Names, decl: &JointForcesDecl) -> JointForces {
    JointForces {
        spring: decl
            .spring
            .as_ref()
            .map(|v| nonnegative(cx, names, v, "a spring's stiffness")),
        rest: decl
            .rest
            .as_ref()
            .map_or(ValueRef::Number(Rational::ZERO), |v| names.value(cx, v)),
        damper: decl
            .damper
            .as_ref()
            .map(|v| nonnegative(cx, names, v, "a damper's coefficient")),
        actuator: names.actuator(cx, decl.actuator.as_ref()),
    }
}

fn joint_kind(cx: &mut Ctxt, names: &mut Names, kind: &JointKindDecl) -> JointKind {
    match kind {
        JointKindDecl::Revolute { axis, angle, speed } => JointKind::Revolute {
            axis: joint_axis(cx, names, axis),
            coordinate: names.coordinate(cx, angle.as_ref()),
            speed: names.speed(cx, speed.as_ref()),
        },
        JointKindDecl::Prismatic {
            axis,
            displacement,
            speed,
        } => JointKind::Prismatic {
            axis: joint_axis(cx, names, axis),
            coordinate: names.coordinate(cx, displacement.as_ref()),
            speed: names.speed(cx, speed.as_ref()),
        },
        JointKindDecl::Spherical {
            orientation,
            angular,
        } => JointKind::Spherical {
            orientation: names.coordinates(cx, orientation),
            angular: names.speeds(cx, angular),
        },
        JointKindDecl::Weld | JointKindDecl::Unknown => JointKind::Weld,
    }
}

fn joints(
    cx: &mut Ctxt,
    names: &mut Names,
    decls: &Declarations,
    table: &BodyTable,
    root_body: Option<usize>,
) -> JointTable {
    let n = table.len();
    let mut out = JointTable {
        joints: Vec::new(),
        parent_joint: vec![None; n],
        attached: vec![false; n],
        excused: vec![false; n],
    };
    for j in &decls.joints {
        let parent = table.lookup(cx, &j.parent);
        let child = table.lookup(cx, &j.child);
        let kind = joint_kind(cx, names, &j.kind);
        let at = names.values(cx, &j.at);
        let to_child = names.values(cx, &j.to_child);
        let frame = j.frame.as_ref().map(|m| mount(cx, names, m));
        let child_frame = j.child_frame.as_ref().map(|m| mount(cx, names, m));
        let forces = joint_forces(cx, names, &j.forces);
        let Some((child, child_guessed)) = child else {
            continue;
        };
        let Some((parent, parent_guessed)) = parent else {
            out.attached[child] = true;
            out.excused[child] = true;
            continue;
        };
        // A joint whose end is a guess (already reported) that does not fit the tree is
        // dropped silently: its misspelling is the one mistake.
        let guessed = child_guessed || parent_guessed;
        let fits = parent != child && Some(child) != root_body && !out.attached[child];
        if guessed && !fits {
            if Some(child) != root_body && !out.attached[child] {
                out.attached[child] = true;
                out.excused[child] = true;
            }
            continue;
        }
        if parent == child {
            cx.error_spanned(
                &j.child,
                format!("joint connects `{}` to itself: a cycle", j.child),
            );
            out.attached[child] = true;
            out.excused[child] = true;
            continue;
        }
        if Some(child) == root_body {
            cx.error_spanned(
                &j.child,
                format!(
                    "`{}` is the root body and cannot be a joint's child: that closes a cycle",
                    j.child
                ),
            );
            continue;
        }
        if out.attached[child] {
            cx.error_spanned(
                &j.child,
                format!(
                    "`{}` already has a parent joint; a second one closes a cycle",
                    j.child
                ),
            );
            continue;
        }
        out.attached[child] = true;
        out.parent_joint[child] = Some(out.joints.len());
        out.joints.push(Joint {
            kind,
            parent,
            child,
            at,
            to_child,
            frame,
            child_frame,
            forces,
        });
    }
    out
}

/// Every body must reach the root through parent joints. A body cut off from the root is
/// reported where its branch stops (the bodies below it are not), and a cycle at each body on
/// it.
fn check_tree(
    cx: &mut Ctxt,
    bodies: &BodyTable,
    joints: &JointTable,
    root: usize,
    root_name: &Ident,
) {
    for (b, name) in bodies.names.iter().enumerate() {
        let mut seen = vec![false; bodies.len()];
        let mut at = b;
        while at != root && !joints.excused[at] {
            if seen[at] {
                if at == b {
                    cx.error_spanned(
                        name,
                        format!("body `{name}` is on a cycle of joints that never reaches the root `{root_name}`"),
                    );
                }
                break;
            }
            seen[at] = true;
            match joints.parent_joint[at] {
                Some(j) => at = joints.joints[j].parent,
                None => {
                    if at == b && !joints.attached[b] {
                        cx.error_spanned(
                            name,
                            format!("body `{name}` is not connected to the root `{root_name}`: no joint has it as its child"),
                        );
                    }
                    break;
                }
            }
        }
    }
}

/// Parents before children, siblings in declaration order.
fn tree_order(root: usize, joints: &[Joint]) -> Vec<usize> {
    let mut order = vec![root];
    let mut k = 0;
    while k < order.len() {
        let p = order[k];
        order.extend(joints.iter().filter(|j| j.parent == p).map(|j| j.child));
        k += 1;
    }
    order
}

/// Checks the declarations against the struct and builds the [`Model`]: names resolved, the
/// tree checked, every mistake reported once. Without a root (reported) the joints are still
/// checked, but not the tree.
pub fn analyse(cx: &mut Ctxt, item: &ItemStruct, decls: Declarations) -> Option<Model> {
    let (params, rejected, skipped) = parameters(cx, item);
    let mut names = Names {
        param_used: vec![false; params.len()],
        params,
        rejected,
        skipped,
        used: HashMap::new(),
        q: Vec::new(),
        u: Vec::new(),
        constants: Vec::new(),
        actuators: Vec::new(),
    };
    let table = bodies(cx, &mut names, &decls);
    let reference = reference(cx, &mut names, &decls.reference);
    let root_decl = decls.root.as_ref();
    let root_name = root_decl.map(|r| match r {
        RootDecl::Floating { body, .. } | RootDecl::Fixed { body } => body,
    });
    let root_body = root_name
        .and_then(|name| table.lookup(cx, name))
        .map(|(i, _)| i);
    let mut root = root_rotation(cx, &mut names, root_decl);
    let joints = joints(cx, &mut names, &decls, &table, root_body);
    root_translation(cx, &mut names, &mut root, root_decl);
    if let (Some(root_body), Some(root_name)) = (root_body, root_name) {
        check_tree(cx, &table, &joints, root_body, root_name);
    }
    if cx.has_errors() {
        return None;
    }
    let root_body = root_body?;
    let unused_params = (0..names.params.len())
        .filter(|&i| !names.param_used[i])
        .collect();
    Some(Model {
        ident: item.ident.clone(),
        fields: item.fields.iter().filter_map(|f| f.ident.clone()).collect(),
        params: names.params,
        unused_params,
        reference,
        root_body,
        root,
        order: tree_order(root_body, &joints.joints),
        bodies: table.bodies,
        joints: joints.joints,
        parent_joint: joints.parent_joint,
        q_names: names.q,
        u_names: names.u,
        constants: names.constants,
        actuators: names.actuators,
        symbolic_jacobian: decls.jacobian,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::declare::declarations;
    use crate::model::syntax::Attribute;

    const ROOT: &str = "root = floating(B, orientation = euler_parameters, angular = [u1, u2, u3], linear = [u5, u6, u7]),
        body(B, mass = m, inertia = diag(i, i, i)),";
    const OFFSETS: &str = "at = [0.0, 0.0, 1.0], to_child = [0.0, 0.0, 1.0]";

    /// The error messages of a model with fields `fields`, and its unused parameters.
    fn check(attr: &str, fields: &str) -> (Vec<String>, Vec<String>) {
        let attr: Attribute = syn::parse_str(attr).expect("attribute syntax");
        let item: ItemStruct = syn::parse_str(&format!("struct M {{ {fields} }}")).unwrap();
        let mut cx = Ctxt::new();
        let decls = declarations(&mut cx, &attr);
        let model = analyse(&mut cx, &item, decls);
        let unused = model.map_or(Vec::new(), |m| {
            m.unused_params
                .iter()
                .map(|&i| m.params[i].to_string())
                .collect()
        });
        let errors = match cx.check() {
            Ok(()) => Vec::new(),
            Err(e) => e.into_iter().map(|e| e.to_string()).collect(),
        };
        (errors, unused)
    }

    fn errors(attr: &str) -> Vec<String> {
        check(attr, "m: f64, i: f64").0
    }

    #[test]
    fn a_body_with_a_broken_key_is_still_declared() {
        let e = errors(&format!(
            "{ROOT} body(W, inertia = diag(i, i, i)),
             joint(revolute(B -> W, axis = 3, angle = b, speed = u4, {OFFSETS}))"
        ));
        assert_eq!(e, ["body `W` needs `mass = ...`"]);
        let e = errors(&format!(
            "root = fixed(B), body(B, mass = m, inertia = full(i, i, i)),
             body(P, mass = m, inertia = diag(i, i, i)), body(Q, mass = m, inertia = diag(i, i, i)),
             joint(weld(B -> P, {OFFSETS})), joint(weld(B -> Q, {OFFSETS}))"
        ));
        assert_eq!(
            e,
            ["`full` takes six entries (I11, I22, I33, I12, I23, I13), found 3"]
        );
    }

    #[test]
    fn a_negative_spring_or_damper_number_is_an_error_at_it() {
        let e = errors(&format!(
            "{ROOT} body(P, mass = m, inertia = diag(i, i, i)), body(Q, mass = m, inertia = diag(i, i, i)),
             joint(revolute(B -> P, axis = 1, angle = a, speed = u4, spring = -2.0, damper = 0.5, {OFFSETS})),
             joint(prismatic(P -> Q, axis = 3, displacement = x, speed = u8, spring = 0.0, damper = -0.1, {OFFSETS}))"
        ));
        assert_eq!(
            e,
            [
                "a spring's stiffness must not be negative",
                "a damper's coefficient must not be negative"
            ]
        );
    }

    #[test]
    fn a_misspelt_key_is_read_as_the_key_it_is_close_to() {
        let e = errors(&format!(
            "{ROOT} body(P, mass = m, inertia = diag(i, i, i)), body(Q, mass = m, inertia = diag(i, i, i)),
             joint(weld(B -> P, at = [0.0, 0.0, 1.0], to_chlid = [0.0, 0.0, 1.0])),
             joint(weld(P -> Q, {OFFSETS}))"
        ));
        assert_eq!(
            e,
            ["unknown key `to_chlid` for `weld`; did you mean `to_child`?"]
        );
    }

    #[test]
    fn a_joint_of_unknown_kind_still_places_its_child() {
        let e = errors(&format!(
            "{ROOT} body(P, mass = m, inertia = diag(i, i, i)), body(Q, mass = m, inertia = diag(i, i, i)),
             joint(hinge(B -> P, axis = 1, angle = a, speed = u4, {OFFSETS})), joint(weld(P -> Q, {OFFSETS}))"
        ));
        assert_eq!(
            e,
            ["unknown joint `hinge`; expected `revolute`, `prismatic`, `spherical` or `weld`"]
        );
    }

    #[test]
    fn a_missing_key_is_reported_once_at_its_construct() {
        let e = errors(&format!(
            "{ROOT} body(P, mass = m, inertia = diag(i, i, i)),
             joint(revolute(B -> P, axis = 1, speed = u4, {OFFSETS}))"
        ));
        assert_eq!(e, ["joint `B -> P` needs `angle = ...`"]);
        let e = errors(
            "root = floating(B, orientation = euler_parameters, angular = [u1, u2], linear = [u5, u6, u7]),
             body(B, mass = m, inertia = diag(i, i, i)), body(P, mass = m, inertia = diag(i, i, q)),",
        );
        assert_eq!(
            e,
            [
                "expected 3 speed names, found 2",
                "unknown parameter `q`: no f64 field of that name (parameters: `m`, `i`)",
                "body `P` is not connected to the root `B`: no joint has it as its child"
            ]
        );
    }

    #[test]
    fn an_unknown_parent_still_attaches_its_child() {
        let e = errors(&format!(
            "{ROOT} body(P, mass = m, inertia = diag(i, i, i)), body(Q, mass = m, inertia = diag(i, i, i)),
             joint(weld(Nowhere -> P, {OFFSETS})), joint(weld(P -> Q, {OFFSETS}))"
        ));
        assert_eq!(e, ["unknown body `Nowhere` (bodies: `B`, `P`, `Q`)"]);
    }

    #[test]
    fn a_misspelt_end_that_does_not_fit_is_one_error() {
        let e = errors(&format!(
            "{ROOT} body(R1, mass = m, inertia = diag(i, i, i)),
             joint(weld(B -> R1, {OFFSETS})), joint(weld(B -> R2, {OFFSETS}))"
        ));
        assert_eq!(e, ["unknown body `R2`; did you mean `R1`?"]);
    }

    #[test]
    fn a_cut_off_branch_is_reported_at_its_top_and_a_cycle_at_its_members() {
        let e = errors(&format!(
            "{ROOT} body(L, mass = m, inertia = diag(i, i, i)), body(L2, mass = m, inertia = diag(i, i, i)),
             joint(weld(L -> L2, {OFFSETS}))"
        ));
        assert_eq!(
            e,
            ["body `L` is not connected to the root `B`: no joint has it as its child"]
        );
        let e = errors(&format!(
            "{ROOT} body(P, mass = m, inertia = diag(i, i, i)), body(Q, mass = m, inertia = diag(i, i, i)),
             body(C, mass = m, inertia = diag(i, i, i)),
             joint(weld(P -> Q, {OFFSETS})), joint(weld(Q -> P, {OFFSETS})), joint(weld(P -> C, {OFFSETS}))"
        ));
        assert_eq!(
            e,
            [
                "body `P` is on a cycle of joints that never reaches the root `B`",
                "body `Q` is on a cycle of joints that never reaches the root `B`"
            ]
        );
    }

    #[test]
    fn names_are_suggested_only_when_close() {
        let fields = "m_b: f64, m_p1: f64, m_p2: f64, i1: f64, i2: f64, i3: f64, i4: f64";
        let attr = |mass: &str| {
            format!("root = fixed(B), body(B, mass = {mass}, inertia = diag(i1, i2, i3))")
        };
        assert_eq!(
            check(&attr("mp1"), fields).0,
            ["unknown parameter `mp1`: no f64 field of that name; did you mean `m_p1`?"]
        );
        assert_eq!(
            check(&attr("mass"), fields).0,
            ["unknown parameter `mass`: no f64 field of that name"]
        );
        assert_eq!(
            check(&attr("label"), "label: f64, i1: f64, i2: f64, i3: f64").0,
            Vec::<String>::new()
        );
        assert_eq!(
            check(
                &attr("label"),
                "#[kane(skip)] label: f64, i1: f64, i2: f64, i3: f64"
            )
            .0,
            ["`label` is marked `#[kane(skip)]`, so it is not a parameter"]
        );
    }

    fn model(attr: &str) -> Model {
        let attr: Attribute = syn::parse_str(attr).expect("attribute syntax");
        let item: ItemStruct = syn::parse_str("struct M { m: f64, i: f64, p: f64 }").unwrap();
        let mut cx = Ctxt::new();
        let decls = declarations(&mut cx, &attr);
        let model = analyse(&mut cx, &item, decls);
        cx.check().expect("no errors");
        model.expect("a model")
    }

    #[test]
    fn literal_mountings_and_axes_fold_exactly_where_they_can() {
        let m = model(&format!(
            "{ROOT} body(P, mass = m, inertia = diag(i, i, i)), body(Q, mass = m, inertia = diag(i, i, i)),
             body(R, mass = m, inertia = diag(i, i, i)),
             joint(revolute(B -> P, axis = [0.0, 3.0, 4.0], angle = a, speed = u4,
                 frame = [rotate(3, deg(90)), rotate(1, deg(-180))], {OFFSETS})),
             joint(revolute(B -> Q, axis = [1.0, 1.0, 0.0], angle = b, speed = u8,
                 frame = [rotate(2, deg(30)), rotate(3, p)], {OFFSETS})),
             joint(weld(B -> R, child_frame = rotate(1, 0.0), {OFFSETS}))"
        ));
        let n = |r: i128, d: i128| ValueRef::Number(Rational::new(r, d));
        // A rational length: the unit vector exactly; quarter turns: an exact permutation.
        let JointKind::Revolute {
            axis: JointAxis::Vector { n: v, normalize },
            ..
        } = m.joints[0].kind
        else {
            panic!("a vector axis")
        };
        assert_eq!((v, normalize), ([n(0, 1), n(3, 5), n(4, 5)], false));
        let Some(Mount::Matrix(c)) = &m.joints[0].frame else {
            panic!("a folded mounting")
        };
        // R3(90) R1(180) = [[0, 1, 0], [1, 0, 0], [0, 0, -1]].
        assert_eq!(
            **c,
            [
                [n(0, 1), n(1, 1), n(0, 1)],
                [n(1, 1), n(0, 1), n(0, 1)],
                [n(0, 1), n(0, 1), n(-1, 1)]
            ]
        );
        // An irrational length and a 30 degree turn: folded f64 constants; a parameter angle
        // keeps the turns.
        let JointKind::Revolute {
            axis: JointAxis::Vector { n: v, .. },
            ..
        } = m.joints[1].kind
        else {
            panic!("a vector axis")
        };
        let ValueRef::Constant(k) = v[0] else {
            panic!("a constant")
        };
        assert_eq!(m.constants[k], 1.0 / 2f64.sqrt());
        assert!(matches!(v[2], ValueRef::Number(r) if r.is_zero()));
        let Some(Mount::Turns(t)) = &m.joints[1].frame else {
            panic!("turns")
        };
        assert!(matches!(t[0], Turn::Fixed { axis: 1, .. }));
        assert!(matches!(t[1], Turn::Param { axis: 2, angle: 2 }));
        // A zero turn is the identity, exactly.
        let Some(Mount::Matrix(c)) = &m.joints[2].child_frame else {
            panic!("a folded mounting")
        };
        assert_eq!(
            **c,
            [
                [n(1, 1), n(0, 1), n(0, 1)],
                [n(0, 1), n(1, 1), n(0, 1)],
                [n(0, 1), n(0, 1), n(1, 1)]
            ]
        );
    }

    #[test]
    fn unused_parameters_are_listed() {
        let (e, unused) = check(
            "root = fixed(B), body(B, mass = m, inertia = diag(i, i, 1.0))",
            "m: f64, spare: f64, i: f64, #[kane(skip)] label: f64",
        );
        assert!(e.is_empty());
        assert_eq!(unused, ["spare"]);
    }
}
