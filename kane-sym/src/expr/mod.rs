//! A hash-consed expression DAG.
//!
//! Expressions live in one arena ([`Graph`]) and are addressed by [`Id`]. A node's children always
//! have smaller ids than the node itself, so the arena order is a topological order and code
//! generation is one `let` per live node. Every node is interned: building the same expression
//! twice returns the same id, which makes common subexpressions shared by construction.
//!
//! Canonical forms kept by the constructors:
//! - a sum is `c0 + c1 t1 + c2 t2 + ...` with exact rational coefficients, terms sorted by id,
//!   no nested sums and no zero coefficients (like terms are collected);
//! - a product is `t1^p1 t2^p2 ...` with nonzero integer powers, factors sorted by id, no nested
//!   products and no numeric factor (a coefficient lives in the enclosing sum: `2 x y` is the sum
//!   with one term `x y` of coefficient 2);
//! - constants are folded, `0` and `1` are eliminated, products of sums are never expanded.

mod calculus;
mod eval;
mod hash;
mod print;
mod rational;

pub use calculus::NotLinear;
pub use eval::Evaluator;
pub use print::{term_groups, OpCounts, TermGroup};
pub use rational::Rational;

pub use hash::FxHashMap;

use std::collections::{BTreeMap, HashMap};

/// Index of a node in a [`Graph`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct Id(u32);

impl Id {
    /// The id of the node at arena position `index`. Panics past 2^32 nodes.
    pub fn from_index(index: usize) -> Id {
        Id(u32::try_from(index).expect("expression graph exceeds 2^32 nodes"))
    }

    /// The arena position of this node (its index in [`Graph`] order).
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// What kind of leaf a symbol is.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub enum SymbolKind {
    /// A numeric model parameter (a struct field).
    Param,
    /// A generalized coordinate.
    Coordinate,
    /// A generalized speed.
    Speed,
    /// Time.
    Time,
    /// A run-time input (a load component or a joint actuator input).
    Input,
    /// A constant folded from literals at compile time (index into the model's constants).
    Constant,
}

/// A leaf of the graph: a kind and an index within that kind.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct Symbol {
    /// Which kind of leaf this is: parameter, coordinate, speed, time or load input.
    pub kind: SymbolKind,
    /// Index within the kind: the parameter's position in the model's parameter list, the
    /// coordinate's position in q, the speed's position in u, or `6 * body + component` for a load
    /// input (see `kane::load_symbol`); 0 for time.
    pub index: u32,
}

impl Symbol {
    /// The symbol of `kind` with index `index`.
    pub fn new(kind: SymbolKind, index: usize) -> Symbol {
        Symbol {
            kind,
            index: index as u32,
        }
    }
}

/// One node of the graph.
#[derive(Clone, PartialEq, Eq, Hash, Debug)]
pub enum Node {
    /// An exact rational constant.
    Num(Rational),
    /// A leaf symbol (parameter, coordinate, speed, time or input).
    Sym(Symbol),
    /// `constant + sum(coefficient * term)`.
    Add {
        /// The non-constant terms with their nonzero coefficients, sorted by id.
        terms: Box<[(Id, Rational)]>,
        /// The constant term.
        constant: Rational,
    },
    /// `prod(factor ^ power)`.
    Mul(Box<[(Id, i32)]>),
    /// `sin(x)` of the child, in radians.
    Sin(Id),
    /// `cos(x)` of the child, in radians.
    Cos(Id),
    /// The square root of the child.
    Sqrt(Id),
}

/// The arena of interned expression nodes, plus the names of the symbols.
#[derive(Default)]
pub struct Graph {
    nodes: Vec<Node>,
    interned: FxHashMap<Node, Id>,
    names: HashMap<Symbol, String>,
}

impl Graph {
    /// An empty graph.
    pub fn new() -> Graph {
        Graph::default()
    }

    /// The id of leaf `s`, if the graph holds it.
    pub fn find_symbol(&self, s: Symbol) -> Option<Id> {
        self.interned.get(&Node::Sym(s)).copied()
    }

    /// Number of nodes in the arena.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the arena holds no nodes.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The node with id `id`.
    pub fn node(&self, id: Id) -> &Node {
        &self.nodes[id.index()]
    }

    fn intern(&mut self, node: Node) -> Id {
        if let Some(&id) = self.interned.get(&node) {
            return id;
        }
        let id = Id(u32::try_from(self.nodes.len()).expect("expression graph exceeds 2^32 nodes"));
        self.nodes.push(node.clone());
        self.interned.insert(node, id);
        id
    }

    // ----- leaves -------------------------------------------------------------------------

    /// The exact constant `value`.
    pub fn num(&mut self, value: Rational) -> Id {
        self.intern(Node::Num(value))
    }

    /// The integer constant `value`.
    pub fn int(&mut self, value: i128) -> Id {
        self.num(Rational::integer(value))
    }

    /// The constant 0.
    pub fn zero(&mut self) -> Id {
        self.int(0)
    }

    /// The constant 1.
    pub fn one(&mut self) -> Id {
        self.int(1)
    }

    /// A named symbol. Naming the same symbol twice keeps the first name.
    pub fn symbol(&mut self, symbol: Symbol, name: &str) -> Id {
        self.names.entry(symbol).or_insert_with(|| name.to_string());
        self.intern(Node::Sym(symbol))
    }

    /// The name given to `symbol` when it was first interned, or `"?"` if it never was.
    pub fn symbol_name(&self, symbol: Symbol) -> &str {
        self.names.get(&symbol).map_or("?", String::as_str)
    }

    /// The value of a numeric node.
    pub fn as_num(&self, id: Id) -> Option<Rational> {
        match self.node(id) {
            Node::Num(r) => Some(*r),
            _ => None,
        }
    }

    /// Whether `id` is the constant 0 (only structurally: a non-constant node is never zero here).
    pub fn is_zero(&self, id: Id) -> bool {
        self.as_num(id).is_some_and(Rational::is_zero)
    }

    /// Splits `id` into `(coefficient, rest)` with `id == coefficient * rest`.
    fn split_coefficient(&self, id: Id) -> (Rational, Id) {
        match self.node(id) {
            Node::Add { terms, constant } if terms.len() == 1 && constant.is_zero() => {
                (terms[0].1, terms[0].0)
            }
            _ => (Rational::ONE, id),
        }
    }

    // ----- sums ---------------------------------------------------------------------------

    /// `sum(coefficient * term)`, canonicalised.
    pub fn linear_combination(&mut self, items: &[(Id, Rational)]) -> Id {
        let mut constant = Rational::ZERO;
        let mut terms: BTreeMap<Id, Rational> = BTreeMap::new();
        for &(id, c) in items {
            if c.is_zero() {
                continue;
            }
            match self.node(id) {
                Node::Num(r) => constant = constant.add(r.mul(c)),
                Node::Add {
                    terms: inner,
                    constant: k,
                } => {
                    constant = constant.add(k.mul(c));
                    for &(t, tc) in inner.iter() {
                        let e = terms.entry(t).or_insert(Rational::ZERO);
                        *e = e.add(tc.mul(c));
                    }
                }
                _ => {
                    let e = terms.entry(id).or_insert(Rational::ZERO);
                    *e = e.add(c);
                }
            }
        }
        terms.retain(|_, c| !c.is_zero());
        self.collect_pythagorean(&mut terms, &mut constant);
        let terms: Vec<(Id, Rational)> = terms.into_iter().collect();
        match terms.as_slice() {
            [] => self.num(constant),
            [(t, c)] if c.is_one() && constant.is_zero() => *t,
            _ => self.intern(Node::Add {
                terms: terms.into_boxed_slice(),
                constant,
            }),
        }
    }

    /// `c r cos(x)^2 + c r sin(x)^2 -> c r` for terms of a sum with equal coefficients: the
    /// one trigonometric identity that rotations produce all the time (e.g. the squared
    /// length of a rotated vector). Only existing nodes are looked up; nothing is expanded.
    fn collect_pythagorean(&mut self, terms: &mut BTreeMap<Id, Rational>, constant: &mut Rational) {
        loop {
            let mut found = None;
            for (&t, &c) in terms.iter() {
                let Node::Mul(factors) = self.node(t) else {
                    continue;
                };
                for (k, &(f, p)) in factors.iter().enumerate() {
                    let Node::Cos(x) = *self.node(f) else {
                        continue;
                    };
                    if p != 2 {
                        continue;
                    }
                    let Some(&sin) = self.interned.get(&Node::Sin(x)) else {
                        continue;
                    };
                    let mut partner: Vec<(Id, i32)> = factors.to_vec();
                    partner[k] = (sin, 2);
                    partner.sort();
                    if partner.windows(2).any(|w| w[0].0 == w[1].0) {
                        continue;
                    }
                    let Some(&other) = self.interned.get(&Node::Mul(partner.into_boxed_slice()))
                    else {
                        continue;
                    };
                    if terms.get(&other) == Some(&c) {
                        let rest: Vec<(Id, i32)> = factors
                            .iter()
                            .enumerate()
                            .filter(|&(i, _)| i != k)
                            .map(|(_, &f)| f)
                            .collect();
                        found = Some((t, other, c, rest));
                        break;
                    }
                }
                if found.is_some() {
                    break;
                }
            }
            let Some((t, other, c, rest)) = found else {
                return;
            };
            terms.remove(&t);
            terms.remove(&other);
            let rest = self.product(&rest);
            match self.node(rest).clone() {
                Node::Num(r) => *constant = constant.add(r.mul(c)),
                Node::Add {
                    terms: inner,
                    constant: k,
                } => {
                    *constant = constant.add(k.mul(c));
                    for &(i, ic) in inner.iter() {
                        let e = terms.entry(i).or_insert(Rational::ZERO);
                        *e = e.add(ic.mul(c));
                    }
                }
                _ => {
                    let e = terms.entry(rest).or_insert(Rational::ZERO);
                    *e = e.add(c);
                }
            }
            terms.retain(|_, c| !c.is_zero());
        }
    }

    /// `a + b`.
    pub fn add(&mut self, a: Id, b: Id) -> Id {
        self.linear_combination(&[(a, Rational::ONE), (b, Rational::ONE)])
    }

    /// `a - b`.
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        self.linear_combination(&[(a, Rational::ONE), (b, Rational::MINUS_ONE)])
    }

    /// `-a`.
    pub fn neg(&mut self, a: Id) -> Id {
        self.scale(a, Rational::MINUS_ONE)
    }

    /// `c a` for an exact rational `c`.
    pub fn scale(&mut self, a: Id, c: Rational) -> Id {
        self.linear_combination(&[(a, c)])
    }

    /// The sum of `items`.
    pub fn sum(&mut self, items: &[Id]) -> Id {
        let items: Vec<(Id, Rational)> = items.iter().map(|&i| (i, Rational::ONE)).collect();
        self.linear_combination(&items)
    }

    // ----- products -----------------------------------------------------------------------

    /// `prod(factor ^ power)`, canonicalised. Panics on an exact division by zero (`0^-1`),
    /// which only a bug in the caller can produce.
    pub fn product(&mut self, items: &[(Id, i32)]) -> Id {
        let mut coefficient = Rational::ONE;
        let mut factors: BTreeMap<Id, i32> = BTreeMap::new();
        for &(id, p) in items {
            if p == 0 {
                continue;
            }
            let (c, rest) = self.split_coefficient(id);
            coefficient = coefficient.mul(c.powi(p).expect("kane: exact division by zero"));
            match self.node(rest) {
                Node::Num(r) => {
                    coefficient = coefficient.mul(r.powi(p).expect("kane: exact division by zero"))
                }
                Node::Mul(inner) => {
                    for &(f, fp) in inner.iter() {
                        *factors.entry(f).or_insert(0) += fp * p;
                    }
                }
                _ => *factors.entry(rest).or_insert(0) += p,
            }
        }
        if coefficient.is_zero() {
            return self.zero();
        }
        let factors: Vec<(Id, i32)> = factors.into_iter().filter(|&(_, p)| p != 0).collect();
        let monomial = match factors.as_slice() {
            [] => return self.num(coefficient),
            [(f, 1)] => *f,
            _ => self.intern(Node::Mul(factors.into_boxed_slice())),
        };
        self.scale(monomial, coefficient)
    }

    /// `a b`.
    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        self.product(&[(a, 1), (b, 1)])
    }

    /// `a b c`.
    pub fn mul3(&mut self, a: Id, b: Id, c: Id) -> Id {
        self.product(&[(a, 1), (b, 1), (c, 1)])
    }

    /// `a / b`. Panics if `b` is the constant 0.
    pub fn div(&mut self, a: Id, b: Id) -> Id {
        self.product(&[(a, 1), (b, -1)])
    }

    /// `a^p` for an integer power `p`.
    pub fn powi(&mut self, a: Id, p: i32) -> Id {
        self.product(&[(a, p)])
    }

    /// `a^2`.
    pub fn square(&mut self, a: Id) -> Id {
        self.powi(a, 2)
    }

    // ----- functions ----------------------------------------------------------------------

    /// `sin(x)`, `x` in radians; `sin(0) = 0` and `sin(-y) = -sin(y)` are applied.
    pub fn sin(&mut self, x: Id) -> Id {
        let (c, _) = self.split_coefficient(x);
        if self.is_zero(x) {
            self.zero()
        } else if c.is_negative() {
            // sin(-y) = -sin(y)
            let y = self.neg(x);
            let s = self.sin(y);
            self.neg(s)
        } else {
            self.intern(Node::Sin(x))
        }
    }

    /// `cos(x)`, `x` in radians; `cos(0) = 1` and `cos(-y) = cos(y)` are applied.
    pub fn cos(&mut self, x: Id) -> Id {
        let (c, _) = self.split_coefficient(x);
        if self.is_zero(x) {
            self.one()
        } else if c.is_negative() {
            // cos(-y) = cos(y)
            let y = self.neg(x);
            self.cos(y)
        } else {
            self.intern(Node::Cos(x))
        }
    }

    /// Square root. Exact for perfect-square constants; panics for a negative constant.
    pub fn sqrt(&mut self, x: Id) -> Id {
        if let Some(r) = self.as_num(x) {
            assert!(!r.is_negative(), "kane: square root of a negative constant");
            if let Some(s) = r.sqrt_exact() {
                return self.num(s);
            }
        }
        self.intern(Node::Sqrt(x))
    }

    /// The children of a node, in order.
    pub fn children(&self, id: Id) -> Vec<Id> {
        match self.node(id) {
            Node::Num(_) | Node::Sym(_) => Vec::new(),
            Node::Add { terms, .. } => terms.iter().map(|t| t.0).collect(),
            Node::Mul(factors) => factors.iter().map(|f| f.0).collect(),
            Node::Sin(x) | Node::Cos(x) | Node::Sqrt(x) => vec![*x],
        }
    }

    /// The depth of every node (leaves 0, otherwise one more than the deepest child).
    pub fn depths(&self) -> Vec<usize> {
        let mut depth = vec![0; self.len()];
        for i in 0..self.len() {
            depth[i] = self
                .children(Id::from_index(i))
                .iter()
                .map(|c| depth[c.index()] + 1)
                .max()
                .unwrap_or(0);
        }
        depth
    }

    /// Marks every node reachable from `roots`; indexed by node id.
    pub fn live(&self, roots: &[Id]) -> Vec<bool> {
        let mut live = vec![false; self.len()];
        let mut stack: Vec<Id> = roots.to_vec();
        while let Some(id) = stack.pop() {
            if !std::mem::replace(&mut live[id.index()], true) {
                stack.extend(self.children(id));
            }
        }
        live
    }
}

#[cfg(test)]
mod tests;
