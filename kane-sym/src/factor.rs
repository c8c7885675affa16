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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::{Evaluator, Symbol, SymbolKind};

    fn leaves(g: &mut Graph) -> [Id; 5] {
        let s = |g: &mut Graph, kind, i: usize, name: &str| g.symbol(Symbol::new(kind, i), name);
        [
            s(g, SymbolKind::Param, 0, "a"),
            s(g, SymbolKind::Param, 1, "b"),
            s(g, SymbolKind::Speed, 0, "x"),
            s(g, SymbolKind::Speed, 1, "y"),
            s(g, SymbolKind::Speed, 2, "z"),
        ]
    }

    fn value(g: &Graph, id: Id) -> f64 {
        Evaluator::new(g, |s| {
            1.0 + 0.37 * s.index as f64 + 0.11 * s.kind as u8 as f64
        })
        .eval(id)
    }

    #[test]
    fn a_shared_factor_is_pulled_out_once() {
        let mut g = Graph::new();
        let [a, b, x, y, _] = leaves(&mut g);
        let abx = g.product(&[(a, 1), (b, 1), (x, 1)]);
        let aby = g.product(&[(a, 1), (b, 1), (y, 1)]);
        let sum = g.sub(abx, aby);
        let map = factor_sums(&mut g, &[sum]);
        let factored = map[sum.index()];
        let x_minus_y = g.sub(x, y);
        let want = g.product(&[(a, 1), (b, 1), (x_minus_y, 1)]);
        assert_eq!(factored, want, "{}", g.to_text(factored));
        assert_eq!(g.op_counts(&[sum]).total(), 5);
        assert_eq!(g.op_counts(&[factored]).total(), 3);
        // The same value up to the rounding of a different association.
        assert!((value(&g, factored) - value(&g, sum)).abs() <= 1e-15 * value(&g, sum).abs());
    }

    #[test]
    fn terms_other_expressions_use_are_left_whole() {
        let mut g = Graph::new();
        let [a, b, x, y, z] = leaves(&mut g);
        let ax = g.mul(a, x);
        let ay = g.mul(a, y);
        let bz = g.mul(b, z);
        let first = g.add(ax, ay);
        let second = g.add(ax, bz);
        let map = factor_sums(&mut g, &[first, second]);
        assert_eq!(map[first.index()], first);
        assert_eq!(map[second.index()], second);
    }

    #[test]
    fn factoring_recurses_inside_and_outside_the_factor() {
        // x y a + x y b + x z + z a + z b: x first (three terms), then y inside, z outside.
        let mut g = Graph::new();
        let [a, b, x, y, z] = leaves(&mut g);
        let terms = [
            g.product(&[(x, 1), (y, 1), (a, 1)]),
            g.product(&[(x, 1), (y, 1), (b, 1)]),
            g.mul(x, z),
            g.mul(z, a),
            g.mul(z, b),
        ];
        let sum = g.sum(&terms);
        let factored = factor_sums(&mut g, &[sum])[sum.index()];
        assert!(g.op_counts(&[factored]).total() < g.op_counts(&[sum]).total());
        assert!((value(&g, factored) - value(&g, sum)).abs() <= 1e-15 * value(&g, sum).abs());
    }
}
