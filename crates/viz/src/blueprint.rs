//! The viewer layout of a comparison: phase plane, controls and gap side by side.

use rerun::blueprint::{
    Blueprint, Horizontal, Spatial2DView, Tabs, TextDocumentView, TimePanel, TimeSeriesView,
    Vertical,
};

use crate::paths;

/// [`comparison_blueprint_hiding`] with every static control strip shown.
pub fn comparison_blueprint() -> Blueprint {
    comparison_blueprint_hiding(&[])
}

/// Phase plane (`phase/**`, wide) | tabs of the static u(t) plot (`controls_plane/**`, without
/// the entity paths of `hidden_controls`) and the u(t) series (`control/**`) | gap (`gap/**`)
/// over tabs of best cost (`cost/**`), the anytime curves over trials (`anytime/cost/**` and
/// `anytime/ratio/**` on `iteration`, and in a view of their own the wall-time curves
/// `anytime/cost_time/**`, on `plan_time`) and the summary.
///
/// Each time-series view holds series of one timeline only, and its title names the timeline
/// when it is not `iteration`: a time-series view plots against the active timeline and
/// cannot be pinned to another. The time panel opens on `iteration`; the `control/**` series
/// show once it is switched to `time`, the wall-time anytime curves on `plan_time`, the
/// static plot (the first tab) on every timeline. The phase plane's static scene stays
/// visible too; the tree and best path are only on `iteration`.
pub fn comparison_blueprint_hiding(hidden_controls: &[String]) -> Blueprint {
    comparison_layout(hidden_controls, false)
}

/// [`comparison_blueprint_hiding`]; with `best_horizon`, the reference
/// [`paths::BEST_HORIZON_REFERENCE`] (the QP at the best horizon, e.g. a 1000-step spiral
/// over 100 s beside 1.4 s paths) is left out of the phase plane and the u(t) series, which
/// it would scale to itself, and shown in tabs of its own behind them: "Best-horizon
/// reference" (with the state box, goal and start) and "Best-horizon control u(t)".
pub fn comparison_layout(hidden_controls: &[String], best_horizon: bool) -> Blueprint {
    let best_phase = paths::reference(paths::BEST_HORIZON_REFERENCE);
    let best_control = paths::control(paths::BEST_HORIZON_REFERENCE);
    // Origin `/` so the transforms logged at `phase` (see `scene::log_phase_frame`) and at
    // `controls_plane` (see `control_plane`) apply.
    let mut phase_contents = vec![format!("+ /{}/**", paths::PHASE)];
    let mut control_contents = vec!["+ $origin/**".to_owned()];
    if best_horizon {
        phase_contents.push(format!("- {best_phase}/**"));
        control_contents.push(format!("- {best_control}/**"));
    }
    let phase = Spatial2DView::new("Phase plane")
        .with_origin("/")
        .with_contents(phase_contents);
    let plane_contents = std::iter::once(format!("+ /{}/**", paths::CONTROLS_PLANE))
        .chain(hidden_controls.iter().map(|e| format!("- {e}")));
    let controls_plane = Spatial2DView::new("Controls u(t) (static)")
        .with_origin("/")
        .with_contents(plane_contents);
    let controls = TimeSeriesView::new("Controls u(t) (timeline time)")
        .with_origin(paths::CONTROL)
        .with_contents(control_contents);
    let mut left = vec![phase.into()];
    let mut middle = vec![controls_plane.into(), controls.into()];
    if best_horizon {
        let scene = [paths::STATE_BOX, paths::GOAL, paths::START].map(|e| format!("+ /{e}"));
        left.push(
            Spatial2DView::new("Best-horizon reference")
                .with_origin("/")
                .with_contents(scene.into_iter().chain([format!("+ {best_phase}/**")]))
                .into(),
        );
        middle.push(
            TimeSeriesView::new("Best-horizon control u(t) (timeline time)")
                .with_origin(best_control)
                .into(),
        );
    }
    let left = Tabs::new(left);
    let middle = Tabs::new(middle);
    let gap = TimeSeriesView::new("Gap to reference").with_origin(paths::GAP);
    let cost = TimeSeriesView::new("Best cost").with_origin(paths::COST);
    let summary = TextDocumentView::new("Summary").with_origin(paths::SUMMARY);
    let anytime_cost = TimeSeriesView::new("Anytime cost (median, 95% band)")
        .with_origin(paths::anytime_root(paths::ANYTIME_COST));
    let anytime_ratio = TimeSeriesView::new("Anytime ratio J / J*(N)")
        .with_origin(paths::anytime_root(paths::ANYTIME_RATIO));
    let anytime_cost_time = TimeSeriesView::new("Anytime cost over wall time (timeline plan_time)")
        .with_origin(paths::anytime_root(paths::ANYTIME_COST_TIME));
    let right = Vertical::new([
        gap.into(),
        Tabs::new([
            cost.into(),
            anytime_cost.into(),
            anytime_ratio.into(),
            anytime_cost_time.into(),
            summary.into(),
        ])
        .into(),
    ]);
    Blueprint::new(
        Horizontal::new([left.into(), middle.into(), right.into()])
            .with_column_shares([2.0, 1.0, 1.0]),
    )
    .with_time_panel(TimePanel::new().with_timeline(paths::ITERATION))
    .with_auto_views(false)
}
