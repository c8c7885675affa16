//! The parameter-only part of the equations, computed once per model instead of once per
//! evaluation.
//!
//! Products and sums of parameters (`m_r * s1`, `m_b + m_r`, `i2 - i3`) and the reciprocals of
//! parameter-only pivots and denominators (`1 / m`, `1 / i1`) do not change along a
//! trajectory. `constants()` computes them; `derivatives_prepared` reads them from that array
//! and evaluates only what depends on the state and the loads. A value is hoisted where the
//! state-dependent code meets it (the largest parameter-only subexpressions it uses), and the
//! parameter factors of a product are hoisted as one (`omega i1 x` reads `omega i1`). One array
//! serves every generated function (the Jacobian's constants too), so it holds nothing they do
//! not read; a function that reads only part of it, inlined, lets the compiler drop the rest.

use crate::expr::{FxHashMap, Graph, Id, Node, OpCounts, SymbolKind};

/// The factors of a product with their powers.
type Factors = Vec<(Id, i32)>;

/// One quantity of the constants array.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Constant {
    /// The value of a parameter-only node (never a leaf: parameters are read from the model).
    Value(Id),
    /// The reciprocal of a parameter-only node (a leaf parameter or not).
    Reciprocal(Id),
}

/// Which nodes prepared evaluations read from the constants array: one array for every
/// generated function, so each computes a node exactly as the others do.
pub struct Prepared {
    /// For each node, whether it depends on parameters and numbers only.
    only: Vec<bool>,
    /// Each hoisted quantity's index in the constants array.
    slots: FxHashMap<Constant, usize>,
    /// Products whose parameter factors are read as one hoisted value: product -> the
    /// factors evaluated (its state-dependent ones and that value).
    split: FxHashMap<Id, Factors>,
    /// The constants array, in index order.
    pub items: Vec<Constant>,
}

/// What one prepared evaluation computes.
pub struct Reach {
    /// The nodes it touches: state-dependent nodes reachable from its roots, and the
    /// parameter-only nodes where that reachability stops.
    pub live: Vec<bool>,
    /// The bases whose reciprocal it uses (computed, or read from the constants).
    pub recip: Vec<bool>,
}

/// For each node, whether it depends on parameters and numbers only.
pub(crate) fn parameter_only(g: &Graph, only: &mut Vec<bool>) {
    for i in only.len()..g.len() {
        let id = Id::from_index(i);
        let value = match g.node(id) {
            Node::Num(_) => true,
            Node::Sym(s) => matches!(s.kind, SymbolKind::Param | SymbolKind::Constant),
            _ => g.children(id).iter().all(|c| only[c.index()]),
        };
        only.push(value);
    }
}

fn is_leaf(g: &Graph, id: Id) -> bool {
    matches!(g.node(id), Node::Num(_) | Node::Sym(_))
}

impl Prepared {
    /// The prepared evaluations of `roots` (every generated function's): reachability stops
    /// at parameter-only nodes, whose values (and reciprocals, where an evaluated product
    /// divides by them) become constants. Adds the products of parameter factors it hoists to
    /// `g`.
    pub fn new(g: &mut Graph, roots: &[Id]) -> Prepared {
        let mut only = Vec::new();
        parameter_only(g, &mut only);
        let mut split = FxHashMap::default();
        for i in 0..g.len() {
            let id = Id::from_index(i);
            let Node::Mul(factors) = g.node(id) else {
                continue;
            };
            if only[i] {
                continue;
            }
            let (params, mut state): (Factors, Factors) =
                factors.iter().partition(|&&(f, _)| only[f.index()]);
            if params.iter().map(|&(_, p)| p.abs()).sum::<i32>() >= 2 {
                let c = g.product(&params);
                parameter_only(g, &mut only);
                state.push((c, 1));
                split.insert(id, state);
            }
        }
        let mut prepared = Prepared {
            only,
            slots: FxHashMap::default(),
            split,
            items: Vec::new(),
        };
        let reach = prepared.reach(g, roots);
        for i in (0..g.len()).filter(|&i| reach.live[i] && prepared.only[i]) {
            let id = Id::from_index(i);
            if !is_leaf(g, id) {
                prepared.items.push(Constant::Value(id));
            }
            if reach.recip[i] {
                prepared.items.push(Constant::Reciprocal(id));
            }
        }
        prepared.slots = prepared
            .items
            .iter()
            .enumerate()
            .map(|(k, &c)| (c, k))
            .collect();
        prepared
    }

    /// What the prepared evaluation of `roots` computes.
    pub fn reach(&self, g: &Graph, roots: &[Id]) -> Reach {
        let mut live = vec![false; g.len()];
        let mut recip = vec![false; g.len()];
        let mut stack: Vec<Id> = roots.to_vec();
        while let Some(id) = stack.pop() {
            if std::mem::replace(&mut live[id.index()], true) || self.only[id.index()] {
                continue;
            }
            if !matches!(g.node(id), Node::Mul(_)) {
                stack.extend(g.children(id));
                continue;
            }
            for &(f, p) in self.factors(g, id) {
                if p < 0 {
                    recip[f.index()] = true;
                }
                stack.push(f);
            }
        }
        Reach { live, recip }
    }

    /// The constants-array index of a hoisted quantity.
    pub fn slot(&self, c: Constant) -> Option<usize> {
        self.slots.get(&c).copied()
    }

    /// The factors the prepared evaluation multiplies for product `id`: its state-dependent
    /// factors and, if its parameter factors are hoisted as one, that value.
    pub fn factors<'g>(&'g self, g: &'g Graph, id: Id) -> &'g [(Id, i32)] {
        match (self.split.get(&id), g.node(id)) {
            (Some(f), _) => f,
            (None, Node::Mul(f)) => f,
            (None, _) => &[],
        }
    }

    /// The roots whose code computes the constants (hoisted nodes and reciprocal bases).
    pub fn constant_roots(&self) -> Vec<Id> {
        self.items
            .iter()
            .map(|c| match *c {
                Constant::Value(id) | Constant::Reciprocal(id) => id,
            })
            .collect()
    }

    /// Operations of one prepared evaluation of `roots`: the nodes it computes itself.
    pub fn op_counts(&self, g: &Graph, roots: &[Id]) -> OpCounts {
        let reach = self.reach(g, roots);
        let mut total = OpCounts::default();
        for i in (0..g.len()).filter(|&i| reach.live[i] && !self.only[i]) {
            let id = Id::from_index(i);
            let ops = match g.node(id) {
                Node::Mul(_) => {
                    let n: i32 = self.factors(g, id).iter().map(|f| f.1.abs()).sum();
                    OpCounts {
                        mul: (n - 1) as usize,
                        ..OpCounts::default()
                    }
                }
                _ => g.node_ops(id),
            };
            total.add += ops.add;
            total.mul += ops.mul;
            total.func += ops.func;
        }
        total.div = (0..g.len())
            .filter(|&i| reach.recip[i] && !self.only[i])
            .count();
        total
    }

    /// Operations of `constants()`: the hoisted values and one division per reciprocal
    /// (shared with the divisions inside the hoisted values).
    pub fn constants_op_counts(&self, g: &Graph) -> OpCounts {
        let roots = self.constant_roots();
        let mut ops = g.op_counts(&roots);
        let mut recip = g.reciprocal_bases(&g.live(&roots));
        for c in &self.items {
            if let Constant::Reciprocal(id) = *c {
                recip[id.index()] = true;
            }
        }
        ops.div = recip.iter().filter(|&&r| r).count();
        ops
    }
}
