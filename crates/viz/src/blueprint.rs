//! The viewer layout of a comparison: phase plane, controls and gap side by side.

use re_sdk_types::blueprint::archetypes::TimeAxis;
use rerun::blueprint::components::{LoopMode, PlayState};
use rerun::blueprint::{
    Blueprint, BlueprintActivation, ContainerLike, Horizontal, Spatial2DView, Tabs,
    TextDocumentView, TimePanel, TimeSeriesView, Vertical,
};
use rerun::log::LogMsg;
use rerun::{EntityPath, RecordingStream, RecordingStreamBuilder, StoreKind};

use crate::error::VizError;
use crate::paths;

/// The title of the anytime cost view: its band is the spread of the trials (2.5th to
/// 97.5th percentile), not a confidence interval.
pub const ANYTIME_COST_VIEW: &str =
    "Anytime cost (median, 2.5-97.5 percentile of trials) (timeline iteration)";

/// How long, in seconds of wall time, the opening replay of the trees up to their first
/// solution lasts (see [`time_panel`]).
pub const OPENING_REPLAY_SECONDS: f64 = 2.0;

/// Rerun's playback rate of a sequence timeline at speed 1, in steps per second.
const VIEWER_FPS: f64 = 30.0;

/// Where the showcase trees' timeline ([`paths::TREE_ITERATION`]) begins to matter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TreeSpan {
    /// The earliest first solution of the showcase runs.
    pub first_solution: u64,
    /// The last iteration of the longest run (the end of the timeline).
    pub end: u64,
}

/// The time panel on [`paths::TREE_ITERATION`], opening on the trees at their first solution.
///
/// Rerun 0.36's time-panel blueprint has no field for the time cursor (it holds the timeline,
/// play state, speed, fps, loop mode and time selection), and a paused recording opens at
/// its end. So with a `span` the panel opens *playing* with the loop on a one-iteration
/// selection at `span.first_solution`: the viewer replays the trees from iteration 0 to the
/// first solution in about [`OPENING_REPLAY_SECONDS`] and holds there. Pause (space) and
/// scrub, or turn the loop off, to see the improvements after it. Without a span (nothing
/// solved) it opens paused at the end.
pub fn time_panel(span: Option<TreeSpan>) -> TimePanel {
    let panel = TimePanel::new().with_timeline(paths::TREE_ITERATION);
    match span {
        Some(s) if s.first_solution <= s.end => {
            let at = rerun::time::TimeInt::new_temporal(
                i64::try_from(s.first_solution).unwrap_or(i64::MAX),
            );
            panel
                .with_play_state(PlayState::Playing)
                .with_loop_mode(LoopMode::Selection)
                .with_time_selection(at..=at)
                .with_fps(VIEWER_FPS)
                .with_playback_speed(opening_speed(s.first_solution))
        }
        _ => panel.with_play_state(PlayState::Paused),
    }
}

/// The playback speed that replays `first_solution` iterations in [`OPENING_REPLAY_SECONDS`].
pub fn opening_speed(first_solution: u64) -> f64 {
    (first_solution.max(1) as f64 / (VIEWER_FPS * OPENING_REPLAY_SECONDS)).max(0.05)
}

/// The time panel's URL fragment that opens the viewer at `iteration` of the trees.
pub fn open_at_fragment(iteration: u64) -> String {
    format!("#when={}@{iteration}", paths::TREE_ITERATION)
}

/// A comparison's blueprint with the view properties the SDK's view builders cannot set: the
/// x-axis range ([`TimeAxis`] view range) of the time-series views.
///
/// Rerun's default is the range of the view's own data, but the cursor ± 1000 on a sequence
/// timeline of more than 2000 steps and the cursor ± 30 s on a time timeline of more than
/// 60 s; that showed the anytime curves over 10^4 iterations as a window around the cursor,
/// and a cost series that starts at the first solution hugging the left edge. So:
/// * best cost and gap (on `tree_iteration`): iteration 0 to a little past the end of the
///   trees, so a series that starts late shows where it starts and a last-iteration marker
///   is not cut in half;
/// * the anytime curves and the best-horizon control: their whole timeline;
/// * the tree paths' controls u(t) (on `time`, without the long best-horizon reference):
///   the viewer's default, their own span.
pub struct ComparisonLayout {
    blueprint: Blueprint,
    /// Blueprint paths (`view/<uuid>`) of time-series views and their x-axis range.
    axes: Vec<(EntityPath, rerun::datatypes::TimeRange)>,
}

impl ComparisonLayout {
    /// Sends the layout to `stream`, made active and default, as one blueprint store: the
    /// SDK's messages with the view properties added before the activation command.
    pub fn send(&self, stream: &RecordingStream) -> Result<(), VizError> {
        let app_id = stream
            .store_info()
            .map(|info| info.application_id().clone())
            .unwrap_or_else(|| rerun::ApplicationId::from("rrt-control"));
        let (scratch, storage) = RecordingStreamBuilder::new(app_id.clone()).memory()?;
        self.blueprint
            .send(&scratch, BlueprintActivation::default())?;
        let mut messages = storage.take();
        let activation = messages
            .iter()
            .find_map(|m| match m {
                LogMsg::BlueprintActivationCommand(cmd) => Some(cmd.clone()),
                _ => None,
            })
            .ok_or_else(|| VizError::Blueprint("the SDK sent no activation command".into()))?;
        messages.retain(|m| {
            m.store_id().kind() == StoreKind::Blueprint
                && !matches!(m, LogMsg::BlueprintActivationCommand(_))
        });
        let (properties, property_storage) = RecordingStreamBuilder::new(app_id)
            .recording_id(activation.blueprint_id.recording_id().clone())
            .blueprint()
            .memory()?;
        // The blueprint store's own timeline, as the SDK's blueprints use it.
        properties.set_time_sequence("blueprint", 0);
        for (view, range) in &self.axes {
            let axis = TimeAxis::new().with_view_range(*range);
            properties.log(format!("{view}/TimeAxis"), &axis)?;
        }
        messages.extend(
            property_storage
                .take()
                .into_iter()
                .filter(|m| matches!(m, LogMsg::ArrowMsg(..))),
        );
        stream.send_blueprint(messages, activation);
        Ok(())
    }
}

/// Collects the x-axis ranges of a layout's time-series views as they are placed in it.
#[derive(Default)]
struct SeriesAxes(Vec<(EntityPath, rerun::datatypes::TimeRange)>);

impl SeriesAxes {
    /// `view` as a layout item, its x axis set to `range` (`None`: the viewer's default).
    fn add(
        &mut self,
        view: TimeSeriesView,
        range: Option<rerun::datatypes::TimeRange>,
    ) -> ContainerLike {
        let item = ContainerLike::from(view);
        if let (ContainerLike::View(v), Some(range)) = (&item, range) {
            self.0.push((v.blueprint_path(), range));
        }
        item
    }
}

/// The x-axis range of the best-cost and gap views: iteration 0 to 2% (at least one
/// iteration) past the end of the trees; the whole timeline without a span.
fn tree_axis(span: Option<TreeSpan>) -> rerun::datatypes::TimeRange {
    use rerun::datatypes::{TimeInt, TimeRange, TimeRangeBoundary};
    match span {
        Some(s) => {
            let end = s.end.saturating_add((s.end / 50).max(1));
            TimeRange {
                start: TimeRangeBoundary::Absolute(TimeInt(0)),
                end: TimeRangeBoundary::Absolute(TimeInt(i64::try_from(end).unwrap_or(i64::MAX))),
            }
        }
        None => TimeRange::EVERYTHING,
    }
}

/// Phase plane (`phase/**`, wide) | tabs of the static u(t) plot (`controls_plane/**`, without
/// the entity paths of `hidden_controls`) and the u(t) series (`control/**`) | gap (`gap/**`)
/// over tabs of best cost (`cost/**`), the anytime curves over trials (`anytime/cost/**` and
/// `anytime/ratio/**` on `iteration`, and in a view of their own the wall-time curves
/// `anytime/cost_time/**`, on `plan_time`) and the summary.
///
/// Each time-series view holds series of one timeline only, and its title names the timeline
/// when it is not `tree_iteration`: a time-series view plots against the active timeline and
/// cannot be pinned to another. The time panel opens on `tree_iteration` (see
/// [`time_panel`]): the trees, best paths, gap and best cost; the anytime curves over trials
/// show once it is switched to `iteration`, the `control/**` series on `time`, the wall-time
/// anytime curves on `plan_time`, the static plot (the first tab) on every timeline. The
/// phase plane's static scene stays visible too.
///
/// The time selection is `span` (see [`time_panel`]); with `best_horizon`, the reference
/// [`paths::BEST_HORIZON_REFERENCE`] (the QP at the best horizon, e.g. a 1000-step spiral
/// over 100 s beside 1.4 s paths) is left out of the phase plane and the u(t) series, which
/// it would scale to itself, and shown in tabs of its own behind them: "Best-horizon
/// reference" (with the state box, goal and start, and with `obstacles` the obstacles) and
/// "Best-horizon control u(t)". The controls of `hidden_controls` (entity paths) are left out
/// of the static u(t) plot.
pub fn comparison_layout(
    hidden_controls: &[String],
    best_horizon: bool,
    obstacles: bool,
    span: Option<TreeSpan>,
) -> ComparisonLayout {
    let mut series = SeriesAxes::default();
    let whole = || Some(rerun::datatypes::TimeRange::EVERYTHING);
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
    let mut middle = vec![controls_plane.into(), series.add(controls, None)];
    if best_horizon {
        let scene = [paths::STATE_BOX, paths::GOAL, paths::START].map(|e| format!("+ /{e}"));
        let obstacles = obstacles.then(|| format!("+ /{}/**", paths::OBSTACLES));
        left.push(
            Spatial2DView::new("Best-horizon reference")
                .with_origin("/")
                .with_contents(
                    scene
                        .into_iter()
                        .chain(obstacles)
                        .chain([format!("+ {best_phase}/**")]),
                )
                .into(),
        );
        middle.push(
            series.add(
                TimeSeriesView::new("Best-horizon control u(t) (timeline time)")
                    .with_origin(best_control),
                whole(),
            ),
        );
    }
    let left = Tabs::new(left);
    let middle = Tabs::new(middle);
    let gap = TimeSeriesView::new("Gap to reference").with_origin(paths::GAP);
    let cost = TimeSeriesView::new("Best cost").with_origin(paths::COST);
    let summary = TextDocumentView::new("Summary").with_origin(paths::SUMMARY);
    let anytime_cost = TimeSeriesView::new(ANYTIME_COST_VIEW)
        .with_origin(paths::anytime_root(paths::ANYTIME_COST));
    let anytime_ratio = TimeSeriesView::new("Anytime ratio J / J*(N) (timeline iteration)")
        .with_origin(paths::anytime_root(paths::ANYTIME_RATIO));
    let anytime_cost_time = TimeSeriesView::new("Anytime cost over wall time (timeline plan_time)")
        .with_origin(paths::anytime_root(paths::ANYTIME_COST_TIME));
    let right = Vertical::new([
        series.add(gap, Some(tree_axis(span))),
        Tabs::new([
            series.add(cost, Some(tree_axis(span))),
            series.add(anytime_cost, whole()),
            series.add(anytime_ratio, whole()),
            series.add(anytime_cost_time, whole()),
            summary.into(),
        ])
        .into(),
    ]);
    let blueprint = Blueprint::new(
        Horizontal::new([left.into(), middle.into(), right.into()])
            .with_column_shares([2.0, 1.0, 1.0]),
    )
    .with_time_panel(time_panel(span))
    .with_auto_views(false);
    ComparisonLayout {
        blueprint,
        axes: series.0,
    }
}
