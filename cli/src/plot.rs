//! All plotting of kane, drawn with plotters' bitmap backend and the DejaVu Sans font shipped in
//! `assets/fonts/` (no system libraries):
//!
//! - [`family_png`]: family figures like the paper's Figs. 3, 4, 8 and 20 (three projections of
//!   each orbit, colored by the family parameter);
//! - [`plot_series`] and [`plot_stacked`]: time histories like the paper's Figs. 5-7 (angles
//!   against revolutions, solid and dashed lines), in one panel or several sharing the x axis;
//! - [`plot_orbit_projections`]: x-y, x-z and y-z projections of tracks in km (Fig. 12);
//! - [`region_map_png`]: a plane of cells colored by region (the inertia-ratio stability map).

use plotters::element::DashedPathElement;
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
    /// A time-series or track plot has no finite data (the string names the plot).
    #[error("nothing to plot in {0}: no finite points")]
    NoData(String),
    /// Inconsistent input, e.g. a series whose x and y differ in length.
    #[error("{0}")]
    Input(String),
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

// ---------------------------------------------------------------------------------------------
// Time series and orbit tracks.

/// One curve of a time-series plot.
///
/// Colors are assigned by position: the k-th solid series and the k-th dashed series of a
/// panel share the k-th palette color, so "unperturbed" (solid) and "perturbed" (dashed)
/// versions of the same case match, in whichever order they are passed. Points where x or y
/// is not finite break the line. An empty label leaves the series out of the legend.
#[derive(Debug, Clone, Copy)]
pub struct Series<'a> {
    /// Legend text ("" for none).
    pub label: &'a str,
    /// Abscissae (e.g. revolutions).
    pub x: &'a [f64],
    /// Ordinates, as many as `x` (e.g. degrees).
    pub y: &'a [f64],
    /// Draw dashed (the paper's "perturbed") instead of solid.
    pub dashed: bool,
}

/// Categorical colors (Tableau 10, with black first as in the paper).
const PALETTE: [RGBColor; 10] = [
    RGBColor(0, 0, 0),
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(23, 190, 207),
];

/// Dash and gap lengths of dashed lines, pixels.
const DASH: (u32, u32) = (9, 6);

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

/// The k-th solid and the k-th dashed series get the same color.
fn series_colors(series: &[Series]) -> Vec<RGBColor> {
    let (mut solid, mut dashed) = (0, 0);
    series
        .iter()
        .map(|s| {
            let k = if s.dashed { &mut dashed } else { &mut solid };
            *k += 1;
            PALETTE[(*k - 1) % PALETTE.len()]
        })
        .collect()
}

/// Smallest and largest finite value.
fn finite_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((a, b)) => Some((a.min(v), b.max(v))),
        })
}

/// `range` widened by 5% on each side (a flat range gets a width of its own).
fn padded((lo, hi): (f64, f64), pad: f64) -> (f64, f64) {
    let span = hi - lo;
    let scale = lo.abs().max(hi.abs());
    if span > 1e-9 * scale && span > 1e-300 {
        (lo - pad * span, hi + pad * span)
    } else {
        let w = if scale > 0.0 { 0.05 * scale } else { 1.0 };
        (lo - w, hi + w)
    }
}

/// Tick labels with as many digits as the span of the axis needs, and no "-0": fixed-point
/// while that takes at most four decimals and the values stay below 1e6, otherwise in
/// scientific notation (an axis of |delta| from 1e-13 to 1e-10 km reads 2.0e-11, not
/// 0.000000000020).
fn tick_label(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let span = (hi - lo).abs().max(f64::MIN_POSITIVE);
    let magnitude = lo.abs().max(hi.abs()).max(f64::MIN_POSITIVE);
    let decimals = 1.0 - span.log10().floor();
    let scientific = decimals > 4.0 || magnitude >= 1e6;
    let decimals = decimals.clamp(0.0, 12.0) as usize;
    let mantissa_digits =
        (magnitude.log10().floor() - span.log10().floor() + 1.0).clamp(0.0, 12.0) as usize;
    move |v: &f64| {
        let v = if v.abs() < 1e-9 * span { 0.0 } else { *v };
        match (scientific, v == 0.0) {
            (true, true) => "0".to_string(),
            (true, false) => format!("{v:.mantissa_digits$e}"),
            (false, _) => format!("{v:.decimals$}"),
        }
    }
}

/// The finite stretches of a polyline.
fn finite_runs(points: impl Iterator<Item = (f64, f64)>) -> Vec<Vec<(f64, f64)>> {
    let mut runs = vec![Vec::new()];
    for (x, y) in points {
        if x.is_finite() && y.is_finite() {
            runs.last_mut().expect("never empty").push((x, y));
        } else if !runs.last().expect("never empty").is_empty() {
            runs.push(Vec::new());
        }
    }
    runs.retain(|r| !r.is_empty());
    runs
}

/// `area` with `title` on top, in the largest font size up to `size` that fits the width.
fn titled<'a>(area: &Area<'a>, title: &str, size: u32) -> Result<Area<'a>, String> {
    let width = area.dim_in_pixel().0.saturating_sub(20);
    let mut size = size;
    while size > 10 {
        let style: TextStyle = ("sans-serif", size).into();
        let (w, _) = area
            .estimate_text_size(title, &style)
            .map_err(|e| e.to_string())?;
        if w <= width {
            break;
        }
        size -= 1;
    }
    area.titled(title, ("sans-serif", size))
        .map_err(|e| e.to_string())
}

/// The pieces of a polyline to stroke, each a two-point segment in data coordinates.
///
/// plotters fills a line wider than one pixel as a single polygon (the outline out along one
/// side and back along the other) with an even-odd rule, so a path that overlaps itself, such
/// as an orbit over several revolutions or a dense oscillation, gets holes where it does;
/// separate segments are filled one by one. Consecutive points that land in the same pixel
/// (`pixel` maps data to backend coordinates) are merged first. `dash = Some((on, off))`
/// keeps only the "on" stretches of a dash pattern measured in pixels along the line and
/// continued across points.
fn stroke_pieces(
    run: &[(f64, f64)],
    pixel: &dyn Fn((f64, f64)) -> (i32, i32),
    dash: Option<(f64, f64)>,
) -> Vec<[(f64, f64); 2]> {
    let Some(&first) = run.first() else {
        return Vec::new();
    };
    let mut kept = vec![(first, pixel(first))];
    for &p in &run[1..] {
        let q = pixel(p);
        if q != kept[kept.len() - 1].1 {
            kept.push((p, q));
        }
    }
    // End exactly at the last point, not at the first one in its pixel.
    if let (Some(&last), Some(end)) = (run.last(), kept.last_mut()) {
        *end = (last, end.1);
    }
    let Some((on, off)) = dash.filter(|&(on, off)| on > 0.0 && off > 0.0) else {
        return kept.windows(2).map(|w| [w[0].0, w[1].0]).collect();
    };
    let period = on + off;
    let lerp =
        |a: (f64, f64), b: (f64, f64), t: f64| (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
    let mut out = Vec::new();
    let mut phase = 0.0; // distance into the current on + off period, pixels
    for w in kept.windows(2) {
        let ((a, pa), (b, pb)) = (w[0], w[1]);
        let len = f64::from(pb.0 - pa.0).hypot(f64::from(pb.1 - pa.1));
        let mut done = 0.0;
        while done < len {
            let drawing = phase < on;
            let step = (if drawing { on - phase } else { period - phase }).min(len - done);
            if drawing {
                out.push([lerp(a, b, done / len), lerp(a, b, (done + step) / len)]);
            }
            done += step;
            phase += step;
            if phase >= period {
                phase -= period;
            }
        }
    }
    out
}

/// Where the legend goes: the corner of the plot whose legend-sized box (fractions `fx`, `fy`
/// of the plot's width and height) holds the fewest pieces of line, and whether that corner is
/// clear. Lines are sampled along each segment, not only at their points.
fn legend_corner(
    series: &[Series],
    x: (f64, f64),
    y: (f64, f64),
    (fx, fy): (f64, f64),
) -> (Corner, bool) {
    let (wx, wy) = (fx * (x.1 - x.0), fy * (y.1 - y.0));
    // Preference order on ties: upper right, upper left, lower right, lower left.
    let corners = [
        (Corner::UpperRight, true, true),
        (Corner::UpperLeft, false, true),
        (Corner::LowerRight, true, false),
        (Corner::LowerLeft, false, false),
    ];
    let count = |right: bool, upper: bool| {
        let inside = |(px, py): (f64, f64)| {
            let inx = if right { px > x.1 - wx } else { px < x.0 + wx };
            let iny = if upper { py > y.1 - wy } else { py < y.0 + wy };
            inx && iny
        };
        let mut n = 0;
        for s in series {
            for run in finite_runs(s.x.iter().copied().zip(s.y.iter().copied())) {
                n += usize::from(inside(run[0]));
                for w in run.windows(2) {
                    let ((x0, y0), (x1, y1)) = (w[0], w[1]);
                    n += [0.25, 0.5, 0.75, 1.0]
                        .iter()
                        .filter(|&&t| inside((x0 + t * (x1 - x0), y0 + t * (y1 - y0))))
                        .count();
                }
            }
        }
        n
    };
    let mut best = (usize::MAX, Corner::UpperRight);
    for (pos, right, upper) in corners {
        let n = count(right, upper);
        if n < best.0 {
            best = (n, pos);
        }
    }
    (best.1, best.0 == 0)
}

fn check_series(what: &str, series: &[Series]) -> Result<(), PlotError> {
    for s in series {
        if s.x.len() != s.y.len() {
            return Err(PlotError::Input(format!(
                "{what}: series \"{}\" has {} x values but {} y values",
                s.label,
                s.x.len(),
                s.y.len()
            )));
        }
    }
    Ok(())
}

fn series_x_range<'s>(series: impl Iterator<Item = &'s Series<'s>>) -> Option<(f64, f64)> {
    finite_range(series.flat_map(|s| {
        s.x.iter()
            .zip(s.y)
            .filter(|(_, y)| y.is_finite())
            .map(|(x, _)| *x)
    }))
}

/// A corner of a plot.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Corner {
    UpperRight,
    UpperLeft,
    LowerRight,
    LowerLeft,
}

impl Corner {
    fn position(self) -> SeriesLabelPosition {
        match self {
            Corner::UpperRight => SeriesLabelPosition::UpperRight,
            Corner::UpperLeft => SeriesLabelPosition::UpperLeft,
            Corner::LowerRight => SeriesLabelPosition::LowerRight,
            Corner::LowerLeft => SeriesLabelPosition::LowerLeft,
        }
    }
}

/// Where a panel's legend goes.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Placement {
    /// No labelled series.
    Nothing,
    /// Inside, in a corner the data leave clear.
    Corner(Corner),
    /// Inside at the upper right, the top of the y axis raised so that the data stay out of
    /// the top fraction (this value) of the plot.
    Headroom(f64),
    /// In a strip to the right of the plots, drawn by the caller.
    Outside,
}

/// Legend entries of a panel (label, color, dashed): labelled series with finite points.
fn legend_entries<'s>(series: &[Series<'s>]) -> Vec<(&'s str, RGBColor, bool)> {
    series
        .iter()
        .zip(series_colors(series))
        .filter(|(s, _)| {
            !s.label.is_empty()
                && s.x
                    .iter()
                    .zip(s.y)
                    .any(|(x, y)| x.is_finite() && y.is_finite())
        })
        .map(|(s, c)| (s.label, c, s.dashed))
        .collect()
}

fn y_range_of(series: &[Series]) -> (f64, f64) {
    finite_range(series.iter().flat_map(|s| {
        s.x.iter()
            .zip(s.y)
            .filter(|(x, _)| x.is_finite())
            .map(|(_, y)| *y)
    }))
    .map(|r| padded(r, 0.05))
    .unwrap_or((-1.0, 1.0))
}

/// Panel layout, pixels: y label area, margins, x label area with and without the x label.
const Y_AREA: u32 = 85;
const MARGIN: u32 = 12;
const MARGIN_RIGHT: u32 = 25;
const X_AREA: (u32, u32) = (50, 30);

/// Legend box size in pixels as plotters draws it: 38 px of sample line, then the text, rows
/// of about 20 px.
fn legend_size(entries: &[(&str, RGBColor, bool)]) -> (f64, f64) {
    let longest = entries
        .iter()
        .map(|e| e.0.chars().count())
        .max()
        .unwrap_or(0);
    (
        38.0 + 9.0 * longest as f64 + 36.0,
        20.0 * entries.len() as f64 + 30.0,
    )
}

/// Find a clear corner for the legend of a panel of `size` pixels, else head room if the
/// legend is short enough, else a place outside.
fn plan_legend(series: &[Series], x_range: (f64, f64), size: (u32, u32), x_area: u32) -> Placement {
    let entries = legend_entries(series);
    if entries.is_empty() {
        return Placement::Nothing;
    }
    let plot_w = (f64::from(size.0) - f64::from(Y_AREA + MARGIN + MARGIN_RIGHT)).max(50.0);
    let plot_h = (f64::from(size.1) - f64::from(x_area + 2 * MARGIN)).max(50.0);
    let (lw, lh) = legend_size(&entries);
    let (fx, fy) = (lw / plot_w, lh / plot_h);
    let (position, clear) = legend_corner(series, x_range, y_range_of(series), (fx, fy));
    if clear && fx < 0.9 {
        Placement::Corner(position)
    } else if fy <= 0.35 && fx < 0.9 {
        Placement::Headroom(fy)
    } else {
        Placement::Outside
    }
}

/// One panel of series on `area`; `x_label` None leaves the x axis undescribed.
fn draw_series_panel(
    area: &Area,
    x_range: (f64, f64),
    x_label: Option<&str>,
    y_label: &str,
    series: &[Series],
    placement: Placement,
) -> Result<(), String> {
    let mut y_range = y_range_of(series);
    if let Placement::Headroom(fy) = placement {
        y_range.1 = y_range.0 + (y_range.1 - y_range.0) / (1.0 - fy);
    }
    let mut chart = ChartBuilder::on(area)
        .margin(MARGIN)
        .margin_right(MARGIN_RIGHT)
        .x_label_area_size(if x_label.is_some() {
            X_AREA.0
        } else {
            X_AREA.1
        })
        .y_label_area_size(Y_AREA)
        .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
        .map_err(|e| e.to_string())?;
    let x_fmt = tick_label(x_range.0, x_range.1);
    let y_fmt = tick_label(y_range.0, y_range.1);
    chart
        .configure_mesh()
        .x_desc(x_label.unwrap_or(""))
        .y_desc(y_label)
        .x_labels(10)
        .y_labels(7)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(205, 205, 205))
        .draw()
        .map_err(|e| e.to_string())?;
    let colors = series_colors(series);
    let inside = matches!(placement, Placement::Corner(_) | Placement::Headroom(_));
    for (s, &c) in series.iter().zip(&colors) {
        let style = c.stroke_width(2);
        let dash = s.dashed.then_some((f64::from(DASH.0), f64::from(DASH.1)));
        let runs = finite_runs(s.x.iter().copied().zip(s.y.iter().copied()));
        let pieces: Vec<[(f64, f64); 2]> = runs
            .iter()
            .flat_map(|run| stroke_pieces(run, &|p| chart.backend_coord(&p), dash))
            .collect();
        let ann = chart
            .draw_series(
                pieces
                    .into_iter()
                    .map(|[a, b]| PathElement::new(vec![a, b], style)),
            )
            .map_err(|e| e.to_string())?;
        if inside && !s.label.is_empty() && !runs.is_empty() {
            let dashed = s.dashed;
            ann.label(s.label)
                .legend(move |(x, y)| legend_sample((x, y), dashed, style));
        }
    }
    if inside {
        let position = match placement {
            Placement::Corner(c) => c.position(),
            _ => SeriesLabelPosition::UpperRight,
        };
        chart
            .configure_series_labels()
            .position(position)
            .margin(MARGIN)
            .legend_area_size(38)
            .label_font(("sans-serif", 15))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// A 30 px legend sample line starting at `(x, y)`.
fn legend_sample(
    (x, y): (i32, i32),
    dashed: bool,
    style: ShapeStyle,
) -> DashedPathElement<std::vec::IntoIter<(i32, i32)>, u32> {
    let (on, off) = if dashed { DASH } else { (30, 0) };
    DashedPathElement::new(vec![(x, y), (x + 30, y)], on, off, style)
}

/// A legend drawn as a list on `area` (outside any chart), first row at `top` pixels.
fn draw_legend_list(
    area: &Area,
    entries: &[(&str, RGBColor, bool)],
    top: i32,
) -> Result<(), String> {
    let font = ("sans-serif", 15).into_font();
    for (k, &(label, c, dashed)) in entries.iter().enumerate() {
        let y = top + 24 * k as i32;
        area.draw(&legend_sample((10, y), dashed, c.stroke_width(2)))
            .map_err(|e| e.to_string())?;
        area.draw(&Text::new(label.to_string(), (48, y - 9), font.clone()))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Draw `series` in one panel, with a legend, into the PNG `path` (1100 x 650), like the
/// paper's Figs. 5-7 (angles in degrees against revolutions, solid "unperturbed" and dashed
/// "perturbed" lines). See [`Series`] for colors and gaps.
///
/// The legend goes in a corner the lines leave clear; failing that, the top of the y axis is
/// raised to make room for it at the upper right; if it is too tall for that, it goes in a
/// strip to the right of the plot (which makes the image wider).
pub fn plot_series(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> Result<(), PlotError> {
    plot_panels(path, title, x_label, &[(y_label, series)], (1100, 650))
}

/// Draw several panels stacked vertically, sharing the x range and `x_label` (written under
/// the bottom panel), into the PNG `path` (1100 wide, 300 per panel): e.g. theta, phi and psi
/// against revolutions. Each panel is `(y label, series)` with its own y range and legend;
/// colors follow [`Series`] within each panel, so the same order gives the same colors.
/// Legends are placed as in [`plot_series`]; if any panel's needs the strip, all go there,
/// drawn once when every panel has the same entries.
pub fn plot_stacked(
    path: &Path,
    title: &str,
    x_label: &str,
    panels: &[(&str, Vec<Series>)],
) -> Result<(), PlotError> {
    let panels: Vec<(&str, &[Series])> = panels.iter().map(|(l, s)| (*l, &s[..])).collect();
    let height = 60 + 300 * panels.len().max(1) as u32;
    plot_panels(path, title, x_label, &panels, (1100, height))
}

fn plot_panels(
    path: &Path,
    title: &str,
    x_label: &str,
    panels: &[(&str, &[Series])],
    size: (u32, u32),
) -> Result<(), PlotError> {
    for (_, series) in panels {
        check_series(title, series)?;
    }
    let x_range = series_x_range(panels.iter().flat_map(|(_, s)| s.iter()))
        .ok_or_else(|| PlotError::NoData(title.to_string()))?;
    let x_range = padded(x_range, 0.0);
    let n = panels.len();
    let x_area = |k: usize| if k + 1 == n { X_AREA.0 } else { X_AREA.1 };
    // Legends inside where they fit; if one does not, all go to a strip at the right (once,
    // if every panel has the same entries).
    let panel_size = (size.0, size.1.saturating_sub(40) / n as u32);
    let mut plans: Vec<Placement> = panels
        .iter()
        .enumerate()
        .map(|(k, (_, s))| plan_legend(s, x_range, panel_size, x_area(k)))
        .collect();
    let entries: Vec<_> = panels.iter().map(|(_, s)| legend_entries(s)).collect();
    let outside = plans.contains(&Placement::Outside);
    let strip = if outside {
        for p in plans.iter_mut() {
            if *p != Placement::Nothing {
                *p = Placement::Outside;
            }
        }
        let longest = entries
            .iter()
            .flatten()
            .map(|e| e.0.chars().count())
            .max()
            .unwrap_or(0);
        (70 + 9 * longest as u32).clamp(160, 420)
    } else {
        0
    };
    register()?;
    let err = |e: String| PlotError::Draw {
        path: path.display().to_string(),
        message: e,
    };
    let root = BitMapBackend::new(path, (size.0 + strip, size.1)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let root = titled(&root, title, 24).map_err(err)?;
    let (plots, legend) = root.split_horizontally(size.0);
    let areas = plots.split_evenly((n, 1));
    for (k, (area, (y_label, series))) in areas.iter().zip(panels).enumerate() {
        let last = k + 1 == n;
        draw_series_panel(
            area,
            x_range,
            last.then_some(x_label),
            y_label,
            series,
            plans[k],
        )
        .map_err(err)?;
    }
    if outside {
        let top = (MARGIN + 10) as i32;
        if entries.windows(2).all(|w| w[0] == w[1]) {
            draw_legend_list(&legend, &entries[0], top).map_err(err)?;
        } else {
            for (area, e) in legend.split_evenly((n, 1)).iter().zip(&entries) {
                draw_legend_list(area, e, top).map_err(err)?;
            }
        }
    }
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}

/// Draw the x-y, x-z and y-z projections of `tracks` (name, points in km) into the PNG `path`,
/// one color per track (the [`Series`] palette, in order), a dot at each track's first point,
/// and a legend at the right, like the family plots and the paper's Fig. 12. Each panel has
/// its own ranges; non-finite points break a track.
pub fn plot_orbit_projections(
    path: &Path,
    title: &str,
    tracks: &[(&str, &[[f64; 3]])],
) -> Result<(), PlotError> {
    let tracks: Vec<Track> = tracks
        .iter()
        .enumerate()
        .map(|(k, &(label, points))| Track {
            label,
            color: PALETTE[k % PALETTE.len()],
            points,
            mark: Mark::Line,
        })
        .collect();
    plot_projections(path, title, &tracks)
}

/// How a [`Track`] is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    /// A line through the points (broken at non-finite points), a dot at its first point.
    Line,
    /// A filled dot at every point.
    Dots,
}

/// One labelled set of points (km) of [`plot_projections`].
pub struct Track<'a> {
    /// Legend label.
    pub label: &'a str,
    /// Color.
    pub color: RGBColor,
    /// Points in km, `a` frame; non-finite points break a line.
    pub points: &'a [[f64; 3]],
    /// Line or dots.
    pub mark: Mark,
}

/// Draw the x-y, x-z and y-z projections of `tracks` into the PNG `path` (each with its own
/// color and mark), with a legend at the right. Each panel has its own ranges.
pub fn plot_projections(path: &Path, title: &str, tracks: &[Track]) -> Result<(), PlotError> {
    let range = |k: usize| {
        finite_range(
            tracks
                .iter()
                .flat_map(|t| t.points.iter())
                .filter(|p| p.iter().all(|v| v.is_finite()))
                .map(|p| p[k]),
        )
    };
    let ranges = match (range(0), range(1), range(2)) {
        (Some(x), Some(y), Some(z)) => [x, y, z].map(|r| padded(r, 0.05)),
        _ => return Err(PlotError::NoData(title.to_string())),
    };
    register()?;
    let err = |e: String| PlotError::Draw {
        path: path.display().to_string(),
        message: e,
    };
    let longest = tracks
        .iter()
        .map(|t| t.label.chars().count())
        .max()
        .unwrap_or(0);
    // No labels (a single run, named by the title): no legend column.
    let legend_width = if longest == 0 {
        0
    } else {
        (60 + 9 * longest as u32).clamp(120, 420)
    };
    let root = BitMapBackend::new(path, (1440 + legend_width, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let root = titled(&root, title, 24).map_err(err)?;
    let (plots, legend) = root.split_horizontally(1440);
    let views = [
        (0, 1, "x (km)", "y (km)"),
        (0, 2, "x (km)", "z (km)"),
        (1, 2, "y (km)", "z (km)"),
    ];
    for (area, &(i, j, xl, yl)) in plots.split_evenly((1, 3)).iter().zip(&views) {
        let ((x0, x1), (y0, y1)) = (ranges[i], ranges[j]);
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .margin_right(22)
            .x_label_area_size(48)
            .y_label_area_size(85)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(e.to_string()))?;
        let x_fmt = tick_label(x0, x1);
        let y_fmt = tick_label(y0, y1);
        chart
            .configure_mesh()
            .x_desc(xl)
            .y_desc(yl)
            .x_labels(5)
            .y_labels(6)
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .light_line_style(RGBColor(235, 235, 235))
            .bold_line_style(RGBColor(205, 205, 205))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        for track in tracks {
            let c = track.color;
            if track.mark == Mark::Dots {
                chart
                    .draw_series(
                        track
                            .points
                            .iter()
                            .filter(|p| p.iter().all(|v| v.is_finite()))
                            .map(|p| Circle::new((p[i], p[j]), 5, c.filled())),
                    )
                    .map_err(|e| err(e.to_string()))?;
                continue;
            }
            let runs = finite_runs(track.points.iter().map(|p| {
                if p.iter().all(|v| v.is_finite()) {
                    (p[i], p[j])
                } else {
                    (f64::NAN, f64::NAN)
                }
            }));
            if let Some(&start) = runs.first().and_then(|r| r.first()) {
                chart
                    .draw_series(std::iter::once(Circle::new(start, 4, c.filled())))
                    .map_err(|e| err(e.to_string()))?;
            }
            let pieces: Vec<[(f64, f64); 2]> = runs
                .iter()
                .flat_map(|run| stroke_pieces(run, &|p| chart.backend_coord(&p), None))
                .collect();
            chart
                .draw_series(
                    pieces
                        .into_iter()
                        .map(|[a, b]| PathElement::new(vec![a, b], c.stroke_width(2))),
                )
                .map_err(|e| err(e.to_string()))?;
        }
    }
    let entries: Vec<(&str, RGBColor, bool)> = tracks
        .iter()
        .filter(|t| !t.label.is_empty())
        .map(|t| (t.label, t.color, false))
        .collect();
    draw_legend_list(&legend, &entries, 70).map_err(err)?;
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_switch_to_scientific_for_tiny_and_huge_axes() {
        let degrees = tick_label(-30.0, 45.0);
        assert_eq!(
            (degrees(&-20.0), degrees(&-1e-12)),
            ("-20".into(), "0".into())
        );
        assert_eq!(tick_label(0.0, 0.02)(&0.015), "0.015");
        // |delta| of a run that stays put: 1e-13 .. 1e-10 km.
        let tiny = tick_label(1e-13, 1e-10);
        assert_eq!((tiny(&2e-11), tiny(&0.0)), ("2.00e-11".into(), "0".into()));
        // A small span far from zero keeps the digits that tell the ticks apart.
        assert_eq!(tick_label(384_400.0, 384_400.5)(&384_400.25), "384400.25");
        assert_eq!(
            tick_label(3.844e8, 3.844e8 + 50.0)(&384_400_025.0),
            "3.84400025e8"
        );
        assert_eq!(tick_label(0.0, 4.0e8)(&1.0e8), "1.0e8");
    }

    #[test]
    fn stroke_pieces_merge_pixels_and_dash_along_the_line() {
        // Identity "pixels" at a scale of 10 per unit: x in [0, 10] is 100 px long.
        let pixel = |p: (f64, f64)| ((p.0 * 10.0).round() as i32, (p.1 * 10.0).round() as i32);
        let run: Vec<(f64, f64)> = (0..=1000).map(|i| (i as f64 * 0.01, 0.0)).collect();
        let solid = stroke_pieces(&run, &pixel, None);
        assert_eq!(solid.len(), 100);
        let dashed = stroke_pieces(&run, &pixel, Some((9.0, 6.0)));
        assert_eq!(solid[0][0], (0.0, 0.0));
        assert_eq!(solid[99][1], (10.0, 0.0));
        // 100 px: six full periods (54 px on) and 10 px of the seventh (9 px on), give or take
        // the half pixels of merging, in seven dashes.
        let lengths: Vec<f64> = dashed.iter().map(|[a, b]| (b.0 - a.0) * 10.0).collect();
        assert!(lengths.iter().all(|&l| l > 0.0 && l <= 9.5), "{lengths:?}");
        let total: f64 = lengths.iter().sum();
        assert!((total - 63.0).abs() < 1.5, "{total}");
        let mut starts: Vec<f64> = Vec::new();
        for w in dashed.windows(2) {
            if w[1][0] != w[0][1] {
                starts.push(w[1][0].0);
            }
        }
        assert_eq!(starts.len(), 6, "{starts:?}");
        assert!(stroke_pieces(&[], &pixel, None).is_empty());
        assert!(stroke_pieces(&[(0.0, 0.0), (0.01, 0.0)], &pixel, None).is_empty());
    }
}

// ---------------------------------------------------------------------------------------------
// Region maps.

/// One cell of a region map: its centre and the index of its region.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapCell {
    /// Abscissa of the cell's centre.
    pub x: f64,
    /// Ordinate of the cell's centre.
    pub y: f64,
    /// Index into the map's region labels.
    pub region: usize,
}

/// Region colors: light green, orange, blue, grey, then the palette.
const REGION_COLORS: [RGBColor; 4] = [
    RGBColor(150, 215, 140),
    RGBColor(250, 190, 110),
    RGBColor(140, 180, 230),
    RGBColor(200, 200, 200),
];

/// Draw a map of `n` x `n` square cells over [-1, 1]^2 colored by region (in the style of the
/// DeBra-Delp diagram), the diagonal y = x dashed, `markers` as labelled black dots, and a
/// legend of `regions` at the right, into the PNG `path` (900 x 700).
pub fn region_map_png(
    path: &Path,
    title: &str,
    axes: (&str, &str),
    n: usize,
    cells: &[MapCell],
    regions: &[&str],
    markers: &[(f64, f64, &str)],
) -> Result<(), PlotError> {
    if cells.is_empty() || n == 0 {
        return Err(PlotError::Empty);
    }
    if let Some(c) = cells.iter().find(|c| c.region >= regions.len()) {
        return Err(PlotError::Input(format!(
            "a map cell has region {} of {}",
            c.region,
            regions.len()
        )));
    }
    register()?;
    let err = |e: String| PlotError::Draw {
        path: path.display().to_string(),
        message: e,
    };
    let region_color = |k: usize| {
        REGION_COLORS
            .get(k)
            .copied()
            .unwrap_or(PALETTE[k % PALETTE.len()])
    };
    let root = BitMapBackend::new(path, (900, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let root = titled(&root, title, 22).map_err(err)?;
    let (plot, legend) = root.split_horizontally(680);
    let mut chart = ChartBuilder::on(&plot)
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(-1.0..1.0, -1.0..1.0)
        .map_err(|e| err(e.to_string()))?;
    let half = 1.0 / n as f64;
    chart
        .draw_series(cells.iter().map(|c| {
            Rectangle::new(
                [(c.x - half, c.y - half), (c.x + half, c.y + half)],
                region_color(c.region).filled(),
            )
        }))
        .map_err(|e| err(e.to_string()))?;
    chart
        .configure_mesh()
        .x_desc(axes.0)
        .y_desc(axes.1)
        .x_labels(9)
        .y_labels(9)
        .disable_mesh()
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(|e| err(e.to_string()))?;
    chart
        .draw_series(std::iter::once(DashedPathElement::new(
            vec![(-1.0, -1.0), (1.0, 1.0)],
            DASH.0,
            DASH.1,
            BLACK.stroke_width(1),
        )))
        .map_err(|e| err(e.to_string()))?;
    for &(x, y, label) in markers {
        chart
            .draw_series(std::iter::once(Circle::new((x, y), 5, BLACK.filled())))
            .map_err(|e| err(e.to_string()))?;
        chart
            .draw_series(std::iter::once(Text::new(
                label.to_string(),
                (x + 0.03, y + 0.03),
                ("sans-serif", 15).into_font(),
            )))
            .map_err(|e| err(e.to_string()))?;
    }
    let font = ("sans-serif", 15).into_font();
    for (k, label) in regions.iter().enumerate() {
        let y = 60 + 30 * k as i32;
        legend
            .draw(&Rectangle::new(
                [(10, y - 8), (32, y + 8)],
                region_color(k).filled(),
            ))
            .map_err(|e| err(e.to_string()))?;
        legend
            .draw(&Text::new(label.to_string(), (40, y - 8), font.clone()))
            .map_err(|e| err(e.to_string()))?;
    }
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}
