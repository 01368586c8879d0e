//! u(t) of several series: piecewise constant ones as steps, smooth ones as curves, with the
//! control bounds as dashed lines.

use crate::axis::{Axis, pad_linear};
use crate::frame::{Labels, build_chart, draw_frame, finish_legend, plot_area, split_for_legend};
use crate::geom::Extent;
use crate::legend::{Entry, Swatch, rgb};
use crate::lines::{Stroke, draw_line};
use crate::slots::Slots;
use crate::{PlotError, Rendered, Rgb, check_size, pick_color};
use plotters::prelude::*;

/// Colour of the bound lines.
const BOUND_COLOR: Rgb = [80, 80, 80];

/// How a control series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ControlShape {
    /// Piecewise constant (zero-order hold): `values[k]` holds on `times[k]..times[k+1]`, so
    /// `times` has one entry more than `values`.
    #[default]
    Steps,
    /// A smooth curve through `(times[k], values[k])`; equal lengths.
    Smooth,
}

/// One control signal.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ControlSeries {
    /// Legend text.
    pub name: String,
    /// Time knots (for [`ControlShape::Steps`]) or sample times (for [`ControlShape::Smooth`]).
    pub times: Vec<f64>,
    /// Control values; a non-finite value leaves a gap.
    pub values: Vec<f64>,
    /// Steps or smooth.
    pub shape: ControlShape,
    /// Line colour; `None` takes colour `index` of [`crate::PALETTE`].
    pub color: Option<Rgb>,
    /// Dashed (e.g. a raw path beside its polished one).
    pub dashed: bool,
    /// Drawn thin (e.g. a reference on top of a path).
    pub thin: bool,
    /// The planner the series belongs to, written as `data-planner` on its line.
    pub planner: Option<String>,
}

/// Line width of series `i`: the first a little thicker, thin ones thinner.
fn width(s: &ControlSeries, i: usize) -> f64 {
    if s.thin {
        1.5
    } else if i == 0 {
        3.0
    } else {
        2.0
    }
}

/// Everything [`controls_plot`] draws.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlsPlot {
    /// Title above the plot; empty for none.
    pub title: String,
    /// Horizontal axis description, `"t [s]"` by default.
    pub x_label: String,
    /// Vertical axis description, "u" by default.
    pub y_label: String,
    /// The series, drawn in order (later ones on top); the first is drawn a little thicker.
    pub series: Vec<ControlSeries>,
    /// Control bounds `[u_min, u_max]`, drawn as dashed lines; an infinite one is not drawn.
    pub bounds: Option<[f64; 2]>,
    /// Figure size in pixels (width, height), legend included.
    pub size: (u32, u32),
}

impl Default for ControlsPlot {
    fn default() -> Self {
        ControlsPlot {
            title: String::new(),
            x_label: "t [s]".to_string(),
            y_label: "u".to_string(),
            series: Vec::new(),
            bounds: None,
            size: (900, 420),
        }
    }
}

/// Renders the control signals to SVG text.
///
/// Errors: a size out of range, or a series whose lengths do not fit its shape
/// ([`PlotError::InvalidInput`]); no finite point in any series ([`PlotError::NoData`]).
pub fn controls_plot(plot: &ControlsPlot) -> Result<String, PlotError> {
    render(plot).map(|r| r.svg)
}

/// The polyline of a series, with NaN points where it must break.
fn polyline(s: &ControlSeries) -> Vec<[f64; 2]> {
    match s.shape {
        ControlShape::Smooth => s
            .times
            .iter()
            .zip(&s.values)
            .map(|(t, u)| [*t, *u])
            .collect(),
        ControlShape::Steps => {
            let mut pts = Vec::with_capacity(2 * s.values.len() + 1);
            for (k, u) in s.values.iter().enumerate() {
                let (t0, t1) = (s.times[k], s.times[k + 1]);
                if u.is_finite() && t0.is_finite() && t1.is_finite() {
                    pts.push([t0, *u]);
                    pts.push([t1, *u]);
                } else {
                    pts.push([f64::NAN, f64::NAN]);
                }
            }
            pts
        }
    }
}

fn validate(plot: &ControlsPlot) -> Result<(), PlotError> {
    check_size(plot.size)?;
    for s in &plot.series {
        let ok = match s.shape {
            ControlShape::Steps => s.times.len() == s.values.len() + 1 || s.values.is_empty(),
            ControlShape::Smooth => s.times.len() == s.values.len(),
        };
        if !ok {
            return Err(PlotError::InvalidInput(format!(
                "control series {:?} ({:?}) has {} times for {} values; steps need one time \
                 more than values, a smooth curve as many",
                s.name,
                s.shape,
                s.times.len(),
                s.values.len()
            )));
        }
    }
    if let Some([lo, hi]) = plot.bounds
        && (lo.is_nan() || hi.is_nan() || lo > hi)
    {
        return Err(PlotError::InvalidInput(format!(
            "control bounds [{lo}, {hi}] need u_min <= u_max"
        )));
    }
    Ok(())
}

pub(crate) fn render(plot: &ControlsPlot) -> Result<Rendered, PlotError> {
    validate(plot)?;
    let lines: Vec<Vec<[f64; 2]>> = plot.series.iter().map(polyline).collect();
    let mut ext = Extent::default();
    for p in lines.iter().flatten() {
        ext.add(*p);
    }
    if !ext.is_set() {
        return Err(PlotError::NoData(
            "no control series has a finite point".to_string(),
        ));
    }
    let finite_bounds: Vec<f64> = plot
        .bounds
        .iter()
        .flatten()
        .copied()
        .filter(|b| b.is_finite())
        .collect();
    for b in &finite_bounds {
        ext.add_y(*b);
    }
    let (x0, x1) = pad_linear(ext.x.0, ext.x.1, 0.01);
    let (y0, y1) = pad_linear(ext.y.0, ext.y.1, 0.08);

    let mut entries: Vec<Entry> = plot
        .series
        .iter()
        .enumerate()
        .map(|(i, s)| {
            Entry::new(
                s.name.clone(),
                Swatch::Line {
                    color: pick_color(s.color, i),
                    width: width(s, i).round() as u32,
                    dashed: s.dashed,
                    marker: false,
                },
            )
        })
        .collect();
    if !finite_bounds.is_empty() {
        entries.push(Entry::new(
            "control bounds",
            Swatch::Line {
                color: BOUND_COLOR,
                width: 1,
                dashed: true,
                marker: false,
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
        let mut chart = build_chart(
            &chart_area,
            &labels,
            Axis::linear(x0, x1),
            Axis::linear(y0, y1),
            None,
        )?;
        plot_px = plot_area(&chart);
        view = (
            chart.x_range().start,
            chart.x_range().end,
            chart.y_range().start,
            chart.y_range().end,
        );
        let (x0, x1) = (chart.x_range().start, chart.x_range().end);
        for b in &finite_bounds {
            chart.draw_series(DashedLineSeries::new(
                vec![(x0, *b), (x1, *b)],
                8,
                5,
                ShapeStyle::from(rgb(BOUND_COLOR)).stroke_width(1),
            ))?;
        }
        for (i, (s, line)) in plot.series.iter().zip(&lines).enumerate() {
            let class = if s.planner.is_some() {
                "path"
            } else {
                "reference"
            };
            let stroke = Stroke::solid(class, pick_color(s.color, i), width(s, i))
                .of(s.planner.as_deref())
                .dashed_if(s.dashed);
            draw_line(&chart, &root, &mut slots, line, &stroke)?;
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
