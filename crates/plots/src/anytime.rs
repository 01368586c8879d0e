//! Anytime curves: best cost against iterations per planner, a median line over a shaded
//! band (e.g. a confidence interval of the median), with optimum lines and other tools'
//! published points.

use crate::axis::{Axis, pad_linear, pad_log};
use crate::frame::{Labels, build_chart, draw_frame, finish_legend, plot_area, split_for_legend};
use crate::legend::{Entry, MarkerShape, Swatch};
use crate::lines::{Fill, Stroke, draw_area, draw_line, marker_svg};
use crate::slots::Slots;
use crate::{PlotError, Rendered, Rgb, check_size, pick_color};
use plotters::prelude::*;

/// Colour of the reference cost lines and of other tools' points.
const REFERENCE_COLOR: Rgb = [30, 30, 30];
/// Opacity of the bands.
const BAND_ALPHA: f64 = 0.2;
/// Colour of the band's legend patch (the bands themselves take their planner's colour).
const BAND_LEGEND: Rgb = [120, 120, 120];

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
    /// The planner the series shows, written as `data-planner` on its line and band.
    pub planner: Option<String>,
}

/// Points published elsewhere (another tool's figures), drawn as hollow markers.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PointSet {
    /// Legend text.
    pub name: String,
    /// (iterations, cost) points; non-finite ones are left out.
    pub points: Vec<[f64; 2]>,
    /// Marker shape.
    pub shape: MarkerShape,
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
    /// What the bands are, for the legend (e.g. "95% CI of the median"; further lines after
    /// a newline go below it); empty hides the band entry. An upper edge of +inf (the interval is unbounded) is drawn to the top of
    /// the plot, and the legend says so.
    pub band_label: String,
    /// Reference costs (optima), each a horizontal line with its legend text: the first
    /// dashed, the next dotted.
    pub references: Vec<(String, f64)>,
    /// Other tools' published points.
    pub points: Vec<PointSet>,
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
            band_label: "band".to_string(),
            references: Vec::new(),
            points: Vec::new(),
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

/// The upper edge at `k`, an unbounded (+inf) one at `top`.
fn upper_at(s: &AnytimeSeries, k: usize, top: f64) -> f64 {
    if s.upper[k] == f64::INFINITY {
        top
    } else {
        s.upper[k]
    }
}

/// The band's polygons: one per run of iterations where both edges are drawable, an
/// unbounded upper edge taken at `top`.
fn band_polygons(s: &AnytimeSeries, log_x: bool, log_y: bool, top: f64) -> Vec<Vec<[f64; 2]>> {
    let mut out = Vec::new();
    let mut run: Vec<usize> = Vec::new();
    let flush = |run: &mut Vec<usize>, out: &mut Vec<Vec<[f64; 2]>>| {
        if run.len() >= 2 {
            let mut poly: Vec<[f64; 2]> =
                run.iter().map(|&k| [s.iterations[k], s.lower[k]]).collect();
            poly.extend(
                run.iter()
                    .rev()
                    .map(|&k| [s.iterations[k], upper_at(s, k, top)]),
            );
            out.push(poly);
        }
        run.clear();
    };
    for k in 0..s.lower.len() {
        let up = upper_at(s, k, top);
        if ok(s.iterations[k], log_x) && ok(s.lower[k], log_y) && ok(up, log_y) {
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
    let mut open_band = false;
    for s in &plot.series {
        for (k, x) in s.iterations.iter().enumerate() {
            grow(*x, s.median[k]);
            if !s.lower.is_empty() {
                grow(*x, s.lower[k]);
                grow(*x, s.upper[k]);
                open_band |= ok(s.lower[k], ly) && s.upper[k] == f64::INFINITY;
            }
        }
    }
    for p in plot.points.iter().flat_map(|p| &p.points) {
        grow(p[0], p[1]);
    }
    if x_ext.0 > x_ext.1 {
        return Err(PlotError::NoData(
            "no anytime series has a point drawable on these axes".to_string(),
        ));
    }
    let references: Vec<&(String, f64)> =
        plot.references.iter().filter(|(_, j)| ok(*j, ly)).collect();
    for (_, j) in &references {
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
    let mut any_band = false;
    for (i, s) in plot.series.iter().enumerate() {
        entries.push(Entry::new(
            s.name.clone(),
            Swatch::Line {
                color: pick_color(s.color, i),
                width: 2,
                dashed: false,
                marker: false,
            },
        ));
        any_band |= !s.lower.is_empty();
    }
    if any_band && !plot.band_label.is_empty() {
        let mut lines = plot.band_label.lines();
        entries.push(Entry::new(
            format!("shaded: {}", lines.next().unwrap_or_default()),
            Swatch::Patch {
                color: BAND_LEGEND,
                alpha: 0.35,
                outline: None,
            },
        ));
        entries.extend(lines.map(|l| Entry::new(l, Swatch::Blank)));
        if open_band {
            entries.push(Entry::new("(to the top: unbounded above)", Swatch::Blank));
        }
    }
    for (k, (name, _)) in references.iter().enumerate() {
        entries.push(Entry::new(
            name.clone(),
            Swatch::Line {
                color: REFERENCE_COLOR,
                width: if k == 0 { 1 } else { 2 },
                dashed: true,
                marker: false,
            },
        ));
    }
    for p in &plot.points {
        entries.push(Entry::new(
            p.name.clone(),
            Swatch::Marker {
                color: REFERENCE_COLOR,
                radius: 5,
                shape: p.shape,
            },
        ));
    }

    let mut svg = String::new();
    let mut slots = Slots::default();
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
        let chart = build_chart(&chart_area, &labels, x_axis, y_axis, None)?;
        plot_px = plot_area(&chart);
        view = (
            chart.x_range().start,
            chart.x_range().end,
            chart.y_range().start,
            chart.y_range().end,
        );
        let top = chart.y_range().end;
        // Bands first, all of them, so no band hides another series' median.
        for (i, s) in plot.series.iter().enumerate() {
            let fill = Fill {
                class: "band",
                planner: s.planner.as_deref(),
                color: pick_color(s.color, i),
                opacity: BAND_ALPHA,
            };
            for poly in band_polygons(s, lx, ly, top) {
                draw_area(&chart, &root, &mut slots, &poly, &fill)?;
            }
        }
        let (x0, x1) = (chart.x_range().start, chart.x_range().end);
        for (k, (_, j)) in references.iter().enumerate() {
            let stroke = Stroke {
                dashed: true,
                ..Stroke::solid("optimum", REFERENCE_COLOR, if k == 0 { 1.0 } else { 2.0 })
            };
            draw_line(&chart, &root, &mut slots, &[[x0, *j], [x1, *j]], &stroke)?;
        }
        for (i, s) in plot.series.iter().enumerate() {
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
            let stroke =
                Stroke::solid("median", pick_color(s.color, i), 2.0).of(s.planner.as_deref());
            draw_line(&chart, &root, &mut slots, &line, &stroke)?;
        }
        let rect = crate::frame::view_rect(&chart);
        for p in &plot.points {
            let px: Vec<(i32, i32)> = p
                .points
                .iter()
                .filter(|q| ok(q[0], lx) && ok(q[1], ly) && rect.contains(**q))
                .map(|q| chart.backend_coord(&(q[0], q[1])))
                .collect();
            if !px.is_empty() {
                let markup: String = px
                    .iter()
                    .map(|c| marker_svg(*c, p.shape, 5.0, REFERENCE_COLOR, "peer", &p.name))
                    .collect();
                slots.place(&root, markup)?;
            }
        }
        draw_frame(&chart)?;
        finish_legend(&chart, legend_area.as_ref(), &entries)?;
        root.present()?;
    }
    slots.splice(&mut svg)?;
    Ok(Rendered {
        svg,
        plot_area: plot_px,
        view,
    })
}
