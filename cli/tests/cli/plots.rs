//! The time-series and orbit-projection plots: each kind is drawn into a temporary directory and
//! must produce a non-trivial PNG.

use super::common::Scratch;
use kane_cli::plot::{plot_orbit_projections, plot_series, plot_stacked, PlotError, Series};
use std::f64::consts::TAU;

fn out_dir(test: &str) -> Scratch {
    Scratch::new(&format!("plots-{test}"))
}

/// Width and height from the PNG header.
fn png_size(path: &std::path::Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    (be(16), be(20))
}

fn assert_png(path: &std::path::Path) {
    let bytes = std::fs::read(path).unwrap();
    assert!(
        bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
        "{} is not a PNG",
        path.display()
    );
    assert!(
        bytes.len() > 20_000,
        "{} is only {} bytes",
        path.display(),
        bytes.len()
    );
}

/// Angle-like histories over 2.5 revolutions: an unwrapped theta down to -1200 deg and
/// oscillating phi, psi, with a "perturbed" version of each.
fn histories() -> (Vec<f64>, [Vec<f64>; 6]) {
    let revs: Vec<f64> = (0..=1000).map(|i| 2.5 * i as f64 / 1000.0).collect();
    let f = |g: &dyn Fn(f64) -> f64| revs.iter().map(|&r| g(r)).collect::<Vec<_>>();
    let h = [
        f(&|r| -480.0 * r),
        f(&|r| -480.0 * r + 5.0 * (3.0 * TAU * r).cos()),
        f(&|r| 2.0 * (TAU * r).sin()),
        f(&|r| 5.0 * (7.0 * TAU * r).cos() + 2.0 * (TAU * r).sin()),
        f(&|_| 0.0),
        f(&|r| 5.0 * (7.0 * TAU * r).sin()),
    ];
    (revs, h)
}

#[test]
fn draws_series_stacked_panels_and_orbit_projections() {
    let mut dir = out_dir("kinds");
    let (revs, h) = histories();
    let series = |k: usize, label: &'static str, dashed| Series {
        label,
        x: &revs,
        y: &h[k],
        dashed,
    };

    let one = dir.join("theta.png");
    plot_series(
        &one,
        "Az = 5000 km: theta",
        "Revs",
        "theta (deg)",
        &[
            series(0, "unperturbed", false),
            series(1, "perturbed", true),
        ],
    )
    .unwrap();
    assert_png(&one);

    let stacked = dir.join("angles.png");
    plot_stacked(
        &stacked,
        "Az = 5000 km: 3-2-1 angles",
        "Revs",
        &[
            (
                "theta (deg)",
                vec![
                    series(0, "unperturbed", false),
                    series(1, "perturbed", true),
                ],
            ),
            (
                "phi (deg)",
                vec![
                    series(2, "unperturbed", false),
                    series(3, "perturbed", true),
                ],
            ),
            (
                "psi (deg)",
                vec![
                    series(4, "unperturbed", false),
                    series(5, "perturbed", true),
                ],
            ),
        ],
    )
    .unwrap();
    assert_png(&stacked);
    // Two legend entries fit inside each panel: no legend strip.
    assert_eq!(png_size(&stacked), (1100, 960));

    // Six entries (three cases, solid and dashed) over data filling every corner do not: one
    // legend in a strip at the right.
    let labels = ["Az=500km", "Az=1000km", "Az=5000km"];
    let many: Vec<Series> = (0..6)
        .map(|k| Series {
            label: labels[k % 3],
            x: &revs,
            y: &h[[3, 5][k % 2]],
            dashed: k >= 3,
        })
        .collect();
    let crowded = dir.join("crowded.png");
    plot_stacked(
        &crowded,
        "six curves per panel",
        "Revs",
        &[("a", many.clone()), ("b", many.clone()), ("c", many)],
    )
    .unwrap();
    assert_png(&crowded);
    let (w, h) = png_size(&crowded);
    assert!(w > 1100 && h == 960, "{w} x {h}");

    // A halo-like track (km, about L1) and a smaller offset one.
    let track = |az: f64, n: usize| -> Vec<[f64; 3]> {
        (0..=n)
            .map(|i| {
                let t = TAU * i as f64 / n as f64;
                [
                    321_000.0 + 20_000.0 * t.cos(),
                    60_000.0 * t.sin(),
                    az * (t.cos() - 0.2),
                ]
            })
            .collect()
    };
    let (a, b) = (track(5000.0, 500), track(50_000.0, 700));
    let orbit = dir.join("orbit.png");
    plot_orbit_projections(
        &orbit,
        "Reference halos",
        &[("Az = 5000 km", &a), ("Az = 50 000 km", &b)],
    )
    .unwrap();
    assert_png(&orbit);
    let labelled = png_size(&orbit).0;
    // One unlabelled track (a single run, named by the title): no legend column.
    let single = dir.join("single.png");
    plot_orbit_projections(&single, "One halo", &[("", &a)]).unwrap();
    assert_png(&single);
    assert_eq!(
        png_size(&single).0,
        1440,
        "against {labelled} with the legend"
    );

    if std::env::var_os("KANE_KEEP_PLOTS").is_some() {
        dir.keep();
    }
}

#[test]
fn gaps_flat_data_and_bad_input() {
    let mut dir = out_dir("edge");
    // Non-finite points break the line; a constant series still gets an axis.
    let x: Vec<f64> = (0..200).map(|i| i as f64 * 0.01).collect();
    let mut y: Vec<f64> = x.iter().map(|v| v.sin()).collect();
    y[50] = f64::NAN;
    y[120] = f64::INFINITY;
    let flat = vec![0.25; 200];
    let p = dir.join("gaps.png");
    plot_series(
        &p,
        "gaps",
        "t",
        "y",
        &[
            Series {
                label: "sin",
                x: &x,
                y: &y,
                dashed: false,
            },
            Series {
                label: "",
                x: &x,
                y: &flat,
                dashed: true,
            },
        ],
    )
    .unwrap();
    assert!(std::fs::metadata(&p).unwrap().len() > 5_000);
    let p = dir.join("flat.png");
    plot_series(
        &p,
        "flat",
        "t",
        "y",
        &[Series {
            label: "c",
            x: &x,
            y: &flat,
            dashed: false,
        }],
    )
    .unwrap();
    let point = [[1.0, 2.0, 3.0]];
    plot_orbit_projections(&dir.join("point.png"), "one point", &[("p", &point)]).unwrap();

    let short = vec![1.0; 3];
    let e = plot_series(
        &p,
        "bad",
        "t",
        "y",
        &[Series {
            label: "s",
            x: &x,
            y: &short,
            dashed: false,
        }],
    )
    .unwrap_err();
    assert!(
        matches!(e, PlotError::Input(ref m) if m.contains("\"s\"")),
        "{e}"
    );
    let e = plot_series(&p, "empty", "t", "y", &[]).unwrap_err();
    assert!(matches!(e, PlotError::NoData(_)), "{e}");
    let nan = [[f64::NAN; 3]];
    let e = plot_orbit_projections(&p, "nan", &[("n", &nan)]).unwrap_err();
    assert!(matches!(e, PlotError::NoData(_)), "{e}");
    if std::env::var_os("KANE_KEEP_PLOTS").is_some() {
        dir.keep();
    }
}
