//! SVG figures for the `compare` report, drawn with [`plotters`].
//!
//! The crate takes primitive data only (numbers, strings, colours as RGB triples), so it does
//! not depend on the problem model or the planners, and it returns each figure as SVG text: the
//! caller decides where and how (atomically) to write it.
//!
//! Four figures:
//! - [`phase_portrait`]: the paper's Fig. 2, the state box, goal ball, start, the tree's edges,
//!   the best tree path and reference trajectories in a 2-D state projection;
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
#[cfg(test)]
mod mapping_tests;
mod phase;
mod ratio;
mod slots;
#[cfg(test)]
mod svgcheck;

use plotters::drawing::DrawingAreaErrorKind;

pub use anytime::{AnytimePlot, AnytimeSeries, anytime_curves};
pub use controls::{ControlSeries, ControlShape, ControlsPlot, controls_plot};
pub use phase::{Curve, Goal, PhasePlot, phase_portrait};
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
