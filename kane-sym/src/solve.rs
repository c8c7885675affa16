//! The linear solve `A u' = w`, unrolled on the graph.
//!
//! A is symmetric positive definite, so an LDL^T factorisation needs no pivoting and no square
//! roots. Built on the graph, every structurally zero entry of A (and every fill-in that stays
//! zero) simplifies away at construction, so the generated code is an LDL^T unrolled for A's
//! zero pattern. The entries of A are used as opaque shared nodes: nothing is expanded, and
//! the size of the solve is O(n^3) operations whatever the size of A's entries.

use crate::expr::{Graph, Id};

/// `x` with `A x = b` for a symmetric positive definite `A` (row-major, full).
///
/// Unknowns are eliminated in an order chosen at compile time: shallowest diagonal entry
/// first, then fewest structural nonzeros in the row. Pivots that are parameter-only
/// expressions (e.g. the total mass on the translational diagonal) then come first, their
/// reciprocals leave the critical path, and the dependent chain of pivots that need the state
/// is as short as the coupling allows.
pub fn ldlt_solve(g: &mut Graph, a: &[Vec<Id>], b: &[Id]) -> Vec<Id> {
    let n = b.len();
    let depth = g.depths();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&i| {
        let nonzeros = a[i].iter().filter(|&&e| !g.is_zero(e)).count();
        (depth[a[i][i].index()], nonzeros, i)
    });
    let pa: Vec<Vec<Id>> = order
        .iter()
        .map(|&r| order.iter().map(|&c| a[r][c]).collect())
        .collect();
    let pb: Vec<Id> = order.iter().map(|&r| b[r]).collect();
    let px = ldlt_solve_in_order(g, &pa, &pb);
    let mut x = vec![g.zero(); n];
    for (k, &i) in order.iter().enumerate() {
        x[i] = px[k];
    }
    x
}

/// LDL^T of `A` eliminating unknowns in index order, then the two triangular solves.
fn ldlt_solve_in_order(g: &mut Graph, a: &[Vec<Id>], b: &[Id]) -> Vec<Id> {
    let n = b.len();
    let mut l = vec![vec![g.zero(); n]; n];
    let mut d = vec![g.zero(); n];
    for j in 0..n {
        // l_jk d_k, reused for the whole column j.
        let ld: Vec<Id> = (0..j).map(|k| g.mul(l[j][k], d[k])).collect();
        let mut parts = vec![a[j][j]];
        for (k, &ldk) in ld.iter().enumerate() {
            let p = g.mul(l[j][k], ldk);
            parts.push(g.neg(p));
        }
        d[j] = g.sum(&parts);
        for i in j + 1..n {
            let mut parts = vec![a[i][j]];
            for (k, &ldk) in ld.iter().enumerate() {
                let p = g.mul(l[i][k], ldk);
                parts.push(g.neg(p));
            }
            let num = g.sum(&parts);
            l[i][j] = g.div(num, d[j]);
        }
    }
    // L y = b
    let mut y = vec![g.zero(); n];
    for i in 0..n {
        let mut parts = vec![b[i]];
        for k in 0..i {
            let p = g.mul(l[i][k], y[k]);
            parts.push(g.neg(p));
        }
        y[i] = g.sum(&parts);
    }
    // D z = y, L^T x = z
    let mut x = vec![g.zero(); n];
    for i in (0..n).rev() {
        let mut parts = vec![g.div(y[i], d[i])];
        for k in i + 1..n {
            let p = g.mul(l[k][i], x[k]);
            parts.push(g.neg(p));
        }
        x[i] = g.sum(&parts);
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::{Evaluator, Symbol, SymbolKind};

    #[test]
    fn solves_a_dense_spd_system_and_skips_zeros() {
        // A symbolic 4x4 with a zero pattern; values checked against a numeric solve.
        let mut g = Graph::new();
        let sym =
            |g: &mut Graph, i: usize| g.symbol(Symbol::new(SymbolKind::Param, i), &format!("a{i}"));
        let z = g.zero();
        let e: Vec<Id> = (0..10).map(|i| sym(&mut g, i)).collect();
        let a = vec![
            vec![e[0], e[1], z, z],
            vec![e[1], e[2], e[3], z],
            vec![z, e[3], e[4], z],
            vec![z, z, z, e[5]],
        ];
        let b = vec![e[6], e[7], e[8], e[9]];
        let x = ldlt_solve(&mut g, &a, &b);
        let vals = [4.0, 1.0, 3.0, 0.5, 2.0, 7.0, 1.0, -2.0, 0.25, 3.5];
        let mut ev = Evaluator::new(&g, |s: Symbol| vals[s.index as usize]);
        let xs: Vec<f64> = x.iter().map(|&i| ev.eval(i)).collect();
        let an = [
            [4.0, 1.0, 0.0, 0.0],
            [1.0, 3.0, 0.5, 0.0],
            [0.0, 0.5, 2.0, 0.0],
            [0.0, 0.0, 0.0, 7.0],
        ];
        for r in 0..4 {
            let ax: f64 = (0..4).map(|c| an[r][c] * xs[c]).sum();
            assert!((ax - vals[6 + r]).abs() < 1e-14, "row {r}: {ax}");
        }
        // The decoupled last unknown is just b/d: one division, no coupling terms.
        assert_eq!(g.to_text(x[3]), "a9/a5");
    }
}
