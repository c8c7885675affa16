//! The PNG figures of `kane run` and `kane paper`, in the style of the paper's figures.

use std::path::Path;

use kane_models::plot::{plot_orbit_projections, plot_series, plot_stacked, Series};
use kane_models::simulation::Report;

/// Columns of one run needed for figures.
pub struct Curves {
    pub label: String,
    pub x: Vec<f64>,
    pub x_label: &'static str,
    pub theta: Vec<f64>,
    pub phi: Vec<f64>,
    pub psi: Vec<f64>,
    pub alpha: Vec<f64>,
    pub zeta: Vec<f64>,
    pub gamma: Vec<f64>,
    pub delta: Vec<f64>,
    /// G* in the a-frame (km): reference plus delta.
    pub track: Vec<[f64; 3]>,
}

fn col(r: &Report, name: &str) -> Vec<f64> {
    r.column(name).unwrap_or_default()
}

impl Curves {
    pub fn from_report(r: &Report, label: &str) -> Curves {
        let revs = col(r, "revolutions");
        let periodic = revs.iter().all(|x| x.is_finite());
        let (x, x_label) = if periodic {
            (revs, "Revs")
        } else {
            (col(r, "t_s").iter().map(|t| t / 86_400.0).collect(), "days")
        };
        let [dx, dy, dz, rx, ry, rz] = [
            "delta_x_km",
            "delta_y_km",
            "delta_z_km",
            "reference_x_km",
            "reference_y_km",
            "reference_z_km",
        ]
        .map(|n| col(r, n));
        let track = (0..dx.len())
            .map(|i| [rx[i] + dx[i], ry[i] + dy[i], rz[i] + dz[i]])
            .collect();
        Curves {
            label: label.to_string(),
            x,
            x_label,
            theta: col(r, "theta_deg"),
            phi: col(r, "phi_deg"),
            psi: col(r, "psi_deg"),
            alpha: col(r, "alpha_deg"),
            zeta: col(r, "zeta_deg"),
            gamma: col(r, "gamma_deg"),
            delta: col(r, "delta_km"),
            track,
        }
    }
}

fn err(e: impl std::fmt::Display) -> String {
    format!("plot: {e}")
}

/// Angle figures for a set of runs: 3-2-1 in one stacked PNG, 3-2-3 in another, |delta|, and
/// the orbit projections. `dashed[k]` draws run k dashed.
pub fn figures(curves: &[Curves], dashed: &[bool], out: &Path, title: &str) -> Result<(), String> {
    let series = |pick: &dyn Fn(&Curves) -> &Vec<f64>| -> Vec<Series> {
        curves
            .iter()
            .zip(dashed)
            .map(|(c, &d)| Series {
                label: &c.label,
                x: &c.x,
                y: pick(c),
                dashed: d,
            })
            .collect()
    };
    let x_label = curves.first().map_or("Revs", |c| c.x_label);
    plot_stacked(
        &out.join("angles_321.png"),
        &format!("{title}: body 3-2-1 angles of b relative to a"),
        x_label,
        &[
            ("theta (deg)", series(&|c| &c.theta)),
            ("phi (deg)", series(&|c| &c.phi)),
            ("psi (deg)", series(&|c| &c.psi)),
        ],
    )
    .map_err(err)?;
    plot_stacked(
        &out.join("angles_323.png"),
        &format!("{title}: body 3-2-3 angles of b relative to a"),
        x_label,
        &[
            ("alpha (deg)", series(&|c| &c.alpha)),
            ("zeta (deg)", series(&|c| &c.zeta)),
            ("gamma (deg)", series(&|c| &c.gamma)),
        ],
    )
    .map_err(err)?;
    plot_series(
        &out.join("delta.png"),
        &format!("{title}: |delta| = |r^G*/O|"),
        x_label,
        "|delta| (km)",
        &series(&|c| &c.delta),
    )
    .map_err(err)?;
    let tracks: Vec<(&str, &[[f64; 3]])> = curves
        .iter()
        .map(|c| (c.label.as_str(), &c.track[..]))
        .collect();
    plot_orbit_projections(
        &out.join("orbit.png"),
        &format!("{title}: center of mass G*, a frame"),
        &tracks,
    )
    .map_err(err)
}

/// The figures of one `kane run`.
pub fn run_figures(report: &Report, out: &Path, title: &str) -> Result<(), String> {
    figures(&[Curves::from_report(report, title)], &[false], out, title)
}
