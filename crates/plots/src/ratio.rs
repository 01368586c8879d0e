//! The distribution of gap ratios J_tree / J* per planner: one row per planner with every
//! trial as a dot, the quartile box, min–max whiskers and the median, and a vertical line at
//! ratio 1 (the optimum, a lower bound when J* is exact).

use crate::axis::{Axis, format_general, pad_linear, pad_log};
use crate::frame::{Labels, build_chart, draw_frame, finish_legend, plot_area, split_for_legend};
use crate::geom::quantile;
use crate::legend::{Entry, Swatch, rgb};
use crate::lines::{Fill, draw_area};
use crate::slots::Slots;
use crate::{PlotError, Rendered, Rgb, check_size, pick_color};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Half the height of a quartile box, in rows.
const BOX_HALF: f64 = 0.26;
/// Half the spread of the dots around the row's centre line, in rows.
const JITTER_HALF: f64 = 0.2;
/// Colour of the line at ratio 1 and of the median marks.
const MARK_COLOR: Rgb = [30, 30, 30];

/// The gap ratios of one planner.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RatioGroup {
    /// Row label, e.g. the planner's name.
    pub name: String,
    /// One ratio J_tree / J* per trial; non-finite ones (and non-positive ones on a log
    /// axis) are left out and counted in the row label.
    pub ratios: Vec<f64>,
    /// Colour of the row's dots and box; `None` takes colour `index` of [`crate::PALETTE`].
    pub color: Option<Rgb>,
    /// The planner of the row, written as `data-planner` on its box.
    pub planner: Option<String>,
}

/// Everything [`ratio_distribution`] draws.
#[derive(Debug, Clone, PartialEq)]
pub struct RatioPlot {
    /// Title above the plot; empty for none.
    pub title: String,
    /// Horizontal axis description, "J_tree / J*" by default.
    pub x_label: String,
    /// One row per group, the first at the top.
    pub groups: Vec<RatioGroup>,
    /// A logarithmic ratio axis.
    pub log_x: bool,
    /// A vertical dashed line with its legend text (by default ratio 1, the optimum); `None`
    /// for none (e.g. a box plot of iterations).
    pub reference: Option<(String, f64)>,
    /// The word for left-out values in the row labels ("n = 8 (2 dropped)"), e.g.
    /// "unsolved" where +inf marks a trial without a solution.
    pub dropped: String,
    /// Figure size in pixels; `None` is 900 wide and tall enough for the rows.
    pub size: Option<(u32, u32)>,
}

impl Default for RatioPlot {
    fn default() -> Self {
        RatioPlot {
            title: String::new(),
            x_label: "J_tree / J*".to_string(),
            groups: Vec::new(),
            log_x: false,
            reference: Some(("ratio 1 (J_tree = J*)".to_string(), 1.0)),
            dropped: "dropped".to_string(),
            size: None,
        }
    }
}

/// Renders the gap-ratio distribution to SVG text.
///
/// Errors: a size out of range ([`PlotError::InvalidInput`]); no group at all
/// ([`PlotError::NoData`]). Groups without a usable ratio get an empty row marked "no data".
pub fn ratio_distribution(plot: &RatioPlot) -> Result<String, PlotError> {
    render(plot).map(|r| r.svg)
}

/// Summary of one row.
struct Row {
    /// The usable ratios, sorted.
    sorted: Vec<f64>,
    /// The usable ratios in input order (for a stable jitter).
    values: Vec<f64>,
    dropped: usize,
}

fn row(g: &RatioGroup, log: bool) -> Row {
    let values: Vec<f64> = g
        .ratios
        .iter()
        .copied()
        .filter(|r| r.is_finite() && (!log || *r > 0.0))
        .collect();
    let mut sorted = values.clone();
    sorted.sort_by(f64::total_cmp);
    Row {
        dropped: g.ratios.len() - values.len(),
        sorted,
        values,
    }
}

/// A deterministic jitter in -1..1 for the k-th dot (golden-ratio sequence).
fn jitter(k: usize) -> f64 {
    let f = (k as f64 * 0.618_033_988_749_894_9).fract();
    2.0 * f - 1.0
}

/// Width of the row-label column: fits the longest name.
fn label_column(groups: &[RatioGroup]) -> u32 {
    let longest = groups
        .iter()
        .map(|g| g.name.chars().count().max(14))
        .max()
        .unwrap_or(8) as f64;
    (longest * 14.0 / 1.24 * 0.75 + 24.0).clamp(80.0, 320.0) as u32
}

pub(crate) fn render(plot: &RatioPlot) -> Result<Rendered, PlotError> {
    if plot.groups.is_empty() {
        return Err(PlotError::NoData("no ratio groups".to_string()));
    }
    let n = plot.groups.len();
    let size = plot
        .size
        .unwrap_or((900, (150 + 80 * n as u32).clamp(240, 4000)));
    check_size(size)?;
    let rows: Vec<Row> = plot.groups.iter().map(|g| row(g, plot.log_x)).collect();

    // The x range: all usable values and the reference line.
    let reference = plot
        .reference
        .as_ref()
        .filter(|(_, v)| v.is_finite() && (!plot.log_x || *v > 0.0));
    let (mut lo, mut hi) = reference.map_or((f64::INFINITY, f64::NEG_INFINITY), |(_, v)| (*v, *v));
    for r in &rows {
        if let (Some(a), Some(b)) = (r.sorted.first(), r.sorted.last()) {
            lo = lo.min(*a);
            hi = hi.max(*b);
        }
    }
    let x_axis = if plot.log_x {
        let (a, b) = pad_log(lo, hi, 0.05);
        Axis::log(a, b)
    } else {
        let (a, b) = pad_linear(lo, hi, 0.05);
        Axis::linear(a, b)
    };
    let y_axis = Axis::linear(-0.5, n as f64 - 0.5).without_ticks();

    let mut entries = vec![
        Entry::new(
            "trial",
            Swatch::Marker {
                color: pick_color(plot.groups[0].color, 0),
                radius: 3,
                shape: crate::MarkerShape::Circle,
            },
        ),
        Entry::new(
            "quartiles",
            Swatch::Patch {
                color: pick_color(plot.groups[0].color, 0),
                alpha: 0.18,
                outline: Some(pick_color(plot.groups[0].color, 0)),
            },
        ),
        Entry::new(
            "median",
            Swatch::Line {
                color: MARK_COLOR,
                width: 3,
                dashed: false,
                marker: false,
            },
        ),
    ];
    if let Some((name, _)) = reference {
        entries.push(Entry::new(
            name.clone(),
            Swatch::Line {
                color: MARK_COLOR,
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
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE)?;
        let (chart_area, legend_area) = split_for_legend(&root, &entries);
        let labels = Labels {
            title: &plot.title,
            x: &plot.x_label,
            y: "",
        };
        let mut chart = build_chart(
            &chart_area,
            &labels,
            x_axis,
            y_axis,
            Some(label_column(&plot.groups)),
        )?;
        plot_px = plot_area(&chart);
        view = (
            chart.x_range().start,
            chart.x_range().end,
            chart.y_range().start,
            chart.y_range().end,
        );
        let x_lo = chart.x_range().start;

        // The reference line, under the data.
        if let Some((_, v)) = reference {
            chart.draw_series(DashedLineSeries::new(
                vec![(*v, -0.5), (*v, n as f64 - 0.5)],
                6,
                4,
                ShapeStyle::from(rgb(MARK_COLOR)).stroke_width(1),
            ))?;
        }

        let name_style = TextStyle::from(("sans-serif", 14.0).into_font())
            .color(&BLACK)
            .pos(Pos::new(HPos::Right, VPos::Bottom));
        let count_style = TextStyle::from(("sans-serif", 12.0).into_font())
            .color(&RGBColor(90, 90, 90))
            .pos(Pos::new(HPos::Right, VPos::Top));
        let median_style = TextStyle::from(("sans-serif", 12.0).into_font())
            .color(&RGBColor(MARK_COLOR[0], MARK_COLOR[1], MARK_COLOR[2]))
            .pos(Pos::new(HPos::Center, VPos::Bottom));

        for (i, (g, r)) in plot.groups.iter().zip(&rows).enumerate() {
            let y = (n - 1 - i) as f64;
            let color = rgb(pick_color(g.color, i));

            // Row label left of the plot.
            let (px, py) = chart.backend_coord(&(x_lo, y));
            let count = if r.dropped > 0 {
                format!("n = {} ({} {})", r.values.len(), r.dropped, plot.dropped)
            } else if r.values.is_empty() {
                "no data".to_string()
            } else {
                format!("n = {}", r.values.len())
            };
            root.draw(&Text::new(
                g.name.clone(),
                (px - 10, py - 1),
                name_style.clone(),
            ))?;
            root.draw(&Text::new(count, (px - 10, py + 2), count_style.clone()))?;

            let (Some(min), Some(max)) = (r.sorted.first().copied(), r.sorted.last().copied())
            else {
                continue;
            };
            let q1 = quantile(&r.sorted, 0.25).unwrap_or(min);
            let med = quantile(&r.sorted, 0.5).unwrap_or(min);
            let q3 = quantile(&r.sorted, 0.75).unwrap_or(max);

            let fill = Fill {
                class: "quartiles",
                planner: g.planner.as_deref(),
                color: pick_color(g.color, i),
                opacity: 0.18,
            };
            let corners = [
                [q1, y - BOX_HALF],
                [q3, y - BOX_HALF],
                [q3, y + BOX_HALF],
                [q1, y + BOX_HALF],
            ];
            draw_area(&chart, &root, &mut slots, &corners, &fill)?;
            chart.draw_series(r.values.iter().enumerate().map(|(k, v)| {
                Circle::new(
                    (*v, y + JITTER_HALF * jitter(k)),
                    3,
                    color.mix(0.6).filled(),
                )
            }))?;
            chart.draw_series(std::iter::once(Rectangle::new(
                [(q1, y - BOX_HALF), (q3, y + BOX_HALF)],
                ShapeStyle::from(color).stroke_width(1),
            )))?;
            // Whiskers with caps.
            let whisker = ShapeStyle::from(color).stroke_width(1);
            for (a, b) in [(min, q1), (q3, max)] {
                chart.draw_series(LineSeries::new(vec![(a, y), (b, y)], whisker))?;
            }
            for v in [min, max] {
                chart.draw_series(LineSeries::new(vec![(v, y - 0.1), (v, y + 0.1)], whisker))?;
            }
            // The median: a thick mark through the box, its value above it.
            chart.draw_series(LineSeries::new(
                vec![(med, y - BOX_HALF - 0.04), (med, y + BOX_HALF + 0.04)],
                ShapeStyle::from(rgb(MARK_COLOR)).stroke_width(3),
            ))?;
            let (mx, my) = chart.backend_coord(&(med, y + BOX_HALF + 0.04));
            root.draw(&Text::new(
                format!("median {}", format_general(med)),
                (mx, my - 2),
                median_style.clone(),
            ))?;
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
