//! Anytime curves: best cost against iterations per planner, a median line over a shaded
//! band (e.g. a 95% interval across trials).

use crate::axis::{Axis, pad_linear, pad_log};
use crate::frame::{
    Labels, build_chart, draw_curve, draw_frame, finish_legend, plot_area, split_for_legend,
};
use crate::legend::{Entry, Swatch, rgb};
use crate::{PlotError, Rendered, Rgb, check_size, pick_color};
use plotters::prelude::*;

/// Colour of the reference cost line.
const REFERENCE_COLOR: Rgb = [30, 30, 30];
/// Opacity of the bands.
const BAND_ALPHA: f64 = 0.2;

/// One planner's cost curve.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AnytimeSeries {
    /// Legend text.
    pub name: String,
    /// Iteration counts (x), ascending.
    pub iterations: Vec<f64>,
    /// Median best cost at each iteration count; non-finite (no solution yet) leaves a gap.
    pub median: Vec<f64>,
    /// Lower edge of the band, as long as `iterations`, or empty for no band.
    pub lower: Vec<f64>,
    /// Upper edge of the band, as long as `lower`.
    pub upper: Vec<f64>,
    /// Colour of line and band; `None` takes colour `index` of [`crate::PALETTE`].
    pub color: Option<Rgb>,
}

/// Everything [`anytime_curves`] draws.
#[derive(Debug, Clone, PartialEq)]
pub struct AnytimePlot {
    /// Title above the plot; empty for none.
    pub title: String,
    /// Horizontal axis description, "iterations" by default.
    pub x_label: String,
    /// Vertical axis description, "best cost J" by default.
    pub y_label: String,
    /// The planners' curves.
    pub series: Vec<AnytimeSeries>,
    /// A reference cost drawn as a dashed horizontal line, with its legend text.
    pub reference: Option<(String, f64)>,
    /// Logarithmic iterations axis (the default).
    pub log_x: bool,
    /// Logarithmic cost axis.
    pub log_y: bool,
    /// Figure size in pixels (width, height), legend included.
    pub size: (u32, u32),
}

impl Default for AnytimePlot {
    fn default() -> Self {
        AnytimePlot {
            title: String::new(),
            x_label: "iterations".to_string(),
            y_label: "best cost J".to_string(),
            series: Vec::new(),
            reference: None,
            log_x: true,
            log_y: false,
            size: (900, 500),
        }
    }
}

/// Renders the anytime curves to SVG text.
///
/// Errors: a size out of range or series whose lengths differ
/// ([`PlotError::InvalidInput`]); no point drawable on the chosen axes
/// ([`PlotError::NoData`]).
pub fn anytime_curves(plot: &AnytimePlot) -> Result<String, PlotError> {
    render(plot).map(|r| r.svg)
}

fn validate(plot: &AnytimePlot) -> Result<(), PlotError> {
    check_size(plot.size)?;
    for s in &plot.series {
        let n = s.iterations.len();
        if s.median.len() != n
            || s.lower.len() != s.upper.len()
            || !(s.lower.is_empty() || s.lower.len() == n)
        {
            return Err(PlotError::InvalidInput(format!(
                "anytime series {:?}: {} iterations, {} medians, {} lower, {} upper; the \
                 medians must match the iterations, the band be empty or match too",
                s.name,
                n,
                s.median.len(),
                s.lower.len(),
                s.upper.len()
            )));
        }
    }
    Ok(())
}

/// Accepts a value for an axis kind: finite, and positive on a log axis.
fn ok(v: f64, log: bool) -> bool {
    v.is_finite() && (!log || v > 0.0)
}

/// The band's polygons: one per run of iterations where both edges are drawable.
fn band_polygons(s: &AnytimeSeries, log_x: bool, log_y: bool) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut run: Vec<usize> = Vec::new();
    let flush = |run: &mut Vec<usize>, out: &mut Vec<Vec<(f64, f64)>>| {
        if run.len() >= 2 {
            let mut poly: Vec<(f64, f64)> =
                run.iter().map(|&k| (s.iterations[k], s.lower[k])).collect();
            poly.extend(run.iter().rev().map(|&k| (s.iterations[k], s.upper[k])));
            out.push(poly);
        }
        run.clear();
    };
    for k in 0..s.lower.len() {
        if ok(s.iterations[k], log_x) && ok(s.lower[k], log_y) && ok(s.upper[k], log_y) {
            run.push(k);
        } else {
            flush(&mut run, &mut out);
        }
    }
    flush(&mut run, &mut out);
    out
}

pub(crate) fn render(plot: &AnytimePlot) -> Result<Rendered, PlotError> {
    validate(plot)?;
    let (lx, ly) = (plot.log_x, plot.log_y);
    let (mut x_ext, mut y_ext) = (
        (f64::INFINITY, f64::NEG_INFINITY),
        (f64::INFINITY, f64::NEG_INFINITY),
    );
    let mut grow = |x: f64, y: f64| {
        if ok(x, lx) && ok(y, ly) {
            x_ext = (x_ext.0.min(x), x_ext.1.max(x));
            y_ext = (y_ext.0.min(y), y_ext.1.max(y));
        }
    };
    for s in &plot.series {
        for (k, x) in s.iterations.iter().enumerate() {
            grow(*x, s.median[k]);
            if !s.lower.is_empty() {
                grow(*x, s.lower[k]);
                grow(*x, s.upper[k]);
            }
        }
    }
    if x_ext.0 > x_ext.1 {
        return Err(PlotError::NoData(
            "no anytime series has a point drawable on these axes".to_string(),
        ));
    }
    if let Some((_, j)) = &plot.reference
        && ok(*j, ly)
    {
        y_ext = (y_ext.0.min(*j), y_ext.1.max(*j));
    }
    let x_axis = if lx {
        let (a, b) = pad_log(x_ext.0, x_ext.1, 0.02);
        Axis::log(a, b)
    } else {
        let (a, b) = pad_linear(x_ext.0, x_ext.1, 0.02);
        Axis::linear(a, b)
    };
    let y_axis = if ly {
        let (a, b) = pad_log(y_ext.0, y_ext.1, 0.06);
        Axis::log(a, b)
    } else {
        let (a, b) = pad_linear(y_ext.0, y_ext.1, 0.06);
        Axis::linear(a, b)
    };

    let mut entries: Vec<Entry> = Vec::new();
    for (i, s) in plot.series.iter().enumerate() {
        let color = pick_color(s.color, i);
        entries.push(Entry::new(
            format!("{} (median)", s.name),
            Swatch::Line {
                color,
                width: 2,
                dashed: false,
                marker: false,
            },
        ));
        if !s.lower.is_empty() {
            entries.push(Entry::new(
                format!("{} (band)", s.name),
                Swatch::Patch {
                    color,
                    alpha: BAND_ALPHA,
                    outline: None,
                },
            ));
        }
    }
    let reference = plot.reference.as_ref().filter(|(_, j)| ok(*j, ly));
    if let Some((name, _)) = reference {
        entries.push(Entry::new(
            name.clone(),
            Swatch::Line {
                color: REFERENCE_COLOR,
                width: 1,
                dashed: true,
                marker: false,
            },
        ));
    }

    let mut svg = String::new();
    let plot_px;
    let view;
    {
        let root = SVGBackend::with_string(&mut svg, plot.size).into_drawing_area();
        root.fill(&WHITE)?;
        let (chart_area, legend_area) = split_for_legend(&root, &entries);
        let labels = Labels {
            title: &plot.title,
            x: &plot.x_label,
            y: &plot.y_label,
        };
        let mut chart = build_chart(&chart_area, &labels, x_axis, y_axis, None)?;
        plot_px = plot_area(&chart);
        view = (
            chart.x_range().start,
            chart.x_range().end,
            chart.y_range().start,
            chart.y_range().end,
        );
        // Bands first, all of them, so no band hides another series' median.
        for (i, s) in plot.series.iter().enumerate() {
            let color = rgb(pick_color(s.color, i));
            for poly in band_polygons(s, lx, ly) {
                chart.draw_series(std::iter::once(Polygon::new(
                    poly,
                    color.mix(BAND_ALPHA).filled(),
                )))?;
            }
        }
        if let Some((_, j)) = reference {
            let (x0, x1) = (chart.x_range().start, chart.x_range().end);
            chart.draw_series(DashedLineSeries::new(
                vec![(x0, *j), (x1, *j)],
                8,
                5,
                ShapeStyle::from(rgb(REFERENCE_COLOR)).stroke_width(1),
            ))?;
        }
        for (i, s) in plot.series.iter().enumerate() {
            let color = rgb(pick_color(s.color, i));
            let line: Vec<[f64; 2]> = s
                .iterations
                .iter()
                .zip(&s.median)
                .map(|(x, y)| {
                    if ok(*x, lx) && ok(*y, ly) {
                        [*x, *y]
                    } else {
                        [f64::NAN, f64::NAN]
                    }
                })
                .collect();
            draw_curve(&mut chart, &line, color.stroke_width(2))?;
        }
        draw_frame(&chart)?;
        finish_legend(&chart, legend_area.as_ref(), &entries)?;
        root.present()?;
    }
    Ok(Rendered {
        svg,
        plot_area: plot_px,
        view,
    })
}
