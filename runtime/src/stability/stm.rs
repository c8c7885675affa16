//! The coupled state-transition matrix: the variational equations of the whole coupled state,
//! integrated with the trajectory, and the monodromy matrix over a reference period.
//!
//! The coupled state y (NX components) is that of [`crate::coupled`]: the reference state
//! (6, nondimensional, rotating frame) when it is integrated alongside, then q and u (SI). Time
//! is in seconds. Its Jacobian A(t, y) = dy'/dy is assembled from
//! [`CoupledSystem::derivatives_with_jacobian`] (the generated Jacobian with the loads' Jacobian
//! chained through it, and du'/d(reference)) and, for the reference rows, the CR3BP Jacobian
//! divided by t* (s' = f(t/t*, s)/t*). Phi(t, t0) = dy(t)/dy(t0) obeys Phi' = A Phi, Phi(t0) = 1.
//!
//! Packed layout (NP = NX (NX + 1) components; stable Rust cannot write that as a const
//! expression, so NP is a second parameter checked at run time): y, then Phi column-major.

use nalgebra::linalg::balancing::balance_parlett_reinsch;
use nalgebra::{Complex, DMatrix, SMatrix, SVector, Schur};

use super::error::StabilityError;
use crate::constants::t_star_s;
use crate::coupled::{CoupledSystem, CoupledTolerances, ReferenceSource};
use crate::integrate::{Dop853, Options, Plain, Stepper, Tolerance, Tolerances};
use crate::model::KaneModel;

/// Step budget of one state-transition propagation.
const MAX_STEPS: usize = 1_000_000;

/// The coupled state and its state-transition matrix at the end of a propagation.
#[derive(Clone, Debug, PartialEq)]
pub struct StmSolution<const NX: usize> {
    /// End time (s).
    pub t: f64,
    /// The coupled state at `t`.
    pub y: SVector<f64, NX>,
    /// Phi(t, t0) = dy(t)/dy(t0), in the units of the state's slots.
    pub stm: SMatrix<f64, NX, NX>,
    /// Accepted steps.
    pub steps: usize,
}

/// A monodromy matrix and its eigenvalues.
#[derive(Clone, Debug, PartialEq)]
pub struct Monodromy<const NX: usize> {
    /// The state-transition matrix over the period, with the end state.
    pub solution: StmSolution<NX>,
    /// Eigenvalues of the monodromy, sorted by decreasing modulus.
    pub eigenvalues: Vec<Complex<f64>>,
}

/// Checks that NP = NX (NX + 1).
fn check_packed<const NX: usize, const NP: usize>() -> Result<(), StabilityError> {
    if NP == NX * (NX + 1) {
        Ok(())
    } else {
        Err(StabilityError::PackedLayout {
            state: NX,
            expected: NX * (NX + 1),
            found: NP,
        })
    }
}

/// y' and A = dy'/dy of the coupled state at time `t` (s).
pub fn coupled_jacobian<
    M: KaneModel<NQ, NU, NB>,
    const NQ: usize,
    const NU: usize,
    const NB: usize,
    const NX: usize,
>(
    system: &CoupledSystem<M, NQ, NU, NB>,
    t: f64,
    y: &SVector<f64, NX>,
) -> Result<(SVector<f64, NX>, SMatrix<f64, NX, NX>), StabilityError> {
    let r = system.reference_slots::<NX>()?;
    let (reference, q, u) = system.split(t, y)?;
    let (qd, ud, jac, ud_reference) = system.derivatives_with_jacobian(t, &reference, &q, &u);
    let mut f = SVector::<f64, NX>::zeros();
    let mut a = SMatrix::<f64, NX, NX>::zeros();
    if let ReferenceSource::Integrated(dynamics) = &system.reference {
        let ts = t_star_s();
        f.fixed_rows_mut::<6>(0)
            .copy_from(&(dynamics.rhs(t / ts, &reference) / ts));
        a.fixed_view_mut::<6, 6>(0, 0)
            .copy_from(&(dynamics.model.jacobian(&reference) / ts));
        a.fixed_view_mut::<NU, 6>(r + NQ, 0)
            .copy_from(&ud_reference);
    }
    f.fixed_rows_mut::<NQ>(r).copy_from(&qd);
    f.fixed_rows_mut::<NU>(r + NQ).copy_from(&ud);
    a.fixed_view_mut::<NQ, NQ>(r, r).copy_from(&jac.qdot_q);
    a.fixed_view_mut::<NQ, NU>(r, r + NQ).copy_from(&jac.qdot_u);
    a.fixed_view_mut::<NU, NQ>(r + NQ, r).copy_from(&jac.udot_q);
    a.fixed_view_mut::<NU, NU>(r + NQ, r + NQ)
        .copy_from(&jac.udot_u);
    Ok((f, a))
}

/// Derivative of the packed state and STM at `t` (s): y' and Phi' = A Phi. A state the coupled
/// system cannot evaluate (a stored reference that does not cover `t`) gives NaN, which the
/// integrator reports as a failure.
fn packed_rhs<
    M: KaneModel<NQ, NU, NB>,
    const NQ: usize,
    const NU: usize,
    const NB: usize,
    const NX: usize,
    const NP: usize,
>(
    system: &CoupledSystem<M, NQ, NU, NB>,
    t: f64,
    p: &SVector<f64, NP>,
) -> SVector<f64, NP> {
    let y = p.fixed_rows::<NX>(0).into_owned();
    let Ok((f, a)) = coupled_jacobian(system, t, &y) else {
        return SVector::from_element(f64::NAN);
    };
    let phi = SMatrix::<f64, NX, NX>::from_column_slice(&p.as_slice()[NX..]);
    let mut out = SVector::<f64, NP>::zeros();
    out.fixed_rows_mut::<NX>(0).copy_from(&f);
    out.as_mut_slice()[NX..].copy_from_slice((a * phi).as_slice());
    out
}

/// Tolerances of the packed propagation: the state's from `tol`, and for Phi_ij the absolute
/// tolerance rtol atol_i / atol_j, so that Phi is controlled to the relative tolerance in the
/// units the state's own tolerances define (Phi_ij maps a change of slot j to one of slot i).
fn packed_tolerances<const NQ: usize, const NU: usize, const NX: usize, const NP: usize>(
    tol: &CoupledTolerances,
    root: &crate::model::FloatingRoot,
) -> Tolerances<NP> {
    let state = tol.per_component::<NQ, NU, NX>(root);
    let atol_state: SVector<f64, NX> = SVector::from_fn(|i, _| state.atol.get(i));
    let mut atol = SVector::<f64, NP>::zeros();
    atol.fixed_rows_mut::<NX>(0).copy_from(&atol_state);
    for j in 0..NX {
        for i in 0..NX {
            atol[NX + j * NX + i] = tol.rtol * atol_state[i] / atol_state[j];
        }
    }
    Tolerances {
        rtol: Tolerance::Scalar(tol.rtol),
        atol: Tolerance::PerComponent(atol),
    }
}

/// Propagates the coupled state `y0` from `t0` to `t1` (s) with its state-transition matrix
/// (DOP853; error control on the state and on Phi, see the module).
pub fn propagate<
    M: KaneModel<NQ, NU, NB>,
    const NQ: usize,
    const NU: usize,
    const NB: usize,
    const NX: usize,
    const NP: usize,
>(
    system: &CoupledSystem<M, NQ, NU, NB>,
    t0: f64,
    y0: &SVector<f64, NX>,
    t1: f64,
    tol: &CoupledTolerances,
) -> Result<StmSolution<NX>, StabilityError> {
    check_packed::<NX, NP>()?;
    system.reference_slots::<NX>()?;
    let mut p0 = SVector::<f64, NP>::zeros();
    p0.fixed_rows_mut::<NX>(0).copy_from(y0);
    for i in 0..NX {
        p0[NX + i * NX + i] = 1.0;
    }
    let mut opts = Options::new(tol.rtol, 0.0).max_steps(MAX_STEPS);
    opts.tol = packed_tolerances::<NQ, NU, NX, NP>(tol, &system.root);
    let rhs =
        Plain::new(|t, p: &SVector<f64, NP>| packed_rhs::<M, NQ, NU, NB, NX, NP>(system, t, p));
    let mut stepper = Stepper::new(Dop853::default(), rhs, t0, p0, t1, &opts)?;
    while stepper.step()? {}
    let p = stepper.y();
    Ok(StmSolution {
        t: stepper.t(),
        y: p.fixed_rows::<NX>(0).into_owned(),
        stm: SMatrix::from_column_slice(&p.as_slice()[NX..]),
        steps: stepper.stats().accepted,
    })
}

/// Diagonal shifts tried, in units of the largest entry.
const SHIFTS: [f64; 4] = [1.0, -1.0, 0.618_033_988_749_895, std::f64::consts::E];

/// Iterations of the Schur decomposition per row of the matrix before it is given up.
const SCHUR_ITERATIONS_PER_ROW: usize = 200;

/// Eigenvalues of a square matrix, sorted by decreasing modulus.
///
/// The matrix is balanced first (Parlett-Reinsch diagonal similarity, so that a matrix whose
/// slots have units twelve orders of magnitude apart keeps its small eigenvalues). Then from the
/// real Schur form of m + s 1 with s = max |m_ij|, less s: nalgebra deflates a
/// subdiagonal entry only when it is small relative to its two diagonal neighbours, which never
/// happens where they are exactly zero (as in x' = A x with A = [[0, 1], [-k, 0]] blocks, whose
/// Schur iteration then runs forever); the shift makes every diagonal of order |m| and costs an
/// absolute error of order eps |m|, the eigenvalues' own conditioning. The iteration is bounded;
/// if every shift cycles on the balanced matrix, the matrix as given is tried the same way.
pub fn eigenvalues_by_modulus(m: DMatrix<f64>) -> Result<Vec<Complex<f64>>, StabilityError> {
    let n = m.nrows();
    if n == 0 || m.iter().any(|v| !v.is_finite()) {
        return Err(StabilityError::Eigenvalues(n));
    }
    let mut balanced = m.clone();
    balance_parlett_reinsch(&mut balanced);
    // nalgebra's Francis iteration has no exceptional shifts, so an unlucky matrix can cycle;
    // another diagonal shift changes the iteration and is tried before giving up, and then the
    // matrix as it came (balancing made the iteration cycle on the linearization about a rest
    // of the gimballed payload, which it solves as given). Unbalanced, eigenvalues small
    // beside the largest entry are less accurate: the balanced matrix is always tried first.
    let mut e = [balanced, m]
        .iter()
        .flat_map(|m| SHIFTS.iter().map(move |&c| (m, c * m.amax())))
        .find_map(|(m, shift)| {
            let shifted = m + DMatrix::identity(n, n) * shift;
            Schur::try_new(shifted, f64::EPSILON, SCHUR_ITERATIONS_PER_ROW * n).map(|schur| {
                schur
                    .complex_eigenvalues()
                    .iter()
                    .map(|z| z - shift)
                    .collect::<Vec<Complex<f64>>>()
            })
        })
        .ok_or(StabilityError::Eigenvalues(n))?;
    e.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    Ok(e)
}

/// The monodromy matrix of the coupled state `y0` at t = 0 over `period` (s): Phi(period, 0)
/// and its eigenvalues. About an integrated periodic reference, its reference block is the
/// reference orbit's own monodromy, and the attitude multipliers are among its eigenvalues
/// (the reference and the translation do not feel the attitude of a rigid body, so the matrix
/// is block triangular).
pub fn monodromy<
    M: KaneModel<NQ, NU, NB>,
    const NQ: usize,
    const NU: usize,
    const NB: usize,
    const NX: usize,
    const NP: usize,
>(
    system: &CoupledSystem<M, NQ, NU, NB>,
    y0: &SVector<f64, NX>,
    period: f64,
    tol: &CoupledTolerances,
) -> Result<Monodromy<NX>, StabilityError> {
    if !(period.is_finite() && period > 0.0) {
        return Err(StabilityError::Argument(format!(
            "the period must be positive and finite, not {period} s"
        )));
    }
    let solution = propagate::<M, NQ, NU, NB, NX, NP>(system, 0.0, y0, period, tol)?;
    let eigenvalues =
        eigenvalues_by_modulus(DMatrix::from_column_slice(NX, NX, solution.stm.as_slice()))?;
    Ok(Monodromy {
        solution,
        eigenvalues,
    })
}
