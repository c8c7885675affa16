//! Local charts of states that hold Euler parameters: each set of four replaced by the small
//! rotation theta of its frame about the frame's own axes, eps = eps0 (x) (theta/2, 1)
//! (Hamilton product, scalar last), which removes the zero eigenvalue along |eps| that the
//! four coordinates of three degrees of freedom leave in a linearization.

use nalgebra::{DMatrix, Matrix3, Matrix4x3, Vector3};

use super::error::StabilityError;

/// The 4 x 3 matrix E(eps) with d eps = E theta for a small rotation theta about the body axes:
/// eps (x) (theta/2, 1) = eps + E theta; E^T E = 1/4 for unit eps.
pub fn chart_basis(eps: &[f64; 4]) -> Matrix4x3<f64> {
    let v = Vector3::new(eps[0], eps[1], eps[2]);
    let top = (Matrix3::identity() * eps[3] + v.cross_matrix()) * 0.5;
    let mut e = Matrix4x3::zeros();
    e.fixed_view_mut::<3, 3>(0, 0).copy_from(&top);
    e.fixed_view_mut::<1, 3>(3, 0)
        .copy_from(&(-v.transpose() * 0.5));
    e
}

/// eps (x) (theta/2, 1) to first order, normalised: `eps` turned by the small rotation theta
/// (rad) about its frame's own axes.
pub fn turned(eps: &[f64; 4], theta: &[f64]) -> [f64; 4] {
    let e = chart_basis(eps);
    let mut out = *eps;
    for (r, o) in out.iter_mut().enumerate() {
        *o += (0..3).map(|k| e[(r, k)] * theta[k]).sum::<f64>();
    }
    crate::attitude::normalized_euler_parameters(&out)
}

/// Checks | |eps| - 1 | <= 1e-9.
pub fn check_unit(eps: &[f64; 4]) -> Result<(), StabilityError> {
    let n = eps.iter().map(|x| x * x).sum::<f64>().sqrt();
    if (n - 1.0).abs() <= 1e-9 {
        Ok(())
    } else {
        Err(StabilityError::NotUnit(*eps))
    }
}

/// One slot of a chart's z.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ChartSlot {
    /// Component `axis` (0-based) of the small rotation of Euler-parameter set `set`.
    Turn {
        /// Index of the set in the chart's sets.
        set: usize,
        /// 0, 1 or 2.
        axis: usize,
    },
    /// Slot `i` of x, unchanged.
    Slot(usize),
}

/// The chart of a state x about a point x0: x - x0 = T z and z = S (x - x0) for small changes,
/// S T = 1.
#[derive(Clone, Debug, PartialEq)]
pub struct Chart {
    /// What each slot of z is: the first set's rotation, then the slots of x in order, each
    /// other set's rotation in place of its four Euler parameters.
    pub slots: Vec<ChartSlot>,
    /// x = T z, n x (n - sets).
    pub t: DMatrix<f64>,
    /// z = S x, (n - sets) x n.
    pub s: DMatrix<f64>,
}

impl Chart {
    /// The chart of a state x of `n` slots about Euler parameters `eps[k]` at the slots
    /// `sets[k]` of x.
    pub fn new(sets: &[[usize; 4]], eps: &[[f64; 4]], n: usize) -> Chart {
        let turns = |set: usize| (0..3).map(move |axis| ChartSlot::Turn { set, axis });
        let first = sets.first().map(|_| 0);
        let slots: Vec<ChartSlot> = first
            .into_iter()
            .flat_map(turns)
            .chain((0..n).flat_map(|i| {
                match sets.iter().position(|s| s.contains(&i)) {
                    None => vec![ChartSlot::Slot(i)],
                    // Another set's rotation where its first Euler parameter was.
                    Some(k) if k > 0 && sets[k][0] == i => turns(k).collect(),
                    Some(_) => vec![],
                }
            }))
            .collect();
        let bases: Vec<Matrix4x3<f64>> = eps.iter().map(chart_basis).collect();
        let mut t = DMatrix::zeros(n, slots.len());
        let mut s = DMatrix::zeros(slots.len(), n);
        for (z, slot) in slots.iter().enumerate() {
            match *slot {
                ChartSlot::Turn { set, axis } => {
                    for (r, &i) in sets[set].iter().enumerate() {
                        t[(i, z)] = bases[set][(r, axis)];
                        s[(z, i)] = 4.0 * bases[set][(r, axis)];
                    }
                }
                ChartSlot::Slot(i) => {
                    t[(i, z)] = 1.0;
                    s[(z, i)] = 1.0;
                }
            }
        }
        Chart { slots, t, s }
    }

    /// The index in z of slot `i` of x, if it is kept as it is.
    pub fn position(&self, i: usize) -> Option<usize> {
        self.slots.iter().position(|s| *s == ChartSlot::Slot(i))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_maps_invert_each_other_with_two_sets() {
        let e0 = crate::attitude::normalized_euler_parameters(&[0.1, -0.2, 0.3, 0.9]);
        let e1 = crate::attitude::normalized_euler_parameters(&[-0.4, 0.1, 0.2, 0.8]);
        let chart = Chart::new(&[[0, 1, 2, 3], [5, 6, 7, 8]], &[e0, e1], 11);
        assert_eq!(chart.slots.len(), 9);
        assert_eq!(chart.slots[4], ChartSlot::Turn { set: 1, axis: 0 });
        assert_eq!(chart.position(4), Some(3));
        assert_eq!(chart.position(9), Some(7));
        let st = &chart.s * &chart.t;
        assert!((st - DMatrix::<f64>::identity(9, 9)).amax() < 1e-15);
        // T's rotation columns are the tangents of `turned`.
        let h = 1e-7;
        let moved = turned(&e1, &[0.0, h, 0.0]);
        for (r, &i) in [5, 6, 7, 8].iter().enumerate() {
            let tangent = (moved[r] - e1[r]) / h;
            assert!((tangent - chart.t[(i, 5)]).abs() < 1e-6, "{r}");
        }
    }
}
