//! A legend drawn in its own panel beside the plot, so it never covers data.

use crate::{PlotError, Rgb};
use plotters::backend::DrawingBackend;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Font size of legend text.
const FONT: f64 = 14.0;
/// Vertical distance between entries.
const ROW: i32 = 24;
/// Labels longer than this are shortened with an ellipsis.
const MAX_CHARS: usize = 48;

/// The shape of a point marker.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MarkerShape {
    /// A circle.
    #[default]
    Circle,
    /// A triangle, point up.
    Triangle,
    /// A square.
    Square,
    /// A diamond (a square on its corner).
    Diamond,
}

impl MarkerShape {
    /// The shapes in the order they are handed out.
    pub const ALL: [MarkerShape; 4] = [
        MarkerShape::Triangle,
        MarkerShape::Square,
        MarkerShape::Diamond,
        MarkerShape::Circle,
    ];

    /// The polygon's vertices around (0, 0) in pixels for radius `r` (None for a circle).
    pub(crate) fn vertices(self, r: f64) -> Option<Vec<(f64, f64)>> {
        match self {
            MarkerShape::Circle => None,
            MarkerShape::Triangle => Some(vec![(0.0, -r), (0.9 * r, 0.6 * r), (-0.9 * r, 0.6 * r)]),
            MarkerShape::Square => Some(vec![
                (-0.8 * r, -0.8 * r),
                (0.8 * r, -0.8 * r),
                (0.8 * r, 0.8 * r),
                (-0.8 * r, 0.8 * r),
            ]),
            MarkerShape::Diamond => Some(vec![(0.0, -r), (r, 0.0), (0.0, r), (-r, 0.0)]),
        }
    }
}

/// What the sample in front of a legend label looks like.
#[derive(Debug, Clone)]
pub(crate) enum Swatch {
    /// A line, optionally dashed, optionally with a round marker in its middle.
    Line {
        color: Rgb,
        width: u32,
        dashed: bool,
        marker: bool,
    },
    /// A marker alone (filled for a circle, hollow for the other shapes).
    Marker {
        color: Rgb,
        radius: u32,
        shape: MarkerShape,
    },
    /// No sample: a line of explanation under the entry above.
    Blank,
    /// A filled patch (a band, a region), optionally outlined.
    Patch {
        color: Rgb,
        alpha: f64,
        outline: Option<Rgb>,
    },
}

/// One legend line.
#[derive(Debug, Clone)]
pub(crate) struct Entry {
    pub label: String,
    pub swatch: Swatch,
}

impl Entry {
    /// An entry.
    pub fn new(label: impl Into<String>, swatch: Swatch) -> Self {
        Entry {
            label: label.into(),
            swatch,
        }
    }
}

fn shorten(s: &str) -> String {
    if s.chars().count() <= MAX_CHARS {
        s.to_string()
    } else {
        let mut t: String = s.chars().take(MAX_CHARS - 1).collect();
        t.push('…');
        t
    }
}

/// The panel width (px) that fits the longest label.
pub(crate) fn legend_width(entries: &[Entry]) -> u32 {
    let longest = entries
        .iter()
        .map(|e| shorten(&e.label).chars().count())
        .max()
        .unwrap_or(0) as u32;
    // 0.7 em a character, as plotters' font-free layout estimates it.
    (60 + (longest as f64 * FONT / 1.24 * 0.75).ceil() as u32).clamp(110, 400)
}

pub(crate) fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// Draws the entries top-down from pixel row `top` of `area`.
pub(crate) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    top: i32,
) -> Result<(), PlotError> {
    if entries.is_empty() {
        return Ok(());
    }
    let text_style = TextStyle::from(("sans-serif", FONT).into_font())
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let (x0, x1) = (12, 42);
    let (w, _) = area.dim_in_pixel();
    // A light frame around the legend.
    let bottom = top + ROW * entries.len() as i32 + 4;
    area.draw(&Rectangle::new(
        [(4, top - 4), (w as i32 - 6, bottom)],
        ShapeStyle::from(RGBColor(200, 200, 200)).stroke_width(1),
    ))?;
    for (i, e) in entries.iter().enumerate() {
        let y = top + ROW / 2 + ROW * i as i32;
        match e.swatch {
            Swatch::Line {
                color,
                width,
                dashed,
                marker,
            } => {
                let style = ShapeStyle::from(rgb(color)).stroke_width(width);
                if dashed {
                    for k in 0..3 {
                        let a = x0 + k * 11;
                        area.draw(&PathElement::new(vec![(a, y), ((a + 7).min(x1), y)], style))?;
                    }
                } else {
                    area.draw(&PathElement::new(vec![(x0, y), (x1, y)], style))?;
                }
                if marker {
                    area.draw(&Circle::new(((x0 + x1) / 2, y), 3, rgb(color).filled()))?;
                }
            }
            Swatch::Marker {
                color,
                radius,
                shape,
            } => {
                let c = ((x0 + x1) / 2, y);
                match shape.vertices(f64::from(radius)) {
                    None => area.draw(&Circle::new(c, radius, rgb(color).filled()))?,
                    Some(v) => {
                        let mut pts: Vec<(i32, i32)> = v
                            .iter()
                            .map(|(dx, dy)| (c.0 + dx.round() as i32, c.1 + dy.round() as i32))
                            .collect();
                        pts.push(pts[0]);
                        area.draw(&PathElement::new(
                            pts,
                            ShapeStyle::from(rgb(color)).stroke_width(2),
                        ))?;
                    }
                }
            }
            Swatch::Blank => {}
            Swatch::Patch {
                color,
                alpha,
                outline,
            } => {
                area.draw(&Rectangle::new(
                    [(x0, y - 7), (x1, y + 7)],
                    rgb(color).mix(alpha).filled(),
                ))?;
                if let Some(o) = outline {
                    area.draw(&Rectangle::new(
                        [(x0, y - 7), (x1, y + 7)],
                        ShapeStyle::from(rgb(o)).stroke_width(1),
                    ))?;
                }
            }
        }
        area.draw(&Text::new(
            shorten(&e.label),
            (x1 + 8, y),
            text_style.clone(),
        ))?;
    }
    Ok(())
}
