//! Differentiation, substitution and coefficient extraction on the graph.
//!
//! All passes memoise per node, so their cost is linear in the size of the shared DAG, not in
//! the size of the expanded tree.

use std::collections::HashMap;

use super::{FxHashMap, Graph, Id, Node, Rational, Symbol, SymbolKind};

/// An expression that was expected to be linear in the generalized speeds but is not.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NotLinear {
    /// The expression.
    pub expression: Id,
    /// A speed it is not linear in.
    pub speed: Symbol,
}

impl Graph {
    /// Whether the expression contains any symbol for which `pred` holds.
    pub fn depends_on(&self, id: Id, pred: &dyn Fn(Symbol) -> bool) -> bool {
        let mut memo: FxHashMap<Id, bool> = FxHashMap::default();
        self.depends_memo(id, pred, &mut memo)
    }

    fn depends_memo(
        &self,
        id: Id,
        pred: &dyn Fn(Symbol) -> bool,
        memo: &mut FxHashMap<Id, bool>,
    ) -> bool {
        if let Some(&d) = memo.get(&id) {
            return d;
        }
        let d = match self.node(id) {
            Node::Num(_) => false,
            Node::Sym(s) => pred(*s),
            _ => self
                .children(id)
                .into_iter()
                .any(|c| self.depends_memo(c, pred, memo)),
        };
        memo.insert(id, d);
        d
    }

    /// The partial derivative of `id` with respect to the symbol `var`.
    pub fn diff(&mut self, id: Id, var: Symbol) -> Id {
        let mut memo = FxHashMap::default();
        self.diff_memo(id, var, &mut memo)
    }

    /// The partial derivatives of every expression in `ids` with respect to `var`, sharing one
    /// memo so the work is linear in the size of the shared DAG of all of them.
    pub fn diff_all(&mut self, ids: &[Id], var: Symbol) -> Vec<Id> {
        let mut memo = FxHashMap::default();
        ids.iter()
            .map(|&i| self.diff_memo(i, var, &mut memo))
            .collect()
    }

    fn diff_memo(&mut self, id: Id, var: Symbol, memo: &mut FxHashMap<Id, Id>) -> Id {
        if let Some(&d) = memo.get(&id) {
            return d;
        }
        let d = match self.node(id).clone() {
            Node::Num(_) => self.zero(),
            Node::Sym(s) => {
                if s == var {
                    self.one()
                } else {
                    self.zero()
                }
            }
            Node::Add { terms, .. } => {
                let mut parts = Vec::with_capacity(terms.len());
                for &(t, c) in terms.iter() {
                    let dt = self.diff_memo(t, var, memo);
                    parts.push((dt, c));
                }
                self.linear_combination(&parts)
            }
            Node::Mul(factors) => {
                // d(prod f_i^p_i) = sum_i p_i * prod * f_i^-1 * d f_i
                let mut parts = Vec::with_capacity(factors.len());
                for &(f, p) in factors.iter() {
                    let df = self.diff_memo(f, var, memo);
                    if self.is_zero(df) {
                        continue;
                    }
                    let term = self.product(&[(id, 1), (f, -1), (df, 1)]);
                    parts.push((term, Rational::integer(p as i128)));
                }
                self.linear_combination(&parts)
            }
            Node::Sin(x) => {
                let dx = self.diff_memo(x, var, memo);
                let c = self.cos(x);
                self.mul(c, dx)
            }
            Node::Cos(x) => {
                let dx = self.diff_memo(x, var, memo);
                let s = self.sin(x);
                let p = self.mul(s, dx);
                self.neg(p)
            }
            Node::Sqrt(x) => {
                let dx = self.diff_memo(x, var, memo);
                let p = self.product(&[(dx, 1), (id, -1)]);
                self.scale(p, Rational::new(1, 2))
            }
        };
        memo.insert(id, d);
        d
    }

    /// Replaces symbols by expressions everywhere in `ids`.
    pub fn substitute(&mut self, ids: &[Id], map: &HashMap<Symbol, Id>) -> Vec<Id> {
        let mut memo = FxHashMap::default();
        ids.iter()
            .map(|&i| self.subst_memo(i, map, &mut memo))
            .collect()
    }

    fn subst_memo(
        &mut self,
        id: Id,
        map: &HashMap<Symbol, Id>,
        memo: &mut FxHashMap<Id, Id>,
    ) -> Id {
        if let Some(&d) = memo.get(&id) {
            return d;
        }
        let out = match self.node(id).clone() {
            Node::Num(_) => id,
            Node::Sym(s) => map.get(&s).copied().unwrap_or(id),
            Node::Add { terms, constant } => {
                let mut parts = Vec::with_capacity(terms.len() + 1);
                for &(t, c) in terms.iter() {
                    parts.push((self.subst_memo(t, map, memo), c));
                }
                let k = self.num(constant);
                parts.push((k, Rational::ONE));
                self.linear_combination(&parts)
            }
            Node::Mul(factors) => {
                let mut parts = Vec::with_capacity(factors.len());
                for &(f, p) in factors.iter() {
                    parts.push((self.subst_memo(f, map, memo), p));
                }
                self.product(&parts)
            }
            Node::Sin(x) => {
                let x = self.subst_memo(x, map, memo);
                self.sin(x)
            }
            Node::Cos(x) => {
                let x = self.subst_memo(x, map, memo);
                self.cos(x)
            }
            Node::Sqrt(x) => {
                let x = self.subst_memo(x, map, memo);
                self.sqrt(x)
            }
        };
        memo.insert(id, out);
        out
    }

    /// Splits an expression that is linear in the given speeds into its coefficients and the
    /// remainder: `id == sum_k coefficients[k] * speeds[k] + remainder`, where no coefficient
    /// and not the remainder contains a speed. These are the partial velocities of Kane's
    /// method when `id` is a velocity component.
    pub fn linear_in(&mut self, id: Id, speeds: &[Symbol]) -> Result<(Vec<Id>, Id), NotLinear> {
        let is_speed = |s: Symbol| s.kind == SymbolKind::Speed;
        let mut coefficients = Vec::with_capacity(speeds.len());
        for &u in speeds {
            let c = self.diff(id, u);
            if self.depends_on(c, &is_speed) {
                return Err(NotLinear {
                    expression: id,
                    speed: u,
                });
            }
            coefficients.push(c);
        }
        let zero = self.zero();
        let map: HashMap<Symbol, Id> = speeds.iter().map(|&u| (u, zero)).collect();
        let remainder = self.substitute(&[id], &map)[0];
        Ok((coefficients, remainder))
    }

    /// The total time derivative `sum_s d(id)/d(s) * rate(s)` for the symbols listed in `rates`.
    pub fn time_derivative(&mut self, id: Id, rates: &[(Symbol, Id)]) -> Id {
        let mut parts = Vec::with_capacity(rates.len());
        for &(s, rate) in rates {
            let d = self.diff(id, s);
            if !self.is_zero(d) {
                parts.push(self.mul(d, rate));
            }
        }
        self.sum(&parts)
    }
}
