//! Errors of the stability analyses.

use crate::coupled::CoupledError;
use crate::cr3bp::{LibrationPoint, OrbitError};
use crate::integrate::IntegrateError;

/// Why a state-transition matrix, a linearization or a periodic solution could not be computed.
#[derive(Debug, thiserror::Error)]
pub enum StabilityError {
    /// The packed length of a state-transition propagation is not NX (NX + 1).
    #[error("a state-transition propagation of a {state}-component state needs {expected} packed components, not {found}")]
    PackedLayout {
        /// Components of the coupled state NX.
        state: usize,
        /// NX (NX + 1).
        expected: usize,
        /// The packed length given.
        found: usize,
    },
    /// The coupled system rejected the state.
    #[error(transparent)]
    Coupled(#[from] CoupledError),
    /// A propagation failed.
    #[error("propagation failed: {0}")]
    Integrate(#[from] IntegrateError),
    /// A reference orbit or family could not be built.
    #[error(transparent)]
    Orbit(#[from] OrbitError),
    /// Equilibria at rest in the rotating frame exist only at the collinear points here.
    #[error("{0} is not a collinear libration point: equilibria with the body at rest in the rotating frame are computed at L1, L2 and L3")]
    NotCollinear(LibrationPoint),
    /// The state is not an equilibrium: its derivative is not zero.
    #[error("the state is not an equilibrium: its rate of change farthest from rest is {slot}' = {residual:e} (q' in units of Omega, u' of Omega^2), more than {tolerance:e}")]
    NotEquilibrium {
        /// The coordinate or speed that changes most.
        slot: &'static str,
        /// Its |q'| / Omega or |u'| / Omega^2.
        residual: f64,
        /// The accepted bound.
        tolerance: f64,
    },
    /// A speed other than a single-axis joint's is not zero: no rest.
    #[error("speed `{speed}` is {value:e}, not 0: at a rest only a revolute or prismatic joint may turn (steadily, when the motion does not depend on its angle)")]
    NotAtRest {
        /// The speed's name.
        speed: &'static str,
        /// Its value (SI).
        value: f64,
    },
    /// A joint given a speed at the rest has a spring: it cannot turn steadily.
    #[error("joint coordinate `{coordinate}` has a speed at the rest, but a spring ({stiffness:e} per rad or m) pulls it back: a sprung joint cannot turn steadily; give its speed 0")]
    SprungSpin {
        /// The coordinate's name.
        coordinate: &'static str,
        /// The spring's stiffness (N m/rad or N/m).
        stiffness: f64,
    },
    /// A joint spins at the equilibrium (its speed is not zero), but the motion depends on its
    /// coordinate, so no steady spin about it is an equilibrium.
    #[error("joint coordinate `{coordinate}` turns at the equilibrium (its speed is not 0), but the motion depends on it (scaled coupling {coupling:e}, more than {tolerance:e}): only a joint the motion does not feel, such as a balanced rotor, can spin steadily")]
    NotIgnorable {
        /// The coordinate's name.
        coordinate: &'static str,
        /// Largest entry of its column of t* diag(1/units) A diag(units).
        coupling: f64,
        /// The accepted bound.
        tolerance: f64,
    },
    /// The Euler parameters of a state are not a unit quaternion.
    #[error("the Euler parameters {0:?} are not of unit norm (| |eps| - 1 | > 1e-9)")]
    NotUnit([f64; 4]),
    /// Inertia ratios outside the physical square |k| < 1.
    #[error("inertia ratios k1 = {k1}, k2 = {k2} are outside the physical range: both must lie in (-1, 1)")]
    InertiaRatios {
        /// k1 = (I3 - I2) / I1.
        k1: f64,
        /// k2 = (I3 - I1) / I2.
        k2: f64,
    },
    /// Newton's method on the periodicity conditions did not converge.
    #[error("the periodic attitude solution did not converge after {iterations} Newton iterations (scaled residual {residual:e})")]
    NoConvergence {
        /// Iterations taken.
        iterations: usize,
        /// Largest scaled residual reached.
        residual: f64,
    },
    /// Newton's method found no rest (attitude and joints) near the start.
    #[error("no rest found from the given attitude and joints: after {iterations} Newton steps the largest angular or joint acceleration is still {residual:e} (in units of Omega^2 per rad or m, over its row's scale). Either no rest is near (a controller holding an attitude against the gravity gradient with wheels or motors, for one, spins them up) or the start is too far from one")]
    NoRest {
        /// Newton steps taken.
        iterations: usize,
        /// The largest |u'| / Omega^2 of the attitude and joints reached, over its row's scale.
        residual: f64,
    },
    /// A Newton step's linear system was singular (a Floquet multiplier at 1).
    #[error("singular periodicity Jacobian: a Floquet multiplier is at 1")]
    Singular,
    /// The eigenvalue iteration did not converge, or the matrix is empty or not finite.
    #[error("the eigenvalues of a {0} x {0} matrix could not be computed (not finite, or the Schur iteration did not converge)")]
    Eigenvalues(usize),
    /// Bad argument.
    #[error("{0}")]
    Argument(String),
}
