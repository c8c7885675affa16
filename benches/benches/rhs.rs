//! ns per evaluation of the generated code: q', A, w, and the full right-hand side (A, w, the
//! unrolled LDL^T solve and q') for rigid_body and two_body, at a generic state with loads
//! given; and `derivatives_with_jacobian` (the values, dq'/d(q, u), du'/d(q, u), du'/d(loads)
//! and the kinematics' Jacobian handed to the loads closure, loads held fixed).
//! `cargo bench -p kane-benches --bench rhs`
use std::hint::black_box;

#[path = "shared/mod.rs"]
mod shared;
use shared::keep;

use criterion::{criterion_group, criterion_main, Criterion};
use kane_models::{RigidBody, TwoBody};
use kane_runtime::constants::omega_rad_s;
use kane_runtime::coupled::{CoupledSystem, ReferenceSource};
use kane_runtime::cr3bp::{Cr3bp, Dynamics, State};
use kane_runtime::loads::Environment;
use kane_runtime::nalgebra::{SVector, Vector3};
use kane_runtime::{KaneModel, Loads};

/// The paper's rods with the rotor's center of mass 1 cm off the joint axis.
fn two_body() -> TwoBody {
    TwoBody {
        j1: 0.01,
        ..TwoBody::stacked_rods(2.6617e-6)
    }
}

fn bench<const NQ: usize, const NU: usize, const NB: usize, M: KaneModel<NQ, NU, NB>>(
    c: &mut Criterion,
    name: &str,
    model: M,
    q: SVector<f64, NQ>,
    u: SVector<f64, NU>,
) {
    let loads = Loads::<NB> {
        force: [Vector3::new(1e-3, -2e-3, 5e-4); NB],
        torque: [Vector3::new(1e-6, 2e-6, -1e-6); NB],
        joint: [],
    };
    let mut g = c.benchmark_group(name);
    g.bench_function("qdot", |b| {
        b.iter(|| keep(black_box(&model).qdot(black_box(&q), black_box(&u))))
    });
    g.bench_function("mass_matrix", |b| {
        b.iter(|| keep(black_box(&model).mass_matrix(black_box(&q))))
    });
    g.bench_function("forcing", |b| {
        b.iter(|| keep(black_box(&model).forcing(black_box(&q), black_box(&u), black_box(&loads))))
    });
    g.bench_function("derivatives (A, w, solve, qdot)", |b| {
        b.iter(|| {
            keep(black_box(&model).derivatives(black_box(&q), black_box(&u), |_| black_box(loads)))
        })
    });
    g.bench_function(
        "jacobian (values, dq'/d(q,u), du'/d(q,u), du'/d(loads))",
        |b| {
            b.iter(|| {
                keep(black_box(&model).derivatives_with_jacobian(
                    black_box(&q),
                    black_box(&u),
                    |_, _| (black_box(loads), None),
                ))
            })
        },
    );
    g.finish();
}

/// The coupled right-hand side of two_body (Encke gravity and gravity gradient of both
/// primaries, reference point near L1) against the same with the full Jacobian, loads chained.
fn coupled(c: &mut Criterion) {
    let system = CoupledSystem::new(
        TwoBody {
            omega: omega_rad_s(),
            ..two_body()
        },
        Environment::default(),
        ReferenceSource::Integrated(Dynamics::natural(Cr3bp::default())),
    )
    .unwrap();
    let reference = State::from([0.8369, 0.0, 0.05, 0.0, 0.1, 0.0]);
    let e = [0.1, 0.2, 0.3, (1.0f64 - 0.14).sqrt()];
    let q = SVector::<f64, 8>::from([e[0], e[1], e[2], e[3], 0.3, 10.0, -5.0, 2.0]);
    let u = SVector::<f64, 7>::from([1e-3, -2e-3, 3e-3, 10.0, 1e-2, 2e-2, -1e-2]);
    let y: SVector<f64, 21> = system.join(&reference, &q, &u).unwrap();
    let mut g = c.benchmark_group("coupled_two_body");
    g.bench_function("rhs (reference, loads, derivatives)", |b| {
        b.iter(|| keep(black_box(&system).rhs(black_box(0.0), black_box(&y))))
    });
    g.bench_function(
        "jacobian (loads and their Jacobian chained, reference held)",
        |b| {
            b.iter(|| {
                keep(black_box(&system).derivatives_with_jacobian(
                    black_box(0.0),
                    black_box(&reference),
                    black_box(&q),
                    black_box(&u),
                ))
            })
        },
    );
    g.finish();
}

fn benches(c: &mut Criterion) {
    coupled(c);
    let e = [0.1, 0.2, 0.3, (1.0f64 - 0.14).sqrt()];
    let rigid = RigidBody {
        omega: 2.6617e-6,
        m: 100.0,
        i1: 7.083,
        i2: 11.333,
        i3: 12.417,
    };
    bench(
        c,
        "rigid_body",
        rigid,
        SVector::from([e[0], e[1], e[2], e[3], 10.0, -5.0, 2.0]),
        SVector::from([1e-3, -2e-3, 3e-3, 1e-2, 2e-2, -1e-2]),
    );
    bench(
        c,
        "two_body",
        two_body(),
        SVector::from([e[0], e[1], e[2], e[3], 0.3, 10.0, -5.0, 2.0]),
        SVector::from([1e-3, -2e-3, 3e-3, 10.0, 1e-2, 2e-2, -1e-2]),
    );
}

criterion_group!(rhs, benches);
criterion_main!(rhs);
