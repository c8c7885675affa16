//! The right-hand side packed into four-lane vectors: superword-level parallelism on the
//! expression graph.
//!
//! Groups of outputs that belong together (the root's four Euler-parameter rates, its three
//! position rates, its three angular and three linear accelerations) are *seeds*: lane k of a
//! seed's vector holds its k-th output. A pack of lanes is built from its operands' packs when
//! the lanes are alike (sums of terms, products of factors): the terms or factors of the lanes
//! are aligned into columns, each column a pack of its own, and the lanes' coefficients become
//! constant vectors. A pack whose lanes are one value is a broadcast; one whose lanes another
//! pack already holds in some order is a permutation of it; coordinates and speeds are loaded
//! four at a time; anything else is gathered from scalar code. A seed is kept only if its
//! vector operations are fewer than the scalar operations they replace. The plan's
//! permutations are then sunk into what they permute where that saves some (`lanes/sink.rs`).
//!
//! An evaluation not handed the constants array computes the constant vectors the plan loads
//! from it from the parameters instead ([`plan_constants`]): reciprocals as one division of
//! the pack of their bases. (Through an inlined `constants()`, the compiler stores the array's
//! values in other groupings than the vectors load them, a stall on each load.)

use std::collections::HashMap;

use crate::expr::{Graph, Id, Node, Rational, SymbolKind};
use crate::prepare::{Constant, Prepared};

mod sink;

/// A scalar the vector code reads.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Operand {
    /// A node's value.
    Node(Id),
    /// The reciprocal of a node's value.
    Recip(Id),
}

/// What one lane of a pack holds.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Lane {
    /// A scalar's value.
    Val(Operand),
    /// An exact number.
    Num(Rational),
    /// Nothing anyone reads.
    Any,
}

/// The four lanes of a pack.
pub type Lanes = [Lane; 4];

/// A column of a sum's terms, and whether it is subtracted from the columns before it.
type Column = (Lanes, bool);

/// Which state vector a load reads.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum State {
    /// The coordinates q.
    Q,
    /// The speeds u.
    U,
}

/// One vector operation; operands are indices of earlier operations.
#[derive(Clone, Debug, PartialEq)]
pub enum Op {
    /// Four consecutive values of a state vector, from index `at`.
    Load(State, usize),
    /// Four consecutive values of the constants array, from index `at`.
    LoadConstants(usize),
    /// One scalar in every lane.
    Splat(Operand),
    /// Lanes assembled from scalars and numbers (`Any` as zero).
    Gather(Lanes),
    /// Lane k is lane `pattern[k]` of the operand.
    Permute(usize, [u8; 4]),
    /// Lane-wise sum.
    Add(usize, usize),
    /// Lane-wise difference.
    Sub(usize, usize),
    /// Lane-wise product.
    Mul(usize, usize),
    /// `a * b + c`, rounded once.
    MulAdd(usize, usize, usize),
    /// Lane-wise negation.
    Neg(usize),
    /// Lane-wise reciprocal.
    Recip(usize),
}

/// Where a lane of a seed goes.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Output {
    /// `q'[i]`.
    Q(usize),
    /// `u'[i]`.
    U(usize),
}

/// A group of outputs to compute in the lanes of one vector.
#[derive(Clone, Debug)]
pub struct Seed {
    /// The outputs, lane by lane (up to four).
    pub outputs: Vec<Output>,
    /// Their expressions.
    pub values: Vec<Id>,
}

/// The vector part of a right-hand side.
#[derive(Clone, Default, Debug)]
pub struct Plan {
    /// The operations, each after its operands.
    pub ops: Vec<Op>,
    /// What each operation's lanes hold.
    holds: Vec<Lanes>,
    /// Each kept seed's operation and the seed.
    pub stores: Vec<(usize, Seed)>,
}

impl Plan {
    /// The scalars the vector code reads (splats and gathers): the scalar code must compute
    /// them.
    pub fn scalars(&self) -> Vec<Operand> {
        let mut out = Vec::new();
        for op in &self.ops {
            match op {
                Op::Splat(x) => out.push(*x),
                Op::Gather(lanes) => out.extend(lanes.iter().filter_map(|l| match l {
                    Lane::Val(x) => Some(*x),
                    _ => None,
                })),
                _ => {}
            }
        }
        out
    }

    /// The outputs the vector code computes.
    pub fn outputs(&self) -> impl Iterator<Item = Output> + '_ {
        self.stores
            .iter()
            .flat_map(|(_, s)| s.outputs.iter().copied())
    }
}

/// A lane's expression seen as a sum or a product.
enum Shape<'g> {
    /// Read as it is (a leaf, a constant, a reciprocal).
    Leaf,
    /// `constant + sum(coefficient * term)`.
    Sum(&'g [(Id, Rational)], Rational),
    /// `prod(factor ^ power)`, reciprocals for negative powers.
    Prod(&'g [(Id, i32)]),
    /// sin, cos, sqrt: scalar only.
    Other,
}

struct Planner<'a> {
    g: &'a Graph,
    prepared: &'a Prepared,
    nq: usize,
    nu: usize,
    plan: Plan,
    memo: HashMap<Lanes, usize>,
    /// The values each computed value is packed with (from a first pass), in id order.
    group_of: HashMap<Id, Vec<Id>>,
    /// The sets of computed values packs asked for.
    wanted: Vec<Vec<Id>>,
    /// The packs being built (a pack its own operands ask for is gathered instead).
    active: std::collections::HashSet<Lanes>,
    /// The number of operations past which the seed being built is given up: every further
    /// pack is gathered.
    budget: usize,
    /// For each value, the packs holding it in some lane, in order.
    holders: HashMap<Lane, Vec<usize>>,
    /// Whether parameter-only values are computed from the parameters (the constant vectors of
    /// an evaluation not handed the constants) rather than read from the constants array.
    plain: bool,
}

/// Plans the seeds' vectors over the prepared evaluation of the graph (`nq` coordinates, `nu`
/// speeds): each seed is kept if its vector operations are fewer than the scalar operations
/// of its outputs.
pub fn plan(g: &Graph, prepared: &Prepared, dims: [usize; 2], seeds: &[Seed]) -> Plan {
    let mut plan = unsunk(g, prepared, dims, seeds);
    sink::sink_permutations(&mut plan);
    plan
}

/// The plan before its permutations are sunk.
fn unsunk(g: &Graph, prepared: &Prepared, dims: [usize; 2], seeds: &[Seed]) -> Plan {
    // A first pass finds which computed values are packed together; the second builds each
    // such group once, in one pack.
    let first = plan_with(g, prepared, dims, seeds, HashMap::new());
    let group_of = groups(first.wanted);
    plan_with(g, prepared, dims, seeds, group_of).plan
}

/// The multiplications of `plan` by a broadcast reciprocal of a parameter, `(operation, the
/// other operand, the parameter)`: an evaluation not handed the constants divides by the
/// parameter instead (one vector division with the parameter broadcast from memory, where the
/// reciprocal would take a scalar division and a broadcast from a register).
pub fn divisions(g: &Graph, plan: &Plan) -> Vec<(usize, usize, Id)> {
    let param = |id: Id| matches!(g.node(id), Node::Sym(s) if s.kind == SymbolKind::Param);
    // `1 / p`, as a reciprocal or as the node `p^-1`.
    let parameter = |x: usize| match plan.ops[x] {
        Op::Splat(Operand::Recip(id)) if param(id) => Some(id),
        Op::Splat(Operand::Node(id)) => match g.node(id) {
            Node::Mul(f) if f.len() == 1 && f[0].1 == -1 && param(f[0].0) => Some(f[0].0),
            _ => None,
        },
        _ => None,
    };
    plan.ops
        .iter()
        .enumerate()
        .filter_map(|(k, op)| match *op {
            Op::Mul(a, b) => match (parameter(a), parameter(b)) {
                (Some(id), _) => Some((k, b, id)),
                (_, Some(id)) => Some((k, a, id)),
                _ => None,
            },
            _ => None,
        })
        .collect()
}

/// The constant vectors `plan` loads from the constants array, computed from the parameters
/// instead, for an evaluation that is not handed the constants: the operations, and for each
/// load of `plan` the operation holding its lanes. `None` if some lane would need a
/// parameter-only value the constants array does not hold.
pub fn plan_constants(
    g: &Graph,
    prepared: &Prepared,
    plan: &Plan,
) -> Option<(Plan, Vec<(usize, usize)>)> {
    let live = sink::live_lanes(plan);
    let mut p = Planner::new(g, prepared, [0, 0], HashMap::new(), true);
    let mut tops = Vec::new();
    for (k, op) in plan.ops.iter().enumerate() {
        let Op::LoadConstants(at) = *op else {
            continue;
        };
        let mut lanes = [Lane::Any; 4];
        for (j, l) in lanes.iter_mut().enumerate().filter(|&(j, _)| live[k][j]) {
            *l = match prepared.items[at + j] {
                Constant::Value(id) => p.lane_of(id),
                Constant::Reciprocal(id) => Lane::Val(Operand::Recip(id)),
            };
        }
        tops.push((k, p.build_as_given(lanes)));
    }
    // The scalars it reads are parameters, numbers and what the constants array holds.
    let readable = |x: &Operand| match *x {
        Operand::Node(id) => {
            matches!(g.node(id), Node::Sym(_) | Node::Num(_))
                || prepared.slot(Constant::Value(id)).is_some()
        }
        Operand::Recip(id) => prepared.slot(Constant::Reciprocal(id)).is_some(),
    };
    p.plan
        .scalars()
        .iter()
        .all(readable)
        .then_some((p.plan, tops))
}

/// The sets of values packs asked for, merged where they overlap and fit in four lanes: each
/// value's group, in id order.
fn groups(wanted: Vec<Vec<Id>>) -> HashMap<Id, Vec<Id>> {
    let mut groups: Vec<Vec<Id>> = Vec::new();
    for mut merged in wanted {
        let fits = |g: &Vec<Id>, m: &Vec<Id>| {
            g.iter().any(|x| m.contains(x))
                && g.len() + m.iter().filter(|x| !g.contains(x)).count() <= 4
        };
        while let Some(i) = groups.iter().position(|g| fits(g, &merged)) {
            for x in groups.remove(i) {
                if !merged.contains(&x) {
                    merged.push(x);
                }
            }
        }
        merged.sort();
        groups.push(merged);
    }
    let mut group_of = HashMap::new();
    for grp in groups {
        for &x in &grp {
            group_of.insert(x, grp.clone());
        }
    }
    group_of
}

fn plan_with<'a>(
    g: &'a Graph,
    prepared: &'a Prepared,
    [nq, nu]: [usize; 2],
    seeds: &[Seed],
    group_of: HashMap<Id, Vec<Id>>,
) -> Planner<'a> {
    let mut p = Planner::new(g, prepared, [nq, nu], group_of, false);
    for seed in seeds {
        let mark = (p.plan.ops.len(), p.memo.clone());
        let mut lanes = [Lane::Any; 4];
        for (l, &v) in lanes.iter_mut().zip(&seed.values) {
            *l = p.lane_of(v);
        }
        let scalar = p.cone_ops(&seed.values);
        // Building stops at the budget: a seed with more vector operations than its scalar
        // ones is dropped anyway (a multibody model's accelerations would be thousands).
        p.budget = mark.0 + scalar;
        let top = p.build_as_given(lanes);
        let vector: usize = p.plan.ops[mark.0..].iter().map(op_cost).sum();
        if vector < scalar {
            p.plan.stores.push((top, seed.clone()));
        } else {
            p.plan.ops.truncate(mark.0);
            p.plan.holds.truncate(mark.0);
            p.memo = mark.1;
            for packs in p.holders.values_mut() {
                packs.retain(|&k| k < mark.0);
            }
        }
    }
    p
}

/// An operation's cost in the comparison with scalar code: a gather is one per scalar lane.
fn op_cost(op: &Op) -> usize {
    match op {
        Op::Gather(lanes) => lanes.iter().filter(|l| matches!(l, Lane::Val(_))).count(),
        _ => 1,
    }
}

impl<'a> Planner<'a> {
    fn new(
        g: &'a Graph,
        prepared: &'a Prepared,
        [nq, nu]: [usize; 2],
        group_of: HashMap<Id, Vec<Id>>,
        plain: bool,
    ) -> Planner<'a> {
        Planner {
            g,
            prepared,
            nq,
            nu,
            plan: Plan::default(),
            memo: HashMap::new(),
            group_of,
            wanted: Vec::new(),
            active: Default::default(),
            budget: usize::MAX,
            holders: HashMap::new(),
            plain,
        }
    }

    fn lane_of(&self, id: Id) -> Lane {
        match self.g.node(id) {
            Node::Num(r) => Lane::Num(*r),
            _ => Lane::Val(Operand::Node(id)),
        }
    }

    fn shape(&self, x: Operand) -> Shape<'_> {
        let Operand::Node(id) = x else {
            return Shape::Leaf;
        };
        if !self.plain && self.prepared.slot(Constant::Value(id)).is_some() {
            return Shape::Leaf;
        }
        match self.g.node(id) {
            Node::Num(_) | Node::Sym(_) => Shape::Leaf,
            Node::Add { terms, constant } => Shape::Sum(terms, *constant),
            Node::Mul(f) if self.plain => Shape::Prod(f),
            Node::Mul(_) => Shape::Prod(self.prepared.factors(self.g, id)),
            Node::Sin(_) | Node::Cos(_) | Node::Sqrt(_) => Shape::Other,
        }
    }

    /// Scalar operations of the seed's expressions, each node once, in the prepared
    /// evaluation: what the seed costs computed on its own. (Against what only it needs, the
    /// operations it shares with the others, the rigid body's accelerations lose, which are
    /// measured faster in lanes: all four groups together 0.56 of the C anchor, the two
    /// kinematic ones alone 1.0, scalar code 0.69.)
    fn cone_ops(&self, values: &[Id]) -> usize {
        self.prepared.op_counts(self.g, values).total()
    }

    fn push(&mut self, op: Op, holds: Lanes) -> usize {
        self.plan.ops.push(op);
        self.plan.holds.push(holds);
        let k = self.plan.ops.len() - 1;
        self.memo.insert(holds, k);
        self.index_holds(k);
        k
    }

    /// Files pack `k` under each value it holds.
    fn index_holds(&mut self, k: usize) {
        for l in self.plan.holds[k] {
            if l != Lane::Any {
                let packs = self.holders.entry(l).or_default();
                if packs.last() != Some(&k) {
                    packs.push(k);
                }
            }
        }
    }

    /// The pack holding `lanes` (`Any` lanes hold whatever comes). Computed values are
    /// built in one order, their ids', and permuted from there, so that every pack of the
    /// same values shares one computation.
    fn build(&mut self, lanes: Lanes) -> usize {
        if let Some(&k) = self.memo.get(&lanes) {
            return k;
        }
        let mut vals: Vec<Id> = Vec::new();
        for l in &lanes {
            match *l {
                Lane::Any => {}
                Lane::Val(Operand::Node(id))
                    if !matches!(self.shape(Operand::Node(id)), Shape::Leaf) =>
                {
                    if !vals.contains(&id) {
                        vals.push(id);
                    }
                }
                _ => return self.build_as_given(lanes),
            }
        }
        let mut sorted = vals.clone();
        sorted.sort();
        self.wanted.push(sorted.clone());
        // The group these values belong to, if it holds them all.
        if let Some(grp) = self.group_of.get(&sorted[0]) {
            if sorted.iter().all(|x| grp.contains(x)) {
                sorted = grp.clone();
            }
        }
        let mut canonical = [Lane::Any; 4];
        for (c, &id) in canonical.iter_mut().zip(&sorted) {
            *c = Lane::Val(Operand::Node(id));
        }
        if canonical == lanes {
            return self.build_as_given(lanes);
        }
        if let Some(k) = self.permutation(&lanes) {
            return k;
        }
        self.build_as_given(canonical);
        self.permutation(&lanes)
            .expect("the canonical pack holds every lane")
    }

    /// [`Planner::build`] in the lanes' own order.
    fn build_as_given(&mut self, lanes: Lanes) -> usize {
        if !self.active.insert(lanes) {
            return self.gather(lanes);
        }
        let k = self.build_new(lanes);
        self.active.remove(&lanes);
        k
    }

    fn build_new(&mut self, lanes: Lanes) -> usize {
        if self.plan.ops.len() > self.budget {
            return self.gather(lanes);
        }
        if let Some(&k) = self.memo.get(&lanes) {
            return k;
        }
        let used: Vec<Lane> = lanes.iter().copied().filter(|l| *l != Lane::Any).collect();
        // Numbers are a constant vector, not worth a permutation.
        if used.iter().all(|l| matches!(l, Lane::Num(_))) {
            return self.push(Op::Gather(lanes), lanes);
        }
        // One leaf in every lane is broadcast from memory (a load, not a shuffle); a computed
        // value already in some pack is permuted (a shuffle either way).
        let single = match used.first() {
            Some(&Lane::Val(x)) if used.iter().all(|l| *l == Lane::Val(x)) => Some(x),
            _ => None,
        };
        if let Some(x) = single.filter(|&x| matches!(self.shape(x), Shape::Leaf)) {
            return match self.memo.get(&[Lane::Val(x); 4]) {
                Some(&k) => k,
                None => self.push(Op::Splat(x), [Lane::Val(x); 4]),
            };
        }
        if let Some(k) = self.permutation(&lanes) {
            return k;
        }
        if let Some(x) = single {
            return self.push(Op::Splat(x), [Lane::Val(x); 4]);
        }
        if let Some(k) = self.constants(&lanes) {
            return k;
        }
        if let Some(k) = self.reciprocals(&lanes) {
            return k;
        }
        let shapes: Vec<Shape> = used
            .iter()
            .map(|l| match *l {
                Lane::Val(x) => self.shape(x),
                _ => Shape::Leaf,
            })
            .collect();
        let has = |f: fn(&Shape) -> bool| shapes.iter().any(f);
        let numbers = used.iter().any(|l| matches!(l, Lane::Num(_)));
        if has(|s| matches!(s, Shape::Other)) {
            return self.gather(lanes);
        }
        if has(|s| matches!(s, Shape::Sum(..))) || (numbers && has(|s| matches!(s, Shape::Prod(_))))
        {
            return self.sum(lanes);
        }
        if has(|s| matches!(s, Shape::Prod(_))) {
            return self.product(lanes);
        }
        if let Some(k) = self.load(&lanes) {
            return k;
        }
        self.gather(lanes)
    }

    fn gather(&mut self, lanes: Lanes) -> usize {
        self.push(Op::Gather(lanes), lanes)
    }

    /// An existing pack holding every used lane's value in some lane.
    fn permutation(&mut self, lanes: &Lanes) -> Option<usize> {
        let mut best: Option<(usize, [u8; 4])> = None;
        let first = lanes.iter().find(|l| **l != Lane::Any)?;
        let candidates = self.holders.get(first)?;
        'packs: for &k in candidates {
            let holds = &self.plan.holds[k];
            let mut pattern = [0u8, 1, 2, 3];
            for (i, l) in lanes.iter().enumerate() {
                if *l == Lane::Any {
                    continue;
                }
                if holds[i] == *l {
                    pattern[i] = i as u8;
                    continue;
                }
                match holds.iter().position(|h| h == l) {
                    Some(j) => pattern[i] = j as u8,
                    None => continue 'packs,
                }
            }
            if pattern == [0, 1, 2, 3] {
                return Some(k);
            }
            // The first pack that holds them: a source rather than a permutation of it.
            best = best.or(Some((k, pattern)));
        }
        let (mut k, mut pattern) = best?;
        // A permutation of a permutation is one permutation of the source.
        if let Op::Permute(src, first) = self.plan.ops[k] {
            pattern = pattern.map(|i| first[i as usize]);
            k = src;
        }
        let mut holds = [Lane::Any; 4];
        for i in 0..4 {
            holds[i] = self.plan.holds[k][pattern[i] as usize];
        }
        Some(self.push(Op::Permute(k, pattern), holds))
    }

    /// Reciprocals in every lane, computed from the parameters: one division of the pack of
    /// their bases.
    fn reciprocals(&mut self, lanes: &Lanes) -> Option<usize> {
        if !self.plain {
            return None;
        }
        // A lane nobody reads divides 1 by 1.
        let mut bases = [Lane::Any; 4];
        for (b, l) in bases.iter_mut().zip(lanes) {
            *b = match *l {
                Lane::Any => Lane::Num(Rational::integer(1)),
                Lane::Val(Operand::Recip(id)) => Lane::Val(Operand::Node(id)),
                _ => return None,
            };
        }
        let k = self.build(bases);
        Some(self.push(Op::Recip(k), *lanes))
    }

    /// Values of the constants array at consecutive slots, in order: one load.
    fn constants(&mut self, lanes: &Lanes) -> Option<usize> {
        if self.plain {
            return None;
        }
        let mut first = None;
        for (k, l) in lanes.iter().enumerate() {
            let slot = match *l {
                Lane::Any => continue,
                Lane::Val(Operand::Node(id)) => self.prepared.slot(Constant::Value(id)),
                Lane::Val(Operand::Recip(id)) => self.prepared.slot(Constant::Reciprocal(id)),
                Lane::Num(_) => None,
            }?;
            let at = slot.checked_sub(k)?;
            if first.replace(at).is_some_and(|f| f != at) {
                return None;
            }
        }
        let at = first?;
        if at + 4 > self.prepared.items.len() {
            return None;
        }
        Some(self.push(Op::LoadConstants(at), *lanes))
    }

    /// Coordinates or speeds within four consecutive positions: one load, then a
    /// permutation if they are out of order.
    fn load(&mut self, lanes: &Lanes) -> Option<usize> {
        let mut state = None;
        let mut idx = Vec::new();
        for l in lanes.iter().filter(|l| **l != Lane::Any) {
            let Lane::Val(Operand::Node(id)) = l else {
                return None;
            };
            let Node::Sym(s) = self.g.node(*id) else {
                return None;
            };
            // Not the loads: the closure has just written them, and a vector load of values
            // stored one by one waits for the stores to retire (no store forwarding).
            let (st, i) = match s.kind {
                SymbolKind::Coordinate => (State::Q, s.index as usize),
                SymbolKind::Speed => (State::U, s.index as usize),
                _ => return None,
            };
            if state.replace(st).is_some_and(|x| x != st) {
                return None;
            }
            idx.push(i);
        }
        let st = state?;
        let n = match st {
            State::Q => self.nq,
            State::U => self.nu,
        };
        let (lo, hi) = (*idx.iter().min()?, *idx.iter().max()?);
        if n < 4 || hi - lo >= 4 {
            return None;
        }
        let at = lo.min(n - 4);
        let mut holds = [Lane::Any; 4];
        for (k, h) in holds.iter_mut().enumerate() {
            let id = self.symbol_id(st, at + k);
            *h = id.map_or(Lane::Any, |id| Lane::Val(Operand::Node(id)));
        }
        if !self.memo.contains_key(&holds) {
            self.push(Op::Load(st, at), holds);
        }
        self.permutation(lanes)
    }

    /// The id of element `i` of `st`, if the graph has it.
    fn symbol_id(&self, st: State, i: usize) -> Option<Id> {
        let kind = match st {
            State::Q => SymbolKind::Coordinate,
            State::U => SymbolKind::Speed,
        };
        self.g.find_symbol(crate::expr::Symbol::new(kind, i))
    }

    /// Lanes that are sums: terms aligned into columns, the coefficients as constant vectors.
    fn sum(&mut self, lanes: Lanes) -> usize {
        let mut items: [Vec<(Operand, Rational)>; 4] = Default::default();
        let mut constant = [Lane::Any; 4];
        for (k, l) in lanes.iter().enumerate() {
            match *l {
                Lane::Any => {}
                Lane::Num(r) => constant[k] = Lane::Num(r),
                Lane::Val(x) => match self.shape(x) {
                    Shape::Sum(terms, c) => {
                        items[k] = terms.iter().map(|&(t, r)| (Operand::Node(t), r)).collect();
                        constant[k] = Lane::Num(c);
                    }
                    _ => {
                        items[k] = vec![(x, Rational::integer(1))];
                        constant[k] = Lane::Num(Rational::integer(0));
                    }
                },
            }
        }
        let mut columns = self.align(&lanes, items);
        self.opposite_signs_apart(&mut columns);
        // Columns with equal coefficient vectors are added first and scaled once, and so are
        // columns with opposite ones, subtracted: `a c - b c` is `(a - b) c`, one
        // multiplication fewer (the cross products' `e2 v3 - e3 v2` lane by lane).
        let mut groups: Vec<(Lanes, Vec<Column>)> = Vec::new();
        for (col, coef) in columns {
            let coef = coef.map(|c| c.map_or(Lane::Any, Lane::Num));
            let opposite = coef.map(|l| match l {
                Lane::Num(r) => Lane::Num(r.neg()),
                other => other,
            });
            let group = groups.iter_mut().find_map(|(c, cols)| {
                if same_coefficients(c, &coef) {
                    merge_any(c, &coef);
                    Some((cols, false))
                } else if same_coefficients(c, &opposite) {
                    merge_any(c, &opposite);
                    Some((cols, true))
                } else {
                    None
                }
            });
            match group {
                Some((cols, negated)) => cols.push((col, negated)),
                None => groups.push((coef, vec![(col, false)])),
            }
        }
        let nonzero = constant
            .iter()
            .any(|l| matches!(l, Lane::Num(r) if !r.is_zero()));
        let mut acc = nonzero.then(|| self.build(constant));
        for (mut coef, mut cols) in groups {
            // A group scaled by -1 with a subtracted column, first in the sum, is the
            // subtraction the other way round (no negation).
            let minus_one = coef
                .iter()
                .all(|l| matches!(l, Lane::Any) || *l == Lane::Num(Rational::MINUS_ONE));
            if acc.is_none() && minus_one && cols.iter().any(|&(_, negated)| negated) {
                for c in cols.iter_mut() {
                    c.1 = !c.1;
                }
                cols.sort_by_key(|&(_, negated)| negated);
                coef = coef.map(|l| match l {
                    Lane::Num(r) => Lane::Num(r.neg()),
                    other => other,
                });
            }
            let mut s = self.build(cols[0].0);
            for &(col, negated) in &cols[1..] {
                let c = self.build(col);
                s = self.fresh(if negated {
                    Op::Sub(s, c)
                } else {
                    Op::Add(s, c)
                });
            }
            let one = Rational::integer(1);
            let all = |v: Rational| {
                coef.iter()
                    .all(|l| matches!(l, Lane::Any) || *l == Lane::Num(v))
            };
            acc = Some(match (acc, all(one), all(one.neg())) {
                (None, true, _) => s,
                (None, _, true) => self.fresh(Op::Neg(s)),
                (Some(a), true, _) => self.fresh(Op::Add(a, s)),
                (Some(a), _, true) => self.fresh(Op::Sub(a, s)),
                (a, _, _) => {
                    let c = self.build(coef);
                    match a {
                        None => self.fresh(Op::Mul(s, c)),
                        Some(a) => self.fresh(Op::MulAdd(s, c, a)),
                    }
                }
            });
        }
        let k = acc.unwrap_or_else(|| self.build([Lane::Num(Rational::integer(0)); 4]));
        self.name(k, lanes)
    }

    /// Two columns whose terms have opposite coefficients lane by lane (a cross product's
    /// `e2 v3 - e3 v2`) trade terms so that each column's coefficients agree: the columns are
    /// then subtracted, `(a - b) c`, and with unit coefficients not scaled at all. Not where a
    /// column's lanes share a factor (a broadcast, which the trade would break).
    fn opposite_signs_apart(&self, columns: &mut [(Lanes, [Option<Rational>; 4])]) {
        for i in 0..columns.len() {
            for j in i + 1..columns.len() {
                if self.shares_factor(&columns[i].0) || self.shares_factor(&columns[j].0) {
                    continue;
                }
                let opposite = |k: usize, a: &[Option<Rational>; 4], b: &[Option<Rational>; 4]| matches!((a[k], b[k]), (Some(x), Some(y)) if !x.is_zero() && x == y.neg());
                let (ci, cj) = (columns[i].1, columns[j].1);
                let Some(first) = (0..4).find(|&k| opposite(k, &ci, &cj)) else {
                    continue;
                };
                for k in (first + 1..4).filter(|&k| opposite(k, &ci, &cj)) {
                    if ci[k] != ci[first] && cj[k] == ci[first] {
                        let (a, b) = (columns[i], columns[j]);
                        columns[i].0[k] = b.0[k];
                        columns[i].1[k] = b.1[k];
                        columns[j].0[k] = a.0[k];
                        columns[j].1[k] = a.1[k];
                    }
                }
            }
        }
    }

    /// Whether every item of a column has one factor in common (or is one value).
    fn shares_factor(&self, col: &Lanes) -> bool {
        let mut common: Option<Vec<Id>> = None;
        for l in col {
            let Lane::Val(x) = *l else {
                continue;
            };
            let factors: Vec<Id> = match (x, self.shape(x)) {
                (_, Shape::Prod(f)) => f.iter().map(|&(b, _)| b).collect(),
                (Operand::Node(id), _) | (Operand::Recip(id), _) => vec![id],
            };
            common = Some(match common {
                None => factors,
                Some(c) => c.into_iter().filter(|f| factors.contains(f)).collect(),
            });
        }
        common.is_some_and(|c| !c.is_empty())
    }

    /// A new operation on earlier ones; what its lanes hold is named by [`Planner::name`].
    fn fresh(&mut self, op: Op) -> usize {
        self.plan.ops.push(op);
        self.plan.holds.push([Lane::Any; 4]);
        self.plan.ops.len() - 1
    }

    /// Records that operation `k` holds `lanes`.
    fn name(&mut self, k: usize, lanes: Lanes) -> usize {
        if self.plan.holds[k] == [Lane::Any; 4] {
            self.plan.holds[k] = lanes;
            self.index_holds(k);
        }
        self.memo.insert(lanes, k);
        k
    }

    /// Lanes that are products: factors aligned into columns (missing ones are 1).
    fn product(&mut self, lanes: Lanes) -> usize {
        let mut items: [Vec<(Operand, Rational)>; 4] = Default::default();
        let one = Rational::integer(1);
        for (k, l) in lanes.iter().enumerate() {
            if let Lane::Val(x) = *l {
                items[k] = match self.shape(x) {
                    Shape::Prod(f) => f
                        .iter()
                        .flat_map(|&(b, p)| {
                            let x = if p > 0 {
                                Operand::Node(b)
                            } else {
                                Operand::Recip(b)
                            };
                            std::iter::repeat_n((x, one), p.unsigned_abs() as usize)
                        })
                        .collect(),
                    _ => vec![(x, one)],
                };
            }
        }
        let columns = self.align(&lanes, items);
        let mut acc: Option<usize> = None;
        for (col, _) in columns {
            let mut col = col;
            // A lane without this factor multiplies by 1.
            for i in 0..4 {
                if lanes[i] != Lane::Any && col[i] == Lane::Any {
                    col[i] = Lane::Num(one);
                }
            }
            let c = self.build(col);
            acc = Some(match acc {
                None => c,
                Some(a) => self.fresh(Op::Mul(a, c)),
            });
        }
        let k = acc.unwrap_or_else(|| self.build([Lane::Num(one); 4]));
        self.name(k, lanes)
    }

    /// Columns of the lanes' items (terms or factors): each column one item per lane (or
    /// none, `None` coefficient), items alike across lanes in the same column.
    fn align(
        &self,
        lanes: &Lanes,
        mut items: [Vec<(Operand, Rational)>; 4],
    ) -> Vec<(Lanes, [Option<Rational>; 4])> {
        let used = lanes_used(lanes);
        let mut columns = Vec::new();
        // The lane with the most items left leads.
        while let Some(lead) = (0..4)
            .filter(|&k| used[k] && !items[k].is_empty())
            .max_by_key(|&k| (items[k].len(), std::cmp::Reverse(k)))
        {
            let (x, c) = items[lead].remove(0);
            let mut col = [Lane::Any; 4];
            let mut coef = [None; 4];
            col[lead] = Lane::Val(x);
            coef[lead] = Some(c);
            for k in (0..4).filter(|&k| used[k] && k != lead) {
                let best = items[k]
                    .iter()
                    .enumerate()
                    .map(|(i, &(y, _))| (self.score(x, y), i))
                    .max_by_key(|&(s, i)| (s, std::cmp::Reverse(i)));
                match best {
                    Some((s, i)) if s > 0 => {
                        let (y, d) = items[k].remove(i);
                        col[k] = Lane::Val(y);
                        coef[k] = Some(d);
                    }
                    // A lane without this item: its coefficient is 0 (the column's lane is
                    // then whatever comes, multiplied by 0).
                    _ => coef[k] = Some(Rational::integer(0)),
                }
            }
            columns.push((col, coef));
        }
        columns
    }

    /// How alike two items are: equal 10, leaves of one kind 6, products by their factors,
    /// sums 2.
    fn score(&self, a: Operand, b: Operand) -> u32 {
        if a == b {
            // A computed value in every lane is a scalar broadcast: the scalar code computes it.
            return if matches!(self.shape(a), Shape::Leaf) {
                10
            } else {
                4
            };
        }
        match (self.shape(a), self.shape(b)) {
            (Shape::Leaf, Shape::Leaf) => match (self.kind(a), self.kind(b)) {
                (Some(x), Some(y)) if x == y => 6,
                _ => 3,
            },
            (Shape::Prod(fa), Shape::Prod(fb)) => {
                let mut s = 0;
                for &(x, _) in fa {
                    s += fb
                        .iter()
                        .map(|&(y, _)| {
                            if x == y {
                                if matches!(self.shape(Operand::Node(x)), Shape::Leaf) {
                                    10
                                } else {
                                    4
                                }
                            } else {
                                match (self.kind(Operand::Node(x)), self.kind(Operand::Node(y))) {
                                    (Some(p), Some(q)) if p == q => 6,
                                    _ => 1,
                                }
                            }
                        })
                        .max()
                        .unwrap_or(0);
                }
                2 + s / fa.len().max(fb.len()) as u32
            }
            (Shape::Sum(..), Shape::Sum(..)) => 2,
            _ => 1,
        }
    }

    /// A leaf's kind (coordinate, speed, input, constant, reciprocal), `None` for other nodes.
    fn kind(&self, x: Operand) -> Option<u8> {
        match x {
            Operand::Recip(_) => Some(10),
            Operand::Node(id) => {
                if self.prepared.slot(Constant::Value(id)).is_some() {
                    return Some(11);
                }
                match self.g.node(id) {
                    Node::Sym(s) => Some(s.kind as u8),
                    _ => None,
                }
            }
        }
    }
}

fn lanes_used(lanes: &Lanes) -> [bool; 4] {
    lanes.map(|l| l != Lane::Any)
}

/// Whether two coefficient vectors agree where both are given.
fn same_coefficients(a: &[Lane; 4], b: &[Lane; 4]) -> bool {
    a.iter()
        .zip(b)
        .all(|(x, y)| *x == Lane::Any || *y == Lane::Any || x == y)
}

/// Fills `a`'s unspecified lanes from `b`.
fn merge_any(a: &mut [Lane; 4], b: &[Lane; 4]) {
    for (x, y) in a.iter_mut().zip(b) {
        if *x == Lane::Any {
            *x = *y;
        }
    }
}

#[cfg(test)]
mod tests;
