//! Stage 5 of the macro: straight-line Rust from the derived equations.
//!
//! Every live interior node of the graph becomes one `let tN: f64 = ...;` in id order (children
//! first), so common subexpressions are computed once. Products divide by multiplying with a
//! reciprocal computed once per denominator. The code works on static nalgebra types and the
//! runtime's four-lane `F64x4` (the vectors [`crate::lanes`] plans), allocates nothing and calls
//! nothing but `sin`, `cos` and `sqrt`.

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use crate::expr::{term_groups, Graph, Id, Node, OpCounts, Rational, Symbol, SymbolKind};
use crate::frames::{Mat3, Vec3};
use crate::jacobian::{derive_jacobian, JacobianEquations};
use crate::kane::Equations;
use crate::lanes::{self, Lane, Op as LaneOp, Operand, Output, Plan, Seed};
use crate::model::{JointAxis, JointKind, Model, Reference, ValueRef};
use crate::prepare::{Constant, Prepared, Reach};

/// The path the generated code uses for the runtime crate.
fn runtime() -> TokenStream {
    quote!(::kane_runtime)
}

fn literal(r: Rational) -> TokenStream {
    let lit = Literal::f64_suffixed(r.to_f64());
    quote!(#lit)
}

/// Local names of leaves, stable and readable.
fn leaf_ident(model: &Model, s: Symbol) -> proc_macro2::Ident {
    let i = s.index as usize;
    match s.kind {
        SymbolKind::Param => format_ident!("p_{}", model.params[i]),
        SymbolKind::Coordinate => format_ident!("q_{}", model.q_names[i]),
        SymbolKind::Speed => format_ident!("u_{}", model.u_names[i]),
        SymbolKind::Time => format_ident!("time"),
        SymbolKind::Input => match actuator_index(model, s) {
            Some(a) => format_ident!("actuator_{}", model.actuators[a]),
            None => format_ident!("load_{}_{}", i / 6, i % 6),
        },
        SymbolKind::Constant => format_ident!("c_{i}"),
    }
}

/// The actuator input a symbol stands for (input symbols after the body loads' 6 NB).
fn actuator_index(model: &Model, s: Symbol) -> Option<usize> {
    let i = s.index as usize;
    let nb = model.bodies.len();
    (s.kind == SymbolKind::Input && i >= 6 * nb).then(|| i - 6 * nb)
}

/// Straight-line code for a set of roots, emitted in stages.
struct Code<'a> {
    g: &'a Graph,
    model: &'a Model,
    live: Vec<bool>,
    recip: Vec<bool>,
    emitted: Vec<bool>,
    /// In a prepared evaluation: which values and reciprocals are read from `__constants`.
    prepared: Option<&'a Prepared>,
}

impl<'a> Code<'a> {
    fn new(g: &'a Graph, model: &'a Model, roots: &[Id]) -> Code<'a> {
        let live = g.live(roots);
        let recip = g.reciprocal_bases(&live);
        Code {
            g,
            model,
            emitted: vec![false; g.len()],
            live,
            recip,
            prepared: None,
        }
    }

    /// Code for `roots` reading the parameter-only values of `prepared` from `__constants`.
    fn prepared(g: &'a Graph, model: &'a Model, prepared: &'a Prepared, roots: &[Id]) -> Code<'a> {
        let Reach { live, recip } = prepared.reach(g, roots);
        Code {
            g,
            model,
            emitted: vec![false; g.len()],
            live,
            recip,
            prepared: Some(prepared),
        }
    }

    /// The constants-array element holding node `id`'s value or reciprocal, in a prepared
    /// evaluation.
    fn constant_slot(&self, id: Id, reciprocal: bool) -> Option<TokenStream> {
        let c = if reciprocal {
            Constant::Reciprocal(id)
        } else {
            Constant::Value(id)
        };
        let k = self.prepared?.slot(c)?;
        Some(quote!(__constants[#k]))
    }

    /// The order of the `let`s: the values read from the constants first (they may be new
    /// nodes, with ids after their users'), then by id, children before parents.
    fn order(&self) -> Vec<usize> {
        let Some(p) = self.prepared else {
            return (0..self.g.len()).collect();
        };
        let hoisted = |i: usize| {
            let id = Id::from_index(i);
            self.live[i]
                && (p.slot(Constant::Value(id)).is_some()
                    || p.slot(Constant::Reciprocal(id)).is_some())
        };
        let (mut first, rest): (Vec<usize>, Vec<usize>) =
            (0..self.g.len()).partition(|&i| hoisted(i));
        first.extend(rest);
        first
    }

    fn operand(&self, id: Id) -> TokenStream {
        match self.g.node(id) {
            Node::Num(r) => literal(*r),
            Node::Sym(s) => {
                let i = leaf_ident(self.model, *s);
                quote!(#i)
            }
            _ => {
                let t = format_ident!("t{}", id.index());
                quote!(#t)
            }
        }
    }

    fn expression(&self, id: Id) -> TokenStream {
        match self.g.node(id) {
            Node::Num(_) | Node::Sym(_) => self.operand(id),
            Node::Add { terms, constant } => {
                let mut out = TokenStream::new();
                for (k, group) in term_groups(terms).iter().enumerate() {
                    let mut body = TokenStream::new();
                    let unit = group.magnitude.is_one();
                    for (i, &(t, minus)) in group.terms.iter().enumerate() {
                        let x = self.operand(t);
                        // Unit coefficients are not factored: each term keeps its own sign.
                        let minus = if unit { minus != group.negative } else { minus };
                        body.extend(match (i, minus) {
                            (0, _) => x,
                            (_, false) => quote!(+ #x),
                            (_, true) => quote!(- #x),
                        });
                    }
                    let term = match (unit, group.terms.len()) {
                        (true, _) => body,
                        (false, 1) => {
                            let m = literal(group.magnitude);
                            quote!(#m * #body)
                        }
                        (false, _) => {
                            let m = literal(group.magnitude);
                            quote!(#m * (#body))
                        }
                    };
                    out.extend(match (k, group.negative) {
                        (0, false) => term,
                        (0, true) => quote!(-#term),
                        (_, false) => quote!(+ #term),
                        (_, true) => quote!(- #term),
                    });
                }
                if !constant.is_zero() {
                    let m = literal(constant.abs());
                    out.extend(if constant.is_negative() {
                        quote!(- #m)
                    } else {
                        quote!(+ #m)
                    });
                }
                out
            }
            Node::Mul(factors) => {
                let factors = match self.prepared {
                    Some(p) => p.factors(self.g, id),
                    None => factors,
                };
                let mut items = Vec::new();
                for &(f, p) in factors.iter() {
                    let x = if p > 0 {
                        self.operand(f)
                    } else {
                        let r = format_ident!("r{}", f.index());
                        quote!(#r)
                    };
                    for _ in 0..p.abs() {
                        items.push(x.clone());
                    }
                }
                let mut items = items.into_iter();
                let first = items.next().unwrap_or_else(|| quote!(1.0f64));
                items.fold(first, |acc, x| quote!(#acc * #x))
            }
            Node::Sin(x) => {
                let x = self.operand(*x);
                quote!(#x.sin())
            }
            Node::Cos(x) => {
                let x = self.operand(*x);
                quote!(#x.cos())
            }
            Node::Sqrt(x) => {
                let x = self.operand(*x);
                quote!(#x.sqrt())
            }
        }
    }

    /// `let` statements for the live, selected nodes not emitted yet (leaves are bound by
    /// `bind`, which receives each live selected symbol).
    fn statements(
        &mut self,
        select: &dyn Fn(Id) -> bool,
        bind: &dyn Fn(Symbol) -> TokenStream,
    ) -> TokenStream {
        let mut lets: Vec<(proc_macro2::Ident, TokenStream)> = Vec::new();
        for i in self.order() {
            let id = Id::from_index(i);
            if !self.live[i] || self.emitted[i] || !select(id) {
                continue;
            }
            self.emitted[i] = true;
            match self.g.node(id) {
                Node::Num(_) => {}
                Node::Sym(s) => lets.push((leaf_ident(self.model, *s), bind(*s))),
                _ => lets.push((
                    format_ident!("t{i}"),
                    self.constant_slot(id, false)
                        .unwrap_or_else(|| self.expression(id)),
                )),
            }
            if self.recip[i] {
                let x = self.operand(id);
                lets.push((
                    format_ident!("r{i}"),
                    self.constant_slot(id, true)
                        .unwrap_or_else(|| quote!(1.0f64 / #x)),
                ));
            }
        }
        declare(&lets)
    }
}

/// `let`s for the named values, in order. Every `let` opens a lexical scope nested in the
/// previous one, and LLVM builds its debug information for nested scopes recursively, which
/// overflows its stack for the tens of thousands of values of a Jacobian. So the names are
/// declared in groups by one `let` each (`let (a, b, ..): (f64, f64, ..);`) and then assigned
/// in order: the nesting depth is the number of groups, the code the same.
fn declare(lets: &[(proc_macro2::Ident, TokenStream)]) -> TokenStream {
    declare_as(lets, &quote!(f64))
}

/// [`declare`] for values of type `ty`.
fn declare_as(lets: &[(proc_macro2::Ident, TokenStream)], ty: &TokenStream) -> TokenStream {
    const GROUP: usize = 256;
    let mut out = TokenStream::new();
    for group in lets.chunks(GROUP) {
        let names: Vec<&proc_macro2::Ident> = group.iter().map(|(n, _)| n).collect();
        let types = names.iter().map(|_| ty);
        out.extend(quote!(let (#(#names,)*): (#(#types,)*);));
        for (name, value) in group {
            out.extend(quote!(#name = #value;));
        }
    }
    out
}

fn vector3(code: &Code, v: &Vec3) -> TokenStream {
    let rt = runtime();
    let [a, b, c] = v.map(|x| code.operand(x));
    quote!(#rt::nalgebra::Vector3::new(#a, #b, #c))
}

fn matrix3(code: &Code, m: &Mat3) -> TokenStream {
    let rt = runtime();
    let e: Vec<TokenStream> = m.iter().flatten().map(|&x| code.operand(x)).collect();
    quote!(#rt::nalgebra::Matrix3::new(#(#e),*))
}

fn svector(code: &Code, v: &[Id]) -> TokenStream {
    let rt = runtime();
    let n = v.len();
    let e: Vec<TokenStream> = v.iter().map(|&x| code.operand(x)).collect();
    quote!(#rt::nalgebra::SVector::<f64, #n>::from([#(#e),*]))
}

fn smatrix(code: &Code, m: &[Vec<Id>]) -> TokenStream {
    let rt = runtime();
    let n = m.len();
    // nalgebra builds a matrix from an array of columns.
    let cols: Vec<TokenStream> = (0..n)
        .map(|c| {
            let e: Vec<TokenStream> = (0..n).map(|r| code.operand(m[r][c])).collect();
            quote!([#(#e),*])
        })
        .collect();
    quote!(#rt::nalgebra::SMatrix::<f64, #n, #n>::from([#(#cols),*]))
}

/// An `SMatrix<f64, rows, cols>` from row-major ids (`m[row][col]`, `cols` columns).
fn rmatrix(code: &Code, m: &[Vec<Id>], cols: usize) -> TokenStream {
    let rt = runtime();
    let rows = m.len();
    if cols == 0 {
        // `from([])` is ambiguous for an empty matrix.
        return quote!(#rt::nalgebra::SMatrix::<f64, #rows, 0>::zeros());
    }
    let columns: Vec<TokenStream> = (0..cols)
        .map(|c| {
            let e: Vec<TokenStream> = (0..rows).map(|r| code.operand(m[r][c])).collect();
            quote!([#(#e),*])
        })
        .collect();
    quote!(#rt::nalgebra::SMatrix::<f64, #rows, #cols>::from([#(#columns),*]))
}

fn op_count_tokens(ops: OpCounts) -> TokenStream {
    let rt = runtime();
    let OpCounts {
        add,
        mul,
        div,
        func,
    } = ops;
    quote!(#rt::OpCount { add: #add, mul: #mul, div: #div, func: #func })
}

/// Everything the generated impl needs besides the token streams of its bodies.
pub struct Generated {
    /// The impls (`KaneModel`, `ModelSizes`, `Default`) as tokens.
    pub tokens: TokenStream,
    /// Their operation counts.
    pub operations: Operations,
}

/// Operation counts per generated function, per evaluation (the parameter-only values read from
/// the constants), and of the constants once.
#[derive(Clone, Copy, Debug)]
pub struct Operations {
    /// q' = f(q, u).
    pub qdot: OpCounts,
    /// The mass matrix A(q).
    pub mass_matrix: OpCounts,
    /// The forcing w(q, u, loads).
    pub forcing: OpCounts,
    /// The per-body kinematics the loads need.
    pub kinematics: OpCounts,
    /// q' and u' together, with the LDL^T solve, per prepared evaluation (the parameter-only
    /// values read from the constants).
    pub derivatives: OpCounts,
    /// `constants()`: the parameter-only values, once per model.
    pub constants: OpCounts,
    /// `derivatives_with_jacobian`: the values and every Jacobian block.
    pub jacobian: OpCounts,
}

/// q', u', and the kinematics, roots of the value computation.
fn value_roots(eq: &Equations) -> Vec<Id> {
    let mut roots = eq.qdot.clone();
    roots.extend(&eq.udot);
    roots.extend(kinematics_roots(eq));
    roots
}

/// The roots of every generated function of the state: the values, the Jacobian, A, w and the
/// spring energy (their parameter-only parts are one constants array).
fn state_roots(eq: &Equations, jac: Option<&JacobianEquations>) -> Vec<Id> {
    let mut roots = value_roots(eq);
    roots.extend(eq.mass_matrix.iter().flatten());
    roots.extend(&eq.forcing);
    roots.push(eq.spring_energy);
    if let Some(jac) = jac {
        roots.extend(jac.roots());
    }
    roots
}

fn kinematics_roots(eq: &Equations) -> Vec<Id> {
    let mut roots = Vec::new();
    for k in &eq.kinematics {
        roots.extend(k.position);
        roots.extend(k.dcm.iter().flatten());
        roots.extend(k.angular_velocity);
        roots.extend(k.velocity);
    }
    roots
}

/// Operation counts of each generated function, after common-subexpression elimination (the
/// Jacobian's zero without a symbolic one: `jacobian = false` takes differences at run time).
/// `prepared` is the models' parameter-only part (`state_roots`), whose constants are counted.
pub fn operations(
    eq: &Equations,
    jac: Option<&JacobianEquations>,
    prepared: &Prepared,
) -> Operations {
    let g = &eq.graph;
    let count = |roots: &[Id]| prepared.op_counts(g, roots);
    let a: Vec<Id> = eq.mass_matrix.iter().flatten().copied().collect();
    let mut all = eq.qdot.clone();
    all.extend(&eq.udot);
    let jacobian = jac.map_or(OpCounts::default(), |jac| {
        let mut with_jacobian = all.clone();
        with_jacobian.extend(kinematics_roots(eq));
        with_jacobian.extend(jac.roots());
        count(&with_jacobian)
    });
    Operations {
        jacobian,
        qdot: count(&eq.qdot),
        mass_matrix: count(&a),
        forcing: count(&eq.forcing),
        kinematics: count(&kinematics_roots(eq)),
        derivatives: count(&all),
        constants: prepared.constants_op_counts(g),
    }
}

/// The derived equations as text: partial velocities, q', A, w, with operation counts.
pub fn equations_text(model: &Model, eq: &Equations, ops: &Operations) -> String {
    let g = &eq.graph;
    let mut outputs = Vec::new();
    for (i, body) in model.bodies.iter().enumerate() {
        for (k, u) in model.u_names.iter().enumerate() {
            for c in 0..3 {
                outputs.push((
                    format!("partial_v[{}][{u}][{}]", body.name, c + 1),
                    eq.partial_velocities[i][k][c],
                ));
            }
        }
        for (k, u) in model.u_names.iter().enumerate() {
            for c in 0..3 {
                outputs.push((
                    format!("partial_w[{}][{u}][{}]", body.name, c + 1),
                    eq.partial_angular_velocities[i][k][c],
                ));
            }
        }
    }
    for (i, q) in model.q_names.iter().enumerate() {
        outputs.push((format!("d/dt {q}"), eq.qdot[i]));
    }
    for k in 0..eq.forcing.len() {
        for l in k..eq.forcing.len() {
            outputs.push((
                format!("A[{}][{}]", model.u_names[k], model.u_names[l]),
                eq.mass_matrix[k][l],
            ));
        }
    }
    for (k, u) in model.u_names.iter().enumerate() {
        outputs.push((format!("w[{u}]"), eq.forcing[k]));
    }
    format!(
        "# Kane's equations of {}\n# q = ({}), u = ({}), bodies = ({})\n# q': {}\n# A: {}\n# w: {}\n# kinematics: {}\n# q' and u' with the LDL^T solve: {}\n# constants (once per model): {}\n{}",
        model.ident,
        model.q_names.join(", "),
        model.u_names.join(", "),
        model.bodies.iter().map(|b| b.name.as_str()).collect::<Vec<_>>().join(", "),
        ops.qdot,
        ops.mass_matrix,
        ops.forcing,
        ops.kinematics,
        ops.derivatives,
        ops.constants,
        g.listing(&outputs),
    )
}

/// The leaf bindings of the generated functions that take `(q, u, loads: &Loads)`.
fn bind_state(model: &Model, s: Symbol) -> TokenStream {
    let i = s.index as usize;
    match s.kind {
        SymbolKind::Param => {
            let f = &model.params[i];
            quote!(self.#f)
        }
        SymbolKind::Coordinate => quote!(q[#i]),
        SymbolKind::Speed => quote!(u[#i]),
        SymbolKind::Time => quote!(0.0f64),
        SymbolKind::Input => load_input(model, s, quote!(loads)),
        SymbolKind::Constant => {
            let c = Literal::f64_suffixed(model.constants[i]);
            quote!(#c)
        }
    }
}

/// A load input of `loads`: a body's force or torque component, or an actuator input.
fn load_input(model: &Model, s: Symbol, loads: TokenStream) -> TokenStream {
    if let Some(a) = actuator_index(model, s) {
        return quote!(#loads.joint[#a]);
    }
    let i = s.index as usize;
    let (b, c) = (i / 6, i % 6);
    if c < 3 {
        quote!(#loads.force[#b][#c])
    } else {
        let c = c - 3;
        quote!(#loads.torque[#b][#c])
    }
}

/// What every generated function is emitted from.
struct Emit<'a> {
    model: &'a Model,
    eq: &'a Equations,
    /// The prepared evaluation of the value roots (q', u', the kinematics).
    prepared: &'a Prepared,
    jac: Option<&'a JacobianEquations>,
    /// For each node, whether it depends on a load input.
    depends: Vec<bool>,
    nq: usize,
    nu: usize,
    nb: usize,
    na: usize,
}

impl Emit<'_> {
    /// `Loads<NB, NA>` (`Loads<NB>` without actuators).
    fn loads_type(&self) -> TokenStream {
        let (rt, nb, na) = (runtime(), self.nb, actuator_argument(self.na));
        quote!(#rt::Loads<#nb #na>)
    }

    /// `LoadsJacobian<NQ, NU, NB, NA>`.
    fn loads_jacobian_type(&self) -> TokenStream {
        let (rt, nq, nu, nb) = (runtime(), self.nq, self.nu, self.nb);
        let na = actuator_argument(self.na);
        quote!(#rt::LoadsJacobian<#nq, #nu, #nb #na>)
    }

    /// The bindings of the leaves computed after the loads closure (`__loads`).
    fn bind_loads(&self, s: Symbol) -> TokenStream {
        load_input(self.model, s, quote!(__loads))
    }

    /// Straight-line code for `roots` with every leaf bound by [`bind_state`].
    /// Straight-line code for `roots`, the parameter-only values read from `__constants`
    /// (bound first from `self.constants()`).
    fn code(&self, roots: &[Id]) -> (Code<'_>, TokenStream) {
        let mut code = Code::prepared(&self.eq.graph, self.model, self.prepared, roots);
        let mut body = self.bind_constants();
        body.extend(code.statements(&|_| true, &|s| bind_state(self.model, s)));
        (code, body)
    }

    /// `let __constants = self.constants();`, for the functions that are not handed them.
    fn bind_constants(&self) -> TokenStream {
        let k = self.prepared.items.len();
        quote!(let __constants: [f64; #k] = self.constants();)
    }

    /// Straight-line code for parameter-only `roots`, everything computed.
    fn plain_code(&self, roots: &[Id]) -> (Code<'_>, TokenStream) {
        let mut code = Code::new(&self.eq.graph, self.model, roots);
        let body = code.statements(&|_| true, &|s| bind_state(self.model, s));
        (code, body)
    }

    /// The per-body `BodyKinematics` array, from nodes `code` has emitted.
    fn kinematics_array(&self, code: &Code) -> TokenStream {
        let rt = runtime();
        let items: Vec<TokenStream> = self
            .eq
            .kinematics
            .iter()
            .map(|k| {
                let p = vector3(code, &k.position);
                let d = matrix3(code, &k.dcm);
                let w = vector3(code, &k.angular_velocity);
                let v = vector3(code, &k.velocity);
                quote!(#rt::BodyKinematics { position: #p, dcm: #d, angular_velocity: #w, velocity: #v })
            })
            .collect();
        quote!([#(#items),*])
    }

    fn qdot_fn(&self) -> TokenStream {
        let (rt, nq, nu) = (runtime(), self.nq, self.nu);
        let (code, body) = self.code(&self.eq.qdot);
        let out = svector(&code, &self.eq.qdot);
        quote! {
            fn qdot(&self, q: &#rt::nalgebra::SVector<f64, #nq>, u: &#rt::nalgebra::SVector<f64, #nu>) -> #rt::nalgebra::SVector<f64, #nq> {
                #body
                #out
            }
        }
    }

    fn mass_matrix_fn(&self) -> TokenStream {
        let (rt, nq, nu) = (runtime(), self.nq, self.nu);
        let roots: Vec<Id> = self.eq.mass_matrix.iter().flatten().copied().collect();
        let (code, body) = self.code(&roots);
        let out = smatrix(&code, &self.eq.mass_matrix);
        quote! {
            fn mass_matrix(&self, q: &#rt::nalgebra::SVector<f64, #nq>) -> #rt::nalgebra::SMatrix<f64, #nu, #nu> {
                #body
                #out
            }
        }
    }

    fn forcing_fn(&self) -> TokenStream {
        let (rt, nq, nu) = (runtime(), self.nq, self.nu);
        let (code, body) = self.code(&self.eq.forcing);
        let out = svector(&code, &self.eq.forcing);
        let loads_ty = self.loads_type();
        quote! {
            fn forcing(&self, q: &#rt::nalgebra::SVector<f64, #nq>, u: &#rt::nalgebra::SVector<f64, #nu>, loads: &#loads_ty) -> #rt::nalgebra::SVector<f64, #nu> {
                #body
                #out
            }
        }
    }

    fn kinematics_fn(&self) -> TokenStream {
        let (rt, nq, nu, nb) = (runtime(), self.nq, self.nu, self.nb);
        let (code, body) = self.code(&kinematics_roots(self.eq));
        let out = self.kinematics_array(&code);
        quote! {
            fn kinematics(&self, q: &#rt::nalgebra::SVector<f64, #nq>, u: &#rt::nalgebra::SVector<f64, #nu>) -> [#rt::BodyKinematics; #nb] {
                #body
                #out
            }
        }
    }

    /// Code staged around the loads closure: every node that does not depend on a load input,
    /// then (after the closure) every node that does.
    fn staged(&self, roots: &[Id]) -> (Code<'_>, TokenStream) {
        let mut code = Code::prepared(&self.eq.graph, self.model, self.prepared, roots);
        let before = code.statements(&|id| !self.depends[id.index()], &|s| {
            bind_state(self.model, s)
        });
        (code, before)
    }

    /// `type Constants` and `constants()`: the parameter-only values the prepared evaluation
    /// reads (see [`crate::prepare`]).
    fn constants_fn(&self) -> TokenStream {
        let k = self.prepared.items.len();
        let (code, body) = self.plain_code(&self.prepared.constant_roots());
        let items = self.prepared.items.iter().map(|c| match *c {
            Constant::Value(id) => code.operand(id),
            Constant::Reciprocal(id) => {
                let x = code.operand(id);
                quote!(1.0f64 / #x)
            }
        });
        quote! {
            type Constants = [f64; #k];
            #[inline]
            fn constants(&self) -> [f64; #k] {
                #body
                [#(#items),*]
            }
        }
    }

    /// `derivatives_prepared` and `derivatives_into`: everything before the loads
    /// (parameter-only values read from the constants), then the loads, then the rest; the
    /// outputs the lanes plan computes ([`crate::lanes`]) in four-lane vectors, each vector
    /// after the scalars it reads. And `derivatives`, the same evaluation with the plan's
    /// constant vectors computed from the parameters and its reciprocal parameters divided by
    /// (where the plan allows; otherwise the trait's default, `constants()` and the prepared
    /// evaluation).
    fn derivatives_fn(&self) -> TokenStream {
        let (rt, nq, nu, nb) = (runtime(), self.nq, self.nu, self.nb);
        let k = self.prepared.items.len();
        let g = &self.eq.graph;
        let plan = lanes::plan(g, self.prepared, [nq, nu], &seeds(self.model, self.eq));
        let computed =
            lanes::plan_constants(g, self.prepared, &plan).map(|(constants, of_load)| {
                ConstantVectors {
                    plan: constants,
                    of_load,
                    divisions: lanes::divisions(g, &plan),
                }
            });
        let mut roots: Vec<Id> = self.scalar_outputs(&plan).map(|(_, x)| x).collect();
        roots.extend(kinematics_roots(self.eq));
        let mut scalars = plan.scalars();
        scalars.extend(computed.iter().flat_map(|c| c.plan.scalars()));
        scalars.extend(
            computed
                .iter()
                .flat_map(|c| c.divisions.iter().map(|&(_, _, p)| Operand::Node(p))),
        );
        roots.extend(scalars.iter().map(|x| match *x {
            Operand::Node(id) | Operand::Recip(id) => id,
        }));
        let mut code = Code::prepared(g, self.model, self.prepared, &roots);
        for x in &scalars {
            if let Operand::Recip(id) = *x {
                code.recip[id.index()] = true;
            }
        }
        let before = code.statements(&|id| !self.depends[id.index()], &|s| {
            bind_state(self.model, s)
        });
        let op_depends = self.op_dependence(&plan);
        let vectors_before =
            |computed| vector_lets(&code, &plan, &|k| !op_depends[k], vector_ident, computed);
        let prepared_vectors = vectors_before(None);
        let plain_vectors = computed.as_ref().map(|c| {
            let constant_vectors = vector_lets(&code, &c.plan, &|_| true, constant_ident, None);
            let vectors = vectors_before(Some(c));
            quote!(#constant_vectors #vectors)
        });
        let kin = self.kinematics_array(&code);
        let after = code.statements(&|id| self.depends[id.index()], &|s| self.bind_loads(s));
        let vectors_after =
            |computed| vector_lets(&code, &plan, &|k| op_depends[k], vector_ident, computed);
        let (prepared_after, plain_after) = (
            vectors_after(None),
            computed.as_ref().map(|c| vectors_after(Some(c))),
        );
        let loads_ty = self.loads_type();
        let outputs = |into: bool| self.output_tokens(&code, &plan, into);
        let (into_outputs, pair_outputs) = (outputs(true), outputs(false));
        let ns = nq + nu;
        // One evaluation, emitted into each function (each stores its own way; `derivatives`
        // computes its constant vectors from the parameters).
        let body = |vectors_before: TokenStream, vectors_after: TokenStream| {
            quote! {
                #before
                #vectors_before
                let __kinematics: [#rt::BodyKinematics; #nb] = #kin;
                let __loads: #loads_ty = loads(&__kinematics);
                #after
                #vectors_after
            }
        };
        let pair = |body: TokenStream| {
            quote! {
                #body
                let mut __pair = (#rt::nalgebra::SVector::<f64, #nq>::zeros(), #rt::nalgebra::SVector::<f64, #nu>::zeros());
                {
                    let __qd = __pair.0.as_mut_slice();
                    let __ud = __pair.1.as_mut_slice();
                    #pair_outputs
                }
                __pair
            }
        };
        // Loaded from the constants array, the constant vectors of an inlined `constants()`
        // come through memory in other groupings than it stores them (a stall on every load).
        let plain = plain_vectors.zip(plain_after).map(|(vectors, after)| {
            let constants = self.bind_constants();
            let evaluation = pair(body(vectors, after));
            quote! {
                #[inline]
                fn derivatives<F>(&self, q: &#rt::nalgebra::SVector<f64, #nq>, u: &#rt::nalgebra::SVector<f64, #nu>, loads: F)
                    -> (#rt::nalgebra::SVector<f64, #nq>, #rt::nalgebra::SVector<f64, #nu>)
                where
                    F: ::core::ops::FnOnce(&[#rt::BodyKinematics; #nb]) -> #loads_ty,
                {
                    #constants
                    #evaluation
                }
            }
        });
        let (body, prepared_pair) = (
            body(prepared_vectors.clone(), prepared_after.clone()),
            pair(body(prepared_vectors, prepared_after)),
        );
        quote! {
            #plain

            #[inline]
            fn derivatives_into<F>(&self, __constants: &[f64; #k], q: &#rt::nalgebra::SVector<f64, #nq>, u: &#rt::nalgebra::SVector<f64, #nu>, loads: F, out: &mut [f64])
            where
                F: ::core::ops::FnOnce(&[#rt::BodyKinematics; #nb]) -> #loads_ty,
            {
                let __out = &mut out[..#ns];
                #body
                #into_outputs
            }

            #[inline]
            fn derivatives_prepared<F>(&self, __constants: &[f64; #k], q: &#rt::nalgebra::SVector<f64, #nq>, u: &#rt::nalgebra::SVector<f64, #nu>, loads: F)
                -> (#rt::nalgebra::SVector<f64, #nq>, #rt::nalgebra::SVector<f64, #nu>)
            where
                F: ::core::ops::FnOnce(&[#rt::BodyKinematics; #nb]) -> #loads_ty,
            {
                #prepared_pair
            }
        }
    }

    /// The outputs' stores: into one array `__out` (`into`), or into `__qd` and `__ud`. Vector
    /// stores come first, by position; in one array a group of three is stored four wide when
    /// the value after it is in the array, since that is written later (by a later store or a
    /// scalar).
    fn output_tokens(&self, code: &Code, plan: &Plan, into: bool) -> TokenStream {
        let (nq, nu) = (self.nq, self.nu);
        let place = |o: Output| match (o, into) {
            (Output::Q(i), true) => ("__out", i, nq + nu),
            (Output::U(i), true) => ("__out", nq + i, nq + nu),
            (Output::Q(i), false) => ("__qd", i, nq),
            (Output::U(i), false) => ("__ud", i, nu),
        };
        let mut stores: Vec<&(usize, Seed)> = plan.stores.iter().collect();
        stores.sort_by_key(|(_, seed)| place(seed.outputs[0]).1);
        let mut out = TokenStream::new();
        for (op, seed) in stores {
            out.extend(store_tokens(*op, seed, &place, into));
        }
        for (o, x) in self.scalar_outputs(plan) {
            let ((target, p, _), v) = (place(o), code.operand(x));
            let target = format_ident!("{}", target);
            out.extend(quote!(#target[#p] = #v;));
        }
        out
    }

    /// The outputs (q' and u') the plan leaves to scalar code, with their expressions.
    fn scalar_outputs<'p>(&'p self, plan: &'p Plan) -> impl Iterator<Item = (Output, Id)> + 'p {
        let vectorised: Vec<Output> = plan.outputs().collect();
        let q = self
            .eq
            .qdot
            .iter()
            .enumerate()
            .map(|(i, &x)| (Output::Q(i), x));
        let u = self
            .eq
            .udot
            .iter()
            .enumerate()
            .map(|(i, &x)| (Output::U(i), x));
        q.chain(u).filter(move |(o, _)| !vectorised.contains(o))
    }

    /// For each operation of `plan`, whether it depends on a load input (and so comes after
    /// the loads closure).
    fn op_dependence(&self, plan: &Plan) -> Vec<bool> {
        let mut dep = Vec::with_capacity(plan.ops.len());
        let scalar = |x: &Operand| match *x {
            Operand::Node(id) | Operand::Recip(id) => self.depends[id.index()],
        };
        for op in &plan.ops {
            let d = match op {
                LaneOp::Load(..) | LaneOp::LoadConstants(_) => false,
                LaneOp::Splat(x) => scalar(x),
                LaneOp::Gather(lanes) => lanes.iter().any(|l| match l {
                    Lane::Val(x) => scalar(x),
                    _ => false,
                }),
                LaneOp::Permute(a, _) | LaneOp::Neg(a) | LaneOp::Recip(a) => dep[*a],
                LaneOp::Add(a, b) | LaneOp::Sub(a, b) | LaneOp::Mul(a, b) => dep[*a] || dep[*b],
                LaneOp::MulAdd(a, b, c) => dep[*a] || dep[*b] || dep[*c],
            };
            dep.push(d);
        }
        dep
    }

    /// `derivatives_with_jacobian`: the same staging, with the kinematics' Jacobian handed to
    /// the loads closure and the loads' Jacobian chained numerically afterwards.
    fn jacobian_fn(&self) -> TokenStream {
        let (rt, nq, nu, nb) = (runtime(), self.nq, self.nu, self.nb);
        let (loads_ty, lj_ty, na) = (self.loads_type(), self.loads_jacobian_type(), self.na);
        let na_arg = actuator_argument(na);
        let signature = quote! {
            fn derivatives_with_jacobian<F>(&self, q: &#rt::nalgebra::SVector<f64, #nq>, u: &#rt::nalgebra::SVector<f64, #nu>, loads: F)
                -> (#rt::nalgebra::SVector<f64, #nq>, #rt::nalgebra::SVector<f64, #nu>, #rt::Jacobian<#nq, #nu, #nb #na_arg>)
            where
                F: ::core::ops::FnOnce(&[#rt::BodyKinematics; #nb], &[#rt::KinematicsJacobian<#nq, #nu>; #nb])
                    -> (#loads_ty, ::core::option::Option<#lj_ty>),
        };
        let Some(jac) = self.jac else {
            return quote! {
                #signature
                {
                    #rt::differences::derivatives_with_jacobian(self, q, u, loads)
                }
            };
        };
        let mut roots = value_roots(self.eq);
        roots.extend(jac.roots());
        let (mut code, before) = self.staged(&roots);
        let constants = self.bind_constants();
        let kin = self.kinematics_array(&code);
        let kin_jac: Vec<TokenStream> = jac
            .kinematics
            .iter()
            .map(|k| {
                let p = rmatrix(&code, &k.position_q, nq);
                let d: Vec<TokenStream> = k.dcm_q.iter().map(|m| matrix3(&code, m)).collect();
                let wq = rmatrix(&code, &k.angular_velocity_q, nq);
                let wu = rmatrix(&code, &k.angular_velocity_u, nu);
                let vq = rmatrix(&code, &k.velocity_q, nq);
                let vu = rmatrix(&code, &k.velocity_u, nu);
                quote!(#rt::KinematicsJacobian {
                    position_q: #p, dcm_q: [#(#d),*], angular_velocity_q: #wq,
                    angular_velocity_u: #wu, velocity_q: #vq, velocity_u: #vu,
                })
            })
            .collect();
        let after = code.statements(&|id| self.depends[id.index()], &|s| self.bind_loads(s));
        let joint_chain = (na > 0).then(|| {
            quote! {
                __udot_q += __udot_joint * __lj.joint_q;
                __udot_u += __udot_joint * __lj.joint_u;
            }
        });
        let qd = svector(&code, &self.eq.qdot);
        let ud = svector(&code, &self.eq.udot);
        let uj = rmatrix(&code, &jac.udot_actuators, na);
        let qq = rmatrix(&code, &jac.qdot_q, nq);
        let qu = rmatrix(&code, &jac.qdot_u, nu);
        let uq = rmatrix(&code, &jac.udot_q, nq);
        let uu = rmatrix(&code, &jac.udot_u, nu);
        let load_block = |b: usize, first: usize| {
            let m: Vec<Vec<Id>> = jac
                .udot_loads
                .iter()
                .map(|row| row[6 * b + first..6 * b + first + 3].to_vec())
                .collect();
            rmatrix(&code, &m, 3)
        };
        let forces: Vec<TokenStream> = (0..nb).map(|b| load_block(b, 0)).collect();
        let torques: Vec<TokenStream> = (0..nb).map(|b| load_block(b, 3)).collect();
        quote! {
            #signature
            {
                #constants
                #before
                let __kinematics: [#rt::BodyKinematics; #nb] = #kin;
                let __kinematics_jacobian: [#rt::KinematicsJacobian<#nq, #nu>; #nb] = [#(#kin_jac),*];
                let (__loads, __loads_jacobian): (#loads_ty, ::core::option::Option<#lj_ty>) =
                    loads(&__kinematics, &__kinematics_jacobian);
                #after
                let __udot_force: [#rt::nalgebra::SMatrix<f64, #nu, 3>; #nb] = [#(#forces),*];
                let __udot_torque: [#rt::nalgebra::SMatrix<f64, #nu, 3>; #nb] = [#(#torques),*];
                let mut __udot_q: #rt::nalgebra::SMatrix<f64, #nu, #nq> = #uq;
                let mut __udot_u: #rt::nalgebra::SMatrix<f64, #nu, #nu> = #uu;
                let __udot_joint: #rt::nalgebra::SMatrix<f64, #nu, #na> = #uj;
                if let ::core::option::Option::Some(__lj) = __loads_jacobian {
                    #joint_chain
                    // Blocks that are exactly zero (e.g. loads independent of the speeds) are
                    // skipped: a comparison instead of a matrix product.
                    for __b in 0..#nb {
                        if __lj.force_q[__b] != #rt::nalgebra::SMatrix::<f64, 3, #nq>::zeros() {
                            __udot_q += __udot_force[__b] * __lj.force_q[__b];
                        }
                        if __lj.torque_q[__b] != #rt::nalgebra::SMatrix::<f64, 3, #nq>::zeros() {
                            __udot_q += __udot_torque[__b] * __lj.torque_q[__b];
                        }
                        if __lj.force_u[__b] != #rt::nalgebra::SMatrix::<f64, 3, #nu>::zeros() {
                            __udot_u += __udot_force[__b] * __lj.force_u[__b];
                        }
                        if __lj.torque_u[__b] != #rt::nalgebra::SMatrix::<f64, 3, #nu>::zeros() {
                            __udot_u += __udot_torque[__b] * __lj.torque_u[__b];
                        }
                    }
                }
                (#qd, #ud, #rt::Jacobian {
                    qdot_q: #qq, qdot_u: #qu, udot_q: __udot_q, udot_u: __udot_u,
                    udot_force: __udot_force, udot_torque: __udot_torque, udot_joint: __udot_joint,
                })
            }
        }
    }

    /// `spring_energy(q)`: the joint springs' potential.
    fn spring_energy_fn(&self) -> TokenStream {
        let (rt, nq) = (runtime(), self.nq);
        let (code, body) = self.code(&[self.eq.spring_energy]);
        let out = code.operand(self.eq.spring_energy);
        quote! {
            fn spring_energy(&self, q: &#rt::nalgebra::SVector<f64, #nq>) -> f64 {
                #body
                #out
            }
        }
    }

    /// `joint_springs()` and `joint_dampers()`: each spring's stiffness at its coordinate's
    /// slot of q, each damper's coefficient at its speed's slot of u, zero elsewhere.
    fn joint_coefficients_fns(&self) -> TokenStream {
        let (rt, nq, nu, model) = (runtime(), self.nq, self.nu, self.model);
        let value = |v: ValueRef| match v {
            ValueRef::Param(i) => {
                let f = &model.params[i];
                quote!(self.#f)
            }
            ValueRef::Number(r) => {
                let x = r.to_f64();
                quote!(#x)
            }
            ValueRef::Constant(i) => {
                let x = model.constants[i];
                quote!(#x)
            }
        };
        let (mut springs, mut dampers) = (Vec::new(), Vec::new());
        for j in &model.joints {
            let Some((coordinate, speed)) = j.kind.single_axis() else {
                continue;
            };
            if let Some(k) = j.forces.spring {
                let k = value(k);
                springs.push(quote!(k[#coordinate] = #k;));
            }
            if let Some(c) = j.forces.damper {
                let c = value(c);
                dampers.push(quote!(c[#speed] = #c;));
            }
        }
        // Without a spring or damper the vector stays zero (and needs no `mut`).
        let filled = |name: TokenStream, n: usize, sets: Vec<TokenStream>| {
            let zeros = quote!(#rt::nalgebra::SVector::<f64, #n>::zeros());
            if sets.is_empty() {
                zeros
            } else {
                quote!({
                    let mut #name = #zeros;
                    #(#sets)*
                    #name
                })
            }
        };
        let (springs, dampers) = (
            filled(quote!(k), nq, springs),
            filled(quote!(c), nu, dampers),
        );
        quote! {
            fn joint_springs(&self) -> #rt::nalgebra::SVector<f64, #nq> {
                #springs
            }

            fn joint_dampers(&self) -> #rt::nalgebra::SVector<f64, #nu> {
                #dampers
            }
        }
    }

    fn mass_properties_fn(&self) -> TokenStream {
        let (rt, nb) = (runtime(), self.nb);
        let mut mp_roots: Vec<Id> = self.eq.masses.clone();
        for m in &self.eq.inertias {
            mp_roots.extend(m.iter().flatten());
        }
        let (code, body) = self.plain_code(&mp_roots);
        let mp: Vec<TokenStream> = self
            .eq
            .masses
            .iter()
            .zip(&self.eq.inertias)
            .map(|(&m, i)| {
                let m = code.operand(m);
                let i = matrix3(&code, i);
                quote!(#rt::MassProperties { mass: #m, inertia: #i })
            })
            .collect();
        quote! {
            fn mass_properties(&self) -> [#rt::MassProperties; #nb] {
                #body
                [#(#mp),*]
            }
        }
    }
}

/// The outputs computed together in lanes: a floating root's Euler-parameter rates, position
/// rates, angular and linear accelerations.
pub(crate) fn seeds(model: &Model, eq: &Equations) -> Vec<Seed> {
    let crate::model::Root::Floating {
        orientation,
        angular,
        linear,
        position,
    } = model.root
    else {
        return Vec::new();
    };
    let q = |idx: &[usize]| Seed {
        outputs: idx.iter().map(|&i| Output::Q(i)).collect(),
        values: idx.iter().map(|&i| eq.qdot[i]).collect(),
    };
    let u = |idx: &[usize]| Seed {
        outputs: idx.iter().map(|&i| Output::U(i)).collect(),
        values: idx.iter().map(|&i| eq.udot[i]).collect(),
    };
    vec![q(&orientation), q(&position), u(&angular), u(&linear)]
}

fn vector_ident(k: usize) -> proc_macro2::Ident {
    format_ident!("__v{}", k)
}

/// The constant vectors of a plan computed from the parameters ([`lanes::plan_constants`]):
/// their operations, and which of them each load of the constants array becomes.
struct ConstantVectors {
    plan: Plan,
    of_load: Vec<(usize, usize)>,
    /// The multiplications by a broadcast reciprocal of a parameter, divisions by it instead
    /// ([`lanes::divisions`]).
    divisions: Vec<(usize, usize, Id)>,
}

fn constant_ident(k: usize) -> proc_macro2::Ident {
    format_ident!("__k{}", k)
}

/// `let`s of the plan's operations selected by `select`, reading the scalars `code` emits,
/// named by `ident`; the loads of the constants array read `computed` instead, if given.
fn vector_lets(
    code: &Code,
    plan: &Plan,
    select: &dyn Fn(usize) -> bool,
    ident: fn(usize) -> proc_macro2::Ident,
    computed: Option<&ConstantVectors>,
) -> TokenStream {
    let rt = runtime();
    let lanes_ty = quote!(#rt::lanes::F64x4);
    let scalar = |x: &Operand| match *x {
        Operand::Node(id) => code.operand(id),
        Operand::Recip(id) => {
            let r = format_ident!("r{}", id.index());
            quote!(#r)
        }
    };
    let mut lets = Vec::new();
    for (k, op) in plan.ops.iter().enumerate() {
        if !select(k) {
            continue;
        }
        let v = |i: &usize| ident(*i);
        let division = computed.and_then(|c| c.divisions.iter().find(|(op, _, _)| *op == k));
        if let Some(&(_, dividend, p)) = division {
            let (x, p) = (ident(dividend), code.operand(p));
            lets.push((ident(k), quote!(#x / #lanes_ty::splat(#p))));
            continue;
        }
        let value = match op {
            LaneOp::Load(st, at) => match st {
                lanes::State::Q => quote!(#lanes_ty::load(q.as_slice(), #at)),
                lanes::State::U => quote!(#lanes_ty::load(u.as_slice(), #at)),
            },
            LaneOp::LoadConstants(at) => match computed {
                Some(c) => {
                    let (_, top) = c
                        .of_load
                        .iter()
                        .find(|(load, _)| *load == k)
                        .expect("computed");
                    let top = constant_ident(*top);
                    quote!(#top)
                }
                None => quote!(#lanes_ty::load(__constants, #at)),
            },
            LaneOp::Splat(x) => {
                let x = scalar(x);
                quote!(#lanes_ty::splat(#x))
            }
            LaneOp::Gather(lanes) => {
                let l = lanes.iter().map(|l| match l {
                    Lane::Val(x) => scalar(x),
                    Lane::Num(r) => literal(*r),
                    Lane::Any => quote!(0.0f64),
                });
                quote!(#lanes_ty::new(#(#l),*))
            }
            LaneOp::Permute(a, p) => {
                let a = v(a);
                let imm = p
                    .iter()
                    .enumerate()
                    .fold(0i32, |m, (k, &l)| m | (i32::from(l) << (2 * k)));
                quote!(#a.permute::<#imm>())
            }
            LaneOp::Add(a, b) => {
                let (a, b) = (v(a), v(b));
                quote!(#a + #b)
            }
            LaneOp::Sub(a, b) => {
                let (a, b) = (v(a), v(b));
                quote!(#a - #b)
            }
            LaneOp::Mul(a, b) => {
                let (a, b) = (v(a), v(b));
                quote!(#a * #b)
            }
            LaneOp::MulAdd(a, b, c) => {
                let (a, b, c) = (v(a), v(b), v(c));
                quote!(#a.mul_add(#b, #c))
            }
            LaneOp::Neg(a) => {
                let a = v(a);
                quote!(-#a)
            }
            LaneOp::Recip(a) => {
                let a = v(a);
                quote!(#lanes_ty::splat(1.0f64) / #a)
            }
        };
        lets.push((ident(k), value));
    }
    declare_as(&lets, &lanes_ty)
}

/// Stores of a seed's lanes, each output at its `place` (the array's name, the index, the
/// array's length): one store of consecutive outputs of one array (four wide if `wide` and the
/// value after them is in the array), else lane by lane.
fn store_tokens(
    op: usize,
    seed: &Seed,
    place: &dyn Fn(Output) -> (&'static str, usize, usize),
    wide: bool,
) -> TokenStream {
    let v = vector_ident(op);
    let (target, first, n) = place(seed.outputs[0]);
    let len = seed.outputs.len();
    let consecutive = seed.outputs.iter().enumerate().all(|(k, &o)| {
        let (t, p, _) = place(o);
        t == target && p == first + k
    });
    if consecutive {
        let (target, lanes) = (
            format_ident!("{}", target),
            if wide && first + 4 <= n { 4 } else { len },
        );
        return quote!(#v.store(#target, #first, #lanes););
    }
    let mut out = quote!(let __lanes = #v.to_array(););
    for (k, &o) in seed.outputs.iter().enumerate() {
        let (t, p, _) = place(o);
        let t = format_ident!("{}", t);
        out.extend(quote!(#t[#p] = __lanes[#k];));
    }
    out
}

/// `FLOATING_ROOT`: where a floating root's slots are in q and u.
fn floating_root_tokens(model: &Model) -> TokenStream {
    let rt = runtime();
    let root_body = model.root_body;
    match model.root {
        crate::model::Root::Floating {
            orientation,
            angular,
            linear,
            position,
        } => quote! {
            ::core::option::Option::Some(#rt::FloatingRoot {
                body: #root_body,
                orientation: [#(#orientation),*],
                angular: [#(#angular),*],
                linear: [#(#linear),*],
                position: [#(#position),*],
            })
        },
        crate::model::Root::Fixed => quote!(::core::option::Option::None),
    }
}

/// The `impl KaneModel for ...` of a model (and `ModelSizes`, `Default`), one generated function
/// per `Emit` method. The Jacobian is derived here, on `eq`'s graph (new nodes only).
pub fn generate(model: &Model, eq: &mut Equations) -> Generated {
    let jac = model.symbolic_jacobian.then(|| derive_jacobian(eq));
    let roots = state_roots(eq, jac.as_ref());
    let prepared = Prepared::new(&mut eq.graph, &roots);
    let ops = operations(eq, jac.as_ref(), &prepared);
    let eq = &*eq;
    let rt = runtime();
    let ident = &model.ident;
    let (nq, nu, nb) = (model.q_names.len(), model.u_names.len(), model.bodies.len());
    let na = model.actuators.len();
    let na_arg = actuator_argument(na);
    let actuators = &model.actuators;
    let text = equations_text(model, eq, &ops);
    let name = ident.to_string();
    let q_names = &model.q_names;
    let u_names = &model.u_names;
    let body_names: Vec<&str> = model.bodies.iter().map(|b| b.name.as_str()).collect();
    let params: Vec<String> = model.params.iter().map(|p| p.to_string()).collect();
    let fields = &model.params;
    let reference = reference_tokens(model);
    let joints = joints_tokens(model);
    let floating = floating_root_tokens(model);
    let (nx, ns) = (6 + nq + nu, nq + nu);
    let sizes = quote! {
        impl #rt::ModelSizes for #ident {
            const NQ: usize = #nq;
            const NU: usize = #nu;
            const NB: usize = #nb;
            const NA: usize = #na;
            fn with_sizes<V: #rt::SizeVisitor<Self>>(visitor: V) -> V::Output {
                visitor.visit::<#nq, #nu, #nb, #na, #nx, #ns>()
            }
        }
    };
    let default_fields = model.fields.iter();
    let emit = Emit {
        model,
        eq,
        prepared: &prepared,
        jac: jac.as_ref(),
        depends: input_dependence(&eq.graph),
        nq,
        nu,
        nb,
        na,
    };
    let (mp_fn, kin_fn, qdot_fn) = (
        emit.mass_properties_fn(),
        emit.kinematics_fn(),
        emit.qdot_fn(),
    );
    let (mass_fn, forcing_fn) = (emit.mass_matrix_fn(), emit.forcing_fn());
    let (constants_fn, deriv_fn) = (emit.constants_fn(), emit.derivatives_fn());
    let jac_fn = emit.jacobian_fn();
    let (spring_fn, coefficients_fn) = (emit.spring_energy_fn(), emit.joint_coefficients_fns());
    let [oq, oa, ow, ok, od, oc, oj] = [
        ops.qdot,
        ops.mass_matrix,
        ops.forcing,
        ops.kinematics,
        ops.derivatives,
        ops.constants,
        ops.jacobian,
    ]
    .map(op_count_tokens);
    let tokens = quote! {
        #[allow(clippy::all, unused_variables, non_snake_case, unused_parens)]
        impl #rt::KaneModel<#nq, #nu, #nb #na_arg> for #ident {
            const NAME: &'static str = #name;
            const Q_NAMES: [&'static str; #nq] = [#(#q_names),*];
            const U_NAMES: [&'static str; #nu] = [#(#u_names),*];
            const BODY_NAMES: [&'static str; #nb] = [#(#body_names),*];
            const PARAMETERS: &'static [&'static str] = &[#(#params),*];
            const REFERENCE: #rt::ReferenceFrame = #reference;
            const JOINTS: &'static [#rt::JointInfo] = &[#(#joints),*];
            const ACTUATORS: [&'static str; #na] = [#(#actuators),*];
            const FLOATING_ROOT: ::core::option::Option<#rt::FloatingRoot> = #floating;
            const EQUATIONS: &'static str = #text;
            const OPERATIONS: #rt::Operations = #rt::Operations {
                qdot: #oq, mass_matrix: #oa, forcing: #ow, kinematics: #ok, derivatives: #od,
                constants: #oc, jacobian: #oj,
            };

            fn parameter(&self, name: &str) -> ::core::option::Option<f64> {
                match name {
                    #(#params => ::core::option::Option::Some(self.#fields),)*
                    _ => ::core::option::Option::None,
                }
            }

            fn set_parameter(&mut self, name: &str, value: f64) -> bool {
                match name {
                    #(#params => { self.#fields = value; true })*
                    _ => false,
                }
            }

            #mp_fn
            #kin_fn
            #qdot_fn
            #mass_fn
            #forcing_fn
            #constants_fn
            #deriv_fn
            #jac_fn
            #spring_fn
            #coefficients_fn
        }

        #sizes

        /// Every field zero (`Default::default()`), to be filled in by name.
        impl ::core::default::Default for #ident {
            fn default() -> Self {
                #ident { #(#default_fields: ::core::default::Default::default()),* }
            }
        }
    };
    Generated {
        tokens,
        operations: ops,
    }
}

/// `ReferenceFrame` of the model: how `a` moves relative to inertial space.
fn reference_tokens(model: &Model) -> TokenStream {
    let rt = runtime();
    match model.reference {
        Reference::Inertial => quote!(#rt::ReferenceFrame::Inertial),
        Reference::Rotating { axis, rate } => {
            let axis = axis + 1;
            let rate = match rate {
                ValueRef::Param(i) => {
                    let p = model.params[i].to_string();
                    quote!(#rt::FrameRate::Parameter(#p))
                }
                ValueRef::Number(r) => {
                    let r = literal(r);
                    quote!(#rt::FrameRate::Literal(#r))
                }
                ValueRef::Constant(i) => {
                    let r = Literal::f64_suffixed(model.constants[i]);
                    quote!(#rt::FrameRate::Literal(#r))
                }
            };
            quote!(#rt::ReferenceFrame::Rotating { axis: #axis, rate: #rate })
        }
    }
}

/// `, NA` after the sizes of a generic type or trait with actuators; nothing without (the
/// parameter defaults to 0, so existing models' impls read as before).
fn actuator_argument(na: usize) -> TokenStream {
    if na == 0 {
        TokenStream::new()
    } else {
        quote!(, #na)
    }
}

/// One `JointInfo` per joint, in declaration order.
fn joints_tokens(model: &Model) -> Vec<TokenStream> {
    let rt = runtime();
    let option = |i: Option<usize>| match i {
        Some(i) => quote!(::core::option::Option::Some(#i)),
        None => quote!(::core::option::Option::None),
    };
    let axis_tokens = |axis: JointAxis| match axis {
        JointAxis::Index(k) => {
            let k = k + 1;
            quote!(#rt::JointAxis::Frame(#k))
        }
        JointAxis::Vector { .. } => quote!(#rt::JointAxis::Vector),
    };
    model
        .joints
        .iter()
        .map(|j| {
            let (parent, child) = (j.parent, j.child);
            let (kind, coordinate, speed) = match j.kind {
                JointKind::Revolute {
                    axis,
                    coordinate,
                    speed,
                } => {
                    let axis = axis_tokens(axis);
                    (
                        quote!(#rt::JointType::Revolute { axis: #axis }),
                        Some(coordinate),
                        Some(speed),
                    )
                }
                JointKind::Prismatic {
                    axis,
                    coordinate,
                    speed,
                } => {
                    let axis = axis_tokens(axis);
                    (
                        quote!(#rt::JointType::Prismatic { axis: #axis }),
                        Some(coordinate),
                        Some(speed),
                    )
                }
                JointKind::Spherical {
                    orientation,
                    angular,
                } => (
                    quote!(#rt::JointType::Spherical),
                    Some(orientation[0]),
                    Some(angular[0]),
                ),
                JointKind::Weld => (quote!(#rt::JointType::Weld), None, None),
            };
            let (coordinate, speed) = (option(coordinate), option(speed));
            let actuator = option(j.forces.actuator);
            let mounted = j.frame.is_some();
            quote!(#rt::JointInfo { kind: #kind, parent: #parent, child: #child, coordinate: #coordinate, speed: #speed, actuator: #actuator, mounted: #mounted })
        })
        .collect()
}

/// For each node, whether it depends on a load input.
fn input_dependence(g: &Graph) -> Vec<bool> {
    let mut dep = vec![false; g.len()];
    for i in 0..g.len() {
        let id = Id::from_index(i);
        dep[i] = match g.node(id) {
            Node::Sym(s) => s.kind == SymbolKind::Input,
            _ => g.children(id).iter().any(|c| dep[c.index()]),
        };
    }
    dep
}
