//! The phase portrait (the paper's Fig. 2): state box, obstacles, goal ball, start, tree, best
//! path and reference trajectories in a plane of two state coordinates.

use crate::axis::{Axis, pad_linear};
use crate::frame::{
    Labels, build_chart, draw_curve, draw_frame, draw_markers, finish_legend, plot_area,
    split_for_legend, view_rect,
};
use crate::geom::{Extent, finite};
use crate::legend::{Entry, Swatch, rgb};
use crate::lines::{Stroke, draw_line, escape_attr, hex};
use crate::slots::{SegmentStyle, Slots, segments_svg};
use crate::{Bounds, PlotError, Rendered, Rgb, check_size, pick_color};
use plotters::prelude::*;
use std::fmt::Write as _;

/// Colour of the tree's edges (drawn thin and translucent).
const EDGE_COLOR: Rgb = [110, 140, 180];
/// Colour of the goal ball.
const GOAL_COLOR: Rgb = [240, 190, 40];
/// Outline colour of the goal ball.
const GOAL_OUTLINE: Rgb = [170, 120, 0];
/// Colour of the state box outline.
const BOX_COLOR: Rgb = [90, 90, 90];
/// Vertices of the polygon approximating the goal circle.
const GOAL_VERTICES: usize = 96;
/// Fill of an obstacle: a light grey, under the tree.
const OBSTACLE_FILL: Rgb = [217, 217, 217];
/// Outline of an obstacle.
const OBSTACLE_OUTLINE: Rgb = [160, 160, 160];
/// Colour of an obstacle's name.
const OBSTACLE_TEXT: Rgb = [85, 85, 85];
/// Font size of an obstacle's name.
const OBSTACLE_FONT: u32 = 13;

/// A named trajectory in the plane of the plot.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Curve {
    /// Legend text.
    pub name: String,
    /// The points in order; a non-finite point breaks the line.
    pub points: Vec<[f64; 2]>,
    /// Also draw a round marker at every point (e.g. the QP's knots).
    pub markers: bool,
    /// Line colour; `None` takes the next colour of [`crate::PALETTE`] (the best path takes
    /// the first, references the following ones in order).
    pub color: Option<Rgb>,
    /// Dashed (e.g. a raw path beside its polished one).
    pub dashed: bool,
    /// The planner the curve belongs to, written as `data-planner` on its line.
    pub planner: Option<String>,
}

/// The goal ball, projected on the plot's plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Goal {
    /// Centre.
    pub center: [f64; 2],
    /// Radius (the goal tolerance), in data units of both axes; 0 draws just the centre.
    pub radius: f64,
}

/// A region of the plane the paths must avoid (an obstacle in the plot's plane), drawn as a
/// filled light-grey polygon under the tree, with its name at its centre.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Obstacle {
    /// Its name, written on it.
    pub name: String,
    /// Its outline, a convex polygon (a closing point equal to the first is allowed);
    /// non-finite vertices are left out.
    pub outline: Vec<[f64; 2]>,
}

/// Everything [`phase_portrait`] draws.
#[derive(Debug, Clone, PartialEq)]
pub struct PhasePlot {
    /// Title above the plot; empty for none.
    pub title: String,
    /// Name of the horizontal coordinate, e.g. "x1".
    pub x_label: String,
    /// Name of the vertical coordinate, e.g. "x2".
    pub y_label: String,
    /// The state box (drawn dashed); `None` when the states are unbounded. Must be finite.
    pub state_box: Option<Bounds>,
    /// The goal ball, drawn as a filled circle (an ellipse if the axes' scales differ).
    pub goal: Option<Goal>,
    /// The start state, drawn as a black dot.
    pub start: Option<[f64; 2]>,
    /// Obstacles in the plot's plane, drawn first (under the tree), their names above the
    /// tree and under the paths; none adds nothing to the figure.
    pub obstacles: Vec<Obstacle>,
    /// The tree's edges, each `[from, to]`; drawn thin and light, batched into a few
    /// `<path>` elements, segments that fall on the same pixels drawn once.
    pub edges: Vec<[[f64; 2]; 2]>,
    /// The best tree path (drawn thick, above the edges); `None` if the tree found none.
    pub best_path: Option<Curve>,
    /// More paths (e.g. other planners' best paths, or raw and polished), drawn above the
    /// best path and below the references, a little thinner (dashed ones thinner still).
    pub paths: Vec<Curve>,
    /// Reference trajectories (Pontryagin, QP, …), drawn above the best path and thinner,
    /// so both stay visible where they coincide.
    pub references: Vec<Curve>,
    /// The axis ranges; `None` fits everything drawn (box, goal, start, edges, curves)
    /// with a 5% margin. Anything outside the view is clipped.
    pub view: Option<Bounds>,
    /// Figure size in pixels (width, height), legend included.
    pub size: (u32, u32),
}

impl Default for PhasePlot {
    fn default() -> Self {
        PhasePlot {
            title: String::new(),
            x_label: "x1".to_string(),
            y_label: "x2".to_string(),
            state_box: None,
            goal: None,
            start: None,
            obstacles: Vec::new(),
            edges: Vec::new(),
            best_path: None,
            paths: Vec::new(),
            references: Vec::new(),
            view: None,
            size: (900, 650),
        }
    }
}

/// Renders the phase portrait to SVG text.
///
/// Errors: an invalid size, box, view or goal ([`PlotError::InvalidInput`]); nothing with a
/// finite coordinate to draw ([`PlotError::NoData`]).
pub fn phase_portrait(plot: &PhasePlot) -> Result<String, PlotError> {
    render(plot).map(|r| r.svg)
}

fn goal_polygon(g: &Goal) -> Vec<[f64; 2]> {
    (0..GOAL_VERTICES)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / GOAL_VERTICES as f64;
            [
                g.center[0] + g.radius * a.cos(),
                g.center[1] + g.radius * a.sin(),
            ]
        })
        .collect()
}

fn validate(plot: &PhasePlot) -> Result<(), PlotError> {
    check_size(plot.size)?;
    if let Some(b) = plot.state_box
        && !b.is_valid()
    {
        return Err(PlotError::InvalidInput(format!(
            "state_box {b:?} must be finite with min <= max (pass None for unbounded states)"
        )));
    }
    if let Some(v) = plot.view
        && !v.is_valid()
    {
        return Err(PlotError::InvalidInput(format!(
            "view {v:?} must be finite with min <= max"
        )));
    }
    if let Some(g) = plot.goal
        && (!finite(g.center) || !g.radius.is_finite() || g.radius < 0.0)
    {
        return Err(PlotError::InvalidInput(format!(
            "goal {g:?} needs a finite centre and a finite radius >= 0"
        )));
    }
    Ok(())
}

fn extent(plot: &PhasePlot) -> Extent {
    let mut e = Extent::default();
    if let Some(b) = plot.state_box {
        e.add([b.x_min, b.y_min]);
        e.add([b.x_max, b.y_max]);
    }
    if let Some(g) = plot.goal {
        e.add([g.center[0] - g.radius, g.center[1] - g.radius]);
        e.add([g.center[0] + g.radius, g.center[1] + g.radius]);
    }
    if let Some(s) = plot.start {
        e.add(s);
    }
    for p in plot.obstacles.iter().flat_map(|o| &o.outline) {
        e.add(*p);
    }
    for [a, b] in &plot.edges {
        e.add(*a);
        e.add(*b);
    }
    for c in plot
        .best_path
        .iter()
        .chain(&plot.paths)
        .chain(&plot.references)
    {
        for p in &c.points {
            e.add(*p);
        }
    }
    e
}

/// Width of one of [`PhasePlot::paths`].
fn path_width(c: &Curve) -> f64 {
    if c.dashed { 2.0 } else { 3.0 }
}

fn legend_entries(plot: &PhasePlot, edges_drawn: bool) -> Vec<Entry> {
    let mut entries = Vec::new();
    if plot.state_box.is_some() {
        entries.push(Entry::new(
            "state box",
            Swatch::Line {
                color: BOX_COLOR,
                width: 1,
                dashed: true,
                marker: false,
            },
        ));
    }
    if !plot.obstacles.is_empty() {
        entries.push(Entry::new(
            if plot.obstacles.len() == 1 {
                "obstacle"
            } else {
                "obstacles"
            },
            Swatch::Patch {
                color: OBSTACLE_FILL,
                alpha: 1.0,
                outline: Some(OBSTACLE_OUTLINE),
            },
        ));
    }
    if edges_drawn {
        entries.push(Entry::new(
            format!("tree edges ({})", plot.edges.len()),
            Swatch::Line {
                color: EDGE_COLOR,
                width: 1,
                dashed: false,
                marker: false,
            },
        ));
    }
    if let Some(c) = &plot.best_path {
        entries.push(Entry::new(
            if c.name.is_empty() {
                "best tree path"
            } else {
                &c.name
            },
            Swatch::Line {
                color: pick_color(c.color, 0),
                width: 4,
                dashed: c.dashed,
                marker: c.markers,
            },
        ));
    }
    for (i, c) in plot.paths.iter().enumerate() {
        entries.push(Entry::new(
            c.name.clone(),
            Swatch::Line {
                color: pick_color(c.color, i + 1),
                width: path_width(c) as u32,
                dashed: c.dashed,
                marker: c.markers,
            },
        ));
    }
    for (i, c) in plot.references.iter().enumerate() {
        entries.push(Entry::new(
            c.name.clone(),
            Swatch::Line {
                color: pick_color(c.color, i + 1 + plot.paths.len()),
                width: 2,
                dashed: c.dashed,
                marker: c.markers,
            },
        ));
    }
    if plot.start.is_some() {
        entries.push(Entry::new(
            "start",
            Swatch::Marker {
                color: [0, 0, 0],
                radius: 5,
                shape: crate::MarkerShape::Circle,
            },
        ));
    }
    if plot.goal.is_some() {
        entries.push(Entry::new(
            "goal",
            Swatch::Patch {
                color: GOAL_COLOR,
                alpha: 0.35,
                outline: Some(GOAL_OUTLINE),
            },
        ));
    }
    entries
}

/// An obstacle's filled `<polygon>` (pixel points), `data-name` its name.
fn obstacle_svg(points: &[(i32, i32)], name: &str) -> String {
    let mut out = format!(
        "<polygon class=\"obstacle\" data-name=\"{}\" fill=\"{}\" stroke=\"{}\" \
         stroke-width=\"1\" points=\"",
        escape_attr(name),
        hex(OBSTACLE_FILL),
        hex(OBSTACLE_OUTLINE)
    );
    for (x, y) in points {
        let _ = write!(out, "{x},{y} ");
    }
    out.push_str("\"/>\n");
    out
}

/// An obstacle's name as a `<text>` centred on the mean of its (clipped) pixel vertices,
/// which lies inside a convex polygon.
fn obstacle_name_svg(points: &[(i32, i32)], name: &str) -> String {
    let n = points.len() as f64;
    let cx = points.iter().map(|p| f64::from(p.0)).sum::<f64>() / n;
    let cy = points.iter().map(|p| f64::from(p.1)).sum::<f64>() / n;
    format!(
        "<text class=\"obstacle-name\" data-name=\"{name}\" x=\"{cx:.1}\" y=\"{cy:.1}\" \
         text-anchor=\"middle\" dominant-baseline=\"middle\" font-family=\"sans-serif\" \
         font-size=\"{OBSTACLE_FONT}\" fill=\"{}\">{name}</text>\n",
        hex(OBSTACLE_TEXT),
        name = escape_attr(name),
    )
}

pub(crate) fn render(plot: &PhasePlot) -> Result<Rendered, PlotError> {
    validate(plot)?;
    let ext = extent(plot);
    if !ext.is_set() && plot.view.is_none() {
        return Err(PlotError::NoData(
            "phase portrait has no box, goal, start, edge or curve with finite coordinates"
                .to_string(),
        ));
    }
    let (x_axis, y_axis) = match plot.view {
        Some(v) => (
            Axis::linear(v.x_min, v.x_max),
            Axis::linear(v.y_min, v.y_max),
        ),
        None => {
            let (x0, x1) = pad_linear(ext.x.0, ext.x.1, 0.05);
            let (y0, y1) = pad_linear(ext.y.0, ext.y.1, 0.05);
            (Axis::linear(x0, x1), Axis::linear(y0, y1))
        }
    };

    let mut svg = String::new();
    let mut slots = Slots::default();
    let plot_px;
    let view;
    {
        let root = SVGBackend::with_string(&mut svg, plot.size).into_drawing_area();
        root.fill(&WHITE)?;
        let has_edges = plot.edges.iter().any(|[a, b]| finite(*a) && finite(*b));
        let entries = legend_entries(plot, has_edges);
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
        let rect = view_rect(&chart);

        // 0. The obstacles, under the tree; their names go above it (after step 1).
        let mut obstacle_names = Vec::new();
        for o in &plot.obstacles {
            let mut outline = o.outline.clone();
            if outline.len() > 1 && outline.first() == outline.last() {
                outline.pop();
            }
            let clipped = rect.clip_polygon(&outline);
            let mut px: Vec<(i32, i32)> = clipped
                .iter()
                .map(|q| chart.backend_coord(&(q[0], q[1])))
                .collect();
            px.dedup();
            while px.len() > 1 && px.first() == px.last() {
                px.pop();
            }
            if px.len() < 3 {
                continue;
            }
            slots.place(&root, obstacle_svg(&px, &o.name))?;
            if !o.name.is_empty() {
                obstacle_names.push(obstacle_name_svg(&px, &o.name));
            }
        }

        // 1. The tree, lightest and lowest.
        let mut pixel_segments = Vec::with_capacity(plot.edges.len());
        for [a, b] in &plot.edges {
            if !(finite(*a) && finite(*b)) {
                continue;
            }
            if let Some((p, q)) = rect.clip_segment(*a, *b) {
                pixel_segments.push((
                    chart.backend_coord(&(p[0], p[1])),
                    chart.backend_coord(&(q[0], q[1])),
                ));
            }
        }
        let (edges_svg, _) = segments_svg(
            &pixel_segments,
            &SegmentStyle {
                class: "tree-edges",
                color: EDGE_COLOR,
                opacity: 0.45,
                width: 0.7,
            },
        );
        if !edges_svg.is_empty() {
            slots.place(&root, edges_svg)?;
        }
        if !obstacle_names.is_empty() {
            slots.place(&root, obstacle_names.concat())?;
        }

        // 2. The state box, dashed so it is not taken for the frame.
        if let Some(b) = plot.state_box {
            let corners = [
                [b.x_min, b.y_min],
                [b.x_max, b.y_min],
                [b.x_max, b.y_max],
                [b.x_min, b.y_max],
                [b.x_min, b.y_min],
            ];
            for piece in rect.clip_polyline(&corners) {
                chart.draw_series(DashedLineSeries::new(
                    piece.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>(),
                    6,
                    4,
                    ShapeStyle::from(rgb(BOX_COLOR)).stroke_width(1),
                ))?;
            }
        }

        // 3. The goal ball.
        if let Some(g) = plot.goal {
            let poly = rect.clip_polygon(&goal_polygon(&g));
            if poly.len() >= 3 {
                let pts: Vec<(f64, f64)> = poly.iter().map(|p| (p[0], p[1])).collect();
                chart.draw_series(std::iter::once(Polygon::new(
                    pts,
                    rgb(GOAL_COLOR).mix(0.35).filled(),
                )))?;
            }
            let mut ring = goal_polygon(&g);
            ring.push(ring[0]);
            draw_curve(
                &mut chart,
                &ring,
                ShapeStyle::from(rgb(GOAL_OUTLINE)).stroke_width(1),
            )?;
            draw_markers(
                &mut chart,
                &[g.center],
                ShapeStyle::from(rgb(GOAL_OUTLINE)).filled(),
                2,
            )?;
        }

        // 4. The best tree path, thick; then the other paths.
        if let Some(c) = &plot.best_path {
            let color = pick_color(c.color, 0);
            let stroke = Stroke::solid("path", color, 4.0)
                .of(c.planner.as_deref())
                .dashed_if(c.dashed);
            draw_line(&chart, &root, &mut slots, &c.points, &stroke)?;
            if c.markers {
                draw_markers(&mut chart, &c.points, rgb(color).filled(), 3)?;
            }
        }
        for (i, c) in plot.paths.iter().enumerate() {
            let color = pick_color(c.color, i + 1);
            let stroke = Stroke::solid("path", color, path_width(c))
                .of(c.planner.as_deref())
                .dashed_if(c.dashed);
            draw_line(&chart, &root, &mut slots, &c.points, &stroke)?;
            if c.markers {
                draw_markers(&mut chart, &c.points, rgb(color).filled(), 3)?;
            }
        }

        // 5. References on top, thinner.
        for (i, c) in plot.references.iter().enumerate() {
            let color = pick_color(c.color, i + 1 + plot.paths.len());
            let stroke = Stroke::solid("reference", color, 2.0)
                .of(c.planner.as_deref())
                .dashed_if(c.dashed);
            draw_line(&chart, &root, &mut slots, &c.points, &stroke)?;
            if c.markers {
                draw_markers(&mut chart, &c.points, rgb(color).filled(), 3)?;
            }
        }

        // 6. The start, a black dot with a white rim so it shows on any line.
        if let Some(s) = plot.start {
            draw_markers(&mut chart, &[s], WHITE.filled(), 7)?;
            draw_markers(&mut chart, &[s], BLACK.filled(), 5)?;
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
