//! Common factors pulled out of sums: `a b x - a b y -> a b (x - y)`.
//!
//! Kane's equations come out of the derivation as sums of products (the gyroscopic term of a
//! rigid body is `w2 w3 i2 - w2 w3 i3`). Factoring such a sum saves one multiplication per
//! extra term that shares the factor, and it often leaves a sum of parameters
//! (`i2 - i3`) that [`crate::prepare`] then computes once per model. The rewrite is greedy: the
//! factor shared by the most terms first, then again inside and outside it. Terms that other
//! expressions also use are left whole, so that factoring never adds work elsewhere.

use std::collections::BTreeMap;

use crate::expr::{Graph, Id, Node, Rational};
use crate::kane::Equations;

/// One term of a sum being factored: `coefficient * node`, and whether it may be split.
#[derive(Clone, Copy)]
struct Term {
    node: Id,
    coefficient: Rational,
    factorable: bool,
}

/// Rebuilds every node reachable from `roots` with the common factors of its sums pulled out.
/// Returns the new id of each node (`map[old.index()]`, the node itself where nothing
/// changed); the old nodes stay in the graph, unreachable from the new roots.
pub fn factor_sums(g: &mut Graph, roots: &[Id]) -> Vec<Id> {
    let n = g.len();
    let live = g.live(roots);
    let mut uses = vec![0usize; n];
    for i in (0..n).filter(|&i| live[i]) {
        for c in g.children(Id::from_index(i)) {
            uses[c.index()] += 1;
        }
    }
    let mut map: Vec<Id> = (0..n).map(Id::from_index).collect();
    for i in (0..n).filter(|&i| live[i]) {
        let id = Id::from_index(i);
        map[i] = match g.node(id).clone() {
            Node::Num(_) | Node::Sym(_) => id,
            Node::Add { terms, constant } => {
                let terms: Vec<Term> = terms
                    .iter()
                    .map(|&(t, c)| Term {
                        node: map[t.index()],
                        coefficient: c,
                        factorable: uses[t.index()] <= 1,
                    })
                    .collect();
                factored_sum(g, terms, constant)
            }
            Node::Mul(factors) => {
                let factors: Vec<(Id, i32)> =
                    factors.iter().map(|&(f, p)| (map[f.index()], p)).collect();
                g.product(&factors)
            }
            Node::Sin(x) => g.sin(map[x.index()]),
            Node::Cos(x) => g.cos(map[x.index()]),
            Node::Sqrt(x) => g.sqrt(map[x.index()]),
        };
    }
    map
}

/// The factors a term may share: a product's factors of positive power, else the term itself.
fn factors_of(g: &Graph, t: Id) -> Vec<Id> {
    match g.node(t) {
        Node::Mul(factors) => factors
            .iter()
            .filter(|&&(_, p)| p > 0)
            .map(|&(f, _)| f)
            .collect(),
        Node::Num(_) => Vec::new(),
        _ => vec![t],
    }
}

/// `constant + sum(terms)`, with the factor shared by the most factorable terms (at least two;
/// the lowest id among equals) pulled out, recursively.
fn factored_sum(g: &mut Graph, terms: Vec<Term>, constant: Rational) -> Id {
    let mut count: BTreeMap<Id, usize> = BTreeMap::new();
    for t in terms.iter().filter(|t| t.factorable) {
        for f in factors_of(g, t.node) {
            *count.entry(f).or_insert(0) += 1;
        }
    }
    let best = count
        .iter()
        .filter(|&(_, &c)| c >= 2)
        .max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(a.0)))
        .map(|(&f, _)| f);
    let Some(f) = best else {
        let mut items: Vec<(Id, Rational)> =
            terms.iter().map(|t| (t.node, t.coefficient)).collect();
        items.push((g.one(), constant));
        return g.linear_combination(&items);
    };
    let (with, mut rest): (Vec<Term>, Vec<Term>) = terms
        .into_iter()
        .partition(|t| t.factorable && factors_of(g, t.node).contains(&f));
    let inner: Vec<Term> = with
        .iter()
        .map(|t| Term {
            node: g.product(&[(t.node, 1), (f, -1)]),
            coefficient: t.coefficient,
            factorable: true,
        })
        .collect();
    let inner = factored_sum(g, inner, Rational::ZERO);
    rest.push(Term {
        node: g.mul(f, inner),
        coefficient: Rational::ONE,
        factorable: false,
    });
    factored_sum(g, rest, constant)
}

/// Every expression of `eq` with the common factors of its sums pulled out.
pub fn factor_equations(eq: &mut Equations) {
    let mut roots: Vec<Id> = Vec::new();
    eq.visit_roots(&mut |id| roots.push(*id));
    let map = factor_sums(&mut eq.graph, &roots);
    eq.visit_roots(&mut |id| *id = map[id.index()]);
}
