//! Parameter-only pivots distributed over the sums they divide, where that cancels a factor
//! and adds no constant.
//!
//! The solve divides each right-hand side by its pivots; for a body's translation the pivot is
//! its mass, and the right-hand side holds the mass times the velocity's transport term:
//! `(F - m (w x v)) / m`. Distributed, that is `F / m - w x v`: one multiplication fewer. A
//! quotient is distributed only where some term's factor cancels a pivot and every other term
//! is free of parameters (the load `F`), so that no new parameter-only product appears: an
//! evaluation not handed the constants would compute it on every call.

use crate::expr::{Graph, Id, Node, Rational};
use crate::kane::Equations;
use crate::prepare::parameter_only;

/// Rewrites the accelerations u' with their parameter-only pivots distributed where that
/// cancels a factor and adds no constant.
pub fn distribute_pivots(eq: &mut Equations) {
    let mut only = Vec::new();
    parameter_only(&eq.graph, &mut only);
    for u in eq.udot.iter_mut() {
        if let Some(d) = distributed(&mut eq.graph, &only, *u) {
            *u = d;
        }
    }
}

/// Product `id` of one sum and parameter-only pivots, as the sum of its terms times the
/// pivots, if some term cancels a pivot and the others have no parameter factors.
fn distributed(g: &mut Graph, only: &[bool], id: Id) -> Option<Id> {
    let Node::Mul(factors) = g.node(id).clone() else {
        return None;
    };
    let mut sum = None;
    let mut pivots = Vec::new();
    for &(f, p) in factors.iter() {
        if only[f.index()] {
            pivots.push((f, p));
        } else if p == 1 && sum.is_none() && matches!(g.node(f), Node::Add { .. }) {
            sum = Some(f);
        } else {
            return None;
        }
    }
    let s = sum?;
    let Node::Add { terms, constant } = g.node(s).clone() else {
        return None;
    };
    if pivots.is_empty() || !constant.is_zero() {
        return None;
    }
    let pivot_degree: i32 = pivots.iter().map(|&(_, p)| p.abs()).sum();
    let mut cancels = false;
    let mut items: Vec<(Id, Rational)> = Vec::with_capacity(terms.len());
    for &(t, c) in terms.iter() {
        let mut f = vec![(t, 1)];
        f.extend(&pivots);
        let product = g.product(&f);
        if degree(g, product) < degree(g, t) + pivot_degree {
            cancels = true;
        } else if has_parameter_factor(g, only, t) {
            return None;
        }
        items.push((product, c));
    }
    cancels.then(|| g.linear_combination(&items))
}

/// The total power of a node's factors (1 for anything but a product or a number).
fn degree(g: &Graph, id: Id) -> i32 {
    match g.node(id) {
        Node::Mul(f) => f.iter().map(|&(_, p)| p.abs()).sum(),
        Node::Num(_) => 0,
        _ => 1,
    }
}

/// Whether `id` is parameter-only or a product with a parameter-only factor.
fn has_parameter_factor(g: &Graph, only: &[bool], id: Id) -> bool {
    only[id.index()]
        || matches!(g.node(id), Node::Mul(f) if f.iter().any(|&(x, _)| only[x.index()]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::{Evaluator, Symbol, SymbolKind};

    /// `(F - m x) / m` becomes `F / m - x`, with the value it had; `(F - k x) / m`, where
    /// nothing cancels, and `(k F - m x) / m`, which would add the constant `k / m`, stay
    /// quotients.
    #[test]
    fn a_pivot_is_distributed_where_it_cancels_and_adds_no_constant() {
        let mut g = Graph::new();
        let m = g.symbol(Symbol::new(SymbolKind::Param, 0), "m");
        let k = g.symbol(Symbol::new(SymbolKind::Param, 1), "k");
        let f = g.symbol(Symbol::new(SymbolKind::Input, 0), "F");
        let x = g.symbol(Symbol::new(SymbolKind::Speed, 0), "x");
        let mx = g.mul(m, x);
        let kx = g.mul(k, x);
        let kf = g.mul(k, f);
        let s = g.sub(f, mx);
        let t = g.sub(f, kx);
        let w = g.sub(kf, mx);
        let q = g.div(s, m);
        let r = g.div(t, m);
        let v = g.div(w, m);
        let mut only = Vec::new();
        parameter_only(&g, &mut only);
        let d = distributed(&mut g, &only, q).expect("m cancels");
        let Node::Add { terms, .. } = g.node(d).clone() else {
            panic!("a sum");
        };
        assert!(terms
            .iter()
            .any(|&(t, c)| t == x && c == Rational::MINUS_ONE));
        let value = |g: &Graph, id| {
            Evaluator::new(g, |s| {
                0.7 + 1.3 * s.index as f64 + 0.5 * s.kind as u8 as f64
            })
            .eval(id)
        };
        let (want, got) = (value(&g, q), value(&g, d));
        assert!(
            (want - got).abs() <= 4.0 * f64::EPSILON * want.abs(),
            "{want} {got}"
        );
        assert!(distributed(&mut g, &only, r).is_none());
        assert!(distributed(&mut g, &only, v).is_none());
    }
}
