//! All plotting of kane: family figures like the paper's Figs. 3, 4, 8 and 20 (three
//! projections of each orbit, colored by the family parameter), drawn with plotters' bitmap
//! backend and the DejaVu Sans font shipped in `assets/fonts/` (no system libraries).

use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};
use std::path::Path;
use std::sync::Once;

/// The font, embedded at compile time (Bitstream Vera / DejaVu license in assets/fonts/).
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// A plotting failure.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The shipped font could not be registered.
    #[error("the embedded font is not a valid TrueType font")]
    Font,
    /// Drawing or writing the image failed.
    #[error("drawing {path} failed: {message}")]
    Draw {
        /// Output file.
        path: String,
        /// What plotters reported.
        message: String,
    },
    /// Nothing to plot.
    #[error("no orbits to plot")]
    Empty,
}

/// One orbit of a family: its parameter value and points (km, rotating frame).
pub struct PlotOrbit {
    /// Family parameter (what the color shows).
    pub parameter: f64,
    /// Points (x, y, z) along one period, km.
    pub points: Vec<[f64; 3]>,
}

/// A blue-to-red colormap (the paper's figures), u in [0, 1].
fn color(u: f64) -> RGBColor {
    let u = u.clamp(0.0, 1.0);
    let ramp = |c: f64| ((1.5 - (4.0 * u - c).abs()).clamp(0.0, 1.0) * 255.0) as u8;
    RGBColor(ramp(3.0), ramp(2.0), ramp(1.0))
}

fn register() -> Result<(), PlotError> {
    static ONCE: Once = Once::new();
    let mut result = Ok(());
    ONCE.call_once(|| {
        result = register_font("sans-serif", FontStyle::Normal, FONT).map_err(|_| PlotError::Font);
    });
    result
}

fn bounds(orbits: &[PlotOrbit], k: usize) -> (f64, f64) {
    let (lo, hi) = orbits
        .iter()
        .flat_map(|o| o.points.iter().map(move |p| p[k]))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    let pad = 0.05 * (hi - lo).max(1.0);
    (lo - pad, hi + pad)
}

/// Draw the three projections (x-y, x-z, y-z) of `orbits` (x-y alone for a planar family) and a
/// color bar for the parameter into the PNG `path`.
pub fn family_png(
    path: &Path,
    title: &str,
    parameter: &str,
    orbits: &[PlotOrbit],
) -> Result<(), PlotError> {
    if orbits.is_empty() {
        return Err(PlotError::Empty);
    }
    register()?;
    let err = |e: String| PlotError::Draw {
        path: path.display().to_string(),
        message: e,
    };
    let (pmin, pmax) = orbits
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), o| {
            (a.min(o.parameter), b.max(o.parameter))
        });
    let scale = |p: f64| {
        if pmax > pmin {
            (p - pmin) / (pmax - pmin)
        } else {
            0.5
        }
    };
    let root = BitMapBackend::new(path, (1500, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let root = root
        .titled(title, ("sans-serif", 26))
        .map_err(|e| err(e.to_string()))?;
    let (plots, bar) = root.split_horizontally(1380);
    let all_views = [
        (0, 1, "x (km)", "y (km)"),
        (0, 2, "x (km)", "z (km)"),
        (1, 2, "y (km)", "z (km)"),
    ];
    // A planar family has nothing to show out of the plane: draw x-y only.
    let (zlo, zhi) = bounds(orbits, 2);
    let (panels, views) = if zhi - zlo <= 1.1 {
        (vec![plots.margin(0, 0, 345, 345)], &all_views[..1])
    } else {
        (plots.split_evenly((1, 3)), &all_views[..])
    };
    for (area, &(i, j, xl, yl)) in panels.iter().zip(views) {
        let (x0, x1) = bounds(orbits, i);
        let (y0, y1) = bounds(orbits, j);
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(75)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(e.to_string()))?;
        chart
            .configure_mesh()
            .x_desc(xl)
            .y_desc(yl)
            .x_labels(5)
            .y_labels(6)
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{v:.0}"))
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        for o in orbits {
            let c = color(scale(o.parameter));
            chart
                .draw_series(LineSeries::new(
                    o.points.iter().map(|p| (p[i], p[j])),
                    c.stroke_width(1),
                ))
                .map_err(|e| err(e.to_string()))?;
        }
    }
    draw_color_bar(&bar, parameter, pmin, pmax).map_err(|e| err(e.to_string()))?;
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}

fn draw_color_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    parameter: &str,
    pmin: f64,
    pmax: f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (top, bottom, left, width) = (60, 440, 20, 30);
    let steps = 100;
    for k in 0..steps {
        let u = 1.0 - k as f64 / steps as f64;
        let y = top + (bottom - top) * k / steps;
        let y2 = top + (bottom - top) * (k + 1) / steps;
        area.draw(&Rectangle::new(
            [(left, y), (left + width, y2)],
            color(u).filled(),
        ))?;
    }
    let font = ("sans-serif", 15).into_font();
    let label = |v: f64| {
        if v.abs() >= 1.0 {
            format!("{v:.0}")
        } else {
            format!("{v:.4}")
        }
    };
    area.draw(&Text::new(label(pmax), (left, top - 22), font.clone()))?;
    area.draw(&Text::new(label(pmin), (left, bottom + 6), font.clone()))?;
    area.draw(&Text::new(
        parameter.to_string(),
        (left - 10, bottom + 30),
        font,
    ))?;
    Ok(())
}
