//! Raw SVG fragments placed at a chosen point of the drawing order.
//!
//! plotters' SVG backend writes every segment as its own `<polyline>` element with all style
//! attributes repeated (~100 bytes an edge). A tree of 10^4–10^5 edges is better one `<path>`
//! of `M x y l dx dy` commands (~12 bytes an edge). The backend has no way to write raw
//! markup, so a placeholder `<text>` element with a unique token is drawn where the fragment
//! belongs, and [`Slots::splice`] swaps it for the fragment once the document is complete.

use crate::PlotError;
use plotters::backend::DrawingBackend;
use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, IntoFont, Text};
use std::fmt::Write as _;

/// Segments in one `<path>` element, so no single attribute grows without bound.
const SEGMENTS_PER_PATH: usize = 4096;

/// Raw fragments waiting to replace their placeholders.
#[derive(Debug, Default)]
pub(crate) struct Slots {
    fragments: Vec<String>,
}

fn token(i: usize) -> String {
    format!("plots-raw-slot-{i}-7c1e")
}

impl Slots {
    /// Draws the placeholder for `fragment` on `area` (anywhere: only its place in the
    /// drawing order matters).
    pub fn place<DB: DrawingBackend>(
        &mut self,
        area: &DrawingArea<DB, Shift>,
        fragment: String,
    ) -> Result<(), PlotError> {
        let t = token(self.fragments.len());
        area.draw(&Text::new(t, (0, 0), ("sans-serif", 10).into_font()))?;
        self.fragments.push(fragment);
        Ok(())
    }

    /// Replaces each placeholder in the finished SVG by its fragment.
    pub fn splice(self, svg: &mut String) -> Result<(), PlotError> {
        for (i, fragment) in self.fragments.into_iter().enumerate() {
            // plotters-svg writes text as `<text ...>\n{escaped text}\n</text>\n`.
            let needle = format!(">\n{}\n</text>\n", token(i));
            let end = svg
                .find(&needle)
                .ok_or_else(|| PlotError::Internal(format!("placeholder {i} missing")))?;
            let start = svg[..end]
                .rfind("<text")
                .ok_or_else(|| PlotError::Internal(format!("placeholder {i} malformed")))?;
            svg.replace_range(start..end + needle.len(), &fragment);
        }
        Ok(())
    }
}

/// A segment between two pixel positions.
pub(crate) type PixelSegment = ((i32, i32), (i32, i32));

/// Style of a batch of segments.
pub(crate) struct SegmentStyle {
    pub class: &'static str,
    pub color: crate::Rgb,
    pub opacity: f64,
    pub width: f64,
}

/// `<path>` elements drawing the given pixel segments, duplicates (same pixels either way
/// round) and zero-length ones left out. Returns the markup and the number of segments kept.
pub(crate) fn segments_svg(segments: &[PixelSegment], style: &SegmentStyle) -> (String, usize) {
    let mut seen = std::collections::HashSet::with_capacity(segments.len());
    let mut kept: Vec<PixelSegment> = Vec::with_capacity(segments.len());
    for &(a, b) in segments {
        if a == b {
            continue;
        }
        let key = if a <= b { (a, b) } else { (b, a) };
        if seen.insert(key) {
            kept.push((a, b));
        }
    }
    let [r, g, b] = style.color;
    let mut out = String::with_capacity(kept.len() * 14 + 200);
    for chunk in kept.chunks(SEGMENTS_PER_PATH) {
        let _ = write!(
            out,
            "<path class=\"{}\" fill=\"none\" stroke=\"#{r:02X}{g:02X}{b:02X}\" \
             stroke-opacity=\"{}\" stroke-width=\"{}\" stroke-linecap=\"round\" d=\"",
            style.class, style.opacity, style.width
        );
        for &((x0, y0), (x1, y1)) in chunk {
            let _ = write!(out, "M{x0} {y0}l{} {}", x1 - x0, y1 - y0);
        }
        out.push_str("\"/>\n");
    }
    (out, kept.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn duplicates_and_points_are_dropped() {
        let style = SegmentStyle {
            class: "t",
            color: [1, 2, 3],
            opacity: 0.5,
            width: 0.5,
        };
        let (svg, n) = segments_svg(
            &[
                ((0, 0), (3, 4)),
                ((3, 4), (0, 0)),
                ((5, 5), (5, 5)),
                ((1, 1), (2, 1)),
            ],
            &style,
        );
        assert_eq!(n, 2);
        assert!(svg.contains("d=\"M0 0l3 4M1 1l1 0\""), "{svg}");
        assert!(svg.contains("stroke=\"#010203\""));
    }

    #[test]
    fn empty_batch_is_empty_markup() {
        let style = SegmentStyle {
            class: "t",
            color: [0, 0, 0],
            opacity: 1.0,
            width: 1.0,
        };
        assert_eq!(segments_svg(&[], &style), (String::new(), 0));
    }
}
