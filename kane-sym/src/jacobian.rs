//! The Jacobian of Kane's equations, derived on the expression graph after the equations.
//!
//! Symbolic differentiation of the graph, column by column (one variable at a time, every root
//! at once, memoised over the shared DAG):
//! - dq'/dq and dq'/du directly;
//! - du'/dx = A^-1 (dw/dx - (dA/dx) u') for x in q and u at fixed load inputs, and
//!   du'/dL = A^-1 dw/dL for each load input L; each column is one more solve with the LDL^T
//!   factors already on the graph (hash-consing returns the same L and D nodes), so no
//!   derivative of the factorisation is ever formed;
//! - the body kinematics with respect to q (position, direction cosines, angular velocity,
//!   velocity) and u (angular velocity, velocity), for chaining the loads' own Jacobian.
//!
//! Differentiating the solve's straight-line program instead (forward mode through L, D and the
//! triangular solves) would cost O(n^3) per column; reusing the factors costs O(n^2).

use crate::expr::{Id, Symbol, SymbolKind};
use crate::frames::Mat3;
use crate::kane::{actuator_symbol, load_symbol, Equations};
use crate::solve::ldlt_solve;

/// Derivatives of one body's kinematics. `[component][variable]`.
pub struct KinematicsJacobian {
    /// d r^{i*/O} / dq, a-frame components (m per unit of each coordinate).
    pub position_q: [Vec<Id>; 3],
    /// dC_ai/dq_k, one matrix per coordinate k.
    pub dcm_q: Vec<Mat3>,
    /// d omega^{n i} / dq, body-frame components.
    pub angular_velocity_q: [Vec<Id>; 3],
    /// d omega^{n i} / du, body-frame components.
    pub angular_velocity_u: [Vec<Id>; 3],
    /// d (d^n/dt r^{i*/O}) / dq, body-frame components.
    pub velocity_q: [Vec<Id>; 3],
    /// d (d^n/dt r^{i*/O}) / du, body-frame components.
    pub velocity_u: [Vec<Id>; 3],
}

/// All Jacobian blocks as graph ids, row-major `[output][variable]`.
pub struct JacobianEquations {
    /// dq'/dq.
    pub qdot_q: Vec<Vec<Id>>,
    /// dq'/du.
    pub qdot_u: Vec<Vec<Id>>,
    /// du'/dq at fixed load inputs.
    pub udot_q: Vec<Vec<Id>>,
    /// du'/du at fixed load inputs.
    pub udot_u: Vec<Vec<Id>>,
    /// du'/dL, columns `6 b + c` (force components 0..3, torque 3..6 of body b).
    pub udot_loads: Vec<Vec<Id>>,
    /// du'/d(actuator inputs), one column per actuator.
    pub udot_actuators: Vec<Vec<Id>>,
    /// Each body's kinematics Jacobian, in body order.
    pub kinematics: Vec<KinematicsJacobian>,
}

impl JacobianEquations {
    /// Every id the generated code has to evaluate.
    pub fn roots(&self) -> Vec<Id> {
        let mut roots = Vec::new();
        for block in [
            &self.qdot_q,
            &self.qdot_u,
            &self.udot_q,
            &self.udot_u,
            &self.udot_loads,
            &self.udot_actuators,
        ] {
            roots.extend(block.iter().flatten());
        }
        for k in &self.kinematics {
            for block in [
                &k.position_q,
                &k.angular_velocity_q,
                &k.angular_velocity_u,
                &k.velocity_q,
                &k.velocity_u,
            ] {
                roots.extend(block.iter().flatten());
            }
            roots.extend(k.dcm_q.iter().flatten().flatten());
        }
        roots
    }
}

/// Transposes `[variable][output]` columns into `[output][variable]` rows.
fn rows(columns: &[Vec<Id>], n_out: usize) -> Vec<Vec<Id>> {
    (0..n_out)
        .map(|i| columns.iter().map(|c| c[i]).collect())
        .collect()
}

/// Derives every Jacobian block of `eq` on its own graph (new nodes only: the ids of the
/// equations themselves are unchanged).
pub fn derive_jacobian(eq: &mut Equations) -> JacobianEquations {
    let (nq, nu, nb) = (eq.qdot.len(), eq.udot.len(), eq.kinematics.len());
    let coordinate = |k| Symbol::new(SymbolKind::Coordinate, k);
    let speed = |k| Symbol::new(SymbolKind::Speed, k);
    let a = eq.mass_matrix.clone();
    let udot = eq.udot.clone();
    let g = &mut eq.graph;

    // Roots differentiated together per variable: q', w, A (row-major), kinematics.
    let mut roots = eq.qdot.clone();
    roots.extend(&eq.forcing);
    roots.extend(a.iter().flatten());
    for k in &eq.kinematics {
        roots.extend(k.position);
        roots.extend(k.dcm.iter().flatten());
        roots.extend(k.angular_velocity);
        roots.extend(k.velocity);
    }
    let (w0, a0, k0) = (nq, nq + nu, nq + nu + nu * nu);

    let columns = |g: &mut crate::expr::Graph, var: Symbol| {
        let d = g.diff_all(&roots, var);
        // dw/dx - (dA/dx) u'
        let rhs: Vec<Id> = (0..nu)
            .map(|i| {
                let mut parts = vec![d[w0 + i]];
                for l in 0..nu {
                    let da = d[a0 + i * nu + l];
                    if !g.is_zero(da) {
                        let p = g.mul(da, udot[l]);
                        parts.push(g.neg(p));
                    }
                }
                g.sum(&parts)
            })
            .collect();
        let du = ldlt_solve(g, &a, &rhs);
        (d, du)
    };

    let mut qdot_q = Vec::new();
    let mut udot_q = Vec::new();
    let mut kin_q = Vec::new();
    for k in 0..nq {
        let (d, du) = columns(g, coordinate(k));
        qdot_q.push(d[..nq].to_vec());
        udot_q.push(du);
        kin_q.push(d[k0..].to_vec());
    }
    let mut qdot_u = Vec::new();
    let mut udot_u = Vec::new();
    let mut kin_u = Vec::new();
    for k in 0..nu {
        let (d, du) = columns(g, speed(k));
        qdot_u.push(d[..nq].to_vec());
        udot_u.push(du);
        let kin = d[k0..].to_vec();
        for b in 0..nb {
            // Position and direction cosines depend on q only.
            debug_assert!(kin[18 * b..18 * b + 12].iter().all(|&x| g.is_zero(x)));
        }
        kin_u.push(kin);
    }
    let mut udot_loads = Vec::new();
    for b in 0..nb {
        for c in 0..6 {
            let dw = g.diff_all(&eq.forcing, load_symbol(b, c));
            udot_loads.push(ldlt_solve(g, &a, &dw));
        }
    }

    let na = eq.actuators;
    let udot_actuators: Vec<Vec<Id>> = (0..na)
        .map(|k| {
            let dw = g.diff_all(&eq.forcing, actuator_symbol(nb, k));
            ldlt_solve(g, &a, &dw)
        })
        .collect();

    // Kinematics per body: 18 entries (3 position, 9 dcm row-major, 3 omega, 3 velocity).
    let kinematics = (0..nb)
        .map(|b| {
            let o = 18 * b;
            let comp =
                |cols: &[Vec<Id>], j: usize| -> Vec<Id> { cols.iter().map(|c| c[o + j]).collect() };
            let three = |cols: &[Vec<Id>], base: usize| -> [Vec<Id>; 3] {
                [comp(cols, base), comp(cols, base + 1), comp(cols, base + 2)]
            };
            KinematicsJacobian {
                position_q: three(&kin_q, 0),
                dcm_q: kin_q
                    .iter()
                    .map(|c| {
                        [
                            [c[o + 3], c[o + 4], c[o + 5]],
                            [c[o + 6], c[o + 7], c[o + 8]],
                            [c[o + 9], c[o + 10], c[o + 11]],
                        ]
                    })
                    .collect(),
                angular_velocity_q: three(&kin_q, 12),
                angular_velocity_u: three(&kin_u, 12),
                velocity_q: three(&kin_q, 15),
                velocity_u: three(&kin_u, 15),
            }
        })
        .collect();

    JacobianEquations {
        qdot_q: rows(&qdot_q, nq),
        qdot_u: rows(&qdot_u, nq),
        udot_q: rows(&udot_q, nu),
        udot_u: rows(&udot_u, nu),
        udot_loads: rows(&udot_loads, nu),
        udot_actuators: rows(&udot_actuators, nu),
        kinematics,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TWO_BODY: &str = "
        reference = rotating(axis = 3, rate = omega),
        root = floating(B, orientation = euler_parameters, angular = [u1, u2, u3], linear = [u5, u6, u7]),
        body(B, mass = m_b, inertia = diag(ib1, ib2, ib3)),
        body(R, mass = m_r, inertia = diag(ir1, ir2, ir3)),
        joint(revolute(B -> R, axis = 3, angle = beta, speed = u4, at = [s1, s2, s3], to_child = [j1, j2, j3])),";
    const TWO_BODY_STRUCT: &str =
        "struct TwoBody { omega: f64, m_b: f64, m_r: f64, ib1: f64, ib2: f64, ib3: f64,
        ir1: f64, ir2: f64, ir3: f64, s1: f64, s2: f64, s3: f64, j1: f64, j2: f64, j3: f64 }";

    /// The Jacobian adds nodes without changing the equations' ids, du'/d(loads) does not
    /// depend on the loads (u' is affine in them), and the operation counts of its parts
    /// (printed with `--nocapture`, incremental over the values and kinematics).
    #[test]
    fn two_body_jacobian_structure_and_breakdown() {
        let item = syn::parse_str(TWO_BODY_STRUCT).unwrap();
        let (_, mut eq) = crate::derive_model(TWO_BODY.parse().unwrap(), &item).unwrap();
        let (before, udot) = (eq.graph.len(), eq.udot.clone());
        let jac = derive_jacobian(&mut eq);
        assert!(eq.graph.len() > before);
        assert_eq!(eq.udot, udot);
        let g = &eq.graph;
        let is_load = |s: Symbol| s.kind == SymbolKind::Input;
        assert!(jac
            .udot_loads
            .iter()
            .flatten()
            .all(|&x| !g.depends_on(x, &is_load)));
        assert!(jac
            .udot_q
            .iter()
            .flatten()
            .any(|&x| g.depends_on(x, &is_load)));
        let mut base = eq.qdot.clone();
        base.extend(&eq.udot);
        for k in &eq.kinematics {
            base.extend(k.position);
            base.extend(k.dcm.iter().flatten());
            base.extend(k.angular_velocity);
            base.extend(k.velocity);
        }
        let b = g.op_counts(&base).total();
        let with = |extra: &[Id]| {
            let mut r = base.clone();
            r.extend(extra);
            g.op_counts(&r).total() - b
        };
        let f = |m: &Vec<Vec<Id>>| m.iter().flatten().copied().collect::<Vec<_>>();
        let mut kin = Vec::new();
        for k in &jac.kinematics {
            for blk in [
                &k.position_q,
                &k.angular_velocity_q,
                &k.angular_velocity_u,
                &k.velocity_q,
                &k.velocity_u,
            ] {
                kin.extend(blk.iter().flatten());
            }
            kin.extend(k.dcm_q.iter().flatten().flatten());
        }
        println!(
            "two_body: values {b}; incremental: dq'/d(q,u) {}, du'/dq {}, du'/du {}, du'/dL {}, kinematics {}, all {}",
            with(&[f(&jac.qdot_q), f(&jac.qdot_u)].concat()),
            with(&f(&jac.udot_q)),
            with(&f(&jac.udot_u)),
            with(&f(&jac.udot_loads)),
            with(&kin),
            with(&jac.roots()),
        );
    }
}
