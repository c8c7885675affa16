//! Lagrange's equations for trees of rigid bodies on revolute, prismatic, spherical and weld joints with
//! mounted joint frames, by exact differentiation of the kinetic energy with nested dual
//! numbers: an independent formulation to check Kane's equations against (no partial
//! velocities, no accelerations, no symbolic engine, no Euler parameters for the joints).
//!
//! Coordinates x: for a floating root, the root's center of mass r^{B*/O} in a components and
//! its 3-2-1 angles (theta, phi, psi) relative to a; then per joint one angle (revolute), one
//! displacement (prismatic), the 3-2-1 angles of the child relative to the joint frame
//! (spherical), or none (weld). The
//! a-frame turns at `omega` about a3; O is treated as an inertial origin, as the Encke form
//! does with `F_i - m_i a^O` as the applied force.

use crate::dual::{Dual, Scalar};
use crate::rotation::{cross, dot, elementary, mat_mul, mat_t_vec, mat_vec, M3};
use nalgebra::{DMatrix, DVector};

/// How a link's child moves relative to its joint frame.
#[derive(Clone, Copy, Debug)]
pub enum Motion {
    /// About a 0-based axis of the joint frame.
    Axis(usize),
    /// About a unit vector of the joint frame (Rodrigues' formula).
    Vector([f64; 3]),
    /// Three 3-2-1 angles: C_JC = R3(x0) R2(x1) R1(x2).
    Spherical,
    /// A slide along a unit vector of the joint frame: the joint point moves by x0 times it,
    /// the joint frame does not turn.
    Slide([f64; 3]),
    /// No motion.
    Weld,
}

impl Motion {
    pub fn dof(self) -> usize {
        match self {
            Motion::Axis(_) | Motion::Vector(_) | Motion::Slide(_) => 1,
            Motion::Spherical => 3,
            Motion::Weld => 0,
        }
    }

    /// C_JJ' at the link's coordinates `x`.
    pub fn rotation<S: Scalar>(self, x: &[S]) -> M3<S> {
        match self {
            Motion::Axis(k) => elementary(k, x[0]),
            Motion::Vector(n) => {
                let (c, s) = (x[0].cos(), x[0].sin());
                let one = S::from_f64(1.0);
                let n = n.map(S::from_f64);
                let k = [[0, -1, 1], [1, 0, -1], [-1, 1, 0]];
                let comp = [[0, 2, 1], [2, 0, 0], [1, 0, 0]];
                std::array::from_fn(|i| {
                    std::array::from_fn(|j| {
                        let diag = if i == j { c } else { S::from_f64(0.0) };
                        let skew = S::from_f64(k[i][j] as f64) * n[comp[i][j]] * s;
                        diag + (one - c) * n[i] * n[j] + skew
                    })
                })
            }
            Motion::Spherical => mat_mul(
                &elementary(2, x[0]),
                &mat_mul(&elementary(1, x[1]), &elementary(0, x[2])),
            ),
            Motion::Weld | Motion::Slide(_) => elementary(0, S::from_f64(0.0)),
        }
    }

    /// The joint point's displacement from its rest place, joint-frame components.
    pub fn displacement<S: Scalar>(self, x: &[S]) -> [S; 3] {
        match self {
            Motion::Slide(n) => n.map(|c| S::from_f64(c) * x[0]),
            _ => [S::from_f64(0.0); 3],
        }
    }
}

#[derive(Clone, Debug)]
pub struct Link {
    pub parent: usize,
    pub motion: Motion,
    /// C_PJ: the joint frame in the parent's.
    pub mount: M3<f64>,
    /// C_J'C: the child's frame in the joint's moving frame.
    pub child_frame: M3<f64>,
    /// Joint relative to the parent's center of mass, parent frame (m).
    pub s: [f64; 3],
    /// Child's center of mass relative to the joint, child frame (m).
    pub j: [f64; 3],
}

/// The 3x3 identity.
pub fn identity() -> M3<f64> {
    elementary(0, 0.0)
}

impl Link {
    /// A revolute link about the 0-based `axis` shared by parent and child frames.
    pub fn revolute(parent: usize, axis: usize, s: [f64; 3], j: [f64; 3]) -> Link {
        Link {
            parent,
            motion: Motion::Axis(axis),
            mount: identity(),
            child_frame: identity(),
            s,
            j,
        }
    }
}

#[derive(Clone, Debug)]
pub struct Tree {
    pub floating: bool,
    /// a-frame rate about a3 (rad/s).
    pub omega: f64,
    pub masses: Vec<f64>,
    /// Principal inertias per body (kg m^2).
    pub inertias: Vec<[f64; 3]>,
    /// `links[k]` makes body `k + 1`.
    pub links: Vec<Link>,
}

/// Applied loads: force in a components, torque in body components.
pub struct AppliedLoads {
    pub force_a: Vec<[f64; 3]>,
    pub torque_body: Vec<[f64; 3]>,
}

fn c<S: Scalar>(x: f64) -> S {
    S::from_f64(x)
}

fn vc<S: Scalar>(v: [f64; 3]) -> [S; 3] {
    v.map(c)
}

impl Tree {
    pub fn root_dof(&self) -> usize {
        if self.floating {
            6
        } else {
            0
        }
    }

    pub fn dof(&self) -> usize {
        self.root_dof() + self.links.iter().map(|l| l.motion.dof()).sum::<usize>()
    }

    /// The first coordinate of each link in x.
    pub fn offsets(&self) -> Vec<usize> {
        let mut at = self.root_dof();
        self.links
            .iter()
            .map(|l| {
                at += l.motion.dof();
                at - l.motion.dof()
            })
            .collect()
    }

    /// Orientation C_ai and position r^{i*/O} (a components) of every body.
    pub fn configuration<S: Scalar>(&self, x: &[S]) -> Vec<(M3<S>, [S; 3])> {
        let mut out: Vec<(M3<S>, [S; 3])> = Vec::new();
        if self.floating {
            let r = mat_mul(
                &elementary(2, x[3]),
                &mat_mul(&elementary(1, x[4]), &elementary(0, x[5])),
            );
            out.push((r, [x[0], x[1], x[2]]));
        } else {
            let i = elementary(0, c::<S>(0.0));
            out.push((i, [c(0.0); 3]));
        }
        for (l, at) in self.links.iter().zip(self.offsets()) {
            let (rp, pp) = out[l.parent];
            let motion = l.motion.rotation(&x[at..]);
            let mount = mat_mul(&l.mount.map(|r| r.map(c::<S>)), &motion);
            let mount = mat_mul(&mount, &l.child_frame.map(|r| r.map(c::<S>)));
            let rc = mat_mul(&rp, &mount);
            let slide = mat_vec(
                &l.mount.map(|r| r.map(c::<S>)),
                l.motion.displacement(&x[at..]),
            );
            let s = mat_vec(&rp, std::array::from_fn(|m| c::<S>(l.s[m]) + slide[m]));
            let j = mat_vec(&rc, vc(l.j));
            out.push((rc, std::array::from_fn(|m| pp[m] + s[m] + j[m])));
        }
        out
    }

    /// Orientation, position, inertial velocity (a components) and angular velocity relative
    /// to a and to n (body components) of every body.
    #[allow(clippy::type_complexity)]
    fn motion<S: Scalar>(&self, x: &[S], xd: &[S]) -> Vec<(M3<S>, [S; 3], [S; 3], [S; 3], [S; 3])> {
        let xt: Vec<Dual<S>> = x.iter().zip(xd).map(|(&a, &b)| Dual::new(a, b)).collect();
        let conf = self.configuration(&xt);
        let omega_a = [c::<S>(0.0), c(0.0), c(self.omega)];
        conf.iter()
            .map(|(r, p)| {
                let rr: M3<S> = r.map(|row| row.map(|e| e.re));
                let rd: M3<S> = r.map(|row| row.map(|e| e.eps));
                let pr = p.map(|e| e.re);
                let pd = p.map(|e| e.eps);
                let w_x = cross(omega_a, pr);
                let v: [S; 3] = std::array::from_fn(|m| pd[m] + w_x[m]);
                // [omega]x = R^T R'
                let rt_rd =
                    |a: usize, b: usize| (0..3).fold(c::<S>(0.0), |s, k| s + rr[k][a] * rd[k][b]);
                let w_rel = [rt_rd(2, 1), rt_rd(0, 2), rt_rd(1, 0)];
                let w_ref = mat_t_vec(&rr, omega_a);
                let w: [S; 3] = std::array::from_fn(|m| w_rel[m] + w_ref[m]);
                (rr, pr, v, w_rel, w)
            })
            .collect()
    }

    /// Kinetic energy relative to inertial axes with origin O.
    pub fn kinetic_energy<S: Scalar>(&self, x: &[S], xd: &[S]) -> S {
        let mut t = c::<S>(0.0);
        for (i, (_, _, v, _, w)) in self.motion(x, xd).into_iter().enumerate() {
            let iw: [S; 3] = std::array::from_fn(|m| c::<S>(self.inertias[i][m]) * w[m]);
            t = t + c::<S>(0.5 * self.masses[i]) * dot(v, v) + c::<S>(0.5) * dot(w, iw);
        }
        t
    }

    /// Kane's speeds of docs/MODEL.md §4 from (x, x'): omega^{a b} (b), joint rates (for a
    /// spherical joint omega of the child relative to the parent, child components),
    /// v^{B*/O} (b).
    pub fn kane_speeds<S: Scalar>(&self, x: &[S], xd: &[S]) -> Vec<S> {
        let m = self.motion(x, xd);
        let mut u = Vec::new();
        if self.floating {
            u.extend(m[0].3);
        }
        for (k, (l, at)) in self.links.iter().zip(self.offsets()).enumerate() {
            match l.motion {
                Motion::Spherical => {
                    // omega^{a c} - omega^{a p}, child components.
                    let (rc, rp) = (m[k + 1].0, m[l.parent].0);
                    let wp_a = mat_vec(&rp, m[l.parent].3);
                    let wp_c = mat_t_vec(&rc, wp_a);
                    u.extend((0..3).map(|i| m[k + 1].3[i] - wp_c[i]));
                }
                _ => u.extend(&xd[at..at + l.motion.dof()]),
            }
        }
        if self.floating {
            u.extend(mat_t_vec(&m[0].0, m[0].2));
        }
        u
    }

    /// x'' from Lagrange's equations.
    pub fn accelerations(&self, x: &[f64], xd: &[f64], loads: &AppliedLoads) -> Vec<f64> {
        let n = self.dof();
        let d1 = |v: &[f64], k: Option<usize>| -> Vec<Dual<f64>> {
            v.iter()
                .enumerate()
                .map(|(i, &a)| Dual::new(a, if Some(i) == k { 1.0 } else { 0.0 }))
                .collect()
        };
        let mut mass = DMatrix::zeros(n, n);
        let mut rhs = DVector::zeros(n);
        for k in 0..n {
            // dT/dx_k
            let dt_dx = self.kinetic_energy(&d1(x, Some(k)), &d1(xd, None)).eps;
            // Generalized force: F . dp/dx_k + M . (partial angular velocity)
            let conf = self.configuration(&d1(x, Some(k)));
            let mut q = 0.0;
            for (i, (r, p)) in conf.iter().enumerate() {
                let dp = p.map(|e| e.eps);
                let rr: M3<f64> = r.map(|row| row.map(|e| e.re));
                let rd: M3<f64> = r.map(|row| row.map(|e| e.eps));
                let rt_rd = |a: usize, b: usize| (0..3).fold(0.0, |s, m| s + rr[m][a] * rd[m][b]);
                let dw = [rt_rd(2, 1), rt_rd(0, 2), rt_rd(1, 0)];
                q += dot(loads.force_a[i], dp) + dot(loads.torque_body[i], dw);
            }
            // d/dt(dT/dx'_k) with x'' = 0, and the row of the mass matrix.
            let xx: Vec<Dual<Dual<f64>>> = x
                .iter()
                .zip(xd)
                .map(|(&a, &b)| Dual::new(Dual::new(a, 0.0), Dual::new(b, 0.0)))
                .collect();
            let xdk: Vec<Dual<Dual<f64>>> = xd
                .iter()
                .enumerate()
                .map(|(i, &a)| {
                    Dual::new(
                        Dual::new(a, if i == k { 1.0 } else { 0.0 }),
                        Dual::new(0.0, 0.0),
                    )
                })
                .collect();
            let coupling = self.kinetic_energy(&xx, &xdk).eps.eps;
            rhs[k] = q + dt_dx - coupling;
            for l in 0..n {
                let xc: Vec<Dual<Dual<f64>>> = x
                    .iter()
                    .map(|&a| Dual::new(Dual::new(a, 0.0), Dual::new(0.0, 0.0)))
                    .collect();
                let xdkl: Vec<Dual<Dual<f64>>> = xd
                    .iter()
                    .enumerate()
                    .map(|(i, &a)| {
                        Dual::new(
                            Dual::new(a, if i == k { 1.0 } else { 0.0 }),
                            Dual::new(if i == l { 1.0 } else { 0.0 }, 0.0),
                        )
                    })
                    .collect();
                mass[(k, l)] = self.kinetic_energy(&xc, &xdkl).eps.eps;
            }
        }
        mass.lu()
            .solve(&rhs)
            .expect("the mass matrix is positive definite")
            .iter()
            .copied()
            .collect()
    }

    /// Kane's u' from Lagrange's x'' by differentiating the speed map along the motion.
    pub fn kane_udot(&self, x: &[f64], xd: &[f64], xdd: &[f64]) -> Vec<f64> {
        let xt: Vec<Dual<f64>> = x.iter().zip(xd).map(|(&a, &b)| Dual::new(a, b)).collect();
        let xdt: Vec<Dual<f64>> = xd.iter().zip(xdd).map(|(&a, &b)| Dual::new(a, b)).collect();
        self.kane_speeds(&xt, &xdt).iter().map(|e| e.eps).collect()
    }
}
