//! The viewer layout of a comparison: phase plane, controls and gap side by side.

use rerun::blueprint::{
    Blueprint, Horizontal, Spatial2DView, Tabs, TextDocumentView, TimePanel, TimeSeriesView,
    Vertical,
};

use crate::paths;

/// Phase plane (`phase/**`, wide) | controls (`control/**`) | gap (`gap/**`) over tabs of best
/// cost (`cost/**`) and the summary. The time panel opens on the `iteration` timeline; switch
/// it to `time` to see the control series (the phase plane's static scene stays visible, the
/// tree and best path are only on `iteration`).
pub fn comparison_blueprint() -> Blueprint {
    // Origin `/` so the y-up transform logged at `phase` (see `scene::log_phase_frame`) applies.
    let phase = Spatial2DView::new("Phase plane")
        .with_origin("/")
        .with_contents([format!("+ /{}/**", paths::PHASE)]);
    let controls = TimeSeriesView::new("Controls u(t)").with_origin(paths::CONTROL);
    let gap = TimeSeriesView::new("Gap to reference").with_origin(paths::GAP);
    let cost = TimeSeriesView::new("Best cost").with_origin(paths::COST);
    let summary = TextDocumentView::new("Summary").with_origin(paths::SUMMARY);
    let right = Vertical::new([gap.into(), Tabs::new([cost.into(), summary.into()]).into()]);
    Blueprint::new(
        Horizontal::new([phase.into(), controls.into(), right.into()])
            .with_column_shares([2.0, 1.0, 1.0]),
    )
    .with_time_panel(TimePanel::new().with_timeline(paths::ITERATION))
    .with_auto_views(false)
}
