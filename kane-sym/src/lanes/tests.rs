//! The lanes plan checked by interpreting it: every kept group's lanes against the scalar
//! evaluation of its outputs.

use super::*;
use crate::ctxt::Ctxt;
use crate::expr::{Evaluator, Symbol};
use crate::kane::{derive, Equations};
use crate::model::analyse::analyse;
use crate::model::declare::declarations;
use crate::model::syntax::Attribute;
use crate::model::Model;
use quote::quote;

fn model(attr: proc_macro2::TokenStream, fields: proc_macro2::TokenStream) -> Model {
    let attr: Attribute = syn::parse2(attr).unwrap();
    let st: syn::ItemStruct = syn::parse2(quote!(struct M { #fields })).unwrap();
    let mut cx = Ctxt::new();
    let decls = declarations(&mut cx, &attr);
    let m = analyse(&mut cx, &st, decls);
    cx.check().unwrap();
    m.unwrap()
}

/// One rigid body; `products` gives it products of inertia.
fn rigid_body(products: bool) -> Model {
    let inertia = if products {
        quote!(full(i1, i2, i3, i12, i23, i13))
    } else {
        quote!(diag(i1, i2, i3))
    };
    model(
        quote!(
            reference = rotating(axis = 3, rate = omega),
            root = floating(B, orientation = euler_parameters(e1, e2, e3, e4),
                angular = [u1, u2, u3], linear = [u5, u6, u7], position = [g1, g2, g3]),
            body(B, mass = m, inertia = #inertia),
        ),
        quote!(omega: f64, m: f64, i1: f64, i2: f64, i3: f64, i12: f64, i23: f64, i13: f64),
    )
}

/// A bus with a wheel on a hinge and a gimbal on a spherical joint.
fn three_bodies() -> Model {
    model(
        quote!(
            reference = rotating(axis = 3, rate = omega),
            root = floating(B, orientation = euler_parameters(e1, e2, e3, e4),
                angular = [u1, u2, u3], linear = [u5, u6, u7], position = [g1, g2, g3]),
            body(B, mass = m_b, inertia = diag(ib1, ib2, ib3)),
            body(R, mass = m_r, inertia = diag(ir1, ir1, ir3)),
            body(G, mass = 3.0, inertia = diag(0.2, 0.3, 0.4)),
            joint(revolute(B -> R, axis = 3, angle = beta, speed = u4,
                at = [0.1, 0.0, 0.3], to_child = [0.0, 0.0, 0.05])),
            joint(spherical(B -> G, orientation = euler_parameters(f1, f2, f3, f4),
                angular = [w1, w2, w3], at = [0.0, 0.5, 0.0], to_child = [0.0, 0.2, 0.0])),
        ),
        quote!(omega: f64, m_b: f64, ib1: f64, ib2: f64, ib3: f64, m_r: f64, ir1: f64, ir3: f64),
    )
}

/// An interpretation's lanes for operation `k` in place of the plan's, given the lanes so far.
type Replaced<'a> = dyn Fn(usize, &[[f64; 4]]) -> Option<[f64; 4]> + 'a;

/// The plan's vector operations, interpreted lane by lane with the scalars evaluated from
/// the graph, against the scalar outputs, as the prepared evaluation runs them and as the
/// plain one does (the constant vectors computed from the parameters, reciprocal parameters
/// divided by): returns the worst relative difference and how many seeds were kept.
fn check_plan(model: &Model, mut eq: Equations, seed: u64) -> (f64, usize) {
    let mut roots = eq.qdot.clone();
    roots.extend(&eq.udot);
    let prepared = Prepared::new(&mut eq.graph, &roots);
    let (nq, nu) = (model.q_names.len(), model.u_names.len());
    let seeds = crate::codegen::seeds(model, &eq);
    let plan = plan(&eq.graph, &prepared, [nq, nu], &seeds);
    // Every leaf a value in 0.2..1.2 of either sign, from the seed and the leaf (Euler
    // parameters need not be unit here).
    let leaf = |s: Symbol| {
        let mut x = seed ^ ((s.kind as u64) << 40) ^ u64::from(s.index).wrapping_mul(0x9e37_79b9);
        for _ in 0..3 {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
        }
        let r = (x >> 11) as f64 / (1u64 << 53) as f64;
        (0.2 + r) * if x & (1 << 7) == 0 { 1.0 } else { -1.0 }
    };
    let g = &eq.graph;
    let mut ev = Evaluator::new(g, leaf);
    let values: Vec<f64> = (0..g.len()).map(|i| ev.eval(Id::from_index(i))).collect();
    let scalar = |x: Operand| match x {
        Operand::Node(id) => values[id.index()],
        Operand::Recip(id) => 1.0 / values[id.index()],
    };
    let state = |kind, i| {
        g.find_symbol(Symbol::new(kind, i))
            .map_or(0.0, |id| values[id.index()])
    };
    let constant = |c: Constant| match c {
        Constant::Value(id) => values[id.index()],
        Constant::Reciprocal(id) => 1.0 / values[id.index()],
    };
    // Each operation's lanes; a load of the constants array reads `computed` (by operation)
    // if given.
    let run = |plan: &Plan, computed: &Replaced| {
        let mut v: Vec<[f64; 4]> = Vec::new();
        for (k, op) in plan.ops.iter().enumerate() {
            if let Some(lanes) = computed(k, &v) {
                v.push(lanes);
                continue;
            }
            let lanes: [f64; 4] = match *op {
                Op::Load(st, at) => {
                    let kind = match st {
                        State::Q => SymbolKind::Coordinate,
                        State::U => SymbolKind::Speed,
                    };
                    std::array::from_fn(|k| state(kind, at + k))
                }
                Op::LoadConstants(at) => std::array::from_fn(|k| constant(prepared.items[at + k])),
                Op::Splat(x) => [scalar(x); 4],
                Op::Gather(l) => l.map(|l| match l {
                    Lane::Val(x) => scalar(x),
                    Lane::Num(r) => r.to_f64(),
                    Lane::Any => 0.0,
                }),
                Op::Permute(a, p) => p.map(|i| v[a][i as usize]),
                Op::Add(a, b) => std::array::from_fn(|k| v[a][k] + v[b][k]),
                Op::Sub(a, b) => std::array::from_fn(|k| v[a][k] - v[b][k]),
                Op::Mul(a, b) => std::array::from_fn(|k| v[a][k] * v[b][k]),
                Op::MulAdd(a, b, c) => std::array::from_fn(|k| v[a][k].mul_add(v[b][k], v[c][k])),
                Op::Neg(a) => v[a].map(|x| -x),
                Op::Recip(a) => v[a].map(|x| 1.0 / x),
            };
            v.push(lanes);
        }
        v
    };
    // The constant vectors computed from the parameters hold what the array does, in every
    // lane anything reads.
    let (cplan, of_load) = plan_constants(g, &prepared, &plan).expect("constant vectors");
    let cv = run(&cplan, &|_, _| None);
    let live = sink::live_lanes(&plan);
    for &(load, top) in &of_load {
        let Op::LoadConstants(at) = plan.ops[load] else {
            panic!("{load} is not a load of constants");
        };
        for j in (0..4).filter(|&j| live[load][j]) {
            let want = constant(prepared.items[at + j]);
            let err = (cv[top][j] - want).abs() / want.abs().max(1.0);
            assert!(err < 1e-14, "constant vector {load}, lane {j}: {err:.1e}");
        }
    }
    // And the multiplications by a reciprocal parameter that evaluation divides instead.
    let divided = divisions(g, &plan);
    let plain = |k: usize, v: &[[f64; 4]]| {
        let top = of_load.iter().find(|(l, _)| *l == k).map(|&(_, t)| cv[t]);
        let division = divided.iter().find(|(op, _, _)| *op == k);
        top.or(division.map(|&(_, a, p)| v[a].map(|x| x / values[p.index()])))
    };
    let mut worst = 0.0f64;
    for v in [run(&plan, &|_, _| None), run(&plan, &plain)] {
        for (op, seed) in &plan.stores {
            for (k, (o, &id)) in seed.outputs.iter().zip(&seed.values).enumerate() {
                let want = values[id.index()];
                let expr = match *o {
                    Output::Q(i) => eq.qdot[i],
                    Output::U(i) => eq.udot[i],
                };
                assert_eq!(expr, id, "seed output {o:?}");
                worst = worst.max((v[*op][k] - want).abs() / want.abs().max(1.0));
            }
        }
    }
    (worst, plan.stores.len())
}

/// Every kept seed's lanes hold its outputs: the rigid body keeps all four groups (with
/// products of inertia, whose accelerations come from the solve, its two kinematic ones),
/// and the three-body model's vectors agree as well, at several states. Bound 1e-13: the
/// vector code sums and fuses in its own order, a few roundings of values of order one (the
/// constant vectors, a rounding or two of their own: 1e-14).
#[test]
fn the_lanes_compute_the_outputs_they_are_stored_as() {
    for seed in 1..4 {
        for (m, least, what) in [
            (rigid_body(false), 4, "rigid body"),
            (rigid_body(true), 2, "rigid body with products of inertia"),
            (three_bodies(), 1, "three bodies"),
        ] {
            let (worst, kept) = check_plan(&m, derive(&m).unwrap(), seed);
            assert!(kept >= least, "{what}: {kept} groups kept");
            assert!(worst < 1e-13, "{what}: {worst:.1e}");
        }
    }
}

/// The rigid body's plan: 15 permutations (more before the sinking) and 38 lane-wise
/// operations, the cross products' opposite terms subtracted before they are scaled, the
/// gyroscopic product's factors traded lane by lane to reuse the packs of angular velocity the
/// other cross products read, the third direction-cosine row computed in the lane order that
/// reads the Euler-parameter rates' permutations; no permutation that only broadcasts a coordinate (a load does
/// that). A regression bound: the multiply-adds' two ports and the one shuffle port are the
/// rigid body's bottleneck.
#[test]
fn the_rigid_body_plan_permutes_little() {
    let m = rigid_body(false);
    let mut eq = derive(&m).unwrap();
    let mut roots = eq.qdot.clone();
    roots.extend(&eq.udot);
    let prepared = Prepared::new(&mut eq.graph, &roots);
    let seeds = crate::codegen::seeds(&m, &eq);
    let plan = plan(&eq.graph, &prepared, [7, 6], &seeds);
    let live = sink::live_lanes(&plan);
    let permutes: Vec<(usize, [u8; 4])> = plan
        .ops
        .iter()
        .enumerate()
        .filter_map(|(k, op)| match *op {
            Op::Permute(_, p) => Some((k, p)),
            _ => None,
        })
        .collect();
    let arithmetic = plan.ops.iter().filter(|op| sink::lane_wise(op)).count();
    assert!(
        permutes.len() <= 15 && arithmetic <= 38,
        "{} permutations, {arithmetic} lane-wise operations",
        permutes.len()
    );
    for (k, p) in permutes {
        let used: Vec<u8> = (0..4).filter(|&j| live[k][j]).map(|j| p[j]).collect();
        let Op::Permute(src, _) = plan.ops[k] else {
            unreachable!()
        };
        let broadcast =
            matches!(plan.ops[src], Op::Load(..)) && used.windows(2).all(|w| w[0] == w[1]);
        assert!(
            !broadcast,
            "permutation {k} broadcasts one loaded value: {p:?}"
        );
    }
    // Without the sinking, the same plan has more.
    let before = unsunk(&eq.graph, &prepared, [7, 6], &seeds)
        .ops
        .iter()
        .filter(|op| matches!(op, Op::Permute(..)))
        .count();
    assert!(before > 15, "{before} permutations before sinking");
}
