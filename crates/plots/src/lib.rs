//! SVG figures for the `compare` report, drawn with [`plotters`].
//!
//! The crate takes primitive data only (numbers, strings, colours as RGB triples), so it does
//! not depend on the problem model or the planners, and it returns each figure as SVG text: the
//! caller decides where and how (atomically) to write it.
//!
//! Four figures:
//! - [`phase_portrait`]: the paper's Fig. 2, the state box, obstacles, goal ball, start, the
//!   tree's edges, the best tree path and reference trajectories in a 2-D state projection;
//! - [`controls_plot`]: u(t) of several series, piecewise constant or smooth, with the bounds;
//! - [`ratio_distribution`]: the distribution of gap ratios J_tree / J* per planner;
//! - [`anytime_curves`]: best cost against iterations, a median line and a band per planner.
//!
//! Non-finite values (NaN, ±∞) are skipped: a curve is broken where they occur, a point is
//! left out. Input that cannot be drawn sensibly gives a [`PlotError`], never a panic.
//!
//! Text is written as SVG `<text>` elements (font family `sans-serif`) and laid out with
//! plotters' font-free size estimate, so no font files or system libraries are needed to
//! render; the viewer picks the actual font.

#![warn(missing_docs)]

mod anytime;
mod axis;
mod controls;
mod frame;
mod geom;
mod legend;
mod lines;
#[cfg(test)]
mod mapping_tests;
mod phase;
mod ratio;
mod slots;
#[cfg(test)]
mod svgcheck;

use plotters::drawing::DrawingAreaErrorKind;

pub use anytime::{AnytimePlot, AnytimeSeries, PointSet, anytime_curves};
pub use controls::{ControlSeries, ControlShape, ControlsPlot, controls_plot};
pub use legend::MarkerShape;
pub use phase::{Curve, Goal, Obstacle, PhasePlot, phase_portrait};
pub use ratio::{RatioGroup, RatioPlot, ratio_distribution};

/// A colour as `[red, green, blue]`, each 0–255.
pub type Rgb = [u8; 3];

/// The colours given to series that carry no colour of their own, in order (a colour-blind
/// friendly qualitative palette, the "tab10" of matplotlib).
pub const PALETTE: [Rgb; 10] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
    [188, 189, 34],
    [23, 190, 207],
];

/// The colours of the planners the repository ships, by name: the same planner has the
/// same colour in every figure of every report. Other names get [`planner_color`]'s hash.
pub const PLANNER_COLORS: [(&str, Rgb); 9] = [
    ("paper", PALETTE[0]),
    ("ao-rrt", PALETTE[1]),
    ("sst", PALETTE[2]),
    ("ao-rrt-ih", PALETTE[3]),
    ("sst-connect", PALETTE[4]),
    ("ao-rrt-T18", PALETTE[5]),
    ("sst-T18", PALETTE[6]),
    ("paper-c2f", PALETTE[8]),
    ("paper-polished", PALETTE[9]),
];

/// The colours [`planner_color`] picks from for a name it does not know (matplotlib's
/// "tab20b", distinct from [`PALETTE`]).
pub const HASHED_COLORS: [Rgb; 12] = [
    [57, 59, 121],
    [82, 84, 163],
    [107, 110, 207],
    [99, 121, 57],
    [140, 162, 82],
    [140, 109, 49],
    [189, 158, 57],
    [132, 60, 57],
    [173, 73, 74],
    [123, 65, 115],
    [165, 81, 148],
    [206, 109, 189],
];

/// The colour of planner `name` in every figure: a fixed colour for the shipped planners
/// ([`PLANNER_COLORS`]), otherwise one of [`HASHED_COLORS`] chosen by a hash of the name
/// (FNV-1a), so a researcher's planner also keeps its colour across figures and reports.
/// Grey ([`PALETTE`] 7) is left to references.
pub fn planner_color(name: &str) -> Rgb {
    if let Some((_, c)) = PLANNER_COLORS.iter().find(|(n, _)| *n == name) {
        return *c;
    }
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in name.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    HASHED_COLORS[(h % HASHED_COLORS.len() as u64) as usize]
}

/// The smallest figure size accepted, in pixels (width, height).
pub const MIN_SIZE: (u32, u32) = (200, 150);
/// The largest figure size accepted, in pixels (width, height).
pub const MAX_SIZE: (u32, u32) = (8000, 8000);

/// An axis-aligned rectangle in data coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Smallest x.
    pub x_min: f64,
    /// Largest x.
    pub x_max: f64,
    /// Smallest y.
    pub y_min: f64,
    /// Largest y.
    pub y_max: f64,
}

impl Bounds {
    /// A rectangle from its corners' coordinates.
    pub fn new(x_min: f64, x_max: f64, y_min: f64, y_max: f64) -> Self {
        Self {
            x_min,
            x_max,
            y_min,
            y_max,
        }
    }

    /// True if every side is finite and no minimum exceeds its maximum.
    pub fn is_valid(&self) -> bool {
        [self.x_min, self.x_max, self.y_min, self.y_max]
            .iter()
            .all(|v| v.is_finite())
            && self.x_min <= self.x_max
            && self.y_min <= self.y_max
    }
}

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The input is inconsistent or out of range (the message says which field and why).
    #[error("invalid plot input: {0}")]
    InvalidInput(String),
    /// The input holds nothing drawable (no series, or no finite value in any of them).
    #[error("nothing to plot: {0}")]
    NoData(String),
    /// plotters failed while drawing.
    #[error("drawing failed: {0}")]
    Drawing(String),
    /// A bug in this crate: the SVG it assembled is not what it expected.
    #[error("internal plotting error: {0}")]
    Internal(String),
}

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for PlotError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        PlotError::Drawing(e.to_string())
    }
}

/// Checks a figure size against [`MIN_SIZE`] and [`MAX_SIZE`].
pub(crate) fn check_size(size: (u32, u32)) -> Result<(), PlotError> {
    if size.0 < MIN_SIZE.0 || size.1 < MIN_SIZE.1 || size.0 > MAX_SIZE.0 || size.1 > MAX_SIZE.1 {
        return Err(PlotError::InvalidInput(format!(
            "size {}x{} px is outside {}x{}..={}x{}",
            size.0, size.1, MIN_SIZE.0, MIN_SIZE.1, MAX_SIZE.0, MAX_SIZE.1
        )));
    }
    Ok(())
}

/// The colour of series `index` when it has none of its own.
pub(crate) fn pick_color(own: Option<Rgb>, index: usize) -> Rgb {
    own.unwrap_or(PALETTE[index % PALETTE.len()])
}

#[cfg(test)]
mod color_tests {
    use super::*;

    #[test]
    fn planner_colours_are_fixed_for_shipped_names_and_stable_for_others() {
        assert_eq!(planner_color("paper"), PALETTE[0]);
        assert_eq!(planner_color("sst-T18"), PALETTE[6]);
        let shipped: Vec<Rgb> = PLANNER_COLORS.iter().map(|(_, c)| *c).collect();
        for (i, a) in shipped.iter().enumerate() {
            assert!(
                !shipped[i + 1..].contains(a),
                "two shipped planners share {a:?}"
            );
            assert_ne!(*a, PALETTE[7], "grey is for references");
        }
        // An unknown name: a hashed colour, the same every time, never a shipped one.
        let c = planner_color("my-planner");
        assert_eq!(c, planner_color("my-planner"));
        assert!(HASHED_COLORS.contains(&c) && !shipped.contains(&c));
        // FNV-1a of "a" is 0xaf63dc4c8601ec8c (the published test vector), 4 mod 12.
        assert_eq!(planner_color("a"), HASHED_COLORS[4]);
    }
}

/// A figure and where its plotting area ended up, for the tests of coordinate mapping.
#[derive(Debug)]
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) struct Rendered {
    pub svg: String,
    /// Pixel corners of the plotting area: (left, top, right, bottom), inclusive.
    pub plot_area: (i32, i32, i32, i32),
    /// The data ranges shown: (x_min, x_max, y_min, y_max).
    pub view: (f64, f64, f64, f64),
}
