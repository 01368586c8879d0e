//! Rerun logging for rrt-control: one `.rrd` recording per comparison.
//!
//! The only crate of the workspace that depends on `rerun` (pinned to 0.36.3, the viewer
//! version users install with `pip install rerun-sdk==0.36.3`).
//!
//! * [`ComparisonRecording`] owns a recording that is written whole: to a temporary file in
//!   the target's directory, renamed onto the target by [`ComparisonRecording::finish`].
//! * [`scene`], [`tree`], [`series`] log primitive data (points `[f64; 2]`, edges, `(t, u)`
//!   samples) to the entities of [`paths`], on the timelines [`paths::TREE_ITERATION`],
//!   [`paths::ITERATION`], [`paths::PLAN_TIME`] and [`paths::TIME`].
//! * [`TreeRecorder`] is a `planners::Observer` that logs a planning run as it happens
//!   (tree growth, best paths, cost and gap); [`problem::scene_of`] projects a problem's
//!   box, goal and start; [`obstacles`] draws a problem's obstacles in the plane;
//!   [`references`] logs Pontryagin and QP solutions.
//! * [`blueprint::comparison_layout`] lays out the viewer.
#![cfg_attr(
    feature = "readback",
    doc = "* [`readback`] (feature `readback`) decodes a written `.rrd` for tests."
)]
#![cfg_attr(
    not(feature = "readback"),
    doc = "* `readback` (feature `readback`, off in this build) decodes a written `.rrd` for tests."
)]
//!
//! Entity layout: `phase` (a static y-flip, stretched for elongated boxes),
//! `phase/{state_box,goal,start}` (static), `phase/obstacles/<name>` (static, under the tree,
//! only the obstacles of the plane), `phase/tree/<planner>/<batch>` (branch strips)
//! and `phase/best/<planner>` (on `tree_iteration`), `phase/checked/<planner>` (the checked
//! states between the best path's knots, with it; only with obstacles),
//! `phase/final_tree/<planner>` (the tree SST kept, from its last iteration on),
//! `phase/polished/<planner>` (a polished result), `phase/reference/<solver>` (static), each
//! labelled path with its label on a point of its own ([`labels`]),
//! `control/<solver>` (on `time`), `controls_plane/<solver>` (the same u(t) as a static
//! strip; `controls_plane` holds its y-flip, t-stretch and axes), `cost/<planner>` and
//! `gap/<planner>` (on `tree_iteration`, with `.../improvements` markers; the recorder's gap
//! is the ratio J / J*), `anytime/<kind>/<experiment>/<planner>/<stat>` (on `iteration`, or
//! `plan_time` for wall time), `summary` (static Markdown).
//!
//! Timelines: `tree_iteration` for the showcase runs (it ends with the longest of them, so
//! a tree of 100 iterations fills the scrubber), `iteration` for the anytime curves over
//! trials (up to the experiments' budgets), `plan_time` for their wall-time version, `time`
//! for controls. A time-series view plots against the viewer's active timeline: the layout
//! opens on `tree_iteration` (tree, best path, cost, gap, and the static controls plot),
//! replaying the trees to the first solution and holding there ([`blueprint::time_panel`]);
//! the other series appear when their timeline is selected.

#![warn(missing_docs)]

pub mod blueprint;
pub mod control_plane;
pub mod error;
pub mod geometry;
pub mod labels;
pub mod observer;
pub mod obstacles;
pub mod paths;
pub mod problem;
#[cfg(feature = "readback")]
pub mod readback;
mod recording;
pub mod references;
pub mod scene;
pub mod series;
mod sink;
pub mod style;
pub mod timeline;
pub mod tree;

pub use error::VizError;
pub use geometry::Point;
pub use observer::{Axes, RecorderSummary, TreeRecorder};
pub use recording::ComparisonRecording;
pub use scene::Scene;
pub use series::Interpolation;

/// The Rerun SDK this crate logs with, for callers that need its types.
pub use rerun;
