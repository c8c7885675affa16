//! Orbits against physics: closure, Jacobi drift, symmetry, linear limit, conventions.

use super::*;

fn km(x: f64) -> f64 {
    x * L_STAR_KM
}

fn check_natural(o: &PeriodicOrbit) {
    assert!(o.closure_error < 1e-10, "closure {:e}", o.closure_error);
    assert!(o.jacobi_drift < 1e-12, "Jacobi drift {:e}", o.jacobi_drift);
    let s = o.state0;
    assert!(
        s[1] == 0.0 && s[3] == 0.0 && s[5] == 0.0,
        "not a perpendicular crossing: {s}"
    );
    // The other perpendicular crossing, half a period later, mirrors the first through y = 0
    // and has the larger x.
    let half = sweep(&o.dynamics, &s, 0.5 * o.period).unwrap().end;
    assert!(
        half[1].abs() < 1e-11 && half[3].abs() < 1e-11 && half[5].abs() < 1e-11,
        "{half}"
    );
    assert!(
        s[0] < half[0],
        "x0 = {} is not the smaller crossing ({})",
        s[0],
        half[0]
    );
    // Monodromy of a periodic orbit of an autonomous Hamiltonian system: a pair at 1, det 1.
    let det = o.monodromy.determinant();
    assert!((det - 1.0).abs() < 1e-6 * o.stability_index, "det {det}");
}

#[test]
fn small_lyapunov_orbit_has_the_linear_period_and_symmetry() {
    let m = Cr3bp::default();
    let p = LibrationPoint::L1;
    let o = lyapunov_orbit(&m, p, 500.0).unwrap();
    check_natural(&o);
    let lin = LinearModes::new(&m, p).unwrap();
    let rel = (o.period - lin.in_plane_period()).abs() / lin.in_plane_period();
    assert!(
        rel < 1e-3,
        "period {} vs linear {}",
        o.period,
        lin.in_plane_period()
    );
    assert!((km(o.max_abs_y) - 500.0).abs() < 1e-6);
    assert!(o.state0[0] < p.position(&m)[0]);
}

#[test]
fn l2_lyapunov_orbit_of_10000_km() {
    let m = Cr3bp::default();
    let o = lyapunov_orbit(&m, LibrationPoint::L2, 10_000.0).unwrap();
    check_natural(&o);
    assert!((km(o.max_abs_y) - 10_000.0).abs() < 1e-5);
    assert!(o.state0[0] < LibrationPoint::L2.position(&m)[0]);
}

#[test]
fn halo_orbits_follow_the_conventions() {
    let m = Cr3bp::default();
    let north = halo_orbit(&m, LibrationPoint::L1, Branch::Northern, 5000.0).unwrap();
    check_natural(&north);
    assert!(north.state0[2] > 0.0);
    assert!(
        (km(north.max_abs_z) - 5000.0).abs() < 1e-5,
        "Az {}",
        km(north.max_abs_z)
    );
    let south = halo_orbit(&m, LibrationPoint::L1, Branch::Southern, 5000.0).unwrap();
    assert_eq!(south.state0[2], -north.state0[2]);
    assert_eq!(south.period, north.period);
    // A periodic orbit of the mirrored state closes too.
    let end = sweep(&south.dynamics, &south.state0, south.period)
        .unwrap()
        .end;
    assert!((end - south.state0).norm() < 1e-10);
}

#[test]
fn sail_orbit_is_periodic_with_the_sunlight_period() {
    let m = Cr3bp::default();
    let o = sail_orbit(&m, LibrationPoint::L2, 0.01).unwrap();
    // The period is imposed (the sunlight's, as the forcing is periodic with it); what is to
    // check is that the state returns after it: the corrector's own figure, and a propagation
    // of the returned state over the period by the sail dynamics.
    let t = std::f64::consts::TAU / SUNLIGHT_RATE;
    assert_eq!(o.period, t);
    assert!(o.closure_error < 1e-7, "closure {:e}", o.closure_error);
    let end = sweep(&o.dynamics, &o.state0, o.period).unwrap().end;
    assert!(
        (end - o.state0).norm() < 1e-7,
        "propagated closure {:e}",
        (end - o.state0).norm()
    );
    assert!(o.state0[2] > 0.0, "the sail lifts the orbit north");
}

#[test]
fn a_sail_curve_ends_before_its_first_departing_member_and_computes_none_past_it() {
    let m = Cr3bp::default();
    let problem = SymmetricProblem::new(m, OrbitKind::Sail);
    let full = sail_curve(&m, LibrationPoint::L2, 0.005).unwrap();
    assert!(full.ended.is_none(), "{:?}", full.ended);
    // Every member past ac = 0.002 said to depart: the curve keeps the members before the first
    // of them, the same as the full curve's, ends with the reason, and asks about nothing after.
    let mut asked = Vec::new();
    let cut = natural_parameter(
        &problem,
        full.members[..2].to_vec(),
        3,
        0.005,
        &SAIL_STEPS,
        |_, next| {
            asked.push(next.x[3]);
            (next.x[3] > 0.002).then(|| "past 0.002".to_string())
        },
    )
    .unwrap();
    assert_eq!(cut.ended.as_deref(), Some("past 0.002"));
    let n = cut.members.len();
    assert!(
        n > 2 && n < full.members.len(),
        "{n} of {}",
        full.members.len()
    );
    assert_eq!(cut.sizes[..], full.sizes[..n]);
    assert!(cut.sizes.iter().all(|&ac| ac <= 0.002));
    // One question per member after the first, and one for the member that departed.
    assert_eq!(asked.len(), n);
    assert!(asked[n - 1] > 0.002);
    // A departing starting member cuts the curve there, before any step.
    let seeds = natural_parameter(
        &problem,
        full.members[..2].to_vec(),
        3,
        0.005,
        &SAIL_STEPS,
        |_, _| Some("the second seed".to_string()),
    )
    .unwrap();
    assert_eq!(seeds.members.len(), 1);
    assert_eq!(seeds.ended.as_deref(), Some("the second seed"));
}

#[test]
fn bad_requests_are_errors() {
    let m = Cr3bp::default();
    assert!(matches!(
        lyapunov_orbit(&m, LibrationPoint::L4, 100.0),
        Err(OrbitError::NotCollinear { .. })
    ));
    assert!(matches!(
        sail_orbit(&m, LibrationPoint::L2, 1e-6),
        Err(OrbitError::BelowRange { .. })
    ));
}

#[test]
fn l1_northern_family_reaches_every_paper_size() {
    let m = Cr3bp::default();
    let curve = halo_curve(&m, LibrationPoint::L1, 70_000.0 / L_STAR_KM).unwrap();
    for az in [500.0, 1000.0, 5000.0, 10_000.0, 50_000.0, 70_000.0] {
        let o = halo_member(&curve, LibrationPoint::L1, Branch::Northern, az / L_STAR_KM).unwrap();
        check_natural(&o);
        assert!(o.state0[2] > 0.0);
        assert!(
            (km(o.max_abs_z) - az).abs() < 1e-5 * az.max(1.0),
            "Az {}",
            km(o.max_abs_z)
        );
    }
}

#[test]
fn dopri5_confirms_a_halo_and_the_sail_symmetry() {
    use crate::integrate::{integrate, Dopri5, Options};
    let m = Cr3bp::default();
    // An integrator other than the correctors' DOP853 closes the orbit too.
    let o = halo_orbit(&m, LibrationPoint::L2, Branch::Northern, 20_000.0).unwrap();
    let opts = Options::new(1e-13, 1e-14).max_steps(1_000_000);
    let f = |t: f64, s: &State| o.dynamics.rhs(t, s);
    let end = integrate(Dopri5::default(), f, 0.0, o.state0, o.period, &opts)
        .unwrap()
        .y;
    assert!(
        (end - o.state0).norm() < 1e-9,
        "DOPRI5 closure {:e}",
        (end - o.state0).norm()
    );
    // A sail orbit crosses y = 0 perpendicularly again at half period.
    let sail = sail_orbit(&m, LibrationPoint::L2, 0.03).unwrap();
    let half = sweep(&sail.dynamics, &sail.state0, 0.5 * sail.period)
        .unwrap()
        .end;
    assert!(
        half[1].abs() < 1e-11 && half[3].abs() < 1e-11 && half[5].abs() < 1e-11,
        "{half}"
    );
    assert!(
        sail.stability_index > 1e5,
        "near-L2 instability expected, nu = {}",
        sail.stability_index
    );
}

#[test]
fn northern_halos_have_their_apex_above_the_plane() {
    // About L1 the apex is the smaller-x crossing (z0 = +Az); about L2 it is the half-period
    // crossing, so the northern L2 halo starts below the plane.
    let m = Cr3bp::default();
    for (point, z0_positive) in [(LibrationPoint::L1, true), (LibrationPoint::L2, false)] {
        for branch in [Branch::Northern, Branch::Southern] {
            let o = halo_orbit(&m, point, branch, 10_000.0).unwrap();
            let half = sweep(&o.dynamics, &o.state0, 0.5 * o.period).unwrap().end;
            let apex = if half[2].abs() > o.state0[2].abs() {
                half[2]
            } else {
                o.state0[2]
            };
            assert!(
                (apex.abs() - o.max_abs_z).abs() < 1e-9,
                "{point:?}: the apex is a crossing"
            );
            assert_eq!(
                apex > 0.0,
                branch == Branch::Northern,
                "{point:?} {branch:?}"
            );
            let north = branch == Branch::Northern;
            assert_eq!(
                o.state0[2] > 0.0,
                z0_positive == north,
                "{point:?} {branch:?} z0 {}",
                o.state0[2]
            );
        }
    }
}
