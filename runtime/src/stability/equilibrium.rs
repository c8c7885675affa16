//! Linearization about an equilibrium: the model at rest in the rotating frame with the
//! reference point O at a collinear libration point, x' = A x + B l.
//!
//! x = (q, u) (SI, docs/MODEL.md §4) and l the load inputs, per body a force then a torque (N,
//! N m, body axes), as the generated code takes them. The environment's own loads (Encke
//! gravity, gravity gradient, a sail) are part of A; the reference state is held at the point.
//! The Euler parameters are four coordinates for three degrees of freedom, so A has a zero
//! eigenvalue along |eps|; [`Linearization::reduced`] is A in a local chart instead: the small
//! rotation theta of b about its own axes, eps = eps0 (x) (theta/2, 1) (Hamilton product, scalar
//! last), in place of the Euler parameters.

use nalgebra::{Complex, DMatrix, SVector};

use super::chart::{check_unit, Chart, ChartSlot};
use super::error::StabilityError;
use super::stm::eigenvalues_by_modulus;
use crate::constants::{t_star_s, L_STAR_M};
use crate::coupled::CoupledSystem;
use crate::cr3bp::{Cr3bp, Forcing, LibrationPoint, State};
use crate::model::{FloatingRoot, Jacobian, JointType, KaneModel};

/// Largest accepted |x'| of an equilibrium, with q' in units of Omega and u' in units of
/// Omega^2 (per rad, per m), times each row's scale (1, or the size of its terms when larger:
/// a stiff spring's, a fast wheel's, see `row_scales`): the state is then within about 1e-9
/// rad or m of the equilibrium, whose own residual is rounding, ~1e-16 of the row's terms.
pub const EQUILIBRIUM_TOLERANCE: f64 = 1e-9;

/// Largest dependence of the motion on a spinning joint's angle: of each entry of the scaled
/// linearization relative to its row's largest, of each rate relative to the larger of its
/// row's scale (see `row_scales`) and the spin's, (beta' t*)^2. A rotor whose transverse
/// inertias differ by a part in 1e12 still counts as balanced, by a percent not.
pub const IGNORABLE_COUPLING: f64 = 1e-6;

/// Largest real part of a "stable" eigenvalue, in units of Omega, beside the rounding bound
/// of [`Spectrum::of_scaled`]: about a conservative equilibrium stability means every
/// eigenvalue on the imaginary axis, and computed ones sit within ~1e-15 Omega of it, or
/// ~1e-8 near a double root, where they split like the square root of the rounding; damping
/// (a damper, a controller) moves them to the left.
pub const STABLE_REAL_PART: f64 = 1e-6;

/// The linearized equations about one equilibrium.
#[derive(Clone, Debug, PartialEq)]
pub struct Linearization {
    /// The libration point O sits at.
    pub point: LibrationPoint,
    /// The equilibrium's q (SI).
    pub q: Vec<f64>,
    /// The equilibrium's u (SI).
    pub u: Vec<f64>,
    /// A = d(q', u')/d(q, u), (NQ + NU) square, SI.
    pub a: DMatrix<f64>,
    /// B = d(q', u')/dl, (NQ + NU) x 6 NB: body i's force in columns 6i..6i+3, its torque in
    /// 6i+3..6i+6 (per N, per N m; body axes). The q' rows are zero.
    pub b: DMatrix<f64>,
    /// A in the chart z (a small rotation, 3 slots, for each set of Euler parameters, the other
    /// slots of (q, u) as they are, the spinning joints' angles left out), square.
    pub reduced: DMatrix<f64>,
    /// The unit of each slot of z (1 for rotations and joint coordinates, L* for delta, 1/t*
    /// and L*/t* for the speeds), for well-scaled eigenvalues.
    pub units: Vec<f64>,
    /// Indices in z of the attitude subsystem: theta, joint coordinates, omega^{ab} and the joint
    /// speeds (everything but delta and the root's linear speeds). For one rigid body the
    /// translation does not feel the attitude (point-mass gravity acts at the center of mass),
    /// so this block's eigenvalues are exactly the attitude's.
    pub attitude_indices: Vec<usize>,
    /// The coordinates (indices into q) of the joints that spin steadily at the equilibrium:
    /// the motion does not depend on them, so they are left out of z (and of `reduced`,
    /// `units`, `attitude_indices`).
    pub spinning: Vec<usize>,
}

/// The eigenvalues of a linear system and whether they are all on the imaginary axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Spectrum {
    /// Eigenvalues (1/s), by decreasing modulus.
    pub eigenvalues: Vec<Complex<f64>>,
    /// Largest real part (1/s).
    pub max_real: f64,
    /// Every real part at most [`STABLE_REAL_PART`] Omega plus the rounding bound.
    pub stable: bool,
}

impl Spectrum {
    /// The spectrum of the square matrix `m` (1/s) acting on slots whose units are `units`:
    /// computed from the similar matrix t* diag(1/units) m diag(units), whose entries are all of
    /// order one, so that the eigenvalues (~1e-6 1/s here) are not lost to rounding of entries
    /// that differ by twelve orders of magnitude (1 and Omega^2).
    pub fn of_scaled(m: &DMatrix<f64>, units: &[f64]) -> Result<Self, StabilityError> {
        if !m.is_square() || units.len() != m.nrows() {
            return Err(StabilityError::Argument(format!(
                "a spectrum needs a square matrix and one unit per row: {} x {} with {} units",
                m.nrows(),
                m.ncols(),
                units.len()
            )));
        }
        let ts = t_star_s();
        let scaled = DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| {
            m[(i, j)] * units[j] / units[i] * ts
        });
        // A double root splits by about the square root of the rounding of the largest entry
        // (fast joint modes make that large): the bound stays in units of Omega, not of the
        // fastest mode, so a slow unstable root beside a stiff hinge is not taken for rounding.
        let bound = STABLE_REAL_PART + (f64::EPSILON * scaled.amax()).sqrt();
        let eigenvalues: Vec<Complex<f64>> = eigenvalues_by_modulus(scaled)?
            .into_iter()
            .map(|e| e / ts)
            .collect();
        let max_real = eigenvalues
            .iter()
            .map(|e| e.re)
            .fold(f64::NEG_INFINITY, f64::max);
        Ok(Spectrum {
            stable: max_real * ts <= bound,
            max_real,
            eigenvalues,
        })
    }
}

/// True for the root's translation slots of x = (q, u): delta and the linear speeds.
pub(super) fn is_translation(root: &FloatingRoot, nq: usize, i: usize) -> bool {
    (i < nq && root.position.contains(&i)) || (i >= nq && root.linear.contains(&(i - nq)))
}

/// The slots of q holding Euler parameters: the root's, then each spherical joint's.
pub(super) fn orientation_sets<
    M,
    const NQ: usize,
    const NU: usize,
    const NB: usize,
    const NA: usize,
>(
    root: &FloatingRoot,
) -> Vec<[usize; 4]>
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    std::iter::once(root.orientation)
        .chain(
            M::JOINTS
                .iter()
                .filter_map(|j| match (j.kind, j.coordinate) {
                    (JointType::Spherical, Some(c)) => Some([c, c + 1, c + 2, c + 3]),
                    _ => None,
                }),
        )
        .collect()
}

/// A natural unit of a slot of z: 1 for a rotation and the joint coordinates (rad, or m), L*
/// for delta (m), 1/t* for the angular and joint speeds, L*/t* for the root's linear speeds.
fn chart_unit(root: &FloatingRoot, nq: usize, slot: ChartSlot) -> f64 {
    let ts = t_star_s();
    match slot {
        ChartSlot::Turn { .. } => 1.0,
        ChartSlot::Slot(i) => match (i < nq, is_translation(root, nq, i)) {
            (true, true) => L_STAR_M,
            (true, false) => 1.0,
            (false, true) => L_STAR_M / ts,
            (false, false) => 1.0 / ts,
        },
    }
}

/// The reference state at rest at a collinear `point` of `model`.
pub fn rest_at(model: &Cr3bp, point: LibrationPoint) -> Result<State, StabilityError> {
    if !point.is_collinear() {
        return Err(StabilityError::NotCollinear(point));
    }
    let r = point.position(model);
    Ok(State::new(r[0], r[1], r[2], 0.0, 0.0, 0.0))
}

/// Linearizes `system` about (q, u) with O at rest at `point` (t = 0). The reference must be
/// natural (no sail acceleration), and (q, u) must be an equilibrium of the attitude and joints
/// there ([`EQUILIBRIUM_TOLERANCE`]), the root's translation held: its rows are left out of the
/// residual as the attitude analysis leaves the translation out (see
/// [`Linearization::attitude`]); with the center of mass at the point the bodies spread about
/// it still feel a net pull beyond the tidal terms (1.5e-17 m/s^2 for the 10 m rods, the
/// octupole term), which is the orbit's concern, not the attitude's.
///
/// An unsprung revolute or prismatic joint whose speed is not zero spins steadily: its
/// coordinate is left out of the residual and of the chart, and the motion must not depend on
/// it (its column of the scaled A, and the scaled A and the rates an eighth and a quarter of a
/// turn on, within [`IGNORABLE_COUPLING`], as for a balanced rotor), else
/// [`StabilityError::NotIgnorable`]; other moving speeds are errors (see `spinning_joints`).
pub fn linearize<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
    system: &CoupledSystem<M, NQ, NU, NB, NA>,
    point: LibrationPoint,
    q: &SVector<f64, NQ>,
    u: &SVector<f64, NU>,
) -> Result<Linearization, StabilityError>
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    let dynamics = system.reference.dynamics();
    if dynamics.forcing != Forcing::None {
        return Err(StabilityError::Argument(
            "the equilibrium needs a natural reference: O rests at the libration point only without a sail".into(),
        ));
    }
    let root = &system.root;
    let sets = orientation_sets::<M, NQ, NU, NB, NA>(root);
    let eps: Vec<[f64; 4]> = sets.iter().map(|o| o.map(|i| q[i])).collect();
    for e in &eps {
        check_unit(e)?;
    }
    let spinning = spinning_joints(system.model(), u)?;
    let reference = rest_at(&dynamics.model, point)?;
    let (qd, ud, jac, _) = system.derivatives_with_jacobian(0.0, &reference, q, u);
    let n = NQ + NU;
    let a = full_jacobian(&jac);
    let mut b = DMatrix::zeros(n, 6 * NB);
    for i in 0..NB {
        b.view_mut((NQ, 6 * i), (NU, 3))
            .copy_from(&jac.udot_force[i]);
        b.view_mut((NQ, 6 * i + 3), (NU, 3))
            .copy_from(&jac.udot_torque[i]);
    }
    let chart = Chart::new(&sets, &eps, n);
    let reduced = &chart.s * &a * &chart.t;
    let units: Vec<f64> = chart
        .slots
        .iter()
        .map(|&z| chart_unit(root, NQ, z))
        .collect();
    // The spinning joints first: a joint the motion depends on would fail the residual too,
    // under a less telling name.
    let x: Vec<f64> = q.iter().chain(u.iter()).copied().collect();
    let scale = row_scales(root, NQ, &a, &x);
    let here = scaled_rates(root, &qd, &ud);
    let rows: Vec<usize> = (0..n)
        .filter(|&r| !is_translation(root, NQ, r) && !spinning.contains(&r))
        .collect();
    for &c in &spinning {
        // The rates and the linearization an eighth and a quarter of a turn on must be those
        // here (a dependence on 2 beta has no slope at beta = 0; a rotor spinning about its axis
        // feels no torque from its imbalance, but its linearization does): each entry of the
        // scaled A against its row's largest (so a stiff hinge elsewhere does not widen the
        // bound), each rate against the larger of its row's scale and the spin's,
        // (beta' t*)^2, the size of a rotor's terms J beta'^2 whose rounding it is.
        let speed = M::JOINTS
            .iter()
            .find(|j| j.coordinate == Some(c))
            .and_then(|j| j.speed)
            .expect("a spinning joint has a speed");
        let spin = (u[speed] * t_star_s()).powi(2);
        let hat = |m: &DMatrix<f64>, r: usize, k: usize| {
            m[(r, k)] * x_unit(root, NQ, k) / x_unit(root, NQ, r) * t_star_s()
        };
        let widest = |r: usize| (0..n).map(|k| hat(&a, r, k).abs()).fold(1.0, nan_max);
        let slope = rows
            .iter()
            .map(|&r| hat(&a, r, c).abs() / widest(r))
            .fold(0.0, nan_max);
        let moved = [std::f64::consts::FRAC_PI_4, std::f64::consts::FRAC_PI_2]
            .iter()
            .map(|shift| {
                let mut p = *q;
                p[c] += shift;
                let (qd, ud, jac, _) = system.derivatives_with_jacobian(0.0, &reference, &p, u);
                let (there, a_there) = (scaled_rates(root, &qd, &ud), full_jacobian(&jac));
                rows.iter()
                    .map(|&r| {
                        let rate = (there[r] - here[r]).abs() / scale[r].max(spin);
                        let entries = (0..n)
                            .filter(|&k| k != c)
                            .map(|k| (hat(&a_there, r, k) - hat(&a, r, k)).abs())
                            .fold(0.0, nan_max)
                            / widest(r);
                        nan_max(rate, entries)
                    })
                    .fold(0.0, nan_max)
            })
            .fold(0.0, nan_max);
        let coupling = nan_max(slope, moved);
        if coupling.is_nan() || coupling > IGNORABLE_COUPLING {
            return Err(StabilityError::NotIgnorable {
                coordinate: M::Q_NAMES[c],
                coupling,
                tolerance: IGNORABLE_COUPLING,
            });
        }
    }
    // Every rate of change but the translation's and the spinning angles', each against its
    // row's own scale (a stiff spring's row rounds at k/I times its coordinate).
    let (slot, residual, tolerance) = rows
        .iter()
        .map(|&r| {
            let name = if r < NQ {
                M::Q_NAMES[r]
            } else {
                M::U_NAMES[r - NQ]
            };
            (name, here[r].abs(), EQUILIBRIUM_TOLERANCE * scale[r])
        })
        // The first NaN, else the worst against its tolerance.
        .fold(("", 0.0_f64, 1.0_f64), |worst, c| {
            if worst.1.is_nan() || c.1 / c.2 <= worst.1 / worst.2 {
                worst
            } else {
                c
            }
        });
    if residual.is_nan() || residual > tolerance {
        return Err(StabilityError::NotEquilibrium {
            slot,
            residual,
            tolerance,
        });
    }
    // z without the spinning joints' angles; its attitude slots are all but the translation's.
    let keep: Vec<usize> = (0..chart.slots.len())
        .filter(|&z| !matches!(chart.slots[z], ChartSlot::Slot(i) if spinning.contains(&i)))
        .collect();
    let attitude_indices = keep
        .iter()
        .enumerate()
        .filter(
            |(_, &z)| !matches!(chart.slots[z], ChartSlot::Slot(i) if is_translation(root, NQ, i)),
        )
        .map(|(k, _)| k)
        .collect();
    Ok(Linearization {
        point,
        q: q.iter().copied().collect(),
        u: u.iter().copied().collect(),
        a,
        b,
        reduced: reduced.select_rows(&keep).select_columns(&keep),
        attitude_indices,
        units: keep.iter().map(|&z| units[z]).collect(),
        spinning,
    })
}

/// The larger of two numbers, NaN if either is.
fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// A = d(q', u')/d(q, u), (NQ + NU) square (SI).
pub(super) fn full_jacobian<const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
    jac: &Jacobian<NQ, NU, NB, NA>,
) -> DMatrix<f64> {
    let n = NQ + NU;
    let mut a = DMatrix::zeros(n, n);
    a.view_mut((0, 0), (NQ, NQ)).copy_from(&jac.qdot_q);
    a.view_mut((0, NQ), (NQ, NU)).copy_from(&jac.qdot_u);
    a.view_mut((NQ, 0), (NU, NQ)).copy_from(&jac.udot_q);
    a.view_mut((NQ, NQ), (NU, NU)).copy_from(&jac.udot_u);
    a
}

/// The unit of slot `i` of x = (q, u) (see [`chart_unit`]).
fn x_unit(root: &FloatingRoot, nq: usize, i: usize) -> f64 {
    chart_unit(root, nq, ChartSlot::Slot(i))
}

/// The rates of change x' = (q', u') in units of their slots per t*: q' over Omega (rad or
/// m), u' over Omega^2.
pub(super) fn scaled_rates<const NQ: usize, const NU: usize>(
    root: &FloatingRoot,
    qd: &SVector<f64, NQ>,
    ud: &SVector<f64, NU>,
) -> Vec<f64> {
    qd.iter()
        .chain(ud.iter())
        .enumerate()
        .map(|(r, x)| x * t_star_s() / x_unit(root, NQ, r))
        .collect()
}

/// Each row's scale for its rounding: the size of its terms, sum over c of |A^_rc x^_c| with
/// A^ = t* diag(1/units) A diag(units) and x^ = x / units the state in its units (at least 1).
/// A stiff spring's terms k (q - rest) / I, and its reaction on the bus, are large beside
/// their difference, as is a fast wheel's gyroscopic term; a residual within
/// `EQUILIBRIUM_TOLERANCE` of the row's scale is then rounding, or a coordinate within about
/// 1e-9 rad (or m) of its rest. A controller's gain at its target (a zero error) adds nothing.
pub(super) fn row_scales(root: &FloatingRoot, nq: usize, a: &DMatrix<f64>, x: &[f64]) -> Vec<f64> {
    (0..a.nrows())
        .map(|r| {
            let terms: f64 = (0..a.ncols())
                .map(|c| (a[(r, c)] / x_unit(root, nq, r) * x[c]).abs())
                .sum();
            (terms * t_star_s()).max(1.0)
        })
        .collect()
}

/// The coordinates (indices into q) of the revolute and prismatic joints whose speed in `u`
/// is not zero; any other speed not zero (the root's angular ones, a spherical joint's; the
/// root's linear speeds are inertial and free) is [`StabilityError::NotAtRest`], and a sprung
/// joint's is [`StabilityError::SprungSpin`]: only an unsprung single-axis joint can turn
/// steadily at a rest.
pub(super) fn spinning_joints<
    M,
    const NQ: usize,
    const NU: usize,
    const NB: usize,
    const NA: usize,
>(
    model: &M,
    u: &SVector<f64, NU>,
) -> Result<Vec<usize>, StabilityError>
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    let single_axis = |s: usize| {
        M::JOINTS.iter().find(|j| {
            matches!(
                j.kind,
                JointType::Revolute { .. } | JointType::Prismatic { .. }
            ) && j.speed == Some(s)
        })
    };
    // The root's linear speeds are inertial (d^n/dt r^{B*/O}): at rest in `a` they are
    // Omega x r^{B*/O}, not zero, unless B* is at O.
    let linear = M::FLOATING_ROOT.map_or([usize::MAX; 3], |r| r.linear);
    let mut spinning = Vec::new();
    for (s, &x) in u
        .iter()
        .enumerate()
        .filter(|(s, x)| **x != 0.0 && !linear.contains(s))
    {
        match single_axis(s).and_then(|j| j.coordinate) {
            Some(c) if model.joint_springs()[c] != 0.0 => {
                return Err(StabilityError::SprungSpin {
                    coordinate: M::Q_NAMES[c],
                    stiffness: model.joint_springs()[c],
                })
            }
            Some(c) => spinning.push(c),
            None => {
                return Err(StabilityError::NotAtRest {
                    speed: M::U_NAMES[s],
                    value: x,
                })
            }
        }
    }
    Ok(spinning)
}

impl Linearization {
    /// The attitude block of [`Self::reduced`] (rows and columns [`Self::attitude_indices`]).
    pub fn attitude(&self) -> DMatrix<f64> {
        self.reduced
            .select_rows(&self.attitude_indices)
            .select_columns(&self.attitude_indices)
    }

    /// The units of the attitude block's slots.
    pub fn attitude_units(&self) -> Vec<f64> {
        self.attitude_indices
            .iter()
            .map(|&i| self.units[i])
            .collect()
    }

    /// The attitude block's spectrum.
    pub fn attitude_spectrum(&self) -> Result<Spectrum, StabilityError> {
        Spectrum::of_scaled(&self.attitude(), &self.attitude_units())
    }

    /// The spectrum of the whole reduced linearization (attitude and translation).
    pub fn spectrum(&self) -> Result<Spectrum, StabilityError> {
        Spectrum::of_scaled(&self.reduced, &self.units)
    }
}
