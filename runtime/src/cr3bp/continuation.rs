//! Continuation along a one-parameter family of symmetric orbits, and root finding along it for
//! a requested size.
//!
//! - pseudo-arclength (Keller): predictor along the family tangent, corrector with
//!   (X - X_prev) . t = ds; adaptive ds;
//! - natural parameter: one free variable stepped, the rest corrected.

use super::correct::{correct, tangent, Constraint, Corrected};
use super::error::OrbitError;
use super::shooting::SymmetricProblem;
use crate::roots::{illinois, Stop};
use nalgebra::DVector;

/// Step-length control of a continuation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepControl {
    /// First step.
    pub ds0: f64,
    /// Smallest step before giving up.
    pub ds_min: f64,
    /// Largest step.
    pub ds_max: f64,
    /// Most members.
    pub max_members: usize,
}

/// A computed stretch of a family: converged members in order, with a scalar size each.
#[derive(Debug, Clone)]
pub struct Curve {
    /// The problem all members solve.
    pub problem: SymmetricProblem,
    /// Converged members.
    pub members: Vec<Corrected>,
    /// Size of each member (A_y, A_z or a_c; nondimensional).
    pub sizes: Vec<f64>,
    /// For natural-parameter curves, the index of the stepped variable.
    pub parameter: Option<usize>,
    /// Why the continuation stopped before its goal, if it did.
    pub ended: Option<String>,
}

/// Continue from `start` with pseudo-arclength steps in the direction of `orient` until
/// `goal(size)` is reached, the size turns back, or the step budget runs out.
pub fn pseudo_arclength(
    problem: &SymmetricProblem,
    start: Corrected,
    orient: &DVector<f64>,
    control: &StepControl,
    mut size: impl FnMut(&Corrected) -> Result<f64, OrbitError>,
    mut goal: impl FnMut(&Corrected, f64) -> bool,
) -> Result<Curve, OrbitError> {
    let mut t = tangent(&start.shot.jacobian, orient)?;
    let mut curve = Curve {
        problem: *problem,
        sizes: vec![size(&start)?],
        members: vec![start],
        parameter: None,
        ended: None,
    };
    let mut ds = control.ds0;
    let mut turned = 0;
    while curve.members.len() < control.max_members {
        let last = &curve.members[curve.members.len() - 1];
        if goal(last, curve.sizes[curve.sizes.len() - 1]) {
            return Ok(curve);
        }
        let constraint = Constraint::Arclength {
            from: last.x.clone(),
            tangent: t.clone(),
            ds,
        };
        match correct(problem, &last.x + &t * ds, &constraint) {
            Ok(next) => {
                t = tangent(&next.shot.jacobian, &t)?;
                if next.iterations <= 3 {
                    ds = (ds * 1.5).min(control.ds_max);
                }
                let s = size(&next)?;
                let prev = curve.sizes[curve.sizes.len() - 1];
                turned = if s < prev { turned + 1 } else { 0 };
                curve.sizes.push(s);
                curve.members.push(next);
                if turned >= 3 {
                    curve.ended = Some("the family's size stopped growing".into());
                    return Ok(curve);
                }
            }
            Err(e) => {
                ds *= 0.5;
                if ds < control.ds_min {
                    curve.ended = Some(format!("step length fell below {:e}: {e}", control.ds_min));
                    return Ok(curve);
                }
            }
        }
    }
    curve.ended = Some(format!("member budget of {} reached", control.max_members));
    Ok(curve)
}

/// Step free variable `index` from the members `start` (at least one, in order) to `end`
/// (natural-parameter continuation); the size of each member is that variable. Predictor: secant
/// through the last two members.
///
/// `departs(previous, next)` says why a member is no longer on the family (it slid onto another
/// one, say), or `None` if it is: the curve ends before the first such member, with that reason,
/// and no member past it is computed. The starting members are checked the same way.
pub fn natural_parameter(
    problem: &SymmetricProblem,
    mut start: Vec<Corrected>,
    index: usize,
    end: f64,
    control: &StepControl,
    mut departs: impl FnMut(&Corrected, &Corrected) -> Option<String>,
) -> Result<Curve, OrbitError> {
    let mut ended = None;
    if let Some((k, why)) =
        (1..start.len()).find_map(|k| departs(&start[k - 1], &start[k]).map(|why| (k, why)))
    {
        start.truncate(k);
        ended = Some(why);
    }
    let Some(last) = start.last() else {
        return Err(OrbitError::Continuation("no starting member".into()));
    };
    let dir = (end - last.x[index]).signum();
    let mut curve = Curve {
        problem: *problem,
        sizes: start.iter().map(|c| c.x[index]).collect(),
        members: start,
        parameter: Some(index),
        ended,
    };
    if curve.ended.is_some() {
        return Ok(curve);
    }
    let mut ds = control.ds0;
    while curve.members.len() < control.max_members {
        let n = curve.members.len();
        let last = &curve.members[n - 1].x;
        if (end - last[index]) * dir <= 0.0 {
            return Ok(curve);
        }
        let value = if (end - last[index] - dir * ds) * dir < 0.0 {
            end
        } else {
            last[index] + dir * ds
        };
        let guess = if n >= 2 {
            let prev = &curve.members[n - 2].x;
            let slope = (last - prev) / (last[index] - prev[index]);
            last + slope * (value - last[index])
        } else {
            let mut g = last.clone();
            g[index] = value;
            g
        };
        match correct(problem, guess, &Constraint::Fix { index, value }) {
            Ok(next) => {
                if let Some(why) = departs(&curve.members[n - 1], &next) {
                    curve.ended = Some(why);
                    return Ok(curve);
                }
                if next.iterations <= 3 {
                    ds = (ds * 1.5).min(control.ds_max);
                }
                curve.sizes.push(value);
                curve.members.push(next);
            }
            Err(e) => {
                ds *= 0.5;
                if ds < control.ds_min {
                    curve.ended = Some(format!("step fell below {:e}: {e}", control.ds_min));
                    return Ok(curve);
                }
            }
        }
    }
    curve.ended = Some(format!("member budget of {} reached", control.max_members));
    Ok(curve)
}

/// Most iterations of the root finding along a curve.
const MAX_LOCATE: usize = 60;

impl Curve {
    /// The same curve measured by another size.
    pub fn resized(
        mut self,
        mut size: impl FnMut(&Corrected) -> Result<f64, OrbitError>,
    ) -> Result<Self, OrbitError> {
        self.sizes = self
            .members
            .iter()
            .map(&mut size)
            .collect::<Result<_, _>>()?;
        Ok(self)
    }

    /// Smallest and largest size on the curve.
    pub fn size_range(&self) -> (f64, f64) {
        self.sizes
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &s| {
                (a.min(s), b.max(s))
            })
    }

    /// The member whose size equals `target` (within `tol`), found between the first pair of
    /// consecutive members that brackets it; `None` if no pair does.
    pub fn locate(
        &self,
        target: f64,
        tol: f64,
        mut size: impl FnMut(&Corrected) -> Result<f64, OrbitError>,
    ) -> Result<Option<Corrected>, OrbitError> {
        if let Some(k) = self.sizes.iter().position(|s| (s - target).abs() <= tol) {
            return Ok(Some(self.members[k].clone()));
        }
        let Some(i) = (1..self.sizes.len()).find(|&i| {
            let (a, b) = (self.sizes[i - 1] - target, self.sizes[i] - target);
            a * b <= 0.0
        }) else {
            return Ok(None);
        };
        let (a, b) = (&self.members[i - 1], &self.members[i]);
        if let Some(index) = self.parameter {
            let w = (target - self.sizes[i - 1]) / (self.sizes[i] - self.sizes[i - 1]);
            let guess = &a.x + (&b.x - &a.x) * w;
            let fix = Constraint::Fix {
                index,
                value: target,
            };
            return correct(&self.problem, guess, &fix).map(Some);
        }
        // Illinois iteration on the arclength s along the chord from a to b.
        let chord = &b.x - &a.x;
        let length = chord.norm();
        let dir = chord / length;
        let at = |s: f64| {
            let constraint = Constraint::Arclength {
                from: a.x.clone(),
                tangent: dir.clone(),
                ds: s,
            };
            correct(&self.problem, &a.x + &dir * s, &constraint)
        };
        let (fa, fb) = (self.sizes[i - 1] - target, self.sizes[i] - target);
        let mut best = if fa.abs() <= fb.abs() {
            (fa.abs(), a.clone())
        } else {
            (fb.abs(), b.clone())
        };
        let stop = Stop {
            width: 0.0,
            residual: tol,
            max_iter: MAX_LOCATE,
        };
        illinois::<OrbitError>(
            |s| {
                let member = at(s)?;
                let f = size(&member)? - target;
                if f.abs() < best.0 {
                    best = (f.abs(), member);
                }
                Ok(f)
            },
            (0.0, fa),
            (length, fb),
            &stop,
        )?;
        Ok(Some(best.1))
    }
}
