//! Vectors and dyadics in named frames.
//!
//! A vector is three component expressions in one frame. Frames form a tree; each frame stores
//! its orientation relative to its parent as a [`Rotation`] `C_parent_child`, meaning
//! `[v]_parent = C_parent_child [v]_child` (docs/MODEL.md §2-3). Simple rotations about a body
//! axis are applied with four multiplications, not a full 3x3 product.

use crate::expr::{Graph, Id};

/// Three components, in the frame the caller keeps track of.
pub type Vec3 = [Id; 3];
/// A 3x3 matrix, row-major: `m[row][column]`.
pub type Mat3 = [[Id; 3]; 3];

/// Component-wise vector algebra on the graph.
impl Graph {
    /// The zero vector `[0, 0, 0]`.
    pub fn vec_zero(&mut self) -> Vec3 {
        let z = self.zero();
        [z, z, z]
    }

    /// The unit vector along `axis` (0-based).
    pub fn unit(&mut self, axis: usize) -> Vec3 {
        let mut v = self.vec_zero();
        v[axis] = self.one();
        v
    }

    /// `a + b`, component by component (both in the same frame).
    pub fn vadd(&mut self, a: Vec3, b: Vec3) -> Vec3 {
        [
            self.add(a[0], b[0]),
            self.add(a[1], b[1]),
            self.add(a[2], b[2]),
        ]
    }

    /// `a - b`, component by component (both in the same frame).
    pub fn vsub(&mut self, a: Vec3, b: Vec3) -> Vec3 {
        [
            self.sub(a[0], b[0]),
            self.sub(a[1], b[1]),
            self.sub(a[2], b[2]),
        ]
    }

    /// `s * a` for a scalar expression `s`.
    pub fn vscale(&mut self, s: Id, a: Vec3) -> Vec3 {
        [self.mul(s, a[0]), self.mul(s, a[1]), self.mul(s, a[2])]
    }

    /// The scalar product `a . b` of components in the same frame.
    pub fn dot(&mut self, a: Vec3, b: Vec3) -> Id {
        let p = [
            self.mul(a[0], b[0]),
            self.mul(a[1], b[1]),
            self.mul(a[2], b[2]),
        ];
        self.sum(&p)
    }

    /// The cross product `a x b` of components in the same (right-handed) frame.
    pub fn cross(&mut self, a: Vec3, b: Vec3) -> Vec3 {
        let c = |g: &mut Graph, i: usize, j: usize| {
            let x = g.mul(a[i], b[j]);
            let y = g.mul(a[j], b[i]);
            g.sub(x, y)
        };
        [c(self, 1, 2), c(self, 2, 0), c(self, 0, 1)]
    }

    /// `m v`.
    pub fn mat_vec(&mut self, m: &Mat3, v: Vec3) -> Vec3 {
        [self.dot(m[0], v), self.dot(m[1], v), self.dot(m[2], v)]
    }

    /// `m^T v`.
    pub fn mat_t_vec(&mut self, m: &Mat3, v: Vec3) -> Vec3 {
        let t = transpose(m);
        self.mat_vec(&t, v)
    }

    /// The matrix product `a b`.
    pub fn mat_mul(&mut self, a: &Mat3, b: &Mat3) -> Mat3 {
        let bt = transpose(b);
        let mut out = *a;
        for (row, a_row) in out.iter_mut().zip(a) {
            for (x, b_col) in row.iter_mut().zip(&bt) {
                *x = self.dot(*a_row, *b_col);
            }
        }
        out
    }
}

/// The transpose `m^T`; for a direction-cosine matrix `C_ab` this is its inverse `C_ba`.
pub fn transpose(m: &Mat3) -> Mat3 {
    [
        [m[0][0], m[1][0], m[2][0]],
        [m[0][1], m[1][1], m[2][1]],
        [m[0][2], m[1][2], m[2][2]],
    ]
}

/// Orientation of a frame relative to its parent, `C_parent_child`.
#[derive(Clone, Debug)]
pub enum Rotation {
    /// The frame is parallel to its parent's (`C = 1`): the root frame `a`, a fixed root body's
    /// frame, and the child frames of prismatic and weld joints.
    Identity,
    /// A simple rotation by an angle about axis `axis` (0-based) shared by both frames,
    /// given by the angle's cosine and sine: `C = R_axis(angle)` of docs/MODEL.md §3.
    Axis {
        /// The rotation axis, 0-based (0, 1, 2 for axes 1, 2, 3).
        axis: usize,
        /// The cosine of the rotation angle.
        cos: Id,
        /// The sine of the rotation angle.
        sin: Id,
    },
    /// The rotation given by Euler parameters `(e1, e2, e3, e4)`, `e4` the scalar part, used
    /// as given (not normalised), turning a vector by the quaternion product: `C v = v + e4 t +
    /// e x t` with `t = 2 e x v` (and `C^T v = v - e4 t + e x t`), algebraically the matrix of
    /// [`Rotation::euler_parameters`] (whose diagonal `1 - 2 (e_j^2 + e_k^2)` is what the
    /// product expands to) in cross products, which four-lane code computes by permutations
    /// ([`crate::lanes`]). A vector along one axis is turned by the matrix's row or column, and
    /// [`FrameTree::dcm`] uses the matrix.
    Quaternion([Id; 4]),
    /// A general direction-cosine matrix.
    Matrix(Mat3),
}

impl Rotation {
    /// A simple rotation by `angle` about `axis` (0-based).
    pub fn about_axis(g: &mut Graph, axis: usize, angle: Id) -> Rotation {
        Rotation::Axis {
            axis,
            cos: g.cos(angle),
            sin: g.sin(angle),
        }
    }

    /// A rotation by `angle` about the unit vector `n` (the same components in both frames),
    /// right-handed: `C = cos(angle) 1 + (1 - cos(angle)) n n^T + sin(angle) [n x]`.
    pub fn about_vector(g: &mut Graph, n: Vec3, angle: Id) -> Rotation {
        let (c, s) = (g.cos(angle), g.sin(angle));
        let one = g.one();
        let versine = g.sub(one, c);
        let zero = g.zero();
        let skew = [[zero, n[2], n[1]], [n[2], zero, n[0]], [n[1], n[0], zero]];
        // Signs of [n x]: [[0, -n3, n2], [n3, 0, -n1], [-n2, n1, 0]].
        let sign = [[0, -1, 1], [1, 0, -1], [-1, 1, 0]];
        let mut m = [[zero; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                let nn = g.mul(n[i], n[j]);
                let mut parts = vec![g.mul(versine, nn)];
                if i == j {
                    parts.push(c);
                } else {
                    let sk = g.mul(s, skew[i][j]);
                    parts.push(g.scale(sk, crate::expr::Rational::integer(sign[i][j])));
                }
                m[i][j] = g.sum(&parts);
            }
        }
        Rotation::Matrix(m)
    }

    /// The direction cosines `C_ab` of docs/MODEL.md §3 from Euler parameters `(e1, e2, e3, e4)`,
    /// `e4` the scalar part, used as given (not normalised).
    pub fn euler_parameters(g: &mut Graph, e: [Id; 4]) -> Rotation {
        let [e1, e2, e3, e4] = e;
        let one = g.one();
        let two = crate::expr::Rational::integer(2);
        let sq = |g: &mut Graph, a: Id, b: Id| {
            let a2 = g.square(a);
            let b2 = g.square(b);
            let s = g.add(a2, b2);
            let s2 = g.scale(s, two.neg());
            g.add(one, s2)
        };
        let d11 = sq(g, e2, e3);
        let d22 = sq(g, e3, e1);
        let d33 = sq(g, e1, e2);
        // 2 (a b + sign c d)
        let pair = |g: &mut Graph, a: Id, b: Id, c: Id, d: Id, sign: i128| {
            let x = g.mul(a, b);
            let y = g.mul(c, d);
            g.linear_combination(&[(x, two), (y, two.mul(crate::expr::Rational::integer(sign)))])
        };
        let d12 = pair(g, e1, e2, e3, e4, -1);
        let d13 = pair(g, e3, e1, e2, e4, 1);
        let d21 = pair(g, e1, e2, e3, e4, 1);
        let d23 = pair(g, e2, e3, e1, e4, -1);
        let d31 = pair(g, e3, e1, e2, e4, -1);
        let d32 = pair(g, e2, e3, e1, e4, 1);
        Rotation::Matrix([[d11, d12, d13], [d21, d22, d23], [d31, d32, d33]])
    }

    /// `[v]_parent = C [v]_child`.
    pub fn to_parent(&self, g: &mut Graph, v: Vec3) -> Vec3 {
        self.turn(g, v, false, false)
    }

    /// `[v]_child = C^T [v]_parent`.
    pub fn to_child(&self, g: &mut Graph, v: Vec3) -> Vec3 {
        self.turn(g, v, true, false)
    }

    /// `C v` (`C^T v` if `transpose`), a quaternion rotation by its matrix if `by_matrix`.
    fn turn(&self, g: &mut Graph, v: Vec3, transpose: bool, by_matrix: bool) -> Vec3 {
        match self {
            Rotation::Identity => v,
            Rotation::Axis { axis, cos, sin } => rotate_about(g, *axis, *cos, *sin, v, transpose),
            Rotation::Quaternion(e) if by_matrix || along_one_axis(g, v) => {
                let m = Rotation::euler_parameters(g, *e);
                m.turn(g, v, transpose, false)
            }
            Rotation::Quaternion(e) => quaternion_rotate(g, *e, v, transpose),
            Rotation::Matrix(m) if transpose => g.mat_t_vec(m, v),
            Rotation::Matrix(m) => g.mat_vec(m, v),
        }
    }

    /// The matrix `C_parent_child`.
    pub fn matrix(&self, g: &mut Graph) -> Mat3 {
        let mut cols = [g.vec_zero(); 3];
        for (k, col) in cols.iter_mut().enumerate() {
            let e = g.unit(k);
            *col = self.to_parent(g, e);
        }
        transpose(&cols)
    }
}

/// Whether at most one component of `v` is nonzero (a unit vector, `Omega a3`).
fn along_one_axis(g: &mut Graph, v: Vec3) -> bool {
    let zero = g.zero();
    v.iter().filter(|&&x| x != zero).count() <= 1
}

/// `C v` (or `C^T v`) for the Euler parameters `e`: `v + s t + e x t`, `t = 2 e x v`, with
/// `s = e4` (or `-e4`).
fn quaternion_rotate(g: &mut Graph, e: [Id; 4], v: Vec3, transpose: bool) -> Vec3 {
    let axis = [e[0], e[1], e[2]];
    let ev = g.cross(axis, v);
    let t = ev.map(|x| g.scale(x, crate::expr::Rational::integer(2)));
    let s = if transpose { g.neg(e[3]) } else { e[3] };
    let st = g.vscale(s, t);
    let et = g.cross(axis, t);
    let turned = g.vadd(st, et);
    g.vadd(v, turned)
}

/// `R_axis(angle) v` (or its transpose), with `R1, R2, R3` as in docs/MODEL.md §3.
fn rotate_about(g: &mut Graph, axis: usize, c: Id, s: Id, v: Vec3, transpose: bool) -> Vec3 {
    // Indices of the plane of rotation, in right-handed order: (i, j) with k = axis.
    let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
    let s = if transpose { g.neg(s) } else { s };
    let mut out = v;
    let ci = g.mul(c, v[i]);
    let sj = g.mul(s, v[j]);
    out[i] = g.sub(ci, sj);
    let si = g.mul(s, v[i]);
    let cj = g.mul(c, v[j]);
    out[j] = g.add(si, cj);
    out
}

/// Index of a frame in a [`FrameTree`].
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct FrameId(usize);

struct Frame {
    name: String,
    parent: Option<FrameId>,
    rotation: Rotation,
}

/// A vector: components in a named frame.
#[derive(Clone, Copy, Debug)]
pub struct Vector {
    /// The frame the components are expressed in.
    pub frame: FrameId,
    /// The components along that frame's unit vectors (SI units of the quantity: m, m/s, rad/s,
    /// ...).
    pub c: Vec3,
}

/// A tree of frames related by rotations.
#[derive(Default)]
pub struct FrameTree {
    frames: Vec<Frame>,
}

impl FrameTree {
    /// An empty tree.
    pub fn new() -> FrameTree {
        FrameTree::default()
    }

    /// A frame with no parent, the tree's root (in the derivation the rotating frame `a`,
    /// docs/MODEL.md §2).
    pub fn add_root(&mut self, name: &str) -> FrameId {
        self.push(name, None, Rotation::Identity)
    }

    /// A frame oriented relative to `parent` by `rotation` (`C_parent_new`).
    pub fn add(&mut self, name: &str, parent: FrameId, rotation: Rotation) -> FrameId {
        self.push(name, Some(parent), rotation)
    }

    fn push(&mut self, name: &str, parent: Option<FrameId>, rotation: Rotation) -> FrameId {
        self.frames.push(Frame {
            name: name.to_string(),
            parent,
            rotation,
        });
        FrameId(self.frames.len() - 1)
    }

    /// The name of frame `f`.
    pub fn name(&self, f: FrameId) -> &str {
        &self.frames[f.0].name
    }

    fn ancestors(&self, mut f: FrameId) -> Vec<FrameId> {
        let mut out = vec![f];
        while let Some(p) = self.frames[f.0].parent {
            out.push(p);
            f = p;
        }
        out
    }

    /// The same vector with components in frame `to`.
    pub fn express(&self, g: &mut Graph, v: Vector, to: FrameId) -> Vector {
        self.express_by(g, v, to, false)
    }

    /// [`FrameTree::express`], turning by the rotations' matrices if `by_matrix`: cheaper where
    /// the same rotations' direction cosines are wanted anyway ([`FrameTree::dcm`]).
    pub fn express_by(&self, g: &mut Graph, v: Vector, to: FrameId, by_matrix: bool) -> Vector {
        if v.frame == to {
            return v;
        }
        let up = self.ancestors(v.frame);
        let down = self.ancestors(to);
        let common = *up
            .iter()
            .find(|f| down.contains(f))
            .expect("frames of one tree share the root");
        let mut c = v.c;
        for f in up.iter().take_while(|&&f| f != common) {
            c = self.frames[f.0].rotation.turn(g, c, false, by_matrix);
        }
        for f in down
            .iter()
            .take_while(|&&f| f != common)
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
        {
            c = self.frames[f.0].rotation.turn(g, c, true, by_matrix);
        }
        Vector { frame: to, c }
    }

    /// `a + b`, in `a`'s frame.
    pub fn add_vectors(&self, g: &mut Graph, a: Vector, b: Vector) -> Vector {
        let b = self.express(g, b, a.frame);
        Vector {
            frame: a.frame,
            c: g.vadd(a.c, b.c),
        }
    }

    /// `a x b`, in `a`'s frame.
    pub fn cross_vectors(&self, g: &mut Graph, a: Vector, b: Vector) -> Vector {
        let b = self.express(g, b, a.frame);
        Vector {
            frame: a.frame,
            c: g.cross(a.c, b.c),
        }
    }

    /// `a . b`.
    pub fn dot_vectors(&self, g: &mut Graph, a: Vector, b: Vector) -> Id {
        let b = self.express(g, b, a.frame);
        g.dot(a.c, b.c)
    }

    /// The direction cosines `C_to_from`: columns are the unit vectors of `from` in `to`.
    pub fn dcm(&self, g: &mut Graph, to: FrameId, from: FrameId) -> Mat3 {
        let mut cols = [g.vec_zero(); 3];
        for (k, col) in cols.iter_mut().enumerate() {
            let e = Vector {
                frame: from,
                c: g.unit(k),
            };
            *col = self.express_by(g, e, to, true).c;
        }
        transpose(&cols)
    }
}

/// A dyadic (e.g. an inertia dyadic) as a matrix of components in one frame.
#[derive(Clone, Copy, Debug)]
pub struct Dyadic {
    /// The frame the components are expressed in (for an inertia dyadic, the body's own frame).
    pub frame: FrameId,
    /// The components `m[row][column]` in that frame (kg m^2 for an inertia dyadic).
    pub m: Mat3,
}

impl Dyadic {
    /// `D . v`, in the dyadic's frame.
    pub fn dot(&self, g: &mut Graph, frames: &FrameTree, v: Vector) -> Vector {
        let v = frames.express(g, v, self.frame);
        Vector {
            frame: self.frame,
            c: g.mat_vec(&self.m, v.c),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::{Evaluator, Symbol, SymbolKind};

    fn coord(g: &mut Graph, i: usize) -> Id {
        g.symbol(Symbol::new(SymbolKind::Coordinate, i), &format!("q{i}"))
    }

    fn eval_mat(g: &Graph, m: &Mat3, values: &[f64]) -> [[f64; 3]; 3] {
        let mut ev = Evaluator::new(g, |s: Symbol| values[s.index as usize]);
        let mut out = [[0.0; 3]; 3];
        for r in 0..3 {
            for c in 0..3 {
                out[r][c] = ev.eval(m[r][c]);
            }
        }
        out
    }

    #[test]
    fn axis_rotations_match_model_md() {
        // R3(x) = [[c,-s,0],[s,c,0],[0,0,1]] etc. (docs/MODEL.md §3)
        let mut g = Graph::new();
        let q = coord(&mut g, 0);
        let x = 0.3f64;
        let (c, s) = (x.cos(), x.sin());
        let want = [
            [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]],
            [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
            [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
        ];
        for (axis, w) in want.iter().enumerate() {
            let m = Rotation::about_axis(&mut g, axis, q).matrix(&mut g);
            let got = eval_mat(&g, &m, &[x]);
            for r in 0..3 {
                for k in 0..3 {
                    assert!((got[r][k] - w[r][k]).abs() < 1e-15, "axis {axis}");
                }
            }
        }
    }

    #[test]
    fn euler_parameters_give_a_rotation_about_a3() {
        // eps = (0, 0, sin(x/2), cos(x/2)) is a rotation by x about a3: C_ab = R3(x).
        let mut g = Graph::new();
        let e: Vec<Id> = (0..4).map(|i| coord(&mut g, i)).collect();
        let m = Rotation::euler_parameters(&mut g, [e[0], e[1], e[2], e[3]]).matrix(&mut g);
        let x = 0.7f64;
        let got = eval_mat(&g, &m, &[0.0, 0.0, (x / 2.0).sin(), (x / 2.0).cos()]);
        let want = [
            [x.cos(), -x.sin(), 0.0],
            [x.sin(), x.cos(), 0.0],
            [0.0, 0.0, 1.0],
        ];
        for r in 0..3 {
            for k in 0..3 {
                assert!((got[r][k] - want[r][k]).abs() < 1e-15);
            }
        }
    }

    /// The quaternion product turns a vector as the direction-cosine matrix does, both ways,
    /// for Euler parameters off the unit sphere too (the identity holds for any four numbers:
    /// the matrix's diagonal `1 - 2 (e_j^2 + e_k^2)` is what the product expands to). Bound
    /// 1e-15: values of order one, a few roundings.
    #[test]
    fn the_quaternion_product_turns_vectors_as_the_matrix_does() {
        let mut g = Graph::new();
        let e: Vec<Id> = (0..4).map(|i| coord(&mut g, i)).collect();
        let v: Vec<Id> = (4..7).map(|i| coord(&mut g, i)).collect();
        let e = [e[0], e[1], e[2], e[3]];
        let v = [v[0], v[1], v[2]];
        let (quaternion, matrix) = (
            Rotation::Quaternion(e),
            Rotation::euler_parameters(&mut g, e),
        );
        let turned = [
            (quaternion.to_parent(&mut g, v), matrix.to_parent(&mut g, v)),
            (quaternion.to_child(&mut g, v), matrix.to_child(&mut g, v)),
        ];
        for values in [
            [0.1, -0.2, 0.3, 0.86f64.sqrt(), 0.7, -1.1, 0.4],
            [0.5, 0.4, -0.9, 0.2, -0.3, 0.8, 1.3],
        ] {
            let mut ev = Evaluator::new(&g, |s: Symbol| values[s.index as usize]);
            for (a, b) in turned {
                for k in 0..3 {
                    let (x, y) = (ev.eval(a[k]), ev.eval(b[k]));
                    assert!((x - y).abs() < 1e-15, "{x} against {y}");
                }
            }
        }
    }

    #[test]
    fn express_round_trips_through_the_tree() {
        let mut g = Graph::new();
        let mut t = FrameTree::new();
        let a = t.add_root("a");
        let e: Vec<Id> = (0..4).map(|i| coord(&mut g, i)).collect();
        let rb = Rotation::euler_parameters(&mut g, [e[0], e[1], e[2], e[3]]);
        let b = t.add("b", a, rb);
        let beta = coord(&mut g, 4);
        let rr = Rotation::about_axis(&mut g, 2, beta);
        let r = t.add("r", b, rr);
        let k = Rotation::about_axis(&mut g, 0, beta);
        let s = t.add("s", b, k);
        let v = Vector {
            frame: r,
            c: [e[0], beta, e[2]],
        };
        let there = t.express(&mut g, v, s);
        let back = t.express(&mut g, there, r);
        // Unit Euler parameters (0.1, -0.2, 0.3, sqrt(0.86)) and beta = 0.9.
        let vals = [0.1, -0.2, 0.3, 0.86f64.sqrt(), 0.9];
        let mut ev = Evaluator::new(&g, |sym: Symbol| vals[sym.index as usize]);
        for k in 0..3 {
            let (x, y) = (ev.eval(v.c[k]), ev.eval(back.c[k]));
            assert!((x - y).abs() < 1e-14, "{x} vs {y}");
        }
        assert_eq!(t.name(there.frame), "s");
    }

    #[test]
    fn frame_aware_operations_agree_in_every_frame() {
        // a . b, a x b and D . a computed with operands in different frames match the same
        // operations done after expressing everything in one frame.
        let mut g = Graph::new();
        let mut t = FrameTree::new();
        let a = t.add_root("a");
        let x = coord(&mut g, 0);
        let y = coord(&mut g, 1);
        let rb = Rotation::about_axis(&mut g, 2, x);
        let b = t.add("b", a, rb);
        let rc = Rotation::about_axis(&mut g, 0, y);
        let c = t.add("c", b, rc);
        let (one, two) = (g.one(), g.int(2));
        let u = Vector {
            frame: b,
            c: [one, x, two],
        };
        let v = Vector {
            frame: c,
            c: [y, one, x],
        };
        let d = Dyadic {
            frame: c,
            m: [[two, one, x], [one, y, one], [x, one, two]],
        };
        let dot = t.dot_vectors(&mut g, u, v);
        let sum = t.add_vectors(&mut g, u, v);
        let cross = t.cross_vectors(&mut g, u, v);
        let du = d.dot(&mut g, &t, u);
        let (ua, va) = (t.express(&mut g, u, a), t.express(&mut g, v, a));
        let dot_a = g.dot(ua.c, va.c);
        let cross_a = g.cross(ua.c, va.c);
        let sum_a = g.vadd(ua.c, va.c);
        let vals = [0.4, -1.1];
        let mut ev = Evaluator::new(&g, |s: Symbol| vals[s.index as usize]);
        assert!((ev.eval(dot) - ev.eval(dot_a)).abs() < 1e-14);
        let in_a = |ev: &mut Evaluator<_>, w: Vector| -> Vec<f64> {
            w.c.iter().map(|&i| ev.eval(i)).collect()
        };
        let (s1, c1) = (t.express(&mut g, sum, a), t.express(&mut g, cross, a));
        let mut ev = Evaluator::new(&g, |s: Symbol| vals[s.index as usize]);
        for k in 0..3 {
            assert!((in_a(&mut ev, s1)[k] - ev.eval(sum_a[k])).abs() < 1e-14);
            assert!((in_a(&mut ev, c1)[k] - ev.eval(cross_a[k])).abs() < 1e-14);
        }
        // D . u with D in c: compare with the matrix product done numerically in c.
        let uc = t.express(&mut g, u, c);
        let mut ev = Evaluator::new(&g, |s: Symbol| vals[s.index as usize]);
        let m = [
            [2.0, 1.0, vals[0]],
            [1.0, vals[1], 1.0],
            [vals[0], 1.0, 2.0],
        ];
        let ucv: Vec<f64> = uc.c.iter().map(|&i| ev.eval(i)).collect();
        for (row, &out) in m.iter().zip(&du.c) {
            let want: f64 = row.iter().zip(&ucv).map(|(a, b)| a * b).sum();
            assert!((ev.eval(out) - want).abs() < 1e-14);
        }
    }
}
