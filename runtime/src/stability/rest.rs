//! The rest of a spacecraft's attitude and joints at a collinear libration point, found by
//! Newton's method: the state [`super::equilibrium::linearize`] needs.

use nalgebra::{DMatrix, DVector, SVector};

use super::chart::{check_unit, turned, Chart, ChartSlot};
use super::equilibrium::{is_translation, orientation_sets, rest_at, spinning_joints};
use super::error::StabilityError;
use crate::constants::omega_rad_s;
use crate::coupled::CoupledSystem;
use crate::cr3bp::LibrationPoint;
use crate::model::{JointType, KaneModel};

/// Largest |u'| / Omega^2 of the attitude and joints at a rest [`find_rest`] accepts: a few
/// hundred roundings of terms of order one.
pub const REST_TOLERANCE: f64 = 1e-12;

/// Most Newton steps of [`find_rest`].
const MAX_REST_STEPS: usize = 30;

/// A rest of the attitude and joints found by [`find_rest`].
#[derive(Clone, Debug, PartialEq)]
pub struct Rest<const NQ: usize> {
    /// The coordinates at rest (the root's translation and the spinning joints' angles as
    /// given).
    pub q: SVector<f64, NQ>,
    /// Newton steps taken.
    pub steps: usize,
    /// The largest |u'| / Omega^2 of the attitude and joints there.
    pub residual: f64,
}

/// A rest of the attitude and joints of `system` with O at `point`, found by Newton's method
/// from `q` with the speeds `u` held (a joint given a speed spins steadily, as in
/// [`super::equilibrium::linearize`]): the orientations (the root's and each spherical
/// joint's, each as a small rotation, [`Chart`]) and the other joints' coordinates move until
/// every angular and joint acceleration is within [`REST_TOLERANCE`]; the root's translation
/// stays where `q` has it. Directions the accelerations do not depend on (a balanced wheel's
/// angle, a turn about an axis of symmetry) are left as they are (least-squares steps of least
/// norm). Newton's method finds the rest its start leads to, not always the nearest: a body
/// 40 deg off may settle on the aligned attitude turned half a revolution, which the gravity
/// gradient cannot tell apart.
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
    let spinning = spinning_joints::<M, NQ, NU, NB, NA>(u);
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
    let (mut steps, mut residual) = (0, f64::NAN);
    while steps <= MAX_REST_STEPS {
        let (_, ud, jac, _) = system.derivatives_with_jacobian(0.0, &reference, &q, u);
        let r = DVector::from_iterator(rows.len(), rows.iter().map(|&j| ud[j] / w2));
        residual = r.amax();
        if residual <= REST_TOLERANCE {
            return Ok(Rest { q, steps, residual });
        }
        if !residual.is_finite() || steps == MAX_REST_STEPS {
            break;
        }
        steps += 1;
        let eps: Vec<[f64; 4]> = sets.iter().map(|o| o.map(|i| q[i])).collect();
        let chart = Chart::new(&sets, &eps, NQ);
        let unknowns: Vec<usize> = (0..chart.slots.len())
            .filter(|&z| free(&chart.slots[z]))
            .collect();
        let t = chart.t.select_columns(&unknowns);
        let dudq = DMatrix::from_fn(rows.len(), NQ, |r, c| jac.udot_q[(rows[r], c)] / w2);
        let svd = (dudq * &t).svd(true, true);
        let tol = 1e-12 * svd.singular_values.max();
        let dz = svd
            .solve(&(-r), tol)
            .map_err(|e| StabilityError::Argument(format!("rest step: {e}")))?;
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
