//! The PNG figures of `kane run` and `kane paper`, in the style of the paper's figures.

use std::path::Path;

use crate::error::Error;
use plotters::style::RGBColor;

use crate::control::ControlPaths;
use crate::plot::{
    plot_orbit_projections, plot_projections, plot_series, plot_stacked, Mark, Series, Track,
};
use crate::simulation::{Report, Row, Trajectory};
use kane_runtime::control::DesignModel;

/// The quantities of one run that the figures draw.
pub struct Curves {
    /// Legend label.
    pub label: String,
    /// Abscissa: revolutions or days.
    pub x: Vec<f64>,
    /// `Revs` or `days`.
    pub x_label: &'static str,
    /// 3-2-1 angles (deg).
    pub theta: Vec<f64>,
    /// 3-2-1 second angle (deg).
    pub phi: Vec<f64>,
    /// 3-2-1 third angle (deg).
    pub psi: Vec<f64>,
    /// 3-2-3 first angle (deg).
    pub alpha: Vec<f64>,
    /// 3-2-3 second angle (deg).
    pub zeta: Vec<f64>,
    /// 3-2-3 third angle (deg).
    pub gamma: Vec<f64>,
    /// |delta| (km).
    pub delta: Vec<f64>,
    /// G* in the a-frame (km): reference plus delta.
    pub track: Vec<[f64; 3]>,
}

impl Curves {
    /// The curves of one run, labelled `label`; x is revolutions for a periodic reference,
    /// days otherwise.
    pub fn from_report(r: &Report, label: &str) -> Curves {
        let t = &r.trajectory;
        let revs = t.series(|r| r.revolutions);
        let (x, x_label) = if revs.iter().all(|x| x.is_finite()) {
            (revs, "Revs")
        } else {
            (t.series(|r| r.t_s / 86_400.0), "days")
        };
        let angle = |k: usize| {
            if k < 3 {
                t.series(|r| r.angles_321_deg[k])
            } else {
                t.series(|r| r.angles_323_deg[k - 3])
            }
        };
        Curves {
            label: label.to_string(),
            x,
            x_label,
            theta: angle(0),
            phi: angle(1),
            psi: angle(2),
            alpha: angle(3),
            zeta: angle(4),
            gamma: angle(5),
            delta: t.series(|r| r.delta_norm_km),
            track: t.rows.iter().map(|r| r.center_of_mass_km()).collect(),
        }
    }
}

/// Angle figures for a set of runs: 3-2-1 in one stacked PNG, 3-2-3 in another, |delta|, and
/// the orbit projections. `dashed[k]` draws run k dashed. A single run has no legend: its
/// name is the title's.
pub fn figures(curves: &[Curves], dashed: &[bool], out: &Path, title: &str) -> Result<(), Error> {
    let legend = curves.len() > 1;
    let series = |pick: &dyn Fn(&Curves) -> &Vec<f64>| -> Vec<Series> {
        curves
            .iter()
            .zip(dashed)
            .map(|(c, &d)| Series {
                label: if legend { &c.label } else { "" },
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
    )?;
    plot_stacked(
        &out.join("angles_323.png"),
        &format!("{title}: body 3-2-3 angles of b relative to a"),
        x_label,
        &[
            ("alpha (deg)", series(&|c| &c.alpha)),
            ("zeta (deg)", series(&|c| &c.zeta)),
            ("gamma (deg)", series(&|c| &c.gamma)),
        ],
    )?;
    plot_series(
        &out.join("delta.png"),
        &format!("{title}: |delta| = |r^G*/O|"),
        x_label,
        "|delta| (km)",
        &series(&|c| &c.delta),
    )?;
    let tracks: Vec<(&str, &[[f64; 3]])> = curves
        .iter()
        .map(|c| (if legend { c.label.as_str() } else { "" }, &c.track[..]))
        .collect();
    plot_orbit_projections(
        &out.join("orbit.png"),
        &format!("{title}: center of mass G*, a frame"),
        &tracks,
    )
    .map_err(Error::from)
}

/// The figures of one `kane run` (with `joints.png` for a model with joints, `loads.png` for
/// a run with user load sources and `control.png` for a controlled run).
pub fn run_figures(report: &Report, out: &Path, title: &str) -> Result<(), Error> {
    let curves = Curves::from_report(report, title);
    figures(std::slice::from_ref(&curves), &[false], out, title)?;
    let t = &report.trajectory;
    column_figure(
        t,
        &curves,
        &t.joint_columns,
        |r, k| r.joints[k],
        &out.join("joints.png"),
        &format!("{title}: joint coordinates"),
    )?;
    column_figure(
        t,
        &curves,
        &t.load_columns,
        |r, k| r.loads[k],
        &out.join("loads.png"),
        &format!("{title}: user load sources"),
    )?;
    if let Some(control) = &report.control {
        control_figure(report, &control.paths, &out.join("control.png"), title)?;
    }
    Ok(())
}

/// Columns of the trajectory table over the run, one panel per column named in `names`
/// (`value(row, k)` the k-th); no file when there are none.
fn column_figure(
    t: &Trajectory,
    curves: &Curves,
    names: &[String],
    value: impl Fn(&Row, usize) -> f64,
    path: &Path,
    title: &str,
) -> Result<(), Error> {
    if names.is_empty() {
        return Ok(());
    }
    let columns: Vec<Vec<f64>> = (0..names.len())
        .map(|k| t.series(|r| value(r, k)))
        .collect();
    let panels: Vec<(&str, Vec<Series>)> = names
        .iter()
        .zip(&columns)
        .map(|(name, y)| {
            (
                name.as_str(),
                vec![Series {
                    label: "",
                    x: &curves.x,
                    y,
                    dashed: false,
                }],
            )
        })
        .collect();
    plot_stacked(path, title, curves.x_label, &panels).map_err(Error::from)
}

/// Figs. 25-27 in one: the reference (blue), the start (red dot), the target (black dot), the
/// patch points (green), the initial multiple-shooting arcs (grey), the designed path (point
/// mass, orange) and the coupled corrected path (G* of the run, purple), in the a1-a2, a1-a3 and
/// a2-a3 planes (km).
pub fn control_figure(
    report: &Report,
    paths: &ControlPaths,
    path: &Path,
    title: &str,
) -> Result<(), Error> {
    let (t_a, t_b) = paths.span_s;
    let coupled: Vec<[f64; 3]> = report
        .trajectory
        .rows
        .iter()
        .filter(|r| r.t_s >= t_a && r.t_s <= t_b)
        .map(|r| r.center_of_mass_km())
        .collect();
    let start = [paths.start];
    let target = [paths.target];
    let mut tracks = vec![Track {
        label: "reference",
        color: RGBColor(31, 119, 180),
        points: &paths.reference,
        mark: Mark::Line,
    }];
    if !paths.initial_arcs.is_empty() {
        tracks.push(Track {
            label: "initial multiple-shooting arcs",
            color: RGBColor(150, 150, 150),
            points: &paths.initial_arcs,
            mark: Mark::Line,
        });
    }
    if !paths.designed.is_empty() {
        tracks.push(Track {
            label: match paths.design_model {
                Some(DesignModel::Coupled) => "coupled design's normals, point mass",
                _ => "designed path (point mass)",
            },
            color: RGBColor(255, 127, 14),
            points: &paths.designed,
            mark: Mark::Line,
        });
    }
    tracks.extend([
        Track {
            label: "coupled, corrected (G*)",
            color: RGBColor(148, 103, 189),
            points: &coupled,
            mark: Mark::Line,
        },
        Track {
            label: "patch points",
            color: RGBColor(44, 160, 44),
            points: &paths.patch_points,
            mark: Mark::Dots,
        },
        Track {
            label: "start",
            color: RGBColor(214, 39, 40),
            points: &start,
            mark: Mark::Dots,
        },
        Track {
            label: "target",
            color: RGBColor(0, 0, 0),
            points: &target,
            mark: Mark::Dots,
        },
    ]);
    plot_projections(
        path,
        &format!("{title}: turn-and-hold corrections, a frame"),
        &tracks,
    )
    .map_err(Error::from)
}
