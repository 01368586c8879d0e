//! The parts every figure shares: the chart with title, axes, grid and a closed frame, and the
//! legend panel on its right.

use crate::PlotError;
use crate::axis::Axis;
use crate::geom::{Rect, finite};
use crate::legend::{Entry, draw_legend, legend_width};
use plotters::coord::Shift;
use plotters::prelude::*;

/// The backend every figure draws on.
pub(crate) type SvgBackend<'a> = SVGBackend<'a>;

/// The chart type of every figure.
pub(crate) type Chart<'a, 'b> = ChartContext<'a, SvgBackend<'b>, Cartesian2d<Axis, Axis>>;

/// Title font size.
const TITLE_FONT: f64 = 20.0;
/// Tick label font size.
const TICK_FONT: f64 = 13.0;
/// Axis description font size.
const DESC_FONT: f64 = 15.0;

/// What the chart needs besides the axes.
pub(crate) struct Labels<'t> {
    pub title: &'t str,
    pub x: &'t str,
    pub y: &'t str,
}

/// Splits off a legend panel on the right of `root` when there are entries; returns the
/// chart area and the legend area.
pub(crate) fn split_for_legend<'b>(
    root: &DrawingArea<SvgBackend<'b>, Shift>,
    entries: &[Entry],
) -> (
    DrawingArea<SvgBackend<'b>, Shift>,
    Option<DrawingArea<SvgBackend<'b>, Shift>>,
) {
    if entries.is_empty() {
        return (root.clone(), None);
    }
    let (w, _) = root.dim_in_pixel();
    let lw = legend_width(entries).min(w / 2);
    let (left, right) = root.split_horizontally(w - lw);
    (left, Some(right))
}

/// Width (px) for the y tick labels plus the y description.
fn y_label_area(y: &Axis) -> u32 {
    let longest = y
        .major_ticks()
        .iter()
        .map(|v| y.label(*v).chars().count())
        .max()
        .unwrap_or(1) as f64;
    (longest * TICK_FONT / 1.24 * 0.75 + 32.0).ceil() as u32
}

/// Builds the chart with title, grid, ticks, axis descriptions and a frame around the
/// plotting area. `extra_left` widens the area left of the plot (for row labels).
pub(crate) fn build_chart<'a, 'b>(
    area: &'a DrawingArea<SvgBackend<'b>, Shift>,
    labels: &Labels<'_>,
    x: Axis,
    y: Axis,
    y_area: Option<u32>,
) -> Result<Chart<'a, 'b>, PlotError> {
    let y_area = y_area.unwrap_or_else(|| y_label_area(&y));
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(12)
        .margin_right(18)
        .x_label_area_size(48)
        .y_label_area_size(y_area);
    if !labels.title.is_empty() {
        builder.caption(labels.title, ("sans-serif", TITLE_FONT).into_font());
    }
    let (xa, ya) = (x.clone(), y.clone());
    let mut chart = builder.build_cartesian_2d(x, y)?;
    let xf = move |v: &f64| xa.label(*v);
    let yf = move |v: &f64| ya.label(*v);
    chart
        .configure_mesh()
        .x_desc(labels.x)
        .y_desc(labels.y)
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .x_labels(64)
        .y_labels(64)
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(218, 218, 218))
        .axis_style(RGBColor(60, 60, 60))
        .label_style(("sans-serif", TICK_FONT).into_font())
        .axis_desc_style(("sans-serif", DESC_FONT).into_font())
        .draw()?;
    Ok(chart)
}

/// Closes the frame around the plotting area: plotters draws the left and bottom axes, this
/// adds the top and right sides.
pub(crate) fn draw_frame(chart: &Chart<'_, '_>) -> Result<(), PlotError> {
    let (x0, x1) = chart.x_range().into_inner_pair();
    let (y0, y1) = chart.y_range().into_inner_pair();
    chart.plotting_area().draw(&PathElement::new(
        vec![(x0, y1), (x1, y1), (x1, y0)],
        ShapeStyle::from(RGBColor(60, 60, 60)).stroke_width(1),
    ))?;
    Ok(())
}

/// The plotting area's pixel corners (left, top, right, bottom), inclusive.
pub(crate) fn plot_area(chart: &Chart<'_, '_>) -> (i32, i32, i32, i32) {
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    (xr.start, yr.start, xr.end - 1, yr.end - 1)
}

/// Draws the legend beside the plot, its top level with the plotting area's top.
pub(crate) fn finish_legend(
    chart: &Chart<'_, '_>,
    legend: Option<&DrawingArea<SvgBackend<'_>, Shift>>,
    entries: &[Entry],
) -> Result<(), PlotError> {
    if let Some(area) = legend {
        let (_, top, _, _) = plot_area(chart);
        let offset = area.get_base_pixel().1;
        draw_legend(area, entries, top - offset + 4)?;
    }
    Ok(())
}

/// Splits a range into its ends.
trait Pair {
    fn into_inner_pair(self) -> (f64, f64);
}

impl Pair for std::ops::Range<f64> {
    fn into_inner_pair(self) -> (f64, f64) {
        (self.start, self.end)
    }
}

/// The chart's view as a clipping rectangle in data coordinates.
pub(crate) fn view_rect(chart: &Chart<'_, '_>) -> Rect {
    Rect {
        x: chart.x_range().into_inner_pair(),
        y: chart.y_range().into_inner_pair(),
    }
}

/// Draws a polyline in data coordinates, broken at non-finite points and clipped to the
/// view. Returns the number of `<polyline>` pieces drawn.
pub(crate) fn draw_curve(
    chart: &mut Chart<'_, '_>,
    points: &[[f64; 2]],
    style: ShapeStyle,
) -> Result<usize, PlotError> {
    let rect = view_rect(chart);
    let mut n = 0;
    for piece in rect.clip_polyline(points) {
        if piece.len() >= 2 {
            chart.draw_series(LineSeries::new(piece.iter().map(|p| (p[0], p[1])), style))?;
            n += 1;
        }
    }
    Ok(n)
}

/// Draws a filled round marker at each finite point inside the view; returns how many.
pub(crate) fn draw_markers(
    chart: &mut Chart<'_, '_>,
    points: &[[f64; 2]],
    style: ShapeStyle,
    radius: u32,
) -> Result<usize, PlotError> {
    let rect = view_rect(chart);
    let inside: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| finite(**p) && rect.contains(**p))
        .map(|p| (p[0], p[1]))
        .collect();
    let n = inside.len();
    chart.draw_series(inside.into_iter().map(|p| Circle::new(p, radius, style)))?;
    Ok(n)
}
