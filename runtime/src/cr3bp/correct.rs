//! Newton's method for the symmetric shooting problem, with one optional extra constraint that
//! picks a member of the family (fixed variable, or pseudo-arclength step).

use super::error::OrbitError;
use super::shooting::{Shot, SymmetricProblem};
use nalgebra::{DMatrix, DVector};

/// Residual norm at which a correction has converged.
pub const CORRECTION_TOL: f64 = 1e-12;
/// Newton iteration budget.
pub const MAX_ITERATIONS: usize = 30;

/// The extra scalar condition that selects one family member.
#[derive(Debug, Clone)]
pub enum Constraint {
    /// None: minimum-norm Newton updates (the result lies near the guess).
    Free,
    /// Free variable `index` held at `value` (natural-parameter continuation).
    Fix {
        /// Index of the free variable.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// (X - from) . tangent = ds (pseudo-arclength continuation).
    Arclength {
        /// The previous member.
        from: DVector<f64>,
        /// Unit tangent of the family there.
        tangent: DVector<f64>,
        /// Step length.
        ds: f64,
    },
}

impl Constraint {
    fn row(&self, x: &DVector<f64>) -> Option<(f64, DVector<f64>)> {
        match self {
            Constraint::Free => None,
            Constraint::Fix { index, value } => {
                let mut g = DVector::zeros(x.len());
                g[*index] = 1.0;
                Some((x[*index] - value, g))
            }
            Constraint::Arclength { from, tangent, ds } => {
                Some(((x - from).dot(tangent) - ds, tangent.clone()))
            }
        }
    }
}

/// A converged member of a family.
#[derive(Debug, Clone)]
pub struct Corrected {
    /// Free variables.
    pub x: DVector<f64>,
    /// The last shot (residual, Jacobian, STM at half period).
    pub shot: Shot,
    /// Newton iterations used.
    pub iterations: usize,
}

/// Solve F(X) = 0 (plus the constraint) from the guess `x`.
pub fn correct(
    problem: &SymmetricProblem,
    mut x: DVector<f64>,
    constraint: &Constraint,
) -> Result<Corrected, OrbitError> {
    let mut best = f64::INFINITY;
    let mut polished = false;
    for it in 0..MAX_ITERATIONS {
        let shot = problem.shoot(&x)?;
        let norm = shot.residual.norm();
        if !norm.is_finite() {
            break;
        }
        let extra = constraint.row(&x);
        let extra_norm = extra.as_ref().map_or(0.0, |(v, _)| v.abs());
        let total = norm.max(extra_norm);
        // Converged: take one more step to polish, and stop when it no longer helps.
        if total < CORRECTION_TOL && (polished || total >= 0.5 * best) {
            return Ok(Corrected {
                x,
                shot,
                iterations: it,
            });
        }
        if total < CORRECTION_TOL {
            polished = true;
        }
        best = best.min(total);
        let dx = newton_step(&shot, extra)?;
        x -= dx;
    }
    let residual = problem.shoot(&x).map_or(f64::NAN, |s| s.residual.norm());
    Err(OrbitError::NoConvergence {
        iterations: MAX_ITERATIONS,
        residual,
    })
}

/// The Newton update dX with J dX = F: square solve when the constraint makes the system square,
/// minimum-norm dX = J^T (J J^T)^-1 F otherwise.
fn newton_step(
    shot: &Shot,
    extra: Option<(f64, DVector<f64>)>,
) -> Result<DVector<f64>, OrbitError> {
    let (mut f, mut j) = (shot.residual.clone(), shot.jacobian.clone());
    if let Some((v, g)) = extra {
        let n = f.len();
        f = f.push(v);
        j = j.insert_row(n, 0.0);
        j.row_mut(n).copy_from(&g.transpose());
    }
    if j.is_square() {
        j.lu().solve(&f).ok_or(OrbitError::Singular)
    } else {
        let jjt = &j * j.transpose();
        let w = jjt.lu().solve(&f).ok_or(OrbitError::Singular)?;
        Ok(j.transpose() * w)
    }
}

/// Unit tangent of the family at a member: the null vector of the (n-1) x n Jacobian, with the
/// sign that makes its dot product with `orient` positive.
pub fn tangent(jacobian: &DMatrix<f64>, orient: &DVector<f64>) -> Result<DVector<f64>, OrbitError> {
    let n = jacobian.ncols();
    let mut a = jacobian.clone().insert_row(jacobian.nrows(), 0.0);
    a.row_mut(n - 1).copy_from(&orient.transpose());
    let mut rhs = DVector::zeros(n);
    rhs[n - 1] = 1.0;
    let t = a.lu().solve(&rhs).ok_or(OrbitError::Singular)?;
    Ok(t.normalize())
}
