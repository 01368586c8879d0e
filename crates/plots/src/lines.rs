//! Data lines and areas written as raw SVG (through [`Slots`]), so each carries what it
//! shows: a `class` (`path`, `reference`, `median`, `band`, …), the planner it belongs to as
//! `data-planner`, and a real `stroke-dasharray` for dashed lines (plotters draws dashes as
//! one element per dash). Readers of the SVG text — the tests, a script — can then find a
//! planner's elements and their colour without guessing from positions.

use crate::frame::{Chart, SvgBackend, view_rect};
use crate::legend::MarkerShape;
use crate::slots::Slots;
use crate::{PlotError, Rgb};
use plotters::coord::Shift;
use plotters::prelude::DrawingArea;
use std::fmt::Write as _;

/// How a data line is drawn.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Stroke<'a> {
    /// The element's `class`.
    pub class: &'a str,
    /// The planner it belongs to (`data-planner`), if any.
    pub planner: Option<&'a str>,
    /// Colour.
    pub color: Rgb,
    /// Width in pixels.
    pub width: f64,
    /// Dashed (`stroke-dasharray`), else solid.
    pub dashed: bool,
    /// Opacity, 0–1.
    pub opacity: f64,
}

impl<'a> Stroke<'a> {
    /// A solid, opaque line.
    pub fn solid(class: &'a str, color: Rgb, width: f64) -> Self {
        Stroke {
            class,
            planner: None,
            color,
            width,
            dashed: false,
            opacity: 1.0,
        }
    }

    /// The same stroke, belonging to `planner`.
    pub fn of(self, planner: Option<&'a str>) -> Self {
        Stroke { planner, ..self }
    }

    /// The same stroke, dashed when `dashed`.
    pub fn dashed_if(self, dashed: bool) -> Self {
        Stroke { dashed, ..self }
    }
}

/// `s` with the five XML special characters escaped, for an attribute value.
pub(crate) fn escape_attr(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// `#RRGGBB`.
pub(crate) fn hex(c: Rgb) -> String {
    format!("#{:02X}{:02X}{:02X}", c[0], c[1], c[2])
}

fn common_attrs(out: &mut String, class: &str, planner: Option<&str>) {
    let _ = write!(out, " class=\"{}\"", escape_attr(class));
    if let Some(p) = planner {
        let _ = write!(out, " data-planner=\"{}\"", escape_attr(p));
    }
}

/// One `<polyline>` per piece of pixel points.
pub(crate) fn polylines_svg(pieces: &[Vec<(i32, i32)>], stroke: &Stroke) -> String {
    let mut out = String::new();
    for piece in pieces.iter().filter(|p| p.len() >= 2) {
        out.push_str("<polyline");
        common_attrs(&mut out, stroke.class, stroke.planner);
        let _ = write!(
            out,
            " fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" stroke-opacity=\"{}\" \
             stroke-linejoin=\"round\"",
            hex(stroke.color),
            stroke.width,
            stroke.opacity
        );
        if stroke.dashed {
            let (on, off) = (3.0 * stroke.width + 3.0, 2.0 * stroke.width + 2.0);
            let _ = write!(out, " stroke-dasharray=\"{on} {off}\"");
        }
        out.push_str(" points=\"");
        for (x, y) in piece {
            let _ = write!(out, "{x},{y} ");
        }
        out.push_str("\"/>\n");
    }
    out
}

/// How a data area (a band, a box) is filled.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fill<'a> {
    /// The element's `class`.
    pub class: &'a str,
    /// The planner it belongs to (`data-planner`), if any.
    pub planner: Option<&'a str>,
    /// Colour.
    pub color: Rgb,
    /// Opacity, 0–1.
    pub opacity: f64,
}

/// A filled `<polygon>` of pixel points.
pub(crate) fn polygon_svg(points: &[(i32, i32)], fill: &Fill) -> String {
    let mut out = String::from("<polygon");
    common_attrs(&mut out, fill.class, fill.planner);
    let _ = write!(
        out,
        " fill=\"{}\" fill-opacity=\"{}\" stroke=\"none\" points=\"",
        hex(fill.color),
        fill.opacity
    );
    for (x, y) in points {
        let _ = write!(out, "{x},{y} ");
    }
    out.push_str("\"/>\n");
    out
}

/// A marker at pixel `c`: a filled circle, or a hollow polygon of `shape`, with `class` and
/// the name of what it marks as `data-name`.
pub(crate) fn marker_svg(
    c: (i32, i32),
    shape: MarkerShape,
    radius: f64,
    color: Rgb,
    class: &str,
    name: &str,
) -> String {
    let mut out = String::new();
    match shape.vertices(radius) {
        None => {
            let _ = writeln!(
                out,
                "<circle class=\"{}\" data-name=\"{}\" cx=\"{}\" cy=\"{}\" r=\"{radius}\" \
                 fill=\"{}\"/>",
                escape_attr(class),
                escape_attr(name),
                c.0,
                c.1,
                hex(color)
            );
        }
        Some(v) => {
            let _ = write!(
                out,
                "<polygon class=\"{}\" data-name=\"{}\" fill=\"#FFFFFF\" stroke=\"{}\" \
                 stroke-width=\"2\" points=\"",
                escape_attr(class),
                escape_attr(name),
                hex(color)
            );
            for (dx, dy) in v {
                let _ = write!(
                    out,
                    "{:.1},{:.1} ",
                    f64::from(c.0) + dx,
                    f64::from(c.1) + dy
                );
            }
            out.push_str("\"/>\n");
        }
    }
    out
}

/// Draws `points` (data coordinates; non-finite points break the line) clipped to the view,
/// as raw polylines at this point of the drawing order. Returns the pieces drawn.
pub(crate) fn draw_line(
    chart: &Chart<'_, '_>,
    root: &DrawingArea<SvgBackend<'_>, Shift>,
    slots: &mut Slots,
    points: &[[f64; 2]],
    stroke: &Stroke,
) -> Result<usize, PlotError> {
    let rect = view_rect(chart);
    let pieces: Vec<Vec<(i32, i32)>> = rect
        .clip_polyline(points)
        .into_iter()
        .filter(|p| p.len() >= 2)
        .map(|p| {
            let mut px: Vec<(i32, i32)> = p
                .iter()
                .map(|q| chart.backend_coord(&(q[0], q[1])))
                .collect();
            px.dedup();
            px
        })
        .filter(|p| p.len() >= 2)
        .collect();
    let n = pieces.len();
    if n > 0 {
        slots.place(root, polylines_svg(&pieces, stroke))?;
    }
    Ok(n)
}

/// Draws a filled polygon (data coordinates) clipped to the view, as a raw `<polygon>`.
pub(crate) fn draw_area(
    chart: &Chart<'_, '_>,
    root: &DrawingArea<SvgBackend<'_>, Shift>,
    slots: &mut Slots,
    polygon: &[[f64; 2]],
    fill: &Fill,
) -> Result<bool, PlotError> {
    let clipped = view_rect(chart).clip_polygon(polygon);
    if clipped.len() < 3 {
        return Ok(false);
    }
    let px: Vec<(i32, i32)> = clipped
        .iter()
        .map(|q| chart.backend_coord(&(q[0], q[1])))
        .collect();
    slots.place(root, polygon_svg(&px, fill))?;
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polylines_carry_class_planner_and_dashes() {
        let s = Stroke::solid("path", [1, 2, 3], 2.0)
            .of(Some("a\"b"))
            .dashed_if(true);
        let svg = polylines_svg(&[vec![(0, 0), (5, 5)], vec![(1, 1)]], &s);
        assert_eq!(svg.matches("<polyline").count(), 1, "{svg}");
        assert!(
            svg.contains("class=\"path\" data-planner=\"a&quot;b\""),
            "{svg}"
        );
        assert!(svg.contains("stroke=\"#010203\""));
        assert!(svg.contains("stroke-dasharray=\"9 6\""), "{svg}");
        assert!(svg.contains("points=\"0,0 5,5 \""));
        let solid = polylines_svg(&[vec![(0, 0), (5, 5)]], &Stroke::solid("x", [0; 3], 1.0));
        assert!(!solid.contains("dasharray") && !solid.contains("data-planner"));
    }
}
