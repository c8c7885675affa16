//! The orbit families of the paper and orbits of a requested size:
//! planar Lyapunov orbits (size A_y = max |y|), northern and southern halo orbits (size
//! A_z = max |z|), and periodic solar-sail orbits (size a_c).
//!
//! - Lyapunov: linear guess at A_x = 1e-4 about the point, then pseudo-arclength continuation.
//! - Halo: the Lyapunov family is continued until the vertical entry Phi_{z', z}(T/2) of its
//!   half-period STM changes sign, the bifurcation is located on it, and the halo family leaves
//!   it with z0 = 1e-4 fixed, then pseudo-arclength continuation. The southern family is the
//!   mirror image (z -> -z) of the northern one.
//! - Sail: linear forced response about the point at a_c = 1e-4 (the sail force rotates at W_l,
//!   plus a constant out-of-plane part), then natural-parameter continuation in a_c.

use super::continuation::{natural_parameter, pseudo_arclength, Curve, StepControl};
use super::correct::{correct, Constraint, Corrected};
use super::dynamics::{Cr3bp, State};
use super::error::OrbitError;
use super::libration::LibrationPoint;
use super::linear::LinearModes;
use super::orbit::{sweep, PeriodicOrbit};
use super::shooting::{OrbitKind, SymmetricProblem};
use crate::constants::{L_STAR_KM, SUNLIGHT_RATE};
use nalgebra::DVector;
use std::str::FromStr;

/// Branch of a halo family.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Branch {
    /// The apex (largest |z|) above the plane, z > 0.
    Northern,
    /// The mirror image of the northern branch.
    Southern,
}

/// A branch name that is neither northern nor southern.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("no halo branch `{0}`: expected northern or southern")]
pub struct UnknownBranch(pub String);

impl FromStr for Branch {
    type Err = UnknownBranch;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "northern" | "north" | "n" => Ok(Self::Northern),
            "southern" | "south" | "s" => Ok(Self::Southern),
            _ => Err(UnknownBranch(s.to_string())),
        }
    }
}

/// Amplitude of the first (linear-guess) member of the Lyapunov and halo families.
const SEED_AMPLITUDE: f64 = 1e-4;
/// a_c of the first sail member (the paper's smallest).
pub const SAIL_AC_MIN: f64 = 1e-4;
/// Tolerance on the size when locating a member (nondimensional).
const SIZE_TOL: f64 = 1e-12;

const ARCLENGTH: StepControl = StepControl {
    ds0: 1e-3,
    ds_min: 1e-8,
    ds_max: 0.02,
    max_members: 2000,
};

const SAIL_STEPS: StepControl = StepControl {
    ds0: 2e-4,
    ds_min: 1e-9,
    ds_max: 1e-3,
    max_members: 2000,
};

fn modes(
    model: &Cr3bp,
    point: LibrationPoint,
    what: &'static str,
) -> Result<LinearModes, OrbitError> {
    LinearModes::new(model, point).ok_or(OrbitError::NotCollinear { point, what })
}

/// Max |coordinate k| over the orbit of a member (the orbits are symmetric, so half a period).
fn extent(problem: &SymmetricProblem, c: &Corrected, k: usize) -> Result<f64, OrbitError> {
    let s0 = problem.initial_state(&c.x);
    Ok(sweep(&problem.dynamics(&c.x), &s0, problem.half_period(&c.x))?.max_abs[k])
}

/// The planar Lyapunov family about `point` from the linear limit up to A_y >= `ay_max`.
pub fn lyapunov_curve(
    model: &Cr3bp,
    point: LibrationPoint,
    ay_max: f64,
) -> Result<Curve, OrbitError> {
    lyapunov_until(model, point, |_, ay| ay >= ay_max)
}

fn lyapunov_until(
    model: &Cr3bp,
    point: LibrationPoint,
    goal: impl FnMut(&Corrected, f64) -> bool,
) -> Result<Curve, OrbitError> {
    let m = modes(model, point, "Lyapunov")?;
    let problem = SymmetricProblem::new(*model, OrbitKind::Lyapunov);
    let xl = point.position(model)[0];
    let a = SEED_AMPLITUDE;
    let guess = DVector::from_vec(vec![
        xl - a,
        m.kappa * a * m.omega_p,
        std::f64::consts::PI / m.omega_p,
    ]);
    let start = correct(
        &problem,
        guess,
        &Constraint::Fix {
            index: 0,
            value: xl - a,
        },
    )?;
    let orient = DVector::from_vec(vec![-1.0, 0.0, 0.0]);
    pseudo_arclength(
        &problem,
        start,
        &orient,
        &ARCLENGTH,
        |c| extent(&problem, c, 1),
        goal,
    )
}

/// The northern halo family about `point`, from its bifurcation off the Lyapunov family up to
/// A_z >= `az_max`.
pub fn halo_curve(model: &Cr3bp, point: LibrationPoint, az_max: f64) -> Result<Curve, OrbitError> {
    modes(model, point, "halo")?;
    let vertical = |c: &Corrected| c.shot.stm[(5, 2)];
    let mut sign0 = None;
    let lyapunov = lyapunov_until(model, point, |c, _| {
        let s = vertical(c).signum();
        *sign0.get_or_insert(s) != s
    })?;
    if let Some(why) = &lyapunov.ended {
        return Err(OrbitError::Continuation(format!(
            "no halo bifurcation found on the {point} Lyapunov family ({why})"
        )));
    }
    let lyapunov = lyapunov.resized(|c| Ok(vertical(c)))?;
    let bif = lyapunov
        .locate(0.0, 1e-12, |c| Ok(vertical(c)))?
        .ok_or_else(|| OrbitError::Continuation("halo bifurcation not bracketed".into()))?;
    let problem = SymmetricProblem::new(*model, OrbitKind::Halo);
    let z0 = SEED_AMPLITUDE;
    let guess = DVector::from_vec(vec![bif.x[0], z0, bif.x[1], bif.x[2]]);
    let start = correct(
        &problem,
        guess,
        &Constraint::Fix {
            index: 1,
            value: z0,
        },
    )?;
    let orient = DVector::from_vec(vec![0.0, 1.0, 0.0, 0.0]);
    pseudo_arclength(
        &problem,
        start,
        &orient,
        &ARCLENGTH,
        |c| extent(&problem, c, 2),
        |_, az| az >= az_max,
    )
}

/// The sail family about `point` (reference orientation), a_c from 1e-4 to `ac_max`.
///
/// The first two members (a_c = 1e-4 and 2e-4) are corrected from the linear forced response;
/// from there a secant predictor in a_c follows the family. Small steps matter: the in-plane
/// frequency at L2 is close to 2 W_l, so the half-period problem is nearly degenerate along the
/// in-plane centre mode and a poor guess slides onto another (large, resonant) orbit. The
/// continuation ends before the first member that leaves the family about `point` (its initial
/// position jumps by more than 0.01 L* from the previous member's, or lies farther from the point
/// than twice the point's distance to the nearest primary), so a request past that end costs no
/// more than the family up to it.
pub fn sail_curve(model: &Cr3bp, point: LibrationPoint, ac_max: f64) -> Result<Curve, OrbitError> {
    let m = modes(model, point, "sail")?;
    let problem = SymmetricProblem::new(*model, OrbitKind::Sail);
    let xl = point.position(model)[0];
    let mut seeds = Vec::new();
    for ac in [SAIL_AC_MIN, 2.0 * SAIL_AC_MIN] {
        let guess = problem.variables(&sail_linear_state(&problem, &m, xl, ac), 0.0, ac);
        seeds.push(correct(
            &problem,
            guess,
            &Constraint::Fix {
                index: 3,
                value: ac,
            },
        )?);
    }
    if ac_max <= 2.0 * SAIL_AC_MIN {
        seeds.truncate(1);
    }
    natural_parameter(&problem, seeds, 3, ac_max, &SAIL_STEPS, |prev, next| {
        sail_departure(&problem, model, point, prev, next)
    })
}

/// Largest jump (nondimensional, L*) of the initial position between consecutive members of the
/// sail family: its steps in a_c are at most 1e-3, over which a member moves by a few 1e-4 L*.
const SAIL_MAX_JUMP: f64 = 0.01;

fn distance_from(r: &[f64; 3], p: nalgebra::Vector3<f64>) -> f64 {
    (0..3).map(|i| (r[i] - p[i]).powi(2)).sum::<f64>().sqrt()
}

/// Why `next`, the member after `prev` on a sail curve about `point`, is no longer about the
/// point, or `None` if it is: its initial position jumped from `prev`'s by more than
/// [`SAIL_MAX_JUMP`] (the continuation slid onto another family), or it is farther from the point
/// than twice the point's distance to the nearest primary.
fn sail_departure(
    problem: &SymmetricProblem,
    model: &Cr3bp,
    point: LibrationPoint,
    prev: &Corrected,
    next: &Corrected,
) -> Option<String> {
    let p = point.position(model);
    let mu = model.mu;
    let nearest = (p[0] + mu).abs().min((p[0] - 1.0 + mu).abs());
    let r = |c: &Corrected| {
        let s = problem.initial_state(&c.x);
        [s[0], s[1], s[2]]
    };
    let km = |x: f64| crate::display::rounded(x * L_STAR_KM);
    let (a, b) = (r(prev), r(next));
    let jump = distance_from(&b, a.into());
    let far = distance_from(&b, p);
    let why = if jump > SAIL_MAX_JUMP || jump.is_nan() {
        format!(
            "jumped by {} km from the previous one: it slid onto another family",
            km(jump)
        )
    } else if far > 2.0 * nearest || far.is_nan() {
        format!(
            "starts {} km from {point}, more than twice {point}'s distance to the nearest primary ({} km)",
            km(far),
            km(nearest)
        )
    } else {
        return None;
    };
    Some(format!(
        "the sail family about {point} is followed up to ac = {}; at ac = {} the continuation's member {why}",
        crate::display::rounded(prev.x[3]),
        crate::display::rounded(next.x[3]),
    ))
}

/// The linear forced response at t = 0 to the reference sail: xi = P cos(W t),
/// eta = Q sin(W t), zeta = a_z / c2, with (P, Q) from the in-plane linear equations.
fn sail_linear_state(problem: &SymmetricProblem, m: &LinearModes, xl: f64, ac: f64) -> State {
    let (sa, ca) = problem.sail.alpha_s.sin_cos();
    let c = ac * ca.powi(3);
    let az = -ac * ca * ca * sa;
    let w = SUNLIGHT_RATE;
    let (a11, a12, a21, a22) = (
        -(w * w + 1.0 + 2.0 * m.c2),
        -2.0 * w,
        -2.0 * w,
        m.c2 - 1.0 - w * w,
    );
    let det = a11 * a22 - a12 * a21;
    let p = (c * a22 + c * a12) / det;
    let q = (-a11 * c - a21 * c) / det;
    State::new(xl + p, 0.0, az / m.c2, 0.0, q * w, 0.0)
}

/// The size measure of a curve's members and its name for messages.
fn size_of(curve: &Curve) -> (&'static str, f64) {
    match curve.problem.kind {
        OrbitKind::Lyapunov => ("Ay (km)", L_STAR_KM),
        OrbitKind::Halo => ("Az (km)", L_STAR_KM),
        OrbitKind::Sail => ("ac", 1.0),
    }
}

/// The member of `curve` with size `target` (nondimensional), measured.
pub fn member_of_size(
    curve: &Curve,
    point: LibrationPoint,
    target: f64,
) -> Result<PeriodicOrbit, OrbitError> {
    let problem = curve.problem;
    let k = if problem.kind == OrbitKind::Halo {
        2
    } else {
        1
    };
    let found = curve.locate(target, SIZE_TOL * target.max(1.0), |c| {
        extent(&problem, c, k)
    })?;
    let Some(c) = found else {
        let (what, unit) = size_of(curve);
        let (min, max) = curve.size_range();
        // Round away the km <-> L* round trip (1e-6 of the unit) for the message.
        let shown = |v: f64| (v * unit * 1e6).round() / 1e6;
        if target < min {
            return Err(OrbitError::BelowRange {
                what,
                requested: shown(target),
                min: shown(min),
            });
        }
        return Err(OrbitError::OutOfRange {
            what,
            requested: shown(target),
            min: shown(min),
            max: shown(max),
            ended: curve.ended.clone(),
        });
    };
    PeriodicOrbit::analyze(&problem, &c.x, &c.shot.end, point)
}

/// The Lyapunov orbit about `point` with A_y = `ay_km`.
pub fn lyapunov_orbit(
    model: &Cr3bp,
    point: LibrationPoint,
    ay_km: f64,
) -> Result<PeriodicOrbit, OrbitError> {
    let ay = ay_km / L_STAR_KM;
    member_of_size(&lyapunov_curve(model, point, ay)?, point, ay)
}

/// The halo orbit about `point` on `branch` with A_z = `az_km`.
pub fn halo_orbit(
    model: &Cr3bp,
    point: LibrationPoint,
    branch: Branch,
    az_km: f64,
) -> Result<PeriodicOrbit, OrbitError> {
    let az = az_km / L_STAR_KM;
    let curve = halo_curve(model, point, az)?;
    halo_member(&curve, point, branch, az)
}

/// A member of a halo curve on the requested branch.
///
/// Northern means the orbit's apex (its largest |z|) lies above the plane, z > 0 (Howell's
/// convention, and the one behind NASA's "southern" L2 NRHO). The state stays at the smaller-x
/// crossing. About L1 the apex is that crossing, so z0 > 0 there; about L2 the apex is the
/// half-period crossing (larger x), so a northern L2 halo has z0 < 0 (see README).
pub fn halo_member(
    curve: &Curve,
    point: LibrationPoint,
    branch: Branch,
    az: f64,
) -> Result<PeriodicOrbit, OrbitError> {
    let orbit = member_of_size(curve, point, az)?;
    let half = sweep(&orbit.dynamics, &orbit.state0, 0.5 * orbit.period)?.end;
    let apex_z = if half[2].abs() > orbit.state0[2].abs() {
        half[2]
    } else {
        orbit.state0[2]
    };
    if (apex_z < 0.0) == (branch == Branch::Northern) {
        Ok(orbit.mirrored())
    } else {
        Ok(orbit)
    }
}

/// The periodic sail orbit about `point` with characteristic acceleration `ac`.
pub fn sail_orbit(
    model: &Cr3bp,
    point: LibrationPoint,
    ac: f64,
) -> Result<PeriodicOrbit, OrbitError> {
    if ac < SAIL_AC_MIN {
        return Err(OrbitError::BelowRange {
            what: "ac",
            requested: ac,
            min: SAIL_AC_MIN,
        });
    }
    member_of_size(&sail_curve(model, point, ac)?, point, ac)
}

#[cfg(test)]
mod tests;
