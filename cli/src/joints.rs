//! A scenario's `initial.joints`: every joint's coordinates and speeds by key, with units, and
//! the joint and speed columns of the trajectory table.
//!
//! | joint | keys |
//! |---|---|
//! | revolute | `<angle>_deg`, `<speed>_rad_s` |
//! | prismatic | `<displacement>_m`, `<speed>_m_s` |
//! | spherical | `<child>_euler_parameters` \[4\] (unit norm), `<child>_euler_321_deg` or `<child>_euler_323_deg` \[3\] (the child's frame relative to the joint frame), `<child>_rad_s` \[3\] (omega of the child relative to the parent, child-frame components) |
//!
//! Slots without a key start at zero, a spherical joint aligned with its joint frame.

use kane_runtime::nalgebra::SVector;
use kane_runtime::{JointType, KaneModel};

use crate::error::Error;
use crate::scenario::{JointValue, OrientationSpec, Scenario};
use crate::simulation::euler_parameters_of;
use crate::validate::{finite, vector};

/// What one key of `initial.joints` sets.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Slot {
    /// `q[index]`, the value times `to_si` (deg to rad, or 1).
    Coordinate { index: usize, to_si: f64 },
    /// `u[index]` (rad/s or m/s).
    Speed(usize),
    /// One of the three ways a spherical joint's orientation is given (`euler_parameters`,
    /// `euler_321_deg`, `euler_323_deg`), read together with the others of its joint.
    Orientation,
    /// The three speeds from `u[first]` on of a spherical joint (rad/s).
    Rates(usize),
}

/// The keys of a spherical joint's orientation after `<child>_`, as those of
/// `initial.orientation`.
const WAYS: [&str; 3] = ["euler_parameters", "euler_321_deg", "euler_323_deg"];

/// Every key of model `M`'s joints, in declaration order.
fn keys<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
) -> Vec<(String, Slot)>
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    let mut keys = Vec::new();
    for j in M::JOINTS {
        let (Some(q), Some(u)) = (j.coordinate, j.speed) else {
            continue;
        };
        let (qs, us, to_si) = match j.kind {
            JointType::Revolute { .. } => ("deg", "rad_s", 1f64.to_radians()),
            JointType::Prismatic { .. } => ("m", "m_s", 1.0),
            JointType::Spherical => {
                let child = M::BODY_NAMES[j.child];
                for way in WAYS {
                    keys.push((format!("{child}_{way}"), Slot::Orientation));
                }
                keys.push((format!("{child}_rad_s"), Slot::Rates(u)));
                continue;
            }
            JointType::Weld => continue,
        };
        let coordinate = Slot::Coordinate { index: q, to_si };
        keys.push((format!("{}_{qs}", M::Q_NAMES[q]), coordinate));
        keys.push((format!("{}_{us}", M::U_NAMES[u]), Slot::Speed(u)));
    }
    keys
}

/// The number of a scalar key.
fn number(path: &str, value: &JointValue) -> Result<f64, Error> {
    match value {
        JointValue::Number(x) => finite(path, *x),
        JointValue::Numbers(_) => Err(Error::key(path, "must be a number, not a list")),
    }
}

/// The numbers of a vector key.
fn list<'a>(path: &str, value: &'a JointValue) -> Result<&'a [f64], Error> {
    match value {
        JointValue::Numbers(v) => Ok(v),
        JointValue::Number(_) => Err(Error::key(path, "must be a list of numbers, not a number")),
    }
}

/// Joint coordinates and speeds from `initial.joints`; every key must name one.
pub fn joint_state<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
    s: &Scenario,
) -> Result<(SVector<f64, NQ>, SVector<f64, NU>), Error>
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    let keys = keys::<M, NQ, NU, NB, NA>();
    let (mut q, mut u) = (SVector::<f64, NQ>::zeros(), SVector::<f64, NU>::zeros());
    for (key, value) in &s.initial.joints {
        let path = format!("initial.joints.{key}");
        match keys.iter().find(|k| &k.0 == key).map(|k| k.1) {
            Some(Slot::Coordinate { index, to_si }) => q[index] = number(&path, value)? * to_si,
            Some(Slot::Speed(index)) => u[index] = number(&path, value)?,
            Some(Slot::Rates(first)) => {
                let w = vector::<3>(&path, list(&path, value)?)?;
                u.fixed_rows_mut::<3>(first).copy_from_slice(&w);
            }
            // Read below, all ways of one joint together.
            Some(Slot::Orientation) => {}
            None => {
                let known: Vec<&str> = keys.iter().map(|k| k.0.as_str()).collect();
                return Err(Error::key(
                    &path,
                    format!(
                        "model `{}` has no such joint coordinate or speed (expected: {}){}",
                        s.model.kind,
                        if known.is_empty() {
                            "none, it has no joints".to_string()
                        } else {
                            known.join(", ")
                        },
                        crate::error::did_you_mean(key, known.iter().copied()),
                    ),
                ));
            }
        }
    }
    for j in M::JOINTS.iter().filter(|j| j.kind == JointType::Spherical) {
        let (Some(first), child) = (j.coordinate, M::BODY_NAMES[j.child]) else {
            continue;
        };
        let given = |way: &str| -> Result<Option<Vec<f64>>, Error> {
            let key = format!("{child}_{way}");
            let path = format!("initial.joints.{key}");
            let value = s.initial.joints.get(&key);
            value
                .map(|v| list(&path, v).map(<[f64]>::to_vec))
                .transpose()
        };
        let spec = OrientationSpec {
            euler_parameters: given(WAYS[0])?,
            euler_321_deg: given(WAYS[1])?,
            euler_323_deg: given(WAYS[2])?,
        };
        let prefix = format!("initial.joints.{child}_");
        let e = euler_parameters_of("initial.joints", &prefix, &spec)?;
        q.fixed_rows_mut::<4>(first).copy_from_slice(&e);
    }
    Ok((q, u))
}

/// The joint columns of the trajectory table: (slot in q, column name, factor from SI to the
/// column's unit), `<angle>_deg`, `<displacement>_m`, and a spherical joint's four Euler
/// parameters under their own names.
pub fn joint_columns<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
) -> Vec<(usize, String, f64)>
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    M::JOINTS
        .iter()
        .filter_map(|j| Some((j.kind, j.coordinate?)))
        .flat_map(|(kind, q)| match kind {
            JointType::Revolute { .. } => {
                vec![(q, format!("{}_deg", M::Q_NAMES[q]), 1f64.to_degrees())]
            }
            JointType::Spherical => (q..q + 4)
                .map(|k| (k, M::Q_NAMES[k].to_string(), 1.0))
                .collect(),
            _ => vec![(q, format!("{}_m", M::Q_NAMES[q]), 1.0)],
        })
        .collect()
}

/// The speed columns of the trajectory table: every generalized speed under its name and unit,
/// `<speed>_rad_s` for the root's angular speeds and revolute and spherical joints (a spherical
/// joint's three by their own names), `<speed>_m_s` for the root's linear speeds and prismatic
/// joints (values in SI).
pub fn speed_columns<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
) -> Vec<String>
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    let mut units = [""; NU];
    if let Some(root) = M::FLOATING_ROOT {
        root.angular.iter().for_each(|&k| units[k] = "rad_s");
        root.linear.iter().for_each(|&k| units[k] = "m_s");
    }
    for j in M::JOINTS {
        let Some(u) = j.speed else { continue };
        match j.kind {
            JointType::Revolute { .. } => units[u] = "rad_s",
            JointType::Prismatic { .. } => units[u] = "m_s",
            JointType::Spherical => units[u..u + 3].fill("rad_s"),
            JointType::Weld => {}
        }
    }
    M::U_NAMES
        .iter()
        .zip(units)
        .map(|(name, unit)| match unit {
            "" => name.to_string(),
            unit => format!("{name}_{unit}"),
        })
        .collect()
}
