//! The plan rewritten where that lowers its cost, each rewrite exact lane by lane:
//! - a lane-wise pack read only through permutations is computed in the order of one of them
//!   (the permutation goes, the other readers permute the new pack);
//! - a lane-wise pack read through one permutation among other readers gets a copy computed in
//!   that order;
//! - a lane-wise pack is computed in another lane order where that makes its operands'
//!   permutations ones the plan has, its other readers permuting it back;
//! - a product's factors are traded lane by lane (`a b = b a`) to reuse packs the plan holds.
//!
//! Operands follow a new order: numbers reordered, broadcasts as they are, permutations
//! composed or reused, an operand only this pack reads rebuilt the same way. A permutation
//! counts three lane-wise operations: on x86-64 a lane-crossing shuffle takes the one shuffle
//! port, where the multiply-adds have two, and it sits on a dependency chain. The rigid body's
//! permutations go from 21 to 15 (its third direction-cosine row reads the Euler-parameter
//! rates' permutations, its gyroscopic product the angular-velocity packs of its cross
//! products).

use super::{Lane, Op, Plan};

/// Rewrites the plan while that lowers its [`cost`].
pub(super) fn sink_permutations(plan: &mut Plan) {
    loop {
        let now = cost(plan);
        let facts = Facts::of(plan);
        let better = (0..plan.ops.len())
            .flat_map(|k| {
                let mut c: Vec<Plan> = sunk(plan, &facts, k).into_iter().collect();
                c.extend(
                    facts.users[k]
                        .iter()
                        .filter_map(|&u| rebuilt_for(plan, &facts, k, u)),
                );
                c.extend(commuted(plan, &facts, k));
                c.extend(
                    orders_worth_trying(plan, &facts, k)
                        .into_iter()
                        .filter_map(|o| reordered(plan, &facts, k, o)),
                );
                c
            })
            .find(|p| cost(p) < now);
        match better {
            Some(p) => *plan = p,
            None => return,
        }
    }
}

/// A permutation counts three lane-wise operations: it takes the one shuffle port, where
/// the arithmetic shares two, and it lengthens a dependency chain.
fn cost(plan: &Plan) -> usize {
    plan.ops
        .iter()
        .map(|op| match op {
            Op::Permute(..) => 3,
            op if lane_wise(op) => 1,
            _ => 0,
        })
        .sum()
}

/// Who reads each operation, which are stored, which lanes are live.
struct Facts {
    users: Vec<Vec<usize>>,
    stored: Vec<bool>,
    live: Vec<[bool; 4]>,
}

impl Facts {
    fn of(plan: &Plan) -> Facts {
        let n = plan.ops.len();
        let mut users = vec![Vec::new(); n];
        for (u, op) in plan.ops.iter().enumerate() {
            for a in operands(op) {
                if users[a].last() != Some(&u) {
                    users[a].push(u);
                }
            }
        }
        let mut stored = vec![false; n];
        for (s, _) in &plan.stores {
            stored[*s] = true;
        }
        Facts {
            users,
            stored,
            live: live_lanes(plan),
        }
    }
}

/// The operands of an operation.
fn operands(op: &Op) -> Vec<usize> {
    match *op {
        Op::Permute(a, _) | Op::Neg(a) | Op::Recip(a) => vec![a],
        Op::Add(a, b) | Op::Sub(a, b) | Op::Mul(a, b) => vec![a, b],
        Op::MulAdd(a, b, c) => vec![a, b, c],
        Op::Load(..) | Op::LoadConstants(_) | Op::Splat(_) | Op::Gather(_) => Vec::new(),
    }
}

/// Lane-wise arithmetic, whose lanes can be computed in any order.
pub(super) fn lane_wise(op: &Op) -> bool {
    matches!(
        op,
        Op::Add(..) | Op::Sub(..) | Op::Mul(..) | Op::MulAdd(..) | Op::Neg(_) | Op::Recip(_)
    )
}

/// Which lanes of each operation anything reads: the stored ones, and back through the
/// operations to their operands' lanes.
pub(super) fn live_lanes(plan: &Plan) -> Vec<[bool; 4]> {
    let mut live = vec![[false; 4]; plan.ops.len()];
    for (k, seed) in &plan.stores {
        for l in live[*k].iter_mut().take(seed.outputs.len()) {
            *l = true;
        }
    }
    for k in (0..plan.ops.len()).rev() {
        let l = live[k];
        match plan.ops[k] {
            Op::Permute(a, p) => {
                for i in (0..4).filter(|&i| l[i]) {
                    live[a][p[i] as usize] = true;
                }
            }
            ref op => {
                for a in operands(op) {
                    for i in (0..4).filter(|&i| l[i]) {
                        live[a][i] = true;
                    }
                }
            }
        }
    }
    live
}

/// A plan being rewritten: new operations go at the end, each with the position it is to
/// take (`keys`), and the plan is put back in order at the end.
struct Rewrite<'f> {
    plan: Plan,
    keys: Vec<(usize, usize)>,
    facts: &'f Facts,
    at: usize,
}

impl<'f> Rewrite<'f> {
    fn new(plan: &Plan, facts: &'f Facts, at: usize) -> Rewrite<'f> {
        Rewrite {
            plan: plan.clone(),
            keys: (0..plan.ops.len()).map(|i| (i, 0)).collect(),
            facts,
            at,
        }
    }

    fn push(&mut self, op: Op, holds: [Lane; 4]) -> usize {
        self.plan.ops.push(op);
        self.plan.holds.push(holds);
        self.keys.push((self.at, self.keys.len()));
        self.plan.ops.len() - 1
    }

    /// Op `x` with its lanes reordered, lane j of the result lane `p[j]` of `x` where
    /// `need[j]`, read by `reader`: rebuilt in that order if it is lane-wise, not stored and
    /// read by `reader` alone, else permuted (numbers reordered, permutations composed).
    fn permuted(&mut self, x: usize, p: [u8; 4], need: [bool; 4], reader: Option<usize>) -> usize {
        if (0..4).all(|j| !need[j] || p[j] as usize == j) {
            return x;
        }
        let alone = reader.is_some_and(|r| self.facts.users[x].iter().all(|&u| u == r));
        match self.plan.ops[x] {
            Op::Splat(_) => x,
            Op::Gather(lanes) => {
                let holds = self.reordered(x, p);
                self.push(Op::Gather(p.map(|i| lanes[i as usize])), holds)
            }
            Op::Permute(s, first) => self.permuted(s, p.map(|i| first[i as usize]), need, None),
            ref op if lane_wise(op) && !self.facts.stored[x] && alone => self.rebuilt(x, p, need),
            _ => {
                // One that exists already, or a new one.
                let same = |op: &Op| matches!(*op, Op::Permute(y, q) if y == x && (0..4).all(|j| !need[j] || q[j] == p[j]));
                match self.plan.ops.iter().position(same) {
                    Some(k) => k,
                    None => {
                        let holds = self.reordered(x, p);
                        self.push(Op::Permute(x, p), holds)
                    }
                }
            }
        }
    }

    /// Lane-wise op `x` computed in the order `p`, its operands read in that order.
    fn rebuilt(&mut self, x: usize, p: [u8; 4], need: [bool; 4]) -> usize {
        let op = self.plan.ops[x].clone();
        let args: Vec<(usize, usize)> = operands(&op)
            .into_iter()
            .map(|a| (a, self.permuted(a, p, need, Some(x))))
            .collect();
        let op = remap(&op, &|a| {
            args.iter().find(|&&(o, _)| o == a).map_or(a, |&(_, n)| n)
        });
        let holds = self.reordered(x, p);
        self.push(op, holds)
    }

    /// What op `x` holds, reordered by `p`.
    fn reordered(&self, x: usize, p: [u8; 4]) -> [Lane; 4] {
        let holds = self.plan.holds[x];
        p.map(|i| holds[i as usize])
    }
}

/// The plan with operation `k` computed in the order of its first reader's permutation, if
/// it is lane-wise, not stored, read only through permutations, and that order keeps every
/// lane they read (the first reader's dead lanes given to those it leaves out).
fn sunk(plan: &Plan, facts: &Facts, k: usize) -> Option<Plan> {
    let live = &facts.live;
    if !lane_wise(&plan.ops[k]) || facts.stored[k] || facts.users[k].is_empty() {
        return None;
    }
    let mut patterns = Vec::new();
    for &u in &facts.users[k] {
        match plan.ops[u] {
            Op::Permute(_, p) => patterns.push((u, p)),
            _ => return None,
        }
    }
    let mut read = [false; 4];
    for &(u, p) in &patterns {
        for i in (0..4).filter(|&i| live[u][i]) {
            read[p[i] as usize] = true;
        }
    }
    let (first, mut order) = patterns[0];
    let mut taken = live[first];
    for s in (0..4).filter(|&s| read[s]) {
        if !(0..4).any(|j| taken[j] && order[j] as usize == s) {
            let free = (0..4).find(|&j| !taken[j])?;
            order[free] = s as u8;
            taken[free] = true;
        }
    }
    // Each lane of k that is read, once: a lane the order repeats need not be right twice.
    let mut need = [false; 4];
    for j in 0..4 {
        need[j] =
            taken[j] && read[order[j] as usize] && !(0..j).any(|i| need[i] && order[i] == order[j]);
    }
    let mut w = Rewrite::new(plan, facts, k);
    let new = w.rebuilt(k, order, need);
    let mut aliases = Vec::new();
    for (u, p) in patterns {
        // Reader u wanted lane p[i] of k: lane j of the new pack, where order[j] = p[i].
        let mut q = [0u8; 4];
        for i in 0..4 {
            q[i] = (0..4)
                .find(|&j| need[j] && order[j] == p[i])
                .map_or(i as u8, |j| j as u8);
        }
        if (0..4).all(|i| !live[u][i] || q[i] as usize == i) {
            aliases.push((u, new));
        } else {
            w.plan.ops[u] = Op::Permute(new, q);
        }
    }
    Some(compact(w.plan, &w.keys, &aliases))
}

/// The lane orders of lane-wise `k` that could save a permutation: one in which a permuting
/// reader reads it in place, and one in which a permutation among its operands (through the
/// operands only it reads) is one the plan already has, or none.
fn orders_worth_trying(plan: &Plan, facts: &Facts, k: usize) -> Vec<[u8; 4]> {
    let mut partial: Vec<[Option<u8>; 4]> = Vec::new();
    for &u in &facts.users[k] {
        if let Op::Permute(_, p) = plan.ops[u] {
            partial.push(std::array::from_fn(|j| facts.live[u][j].then_some(p[j])));
        }
    }
    let mut leaves = Vec::new();
    permutation_leaves(plan, facts, k, &mut leaves);
    for (src, p) in leaves {
        let existing = plan.ops.iter().filter_map(|op| match *op {
            Op::Permute(s, r) if s == src && r != p => Some(r),
            _ => None,
        });
        for r in existing.chain([[0, 1, 2, 3]]) {
            // Lane j of the new order is lane i of k, where the leaf's lane i is r[j].
            partial.push(std::array::from_fn(|j| {
                (0..4u8).find(|&i| facts.live[k][i as usize] && p[i as usize] == r[j])
            }));
        }
    }
    let mut out: Vec<[u8; 4]> = Vec::new();
    for map in partial {
        if let Some(order) = completed(map) {
            if order != [0, 1, 2, 3] && !out.contains(&order) {
                out.push(order);
            }
        }
    }
    out
}

/// The permutations `(source, pattern)` among the operands of `x`, through operands that
/// only it reads (those a rebuild in another order rebuilds too).
fn permutation_leaves(plan: &Plan, facts: &Facts, x: usize, out: &mut Vec<(usize, [u8; 4])>) {
    for a in operands(&plan.ops[x]) {
        match plan.ops[a] {
            Op::Permute(src, p) => out.push((src, p)),
            ref op if lane_wise(op) && !facts.stored[a] && facts.users[a] == [x] => {
                permutation_leaves(plan, facts, a, out)
            }
            _ => {}
        }
    }
}

/// A lane order from a partial one (lane j from lane `map[j]`), if that is one to one: the
/// lanes it leaves out in order.
fn completed(map: [Option<u8>; 4]) -> Option<[u8; 4]> {
    let mut used = [false; 4];
    for i in map.iter().flatten() {
        if std::mem::replace(&mut used[*i as usize], true) {
            return None;
        }
    }
    let mut free = (0..4u8).filter(|&i| !used[i as usize]);
    Some(map.map(|m| m.unwrap_or_else(|| free.next().expect("four lanes"))))
}

/// The plan with lane-wise `k` computed in the lane order `order` (lane j lane `order[j]` of
/// `k`), not stored: its operands read in that order, its permuting readers re-expressed, the
/// others reading one permutation back. Worth it where the operands come in that order for
/// free (the third direction-cosine row from the Euler-parameter rates' permutations).
fn reordered(plan: &Plan, facts: &Facts, k: usize, order: [u8; 4]) -> Option<Plan> {
    if !lane_wise(&plan.ops[k]) || facts.stored[k] || facts.users[k].is_empty() {
        return None;
    }
    let live = facts.live[k];
    let need = order.map(|s| live[s as usize]);
    let mut inverse = [0u8; 4];
    for (j, &s) in order.iter().enumerate() {
        inverse[s as usize] = j as u8;
    }
    let mut w = Rewrite::new(plan, facts, k);
    let new = w.rebuilt(k, order, need);
    let mut aliases = Vec::new();
    let mut back = None;
    for &u in &facts.users[k] {
        match plan.ops[u] {
            Op::Permute(_, p) => {
                let q = p.map(|i| inverse[i as usize]);
                if (0..4).all(|i| !facts.live[u][i] || q[i] as usize == i) {
                    aliases.push((u, new));
                } else {
                    w.plan.ops[u] = Op::Permute(new, q);
                }
            }
            ref op => {
                let b = *back.get_or_insert_with(|| {
                    let holds = plan.holds[k];
                    w.push(Op::Permute(new, inverse), holds)
                });
                w.plan.ops[u] = remap(op, &|x| if x == k { b } else { x });
            }
        }
    }
    Some(compact(w.plan, &w.keys, &aliases))
}

/// The plan with reader `u` of lane-wise `k`, a permutation of it, replaced by `k` computed in
/// that order (its operands permuted, or rebuilt in that order where `k` alone reads them).
fn rebuilt_for(plan: &Plan, facts: &Facts, k: usize, u: usize) -> Option<Plan> {
    let Op::Permute(_, p) = plan.ops[u] else {
        return None;
    };
    if !lane_wise(&plan.ops[k]) {
        return None;
    }
    let mut w = Rewrite::new(plan, facts, u);
    let new = w.rebuilt(k, p, facts.live[u]);
    Some(compact(w.plan, &w.keys, &[(u, new)]))
}

/// The plan with product `m`'s factors traded lane by lane (`a b = b a` in each lane, exactly)
/// so that both are packs the plan already holds, if some such trade exists: its own factors,
/// permutations built for it alone, then go.
fn commuted(plan: &Plan, facts: &Facts, m: usize) -> Option<Plan> {
    let (a, b) = match plan.ops[m] {
        Op::Mul(a, b) | Op::MulAdd(a, b, _) => (a, b),
        _ => return None,
    };
    let live = facts.live[m];
    let (ha, hb) = (plan.holds[a], plan.holds[b]);
    if (0..4).any(|k| live[k] && (ha[k] == Lane::Any || hb[k] == Lane::Any)) {
        return None;
    }
    // What m feeds (the plan is in order: a reader comes after what it reads), which m may
    // not read in turn.
    let mut after_m = vec![false; plan.ops.len()];
    after_m[m] = true;
    for x in m + 1..plan.ops.len() {
        after_m[x] = operands(&plan.ops[x]).iter().any(|&a| after_m[a]);
    }
    // An operation m does not feed holding `lanes` in every live lane, in place.
    let holding = |lanes: &[Lane; 4]| {
        (0..plan.ops.len())
            .filter(|&x| !after_m[x])
            .find(|&x| (0..4).all(|k| !live[k] || plan.holds[x][k] == lanes[k]))
    };
    for swap in 1..16u8 {
        if (0..4).any(|k| swap & (1 << k) != 0 && !live[k]) {
            continue;
        }
        let mut fa = ha;
        let mut fb = hb;
        for k in (0..4).filter(|&k| swap & (1 << k) != 0) {
            fa[k] = hb[k];
            fb[k] = ha[k];
        }
        let (Some(x), Some(y)) = (holding(&fa), holding(&fb)) else {
            continue;
        };
        let mut w = Rewrite::new(plan, facts, m);
        w.plan.ops[m] = match plan.ops[m] {
            Op::MulAdd(_, _, c) => Op::MulAdd(x, y, c),
            _ => Op::Mul(x, y),
        };
        return Some(compact(w.plan, &w.keys, &[]));
    }
    None
}

/// The plan's operations sorted by `keys` (which respects their operands), readers of an
/// operation `aliases` replaces (`(replaced, by)`) reading its replacement, and only what the
/// stores read kept.
fn compact(plan: Plan, keys: &[(usize, usize)], aliases: &[(usize, usize)]) -> Plan {
    let n = plan.ops.len();
    let mut alias: Vec<usize> = (0..n).collect();
    for &(replaced, by) in aliases {
        alias[replaced] = by;
    }
    let resolve = |mut x: usize| {
        while alias[x] != x {
            x = alias[x];
        }
        x
    };
    let ops: Vec<Op> = plan.ops.iter().map(|op| remap(op, &resolve)).collect();
    let stores: Vec<_> = plan
        .stores
        .into_iter()
        .map(|(k, s)| (resolve(k), s))
        .collect();
    let mut reached = vec![false; n];
    let mut stack: Vec<usize> = stores.iter().map(|(k, _)| *k).collect();
    while let Some(x) = stack.pop() {
        if !std::mem::replace(&mut reached[x], true) {
            stack.extend(operands(&ops[x]));
        }
    }
    // In key order, each operation after its operands (a reused one may have come later).
    let mut by_key: Vec<usize> = (0..n).filter(|&x| reached[x]).collect();
    by_key.sort_by_key(|&x| keys[x]);
    let mut order = Vec::with_capacity(by_key.len());
    let mut placed = vec![false; n];
    for x in by_key {
        place(x, &ops, &mut placed, &mut order);
    }
    let mut index = vec![usize::MAX; n];
    for (i, &x) in order.iter().enumerate() {
        index[x] = i;
    }
    let at = |x: usize| {
        debug_assert!(index[x] != usize::MAX, "an operand is kept");
        index[x]
    };
    let mut out = Plan::default();
    for &x in &order {
        let op = remap(&ops[x], &at);
        debug_assert!(operands(&op).iter().all(|&a| a < out.ops.len()));
        out.ops.push(op);
        out.holds.push(plan.holds[x]);
    }
    out.stores = stores.into_iter().map(|(k, s)| (at(k), s)).collect();
    out
}

/// Puts `x` in `order` after its operands.
fn place(x: usize, ops: &[Op], placed: &mut [bool], order: &mut Vec<usize>) {
    if std::mem::replace(&mut placed[x], true) {
        return;
    }
    for a in operands(&ops[x]) {
        place(a, ops, placed, order);
    }
    order.push(x);
}

/// `op` with its operands mapped by `f`.
fn remap(op: &Op, f: &impl Fn(usize) -> usize) -> Op {
    match *op {
        Op::Permute(a, p) => Op::Permute(f(a), p),
        Op::Neg(a) => Op::Neg(f(a)),
        Op::Recip(a) => Op::Recip(f(a)),
        Op::Add(a, b) => Op::Add(f(a), f(b)),
        Op::Sub(a, b) => Op::Sub(f(a), f(b)),
        Op::Mul(a, b) => Op::Mul(f(a), f(b)),
        Op::MulAdd(a, b, c) => Op::MulAdd(f(a), f(b), f(c)),
        ref other => other.clone(),
    }
}
