//! Periodic attitude solutions continued along a halo family: natural-parameter continuation in
//! A_z with a secant predictor, each member corrected by [`periodic_attitude`] about the halo
//! orbit of that size (`cr3bp::halo_member` on one computed family curve).

use nalgebra::SVector;

use super::error::StabilityError;
use super::periodic::{periodic_attitude, PeriodicAttitude, ShootingOptions};
use crate::constants::L_STAR_KM;
use crate::coupled::{CoupledSystem, ReferenceSource};
use crate::cr3bp::{halo_curve, halo_member, Branch, Cr3bp, LibrationPoint};
use crate::display::rounded;
use crate::loads::Environment;
use crate::model::KaneModel;

/// One member: the halo orbit's size and stability, and the periodic attitude about it.
#[derive(Clone, Debug, PartialEq)]
pub struct FamilyMember<const NQ: usize, const NU: usize> {
    /// A_z of the halo orbit (km).
    pub az_km: f64,
    /// Its period (days).
    pub orbit_period_days: f64,
    /// Its own stability index (CR3BP monodromy).
    pub orbit_stability_index: f64,
    /// The periodic attitude motion.
    pub attitude: PeriodicAttitude<NQ, NU>,
}

/// The members computed, in the order of the requested sizes.
#[derive(Clone, Debug, PartialEq)]
pub struct AttitudeFamily<const NQ: usize, const NU: usize> {
    /// Converged members.
    pub members: Vec<FamilyMember<NQ, NU>>,
    /// Why the continuation stopped before the last requested size, if it did.
    pub ended: Option<String>,
}

/// The secant prediction at `az` from the last two members (the last one alone if there is
/// one), Euler parameters renormalised.
fn predict<const NQ: usize, const NU: usize>(
    members: &[FamilyMember<NQ, NU>],
    az: f64,
    orientation: &[usize; 4],
) -> Option<(SVector<f64, NQ>, SVector<f64, NU>)> {
    let last = members.last()?;
    let (mut q, mut u) = (last.attitude.q, last.attitude.u);
    if let [.., a, b] = members {
        let s = (az - b.az_km) / (b.az_km - a.az_km);
        q += (b.attitude.q - a.attitude.q) * s;
        u += (b.attitude.u - a.attitude.u) * s;
    }
    let n = orientation.iter().map(|&i| q[i] * q[i]).sum::<f64>().sqrt();
    for &i in orientation {
        q[i] /= n;
    }
    Some((q, u))
}

/// Continues periodic attitude motions of `model` along the `point` halo family (`branch`)
/// through the sizes `az_km` (km, in the order given), starting from `guess` (q, u at the
/// first orbit's `state0`). `progress` sees every member and may stop the continuation by
/// returning false. A first member that cannot be computed (its halo orbit or its shooting) is
/// an error; a later one ends the family there, with the reason in [`AttitudeFamily::ended`].
#[allow(clippy::too_many_arguments)]
pub fn attitude_family<
    M: KaneModel<NQ, NU, NB> + Clone,
    const NQ: usize,
    const NU: usize,
    const NB: usize,
    const NX: usize,
    const NP: usize,
>(
    model: &M,
    environment: Environment,
    point: LibrationPoint,
    branch: Branch,
    az_km: &[f64],
    guess: (SVector<f64, NQ>, SVector<f64, NU>),
    opts: &ShootingOptions,
    mut progress: impl FnMut(&FamilyMember<NQ, NU>) -> bool,
) -> Result<AttitudeFamily<NQ, NU>, StabilityError> {
    let Some(max) = az_km.iter().copied().reduce(f64::max) else {
        return Err(StabilityError::Argument("no halo sizes requested".into()));
    };
    if az_km.iter().any(|a| !(a.is_finite() && *a > 0.0)) {
        return Err(StabilityError::Argument(
            "halo sizes must be positive and finite".into(),
        ));
    }
    let cr3bp = Cr3bp::default();
    let curve = halo_curve(&cr3bp, point, max / L_STAR_KM)?;
    let mut family = AttitudeFamily {
        members: Vec::with_capacity(az_km.len()),
        ended: None,
    };
    for &az in az_km {
        let member = (|| {
            let orbit = halo_member(&curve, point, branch, az / L_STAR_KM)?;
            let system = CoupledSystem::new(
                model.clone(),
                environment,
                ReferenceSource::Integrated(orbit.dynamics),
            )?;
            let (q, u) = predict(&family.members, az, &system.root.orientation).unwrap_or(guess);
            let attitude =
                periodic_attitude::<M, NQ, NU, NB, NX, NP>(&system, &orbit, (&q, &u), opts)?;
            Ok::<_, StabilityError>(FamilyMember {
                az_km: az,
                orbit_period_days: orbit.period_days(),
                orbit_stability_index: orbit.stability_index,
                attitude,
            })
        })();
        let member = match member {
            Ok(m) => m,
            Err(e) if family.members.is_empty() => return Err(e),
            Err(e) => {
                family.ended = Some(format!("at Az = {} km: {e}", rounded(az)));
                return Ok(family);
            }
        };
        let go_on = progress(&member);
        family.members.push(member);
        if !go_on {
            family.ended = Some(format!("stopped after Az = {} km", rounded(az)));
            return Ok(family);
        }
    }
    Ok(family)
}
