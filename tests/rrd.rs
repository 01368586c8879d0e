//! End to end: the recording `rrt-control compare` writes, decoded with `viz::readback`, has
//! the entity layout of the design, the whole tree of every showcase planner at its last
//! iteration (`tree_nodes - 1` edges, from summary.json) on a timeline of its own, one control
//! series per solver, gaps that respect the QP lower bound, and the blueprint.
//!
//! One `compare` run (20 trials) is shared by the tests of this file; its files are read into
//! memory and the temporary directory is deleted before the first test looks at them.

mod common;

use std::collections::BTreeSet;
use std::path::Path;
use std::sync::OnceLock;

use ocp::AnyProblem;
use serde_json::Value;
use viz::paths::{ITERATION, TIME, TREE_ITERATION};
use viz::readback::Rrd;
use viz::series::Interpolation;

/// What one `compare oscillator --trials 20` run wrote.
struct Compare {
    rrd: Rrd,
    summary: Value,
}

fn compare() -> &'static Compare {
    static RUN: OnceLock<Compare> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = tempfile::tempdir().expect("temp dir");
        common::compare("oscillator", dir.path(), &["--trials", "20"]);
        let rrd = viz::readback::read(&dir.path().join("oscillator.rrd"))
            .unwrap_or_else(|e| panic!("{e}"));
        let json = std::fs::read_to_string(dir.path().join("summary.json")).expect("summary.json");
        let summary = serde_json::from_str(&json).expect("summary.json parses");
        Compare { rrd, summary }
    })
}

/// One entry of `showcase.paths` in summary.json.
#[derive(Debug, serde::Deserialize)]
struct ShowcasePath {
    planner: String,
    steps: usize,
    cost: f64,
    first_iteration: usize,
    tree_nodes: usize,
}

fn showcase_paths(summary: &Value) -> Vec<ShowcasePath> {
    let paths: Vec<ShowcasePath> = serde_json::from_value(summary["showcase"]["paths"].clone())
        .expect("showcase.paths: every showcase planner is solved");
    assert!(paths.len() >= 2, "the oscillator lists two planners");
    paths
}

/// The control bounds of problems/oscillator.toml.
fn control_bounds() -> (f64, f64) {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/oscillator.toml");
    let def = ocp::load_problem(&file).expect("problem file");
    let AnyProblem::Oscillator(problem) = &def.problem else {
        panic!("problems/oscillator.toml is not an oscillator problem")
    };
    (problem.control_box.min[0], problem.control_box.max[0])
}

/// Reference solvers whose trajectory and control the recording shows.
const REFERENCES: [&str; 2] = ["pontryagin", "qp"];

#[test]
fn entity_paths_follow_the_conventions() {
    let c = compare();
    let found = c.rrd.entities();
    let mut expected: Vec<String> = [
        "/phase",
        "/phase/state_box",
        "/phase/goal",
        "/phase/start",
        "/controls_plane",
        "/summary",
    ]
    .map(String::from)
    .into();
    for solver in REFERENCES {
        expected.push(format!("/phase/reference/{solver}"));
        expected.push(format!("/control/{solver}"));
        expected.push(format!("/controls_plane/{solver}"));
    }
    for path in showcase_paths(&c.summary) {
        let p = &path.planner;
        expected.extend(
            ["phase/best", "control", "controls_plane", "cost", "gap"].map(|r| format!("/{r}/{p}")),
        );
        assert!(
            !c.rrd.entities_under(&format!("/phase/tree/{p}")).is_empty(),
            "no tree batches for {p}"
        );
    }
    let missing: Vec<_> = expected.iter().filter(|e| !found.contains(*e)).collect();
    assert!(missing.is_empty(), "missing {missing:?} in {found:?}");
    // The anytime curves of oscillator.toml's `anytime` experiment: median and band per
    // planner, cost and ratio on `iteration`, cost on `plan_time`.
    for planner in ["ao-rrt", "sst"] {
        for kind in ["cost", "ratio", "cost_time"] {
            for stat in ["median", "p2.5", "p97.5"] {
                let e = format!("/anytime/{kind}/anytime/{planner}/{stat}");
                assert!(found.contains(&e), "missing {e}");
            }
        }
        let median = c.rrd.scalar_series(
            &format!("/anytime/cost/anytime/{planner}/median"),
            ITERATION,
        );
        assert!(median.len() > 10, "{planner}: {} points", median.len());
        assert!(
            median.windows(2).all(|w| w[1].1 <= w[0].1),
            "{planner}: the median best cost rises: {median:?}"
        );
    }
    // Only the timelines of the design: the anytime curves on `iteration` and `plan_time`,
    // controls on `time`, the showcase trees on `tree_iteration`.
    assert_eq!(
        c.rrd.timelines(),
        [ITERATION, "plan_time", TIME, TREE_ITERATION]
            .map(String::from)
            .into()
    );
    // The scene, references and summary are static; the summary names every planner.
    for e in [
        "/phase/state_box",
        "/phase/goal",
        "/phase/start",
        "/summary",
    ] {
        assert!(c.rrd.rows_of(e).all(|r| r.is_static), "{e} must be static");
    }
    let text = c
        .rrd
        .last_static("/summary", |r| r.text.is_some())
        .and_then(|r| r.text.clone())
        .expect("summary text");
    for path in showcase_paths(&c.summary) {
        assert!(
            text.contains(&path.planner),
            "summary lacks {}",
            path.planner
        );
    }
}

/// The state box of problems/oscillator.toml.
fn state_box() -> ([f64; 2], [f64; 2]) {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/oscillator.toml");
    let def = ocp::load_problem(&file).expect("problem file");
    let AnyProblem::Oscillator(problem) = &def.problem else {
        panic!("problems/oscillator.toml is not an oscillator problem")
    };
    let (lo, hi) = (problem.state_box.min, problem.state_box.max);
    ([lo[0], lo[1]], [hi[0], hi[1]])
}

#[test]
fn last_iteration_shows_every_tree_edge_of_each_planner() {
    let c = compare();
    let (lo, hi) = state_box();
    for path in showcase_paths(&c.summary) {
        let p = &path.planner;
        assert!(
            path.tree_nodes > 10,
            "{p}: a real tree ({})",
            path.tree_nodes
        );
        // The recorder repeats the cost at the end of the tree timeline.
        let cost = c.rrd.scalar_series(&format!("/cost/{p}"), TREE_ITERATION);
        let &(last, final_cost) = cost.last().expect("cost series");
        assert_eq!(final_cost, path.cost, "{p}: final cost");
        assert!(last >= path.first_iteration as i64, "{p}: {last}");
        // Cost first appears at the first solution.
        assert_eq!(cost[0].0, path.first_iteration as i64, "{p}: {cost:?}");

        // Every edge of the tree (`tree_nodes - 1`: these planners remove no node), as the
        // segments of strips along the branches. (Edges may repeat: the paper's integer
        // controls can add the same child to a node twice.)
        let tree = format!("/phase/tree/{p}");
        let edges = c.rrd.segments_at(&tree, TREE_ITERATION, last);
        assert_eq!(
            edges.len(),
            path.tree_nodes - 1,
            "{p}: edges at iteration {last} = tree nodes - 1"
        );
        let strips = c.rrd.strips_at(&tree, TREE_ITERATION, last);
        let points: usize = strips.iter().map(Vec::len).sum();
        assert_eq!(
            points,
            edges.len() + strips.len(),
            "{p}: strips of segments"
        );
        assert!(strips.len() < edges.len(), "{p}: branches are joined");
        assert_eq!(
            c.rrd.segment_count_at(&tree, TREE_ITERATION, i64::MAX),
            path.tree_nodes - 1,
            "{p}: no edges after the last iteration"
        );
        // A segment between two states of the (convex) state box stays inside its outline.
        let inside = |q: &[f32; 2]| {
            (0..2).all(|k| f64::from(q[k]) >= lo[k] - 1e-6 && f64::from(q[k]) <= hi[k] + 1e-6)
        };
        assert!(
            edges.iter().flatten().all(inside),
            "{p}: a tree vertex outside the state box"
        );
        // The best path at the end: N steps, N + 1 states.
        let best = c
            .rrd
            .strips_at(&format!("/phase/best/{p}"), TREE_ITERATION, last);
        assert_eq!(best.len(), 1, "{p}");
        assert_eq!(best[0].len(), path.steps + 1, "{p}");
    }
}

/// The trees have a timeline of their own that ends where the longest showcase run ends;
/// the viewer opens on it, replaying the trees to the earliest first solution and holding
/// there (a loop on that one iteration); every time-series view spans its whole timeline;
/// every cost and gap series reaches the end, and a planner that stopped at its first
/// solution (one improvement) still shows: as a marker.
#[test]
fn the_trees_timeline_ends_with_the_trees_and_every_series_is_visible() {
    let c = compare();
    let paths = showcase_paths(&c.summary);
    // oscillator.toml's showcase planners stop at their first solution.
    let end = paths
        .iter()
        .map(|p| p.first_iteration)
        .max()
        .expect("paths") as i64;
    let first = paths
        .iter()
        .map(|p| p.first_iteration)
        .min()
        .expect("paths") as i64;
    assert_eq!(c.rrd.last_time(TREE_ITERATION), Some(end));
    assert!(
        c.rrd.last_time(ITERATION).expect("anytime curves") > 10 * end,
        "the anytime curves run far longer than the trees"
    );
    assert_eq!(
        c.rrd.time_panel,
        viz::readback::TimePanel {
            timeline: Some(TREE_ITERATION.to_owned()),
            paused: Some(false),
            selection: Some((first, first)),
            loops_selection: Some(true),
            speed: Some(viz::blueprint::opening_speed(first as u64)),
        }
    );
    for (name, view) in &c.rrd.view_layout {
        use viz::readback::AxisEnd::{Absolute, Infinite};
        let expected = match name.as_str() {
            "Best cost" | "Gap to reference" => {
                Some((Absolute(0), Absolute(end + (end / 50).max(1))))
            }
            "Controls u(t) (timeline time)" => None,
            _ if view.class == "TimeSeries" => Some((Infinite, Infinite)),
            _ => None,
        };
        assert_eq!(view.time_axis, expected, "{name}");
    }
    for path in &paths {
        let p = &path.planner;
        for root in ["cost", "gap"] {
            let series = c.rrd.scalar_series(&format!("/{root}/{p}"), TREE_ITERATION);
            assert_eq!(
                series.last().map(|s| s.0),
                Some(end),
                "{root}/{p}: {series:?}"
            );
            let markers = format!("/{root}/{p}/improvements");
            let points = c.rrd.scalar_series(&markers, TREE_ITERATION);
            // Stopped at the first solution: one improvement, at the first solution.
            assert_eq!(points.len(), 1, "{markers}: {points:?}");
            assert_eq!(points[0].0, path.first_iteration as i64, "{markers}");
            assert_eq!(points[0].1, series[0].1, "{markers}");
            assert!(
                c.rrd
                    .rows_of(&markers)
                    .any(|r| r.is_static && r.series_points),
                "{markers} is drawn as points"
            );
        }
    }
    // The tree is drawn behind the best paths.
    let order = |e: &str| c.rrd.rows_of(e).find_map(|r| r.draw_order);
    let p = &paths[0].planner;
    let tree = c.rrd.entities_under(&format!("/phase/tree/{p}"));
    let batch = tree.first().expect("a batch");
    assert!(order(&format!("/phase/best/{p}")) > order(batch));
}

/// `paper-polished` (polish = true in problems/oscillator.toml) is shown polished from its
/// last iteration on: the polished path (N + 1 points, from the start to the goal ball) above
/// its raw best path, its controls, and cost and gap markers. Polishing re-solves the path's
/// N with the QP and is accepted only if cheaper, so the polished cost is below the raw one,
/// and the gap (to the QP at N with the goal ball, a lower bound) is 1 up to solver accuracy.
/// The unpolished planners have none of it.
#[test]
fn a_polished_planner_is_shown_polished() {
    let c = compare();
    let paths = showcase_paths(&c.summary);
    let end = c.rrd.last_time(TREE_ITERATION).expect("tree timeline");
    for path in &paths {
        let p = &path.planner;
        let entity = format!("/phase/polished/{p}");
        if p != "paper-polished" {
            assert!(!c.rrd.entities().contains(&entity), "{entity}");
            continue;
        }
        let strips = c.rrd.strips_at(&entity, TREE_ITERATION, end);
        assert_eq!(strips.len(), 1, "{entity}");
        assert_eq!(strips[0].len(), path.steps + 1, "{entity}");
        let raw = c
            .rrd
            .strips_at(&format!("/phase/best/{p}"), TREE_ITERATION, end);
        assert_eq!(raw[0][0], strips[0][0], "both start at the start");
        let order = |e: &str| c.rrd.rows_of(e).find_map(|r| r.draw_order);
        assert!(order(&entity) > order(&format!("/phase/best/{p}")));
        let cost = c
            .rrd
            .scalar_series(&format!("/cost/{p}/polished"), TREE_ITERATION);
        assert_eq!(cost.len(), 1, "{cost:?}");
        assert!(
            cost[0].1 < path.cost,
            "polished {} >= raw {}",
            cost[0].1,
            path.cost
        );
        let gap = c
            .rrd
            .scalar_series(&format!("/gap/{p}/polished"), TREE_ITERATION);
        assert_eq!(gap.len(), 1, "{gap:?}");
        assert!((gap[0].1 - 1.0).abs() < 1e-4, "gap {}", gap[0].1);
        let u = c.rrd.scalar_series(&format!("/control/{p}/polished"), TIME);
        assert_eq!(u.len(), path.steps + 1, "ZOH samples, the last held");
    }
}

#[test]
fn exactly_one_control_series_per_solver() {
    let c = compare();
    let planners: Vec<String> = showcase_paths(&c.summary)
        .into_iter()
        .map(|p| p.planner)
        .collect();
    let all = c.rrd.entities_under("/control");
    // A polished planner's result is the child `polished` of its series.
    let (polished, solvers): (BTreeSet<String>, BTreeSet<String>) =
        all.into_iter().partition(|e| e.ends_with("/polished"));
    for e in &polished {
        let planner = e
            .trim_start_matches("/control/")
            .trim_end_matches("/polished");
        assert!(planners.iter().any(|p| p == planner), "{e}: not a planner");
    }
    // Every series belongs to a planner or to a reference drawn on the phase plane; no
    // per-component children for a single-input problem.
    for e in &solvers {
        let name = e.trim_start_matches("/control/");
        assert!(
            !name.contains('/'),
            "{e}: a 1-input control has no components"
        );
        assert!(
            planners.iter().any(|p| p == name)
                || c.rrd
                    .entities()
                    .contains(&format!("/phase/reference/{name}")),
            "{e} is neither a planner nor a reference"
        );
    }
    let names: BTreeSet<&str> = solvers
        .iter()
        .map(|e| e.trim_start_matches("/control/"))
        .collect();
    for required in planners.iter().map(String::as_str).chain(REFERENCES) {
        assert!(names.contains(required), "no control series for {required}");
    }
    // The static u(t) plot has exactly the same solvers.
    let plane: BTreeSet<String> = c
        .rrd
        .entities_under("/controls_plane")
        .into_iter()
        .map(|e| e.replacen("/controls_plane/", "/control/", 1))
        .collect();
    assert_eq!(plane, &solvers | &polished);

    for e in &solvers {
        // One series: one value per time stamp, in one sweep of increasing times, starting at
        // 0 (a solver logged twice would repeat its time stamps).
        let rows: Vec<i64> = c
            .rrd
            .rows_of(e)
            .filter(|r| !r.is_static)
            .map(|r| r.times[TIME])
            .collect();
        assert!(rows.len() >= 2, "{e}: {rows:?}");
        assert_eq!(rows[0], 0, "{e} starts at t = 0");
        assert!(rows.windows(2).all(|w| w[0] < w[1]), "{e}: {rows:?}");
        let strips = c.rrd.rows_of(e).filter(|r| !r.strips.is_empty()).count();
        assert_eq!(strips, 0);
        let plane_e = e.replacen("/control/", "/controls_plane/", 1);
        let plane_rows: Vec<_> = c
            .rrd
            .rows_of(&plane_e)
            .filter(|r| !r.strips.is_empty())
            .collect();
        assert_eq!(plane_rows.len(), 1, "{plane_e}: one row");
        assert_eq!(plane_rows[0].strips.len(), 1, "{plane_e}: one strip");
        assert!(plane_rows[0].is_static, "{plane_e}");
    }

    // The planners' series are their best paths' controls: N steps of dt plus the held last
    // value, within the bounds, and the static strip is their staircase.
    let (u_min, u_max) = control_bounds();
    for path in showcase_paths(&c.summary) {
        let p = &path.planner;
        let u = c.rrd.scalar_series(&format!("/control/{p}"), TIME);
        assert_eq!(u.len(), path.steps + 1, "{p}");
        assert_eq!(u[path.steps].1, u[path.steps - 1].1, "{p}: last value held");
        assert!(u.iter().all(|&(_, v)| (u_min..=u_max).contains(&v)), "{p}");
        let samples: Vec<(f64, f64)> = u.iter().map(|&(t, v)| (t as f64 * 1e-9, v)).collect();
        let staircase = viz::control_plane::strip_of(&samples, Interpolation::StepAfter);
        // Its own strip (a polished planner's `polished` child is another).
        let shown: Vec<Vec<[f32; 2]>> = c
            .rrd
            .rows_of(&format!("/controls_plane/{p}"))
            .flat_map(|r| r.strips.clone())
            .collect();
        assert_eq!(shown.len(), 1, "{p}");
        assert_eq!(shown[0].len(), staircase.len(), "{p}");
        for (a, b) in shown[0].iter().zip(&staircase) {
            assert!(
                (a[0] - b[0]).abs() < 1e-6 && a[1] == b[1],
                "{p}: {a:?} vs {b:?}"
            );
        }
    }
}

#[test]
fn gaps_respect_the_qp_lower_bound() {
    let c = compare();
    let paths = showcase_paths(&c.summary);
    for path in &paths {
        let p = &path.planner;
        let gap = c.rrd.scalar_series(&format!("/gap/{p}"), TREE_ITERATION);
        assert!(!gap.is_empty(), "{p}: no gap series");
        for (iteration, ratio) in &gap {
            assert!(
                *ratio >= 1.0 - 1e-6,
                "{p}: J / J*_QP = {ratio} < 1 at iteration {iteration}"
            );
        }
    }
    // The first planner's final gap is its cost over the showcase's own-horizon QP (goal ball).
    let first = &paths[0];
    let qp = c.summary["showcase"]["references"]
        .as_array()
        .expect("references")
        .iter()
        .find(|r| r["solver"] == "qp" && r["terminal"] == "ball")
        .expect("qp ball reference");
    assert_eq!(qp["steps"].as_u64(), Some(first.steps as u64));
    let j_star = qp["cost"].as_f64().expect("J*");
    let gap = c
        .rrd
        .scalar_series(&format!("/gap/{}", first.planner), TREE_ITERATION);
    let last = gap.last().expect("gap").1;
    assert!(
        (last - first.cost / j_star).abs() <= 1e-9 * last,
        "{last} vs {} / {j_star}",
        first.cost
    );
}

#[test]
fn blueprint_is_present_and_active() {
    let c = compare();
    assert_eq!(c.rrd.recordings, 1);
    assert_eq!(c.rrd.blueprints, 1);
    assert!(c.rrd.blueprint_activated);
    assert!(c.rrd.blueprint_entities.contains("/viewport"));
    // Phase plane, static controls plot, control series, gap, cost, anytime cost and ratio,
    // anytime cost over wall time, summary; and the best-horizon reference's phase plane and
    // control series, in tabs of their own.
    let views = c
        .rrd
        .blueprint_entities
        .iter()
        .filter(|e| e.starts_with("/view/") && e.matches('/').count() == 2)
        .count();
    assert_eq!(views, 11, "{:?}", c.rrd.blueprint_entities);
    for name in [
        viz::blueprint::ANYTIME_COST_VIEW,
        "Anytime ratio J / J*(N) (timeline iteration)",
        "Anytime cost over wall time (timeline plan_time)",
    ] {
        assert!(
            c.rrd.views.contains_key(name),
            "no view {name}: {:?}",
            c.rrd.views.keys()
        );
    }
    // The best-horizon reference (1000 steps over 100 s) would set the scale of the phase
    // plane and of u(t): it is logged, but shown only in views of its own.
    let best = "qp_best_horizon";
    assert!(
        c.rrd
            .entities()
            .contains(&format!("/phase/reference/{best}"))
    );
    assert_eq!(
        c.rrd.views["Phase plane"],
        [
            "+ /phase/**".to_owned(),
            format!("- /phase/reference/{best}/**")
        ]
    );
    let layout = &c.rrd.view_layout;
    assert!(!layout["Controls u(t) (timeline time)"].matches(&format!("/control/{best}")));
    assert!(layout["Best-horizon reference"].matches(&format!("/phase/reference/{best}")));
    assert!(!layout["Best-horizon reference"].matches("/phase/tree/paper/00000"));
    assert!(
        layout["Best-horizon control u(t) (timeline time)"].matches(&format!("/control/{best}"))
    );
    // The static u(t) plot shows every planner; it may leave out only controls that exist.
    let plane = &c.rrd.views["Controls u(t) (static)"];
    assert_eq!(plane[0], "+ /controls_plane/**");
    let entities = c.rrd.entities();
    for query in &plane[1..] {
        let entity = query.strip_prefix("- ").expect("an exclusion");
        assert!(entities.contains(entity), "{query} excludes nothing");
        for path in showcase_paths(&c.summary) {
            assert_ne!(entity, format!("/controls_plane/{}", path.planner));
        }
    }
    assert!(c.rrd.footer_manifests >= 1, "the file ends with its footer");
}

/// Whether a row carries something a view draws (not only a style or a transform).
fn has_data(row: &viz::readback::Row) -> bool {
    !row.strips.is_empty()
        || !row.points.is_empty()
        || !row.scalars.is_empty()
        || row.text.is_some()
}

/// Every view of the blueprint shows data, on the timeline it is meant for, and every entity
/// with data is in a view (or left out of one by name, on purpose): a view whose filter names
/// no logged entity, or a curve logged where no view looks (as `/anytime/cost_time` once was,
/// beside a view on `/anytime/cost`), fails here.
#[test]
fn every_view_shows_data_and_all_data_is_in_a_view() {
    let c = compare();
    let rrd = &c.rrd;
    let layout = &rrd.view_layout;
    assert_eq!(layout.len(), rrd.views.len(), "every view has a name");
    let data: BTreeSet<&str> = rrd
        .rows
        .iter()
        .filter(|r| has_data(r))
        .map(|r| r.entity.as_str())
        .collect();
    for (name, view) in layout {
        let shown: Vec<&str> = data.iter().copied().filter(|e| view.matches(e)).collect();
        match view.class.as_str() {
            "TimeSeries" => {
                // A time-series view plots scalars against the active timeline: its series
                // must be temporal, all on one timeline (so no part of it is empty whenever
                // the other is selected), and say which.
                let mut timelines = BTreeSet::new();
                for e in &shown {
                    let on: BTreeSet<&str> = rrd
                        .rows_of(e)
                        .filter(|r| !r.is_static && !r.scalars.is_empty())
                        .flat_map(|r| r.times.keys().map(String::as_str))
                        .collect();
                    assert!(!on.is_empty(), "{name}: {e} has no temporal scalars");
                    timelines.extend(on);
                }
                assert!(
                    !shown.is_empty(),
                    "{name} ({view:?}) shows no series of {data:?}"
                );
                assert_eq!(
                    timelines.len(),
                    1,
                    "{name}: series on {timelines:?}, a view is empty on all but one"
                );
            }
            "2D" => assert!(
                shown.iter().any(|e| rrd
                    .rows_of(e)
                    .any(|r| !r.strips.is_empty() || !r.points.is_empty())),
                "{name} ({view:?}) shows no strips or points"
            ),
            "TextDocument" => assert!(
                shown
                    .iter()
                    .any(|e| rrd.rows_of(e).any(|r| r.text.is_some())),
                "{name} ({view:?}) shows no text"
            ),
            other => panic!("{name}: a view class {other} this test does not know"),
        }
    }
    let nowhere: Vec<&str> = data
        .iter()
        .copied()
        .filter(|e| {
            !layout.values().any(|v| v.matches(e))
                && !layout.values().any(|v| v.excludes_by_name(e))
        })
        .collect();
    assert!(nowhere.is_empty(), "data in no view: {nowhere:?}");
}
