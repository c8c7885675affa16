//! The rest of a spacecraft's attitude and joints at a collinear libration point, found by
//! Newton's method: the state [`super::equilibrium::linearize`] needs.

use nalgebra::{DMatrix, DVector, SVector};

use super::chart::{check_unit, turned, Chart, ChartSlot};
use super::equilibrium::{
    full_jacobian, is_translation, orientation_sets, rest_at, row_scales, spinning_joints,
    EQUILIBRIUM_TOLERANCE,
};
use super::error::StabilityError;
use crate::constants::omega_rad_s;
use crate::coupled::CoupledSystem;
use crate::cr3bp::LibrationPoint;
use crate::model::{JointType, KaneModel};

/// Largest |u'| / Omega^2 of the attitude and joints, each over its row's scale (see
/// [`super::equilibrium::EQUILIBRIUM_TOLERANCE`]), at a rest [`find_rest`] accepts: a few
/// thousand roundings of the row's terms.
pub const REST_TOLERANCE: f64 = 1e-12;

/// Most Newton steps of [`find_rest`].
const MAX_REST_STEPS: usize = 60;

/// Largest rotation of an orientation, and largest change of a joint coordinate, in one Newton
/// step (rad, or m): each longer one is shortened on its own, so that the iteration walks to a
/// rest near its start instead of leaping through a nearly neutral direction (the bus turning
/// one way while a hinged panel turns back) to another, and a stiff joint's part of the step
/// is not shortened with it.
const MAX_STEP: f64 = 0.1;

/// A rest of the attitude and joints found by [`find_rest`].
#[derive(Clone, Debug, PartialEq)]
pub struct Rest<const NQ: usize> {
    /// The coordinates at rest (the root's translation and the spinning joints' angles as
    /// given).
    pub q: SVector<f64, NQ>,
    /// Newton steps taken.
    pub steps: usize,
    /// The largest |u'| / Omega^2 of the attitude and joints there, each over its row's scale.
    pub residual: f64,
}

/// A rest of the attitude and joints of `system` with O at `point`, found by Newton's method
/// from `q` with the speeds `u` held (a joint given a speed spins steadily, as in
/// [`super::equilibrium::linearize`]): the orientations (the root's and each spherical
/// joint's, each as a small rotation, [`Chart`]) and the other joints' coordinates move until
/// every angular and joint acceleration, over its row's scale, is within [`REST_TOLERANCE`],
/// or has stopped falling within [`EQUILIBRIUM_TOLERANCE`] (the rounding of large terms, a
/// fast wheel's gyroscopic one, sets a floor above the former); the root's translation stays
/// where `q` has it. Directions the accelerations do not depend on (a balanced wheel's angle, a
/// turn about an axis of symmetry) are left as they are (least-squares steps of least norm,
/// rows equilibrated), and each step is at most 0.1 rad (or m) per rotation or coordinate, so
/// the rest found is usually, not always, the one nearest the start.
pub fn find_rest<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
    system: &CoupledSystem<M, NQ, NU, NB, NA>,
    point: LibrationPoint,
    q: &SVector<f64, NQ>,
    u: &SVector<f64, NU>,
) -> Result<Rest<NQ>, StabilityError>
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    let reference = rest_at(&system.reference.dynamics().model, point)?;
    let root = &system.root;
    let spinning = spinning_joints(system.model(), u)?;
    let sets = orientation_sets::<M, NQ, NU, NB, NA>(root);
    // The unknowns: the rotations and the revolute and prismatic coordinates not spinning.
    let free = |slot: &ChartSlot| match *slot {
        ChartSlot::Turn { .. } => true,
        ChartSlot::Slot(i) => M::JOINTS.iter().any(|j| {
            matches!(
                j.kind,
                JointType::Revolute { .. } | JointType::Prismatic { .. }
            ) && j.coordinate == Some(i)
                && !spinning.contains(&i)
        }),
    };
    // The equations: every acceleration but the root's translation's.
    let rows: Vec<usize> = (0..NU)
        .filter(|j| !is_translation(root, NQ, NQ + j))
        .collect();
    let w2 = omega_rad_s().powi(2);
    let mut q = *q;
    for o in &sets {
        check_unit(&o.map(|i| q[i]))?;
    }
    let (mut steps, mut residual, mut previous) = (0, f64::NAN, f64::INFINITY);
    // The best point so far: where the iteration stalls at rounding, it is the rest.
    let mut best: Option<Rest<NQ>> = None;
    while steps <= MAX_REST_STEPS {
        let (_, ud, jac, _) = system.derivatives_with_jacobian(0.0, &reference, &q, u);
        // Each acceleration over its row's scale (see `row_scales`): a stiff joint's row and
        // the attitude's weigh alike in the test and in the least-squares step.
        let x: Vec<f64> = q.iter().chain(u.iter()).copied().collect();
        let scale = row_scales(root, NQ, &full_jacobian(&jac), &x);
        let weight: Vec<f64> = rows.iter().map(|&j| 1.0 / (w2 * scale[NQ + j])).collect();
        let r = DVector::from_iterator(
            rows.len(),
            rows.iter().zip(&weight).map(|(&j, w)| ud[j] * w),
        );
        // nalgebra's amax passes over NaN: a NaN is no rest.
        residual = if r.iter().all(|x| x.is_finite()) {
            r.amax()
        } else {
            f64::NAN
        };
        if !residual.is_finite() {
            break;
        }
        if best.as_ref().is_none_or(|b| residual < b.residual) {
            best = Some(Rest { q, steps, residual });
        }
        if residual <= REST_TOLERANCE {
            return Ok(Rest { q, steps, residual });
        }
        if residual <= EQUILIBRIUM_TOLERANCE && residual > 0.5 * previous {
            return Ok(best.expect("a point was seen"));
        }
        if steps == MAX_REST_STEPS {
            break;
        }
        previous = residual;
        steps += 1;
        let eps: Vec<[f64; 4]> = sets.iter().map(|o| o.map(|i| q[i])).collect();
        let chart = Chart::new(&sets, &eps, NQ);
        let unknowns: Vec<usize> = (0..chart.slots.len())
            .filter(|&z| free(&chart.slots[z]))
            .collect();
        let t = chart.t.select_columns(&unknowns);
        let dudq = DMatrix::from_fn(rows.len(), NQ, |r, c| jac.udot_q[(rows[r], c)] * weight[r]);
        // Each row of the step's system equilibrated to its largest entry (a stiff spring's
        // reaction on the bus makes the bus's rows 1e8 times the joints' own), so that the
        // truncation of small singular values drops only directions the rest does not fix.
        let mut step = dudq * &t;
        let mut rhs = -r;
        // A row whose entries are all rounding (1e-35 beside order one: a rotor's, once the rods
        // tilt) is no equation: equilibrated it would demand a step of millions of radians.
        let noise = 1e-12 * step.amax();
        for i in 0..step.nrows() {
            let big = step.row(i).amax();
            if big > noise {
                step.row_mut(i).scale_mut(1.0 / big);
                rhs[i] /= big;
            } else {
                step.row_mut(i).fill(0.0);
                rhs[i] = 0.0;
            }
        }
        let svd = step.svd(true, true);
        let tol = 1e-12 * svd.singular_values.max();
        let mut dz = svd
            .solve(&rhs, tol)
            .map_err(|e| StabilityError::Argument(format!("rest step: {e}")))?;
        for (k, &z) in unknowns.iter().enumerate() {
            if let ChartSlot::Slot(_) = chart.slots[z] {
                dz[k] = dz[k].clamp(-MAX_STEP, MAX_STEP);
            }
        }
        for (k, &z) in unknowns.iter().enumerate() {
            match chart.slots[z] {
                // Each rotation's three steps are applied together below.
                ChartSlot::Turn { .. } => {}
                ChartSlot::Slot(i) => q[i] += dz[k],
            }
        }
        for (set, o) in sets.iter().enumerate() {
            let theta: Vec<f64> = unknowns
                .iter()
                .zip(dz.iter())
                .filter(
                    |(&z, _)| matches!(chart.slots[z], ChartSlot::Turn { set: s, .. } if s == set),
                )
                .map(|(_, d)| *d)
                .collect();
            let turn = theta.iter().map(|x| x * x).sum::<f64>().sqrt();
            let theta: Vec<f64> = if turn > MAX_STEP {
                theta.iter().map(|x| x * MAX_STEP / turn).collect()
            } else {
                theta
            };
            let e = turned(&eps[set], &theta);
            for (k, &i) in o.iter().enumerate() {
                q[i] = e[k];
            }
        }
    }
    Err(StabilityError::NoRest {
        iterations: steps,
        residual,
    })
}
