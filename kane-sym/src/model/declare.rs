//! Stage 2 of the macro: give meaning to the attribute's syntax, construct by construct
//! (reference, root, body, joint). Names are not resolved here; that is [`super::analyse`].

use proc_macro2::Span;
use syn::Ident;

use super::syntax::{Arg, Attribute, Term};
use crate::ctxt::Ctxt;
use crate::expr::Rational;

/// A numeric value in a declaration: a parameter (struct field) or a literal.
#[derive(Clone, Debug)]
pub enum Value {
    Param(Ident),
    Number(Rational, Span),
}

/// A body axis 1, 2 or 3, stored 0-based.
#[derive(Clone, Copy, Debug)]
pub struct Axis {
    pub index: usize,
    pub span: Span,
}

#[derive(Debug)]
pub enum ReferenceDecl {
    Inertial,
    Rotating { axis: Axis, rate: Value },
}

// Parsed once per model: the size difference between variants does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
pub enum RootDecl {
    /// Euler parameters of the root body relative to the reference frame, body-frame angular
    /// speeds of omega^{a b}, body-frame components of the inertial derivative of the root's
    /// position relative to the reference point, and a-frame components of the system center of
    /// mass relative to that point (MODEL.md §4).
    Floating {
        body: Ident,
        orientation: [Ident; 4],
        angular: [Ident; 3],
        linear: [Ident; 3],
        position: [Ident; 3],
    },
    /// The root body is fixed in the reference frame, its center of mass at the reference point.
    Fixed { body: Ident },
}

#[derive(Debug)]
pub enum InertiaDecl {
    /// Principal moments about the body's center of mass, in its own frame.
    Diag([Value; 3]),
    /// The inertia matrix entries `(I11, I22, I33, I12, I23, I13)`.
    Full([Value; 6]),
}

#[derive(Debug)]
pub struct BodyDecl {
    pub name: Ident,
    pub mass: Value,
    pub inertia: InertiaDecl,
}

#[derive(Debug)]
pub enum JointKindDecl {
    /// Rotation of the child about an axis shared by parent and child frames.
    Revolute {
        axis: Axis,
        angle: Ident,
        speed: Ident,
    },
    /// Translation of the joint point along a parent axis; the child keeps the parent's
    /// orientation.
    Prismatic {
        axis: Axis,
        displacement: Ident,
        speed: Ident,
    },
    /// The child is rigidly attached, with the parent's orientation.
    Weld,
}

#[derive(Debug)]
pub struct JointDecl {
    pub keyword: Ident,
    pub kind: JointKindDecl,
    pub parent: Ident,
    pub child: Ident,
    /// Joint point relative to the parent's center of mass, parent-frame components (m).
    pub at: [Value; 3],
    /// Child's center of mass relative to the joint point, child-frame components (m).
    pub to_child: [Value; 3],
}

/// Everything the attribute declares.
#[derive(Debug)]
pub struct Declarations {
    pub reference: ReferenceDecl,
    pub root: Option<RootDecl>,
    pub bodies: Vec<BodyDecl>,
    pub joints: Vec<JointDecl>,
}

/// Keyed arguments of one call, checked against the keys that call accepts.
struct Keys<'a> {
    call: &'a Ident,
    found: Vec<(&'a Ident, &'a Term)>,
    positional: Vec<&'a Term>,
}

impl<'a> Keys<'a> {
    fn new(cx: &mut Ctxt, call: &'a Ident, args: &'a [Arg], known: &[&str]) -> Keys<'a> {
        let mut found: Vec<(&Ident, &Term)> = Vec::new();
        let mut positional = Vec::new();
        for arg in args {
            match &arg.key {
                None => positional.push(&arg.value),
                Some(key) => {
                    if !known.iter().any(|k| key == k) {
                        cx.error_spanned(
                            key,
                            format!(
                                "unknown key `{key}` for `{call}`; expected one of: {}",
                                known.join(", ")
                            ),
                        );
                    } else if found.iter().any(|(k, _)| *k == key) {
                        cx.error_spanned(key, format!("duplicate `{key}` for `{call}`"));
                    } else {
                        found.push((key, &arg.value));
                    }
                }
            }
        }
        Keys {
            call,
            found,
            positional,
        }
    }

    fn get(&self, key: &str) -> Option<&'a Term> {
        self.found.iter().find(|(k, _)| *k == key).map(|(_, t)| *t)
    }

    fn require(&self, cx: &mut Ctxt, key: &str) -> Option<&'a Term> {
        let t = self.get(key);
        if t.is_none() {
            cx.error_spanned(self.call, format!("`{}` needs `{key} = ...`", self.call));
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
            cx.error_at(at, format!("`{}` takes {what} first", self.call));
            None
        }
    }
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

fn value(cx: &mut Ctxt, term: &Term) -> Option<Value> {
    match term {
        Term::Ident(i) => Some(Value::Param(i.clone())),
        Term::Number { value, span } => Some(Value::Number(*value, *span)),
        other => {
            cx.error_at(
                other.span(),
                format!(
                    "expected a parameter name or a number, found {}",
                    other.describe()
                ),
            );
            None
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

fn value_list<const N: usize>(cx: &mut Ctxt, term: &Term) -> Option<[Value; N]> {
    let items = list::<N>(cx, term, "components")?;
    let values: Vec<Value> = items.iter().filter_map(|t| value(cx, t)).collect();
    <[Value; N]>::try_from(values).ok()
}

fn axis(cx: &mut Ctxt, term: &Term) -> Option<Axis> {
    match term {
        Term::Number { value, span } if value.is_integer() && (1..=3).contains(&value.num()) => {
            Some(Axis {
                index: value.num() as usize - 1,
                span: *span,
            })
        }
        other => {
            cx.error_at(other.span(), "axis must be 1, 2 or 3");
            // Keep the construct so its other mistakes are reported too; the error above
            // already stops the expansion.
            Some(Axis {
                index: 2,
                span: other.span(),
            })
        }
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

fn reference(cx: &mut Ctxt, term: &Term) -> Option<ReferenceDecl> {
    let (name, args) = call(cx, term, "`inertial` or `rotating(axis = .., rate = ..)`")?;
    match name.to_string().as_str() {
        "inertial" => {
            Keys::new(cx, name, args, &[]).positional(cx, 0, "no arguments")?;
            Some(ReferenceDecl::Inertial)
        }
        "rotating" => {
            let keys = Keys::new(cx, name, args, &["axis", "rate"]);
            keys.positional(cx, 0, "only `axis = ..` and `rate = ..`");
            let axis = keys.require(cx, "axis").and_then(|t| axis(cx, t));
            let rate = keys.require(cx, "rate").and_then(|t| value(cx, t));
            Some(ReferenceDecl::Rotating {
                axis: axis?,
                rate: rate?,
            })
        }
        _ => {
            cx.error_spanned(
                name,
                "unknown reference frame; expected `inertial` or `rotating(...)`",
            );
            None
        }
    }
}

fn default_names<const N: usize>(prefix: &str, span: Span) -> [Ident; N] {
    std::array::from_fn(|i| Ident::new(&format!("{prefix}{}", i + 1), span))
}

fn root(cx: &mut Ctxt, term: &Term) -> Option<RootDecl> {
    let (name, args) = call(cx, term, "`floating(..)` or `fixed(..)`")?;
    match name.to_string().as_str() {
        "fixed" => {
            let keys = Keys::new(cx, name, args, &[]);
            let pos = keys.positional(cx, 1, "the root body's name")?;
            Some(RootDecl::Fixed {
                body: ident(cx, pos[0], "a body name")?.clone(),
            })
        }
        "floating" => {
            let keys = Keys::new(
                cx,
                name,
                args,
                &["orientation", "angular", "linear", "position"],
            );
            let body = keys
                .positional(cx, 1, "the root body's name")
                .and_then(|p| ident(cx, p[0], "a body name").cloned());
            let orientation = match keys.require(cx, "orientation") {
                Some(t) => {
                    let (kind, eargs) = call(cx, t, "`euler_parameters`")?;
                    if kind != "euler_parameters" {
                        cx.error_spanned(
                            kind,
                            "orientation must be `euler_parameters` (optionally with 4 names)",
                        );
                        None
                    } else if eargs.is_empty() {
                        Some(default_names::<4>("e", kind.span()))
                    } else {
                        let names: Vec<Ident> = eargs
                            .iter()
                            .filter_map(|a| match &a.key {
                                Some(k) => {
                                    cx.error_spanned(k, "expected the four Euler parameter names");
                                    None
                                }
                                None => ident(cx, &a.value, "a coordinate name").cloned(),
                            })
                            .collect();
                        match <[Ident; 4]>::try_from(names) {
                            Ok(n) => Some(n),
                            Err(_) => {
                                cx.error_spanned(
                                    kind,
                                    "euler_parameters takes four names (e1, e2, e3, e4)",
                                );
                                None
                            }
                        }
                    }
                }
                None => None,
            };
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
                orientation: orientation?,
                angular: angular?,
                linear: linear?,
                position: position?,
            })
        }
        _ => {
            cx.error_spanned(name, "unknown root; expected `floating(..)` or `fixed(..)`");
            None
        }
    }
}

fn body(cx: &mut Ctxt, name: &Ident, args: &[Arg]) -> Option<BodyDecl> {
    let keys = Keys::new(cx, name, args, &["mass", "inertia"]);
    let body = keys
        .positional(cx, 1, "the body's name")
        .and_then(|p| ident(cx, p[0], "a body name").cloned());
    let mass = keys.require(cx, "mass").and_then(|t| value(cx, t));
    let inertia = keys.require(cx, "inertia").and_then(|t| {
        let (kind, iargs) = call(cx, t, "`diag(..)` or `full(..)`")?;
        let values: Vec<Value> = iargs
            .iter()
            .filter_map(|a| match &a.key {
                Some(k) => {
                    cx.error_spanned(k, "inertia entries are positional");
                    None
                }
                None => value(cx, &a.value),
            })
            .collect();
        match kind.to_string().as_str() {
            "diag" => match <[Value; 3]>::try_from(values) {
                Ok(v) => Some(InertiaDecl::Diag(v)),
                Err(_) => {
                    cx.error_spanned(kind, "diag takes the three principal moments (I1, I2, I3)");
                    None
                }
            },
            "full" => match <[Value; 6]>::try_from(values) {
                Ok(v) => Some(InertiaDecl::Full(v)),
                Err(_) => {
                    cx.error_spanned(
                        kind,
                        "full takes six entries (I11, I22, I33, I12, I23, I13)",
                    );
                    None
                }
            },
            _ => {
                cx.error_spanned(kind, "inertia must be `diag(..)` or `full(..)`");
                None
            }
        }
    });
    Some(BodyDecl {
        name: body?,
        mass: mass?,
        inertia: inertia?,
    })
}

fn joint(cx: &mut Ctxt, name: &Ident, args: &[Arg]) -> Option<JointDecl> {
    let keys = Keys::new(cx, name, args, &[]);
    let pos = keys.positional(cx, 1, "one joint such as `revolute(A -> B, ..)`")?;
    let (keyword, jargs) = call(cx, pos[0], "`revolute(..)`, `prismatic(..)` or `weld(..)`")?;
    let known: &[&str] = match keyword.to_string().as_str() {
        "revolute" => &["axis", "angle", "speed", "at", "to_child"],
        "prismatic" => &["axis", "displacement", "speed", "at", "to_child"],
        "weld" => &["at", "to_child"],
        _ => {
            cx.error_spanned(
                keyword,
                "unknown joint; expected `revolute`, `prismatic` or `weld`",
            );
            return None;
        }
    };
    let keys = Keys::new(cx, keyword, jargs, known);
    let ends = keys
        .positional(cx, 1, "`Parent -> Child`")
        .and_then(|p| match p[0] {
            Term::Arrow { from, to } => Some((from.clone(), to.clone())),
            other => {
                cx.error_at(other.span(), "expected `Parent -> Child`");
                None
            }
        });
    let offsets =
        |cx: &mut Ctxt, key: &str| keys.require(cx, key).and_then(|t| value_list::<3>(cx, t));
    let at = offsets(cx, "at");
    let to_child = offsets(cx, "to_child");
    let named = |cx: &mut Ctxt, key: &str, what: &str| {
        keys.require(cx, key)
            .and_then(|t| ident(cx, t, what).cloned())
    };
    let kind = match keyword.to_string().as_str() {
        "revolute" => {
            let axis = keys.require(cx, "axis").and_then(|t| axis(cx, t));
            let angle = named(cx, "angle", "a coordinate name");
            let speed = named(cx, "speed", "a speed name");
            JointKindDecl::Revolute {
                axis: axis?,
                angle: angle?,
                speed: speed?,
            }
        }
        "prismatic" => {
            let axis = keys.require(cx, "axis").and_then(|t| axis(cx, t));
            let displacement = named(cx, "displacement", "a coordinate name");
            let speed = named(cx, "speed", "a speed name");
            JointKindDecl::Prismatic {
                axis: axis?,
                displacement: displacement?,
                speed: speed?,
            }
        }
        _ => JointKindDecl::Weld,
    };
    let (parent, child) = ends?;
    Some(JointDecl {
        keyword: keyword.clone(),
        kind,
        parent,
        child,
        at: at?,
        to_child: to_child?,
    })
}

/// Interprets the attribute. Errors go to `cx`; what could be understood is returned.
pub fn declarations(cx: &mut Ctxt, attr: &Attribute) -> Declarations {
    let mut reference_decl: Option<(ReferenceDecl, Span)> = None;
    let mut root_decl: Option<(RootDecl, Span)> = None;
    let mut bodies = Vec::new();
    let mut joints = Vec::new();
    let mut seen_reference = false;
    let mut seen_root = false;
    for arg in &attr.args {
        match (&arg.key, &arg.value) {
            (Some(key), term) if key == "reference" => {
                if std::mem::replace(&mut seen_reference, true) {
                    cx.error_spanned(key, "duplicate `reference`");
                } else if let Some(r) = reference(cx, term) {
                    reference_decl = Some((r, key.span()));
                }
            }
            (Some(key), term) if key == "root" => {
                if std::mem::replace(&mut seen_root, true) {
                    cx.error_spanned(key, "duplicate `root`");
                } else if let Some(r) = root(cx, term) {
                    root_decl = Some((r, key.span()));
                }
            }
            (Some(key), _) => cx.error_spanned(
                key,
                format!("unknown key `{key}`; expected `reference = ..`, `root = ..`, `body(..)` or `joint(..)`"),
            ),
            (None, Term::Call { name, args }) if name == "body" => {
                if let Some(b) = body(cx, name, args) {
                    bodies.push(b);
                }
            }
            (None, Term::Call { name, args }) if name == "joint" => {
                if let Some(j) = joint(cx, name, args) {
                    joints.push(j);
                }
            }
            (None, other) => cx.error_at(
                other.span(),
                "expected `reference = ..`, `root = ..`, `body(..)` or `joint(..)`",
            ),
        }
    }
    if !seen_root {
        cx.error_at(
            Span::call_site(),
            "the model needs `root = floating(..)` or `root = fixed(..)`",
        );
    }
    Declarations {
        reference: reference_decl.map_or(ReferenceDecl::Inertial, |r| r.0),
        root: root_decl.map(|r| r.0),
        bodies,
        joints,
    }
}
