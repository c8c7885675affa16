//! Benchmarks (not tests): the coupled state-transition matrix of the V.I rigid body over one
//! reference period, and a 50-member periodic orbit-attitude family along the L1 halo family
//! (Az 500 to 70 000 km, the halo family included).
//!
//! `cargo bench -p kane-benches --bench stability`

use criterion::{criterion_group, criterion_main, Criterion};
use kane_models::RigidBody;
use kane_runtime::constants::{omega_rad_s, t_star_s};
use kane_runtime::coupled::{CoupledSystem, ReferenceSource};
use kane_runtime::cr3bp::{halo_orbit, Branch, Cr3bp, LibrationPoint};
use kane_runtime::loads::Environment;
use kane_runtime::stability::family::attitude_family;
use kane_runtime::stability::periodic::ShootingOptions;
use kane_runtime::stability::stm::monodromy;
use nalgebra::SVector;
use std::hint::black_box;

fn v1() -> RigidBody {
    RigidBody {
        omega: omega_rad_s(),
        m: 100.0,
        i1: 7.083,
        i2: 11.333,
        i3: 12.417,
    }
}

fn aligned() -> (SVector<f64, 7>, SVector<f64, 6>) {
    let mut q = SVector::zeros();
    q[3] = 1.0;
    (q, SVector::zeros())
}

fn coupled_monodromy(c: &mut Criterion) {
    let orbit = halo_orbit(
        &Cr3bp::default(),
        LibrationPoint::L1,
        Branch::Northern,
        5000.0,
    )
    .expect("halo");
    let system = CoupledSystem::new(
        v1(),
        Environment::default(),
        ReferenceSource::Integrated(orbit.dynamics),
    )
    .expect("system");
    let (q, u) = aligned();
    let y0 = system.join::<19>(&orbit.state0, &q, &u).expect("layout");
    let tol = ShootingOptions::default().tolerances;
    c.bench_function("coupled 19x19 monodromy, V.I body, Az 5000 km halo", |b| {
        b.iter(|| {
            monodromy::<RigidBody, 7, 6, 1, 19, 380>(
                &system,
                black_box(&y0),
                orbit.period * t_star_s(),
                &tol,
            )
            .expect("monodromy")
        })
    });
}

fn attitude_family_50(c: &mut Criterion) {
    let az: Vec<f64> = (0..50)
        .map(|k| 500.0 + (70_000.0 - 500.0) * k as f64 / 49.0)
        .collect();
    let mut group = c.benchmark_group("stability");
    group.sample_size(10);
    group.bench_function("50-member periodic orbit-attitude family, L1 halo", |b| {
        b.iter(|| {
            let family = attitude_family::<RigidBody, 7, 6, 1, 19, 380>(
                &v1(),
                Environment::default(),
                LibrationPoint::L1,
                Branch::Northern,
                &az,
                aligned(),
                &ShootingOptions::default(),
                |_| true,
            )
            .expect("family");
            assert_eq!(family.members.len(), 50);
            family
        })
    });
    group.finish();
}

criterion_group!(benches, coupled_monodromy, attitude_family_50);
criterion_main!(benches);
