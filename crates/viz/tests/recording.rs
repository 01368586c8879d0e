//! The file is written whole: temp file in the same directory, renamed by `finish`; every
//! failure leaves neither a partial target nor a temp file.

mod common;

use common::{listing, read, scratch_dir};
use viz::control_plane::ASPECT;
use viz::series::{self, Interpolation, zoh_samples};
use viz::{ComparisonRecording, VizError, paths, scene};

fn log_something(rec: &ComparisonRecording) {
    scene::log_start(rec.stream(), [0.0, 0.0]).expect("log start");
}

#[test]
fn target_appears_only_at_finish_and_no_temp_file_remains() {
    let dir = scratch_dir("whole");
    let target = dir.join("osc.rrd");
    let rec = ComparisonRecording::create("rrt-control", &target).expect("create");
    log_something(&rec);
    let during = listing(&dir);
    assert_eq!(during.len(), 1, "{during:?}");
    assert!(
        during[0].starts_with(".osc.rrd.") && during[0].ends_with(".tmp"),
        "{during:?}"
    );
    assert!(!target.exists(), "target must not exist before finish");

    let written = rec.finish().expect("finish");
    assert_eq!(written, target);
    assert_eq!(listing(&dir), vec!["osc.rrd".to_owned()]);
    let rrd = read(&target);
    assert_eq!(rrd.recordings, 1);
    assert!(rrd.entities().contains("/phase/start"));
    assert!(rrd.footer_manifests >= 1, "the file ends with its footer");
}

#[test]
fn finish_replaces_an_existing_file_and_creates_missing_directories() {
    let dir = scratch_dir("replace");
    let target = dir.join("reports/osc/osc.rrd");
    std::fs::create_dir_all(target.parent().expect("parent")).expect("mkdir");
    std::fs::write(&target, b"old").expect("old file");
    let rec = ComparisonRecording::create("rrt-control", &target).expect("create");
    log_something(&rec);
    assert_eq!(
        std::fs::read(&target).expect("old"),
        b"old",
        "old file kept until finish"
    );
    rec.finish().expect("finish");
    assert!(read(&target).entities().contains("/phase/start"));

    let fresh = dir.join("new/sub/dir/x.rrd");
    ComparisonRecording::create("rrt-control", &fresh)
        .expect("create in new dirs")
        .finish()
        .expect("finish");
    assert!(fresh.is_file());
}

#[test]
fn dropping_without_finish_leaves_nothing() {
    let dir = scratch_dir("drop");
    let rec = ComparisonRecording::create("rrt-control", dir.join("osc.rrd")).expect("create");
    log_something(&rec);
    drop(rec);
    assert!(listing(&dir).is_empty(), "{:?}", listing(&dir));
}

#[test]
fn failed_rename_leaves_no_partial_file() {
    // The target is a non-empty directory: everything works until the final rename.
    let dir = scratch_dir("rename-fails");
    let target = dir.join("osc.rrd");
    std::fs::create_dir_all(target.join("occupied")).expect("blocking dir");
    let rec = ComparisonRecording::create("rrt-control", &target).expect("create");
    log_something(&rec);
    let err = rec
        .finish()
        .expect_err("rename onto a non-empty directory must fail");
    assert!(matches!(err, VizError::Rename { .. }), "{err}");
    assert_eq!(
        listing(&dir),
        vec!["osc.rrd".to_owned()],
        "only the blocking directory"
    );
    assert!(target.join("occupied").is_dir());
}

#[test]
fn unusable_directory_fails_at_create_and_writes_nothing() {
    let dir = scratch_dir("bad-dir");
    std::fs::write(dir.join("file"), b"x").expect("file");
    let err = ComparisonRecording::create("rrt-control", dir.join("file/osc.rrd"))
        .err()
        .expect("a file as directory must fail");
    assert!(matches!(err, VizError::CreateDir { .. }), "{err}");
    assert_eq!(listing(&dir), vec!["file".to_owned()]);

    let err = ComparisonRecording::create("", dir.join("osc.rrd"))
        .err()
        .expect("empty app id");
    assert!(matches!(err, VizError::InvalidAppId(_)), "{err}");
    let err = ComparisonRecording::create("rrt-control", dir.join(".."))
        .err()
        .expect("not a file path");
    assert!(matches!(err, VizError::NotAFile(_)), "{err}");
    assert_eq!(listing(&dir), vec!["file".to_owned()]);
}

#[test]
fn blueprint_is_stored_and_activated() {
    let dir = scratch_dir("blueprint");
    let target = dir.join("osc.rrd");
    let rec = ComparisonRecording::create("rrt-control", &target).expect("create");
    log_something(&rec);
    rec.finish().expect("finish");
    let rrd = read(&target);
    assert_eq!(rrd.blueprints, 1);
    assert!(rrd.blueprint_activated);
    // Views of the layout: phase plane, static controls plot, control series, gap, cost,
    // anytime cost and ratio, anytime cost over wall time, summary; plus containers.
    let views = rrd
        .blueprint_entities
        .iter()
        .filter(|e| e.starts_with("/view/") && e.matches('/').count() == 2)
        .count();
    assert_eq!(views, 9, "{:?}", rrd.blueprint_entities);
    assert!(rrd.blueprint_entities.contains("/viewport"));
    let names: Vec<&str> = rrd.views.keys().map(String::as_str).collect();
    assert_eq!(
        names,
        [
            viz::blueprint::ANYTIME_COST_VIEW,
            "Anytime cost over wall time (timeline plan_time)",
            "Anytime ratio J / J*(N) (timeline iteration)",
            "Best cost",
            "Controls u(t) (static)",
            "Controls u(t) (timeline time)",
            "Gap to reference",
            "Phase plane",
            "Summary"
        ]
    );
    assert_eq!(rrd.views["Phase plane"], ["+ /phase/**"]);
    assert_eq!(
        rrd.views["Controls u(t) (static)"],
        ["+ /controls_plane/**"]
    );
    // The wall-time curves have a view of their own, on their root (not `anytime/cost`).
    let wall = &rrd.view_layout["Anytime cost over wall time (timeline plan_time)"];
    assert_eq!(wall.class, "TimeSeries");
    assert_eq!(wall.origin, "/anytime/cost_time");
    assert!(wall.matches("/anytime/cost_time/e/paper/median"));
    assert!(
        !rrd.view_layout[viz::blueprint::ANYTIME_COST_VIEW]
            .matches("/anytime/cost_time/e/paper/median")
    );
    // Opens paused on the trees' timeline; no span was given, so no time selection.
    assert_eq!(
        rrd.time_panel,
        viz::readback::TimePanel {
            timeline: Some(paths::TREE_ITERATION.to_owned()),
            paused: Some(true),
            selection: None,
            loops_selection: None,
            speed: None,
        }
    );
    // Without a span: best cost, gap and the anytime curves span their whole timeline
    // (Rerun's default for a long sequence timeline is a window of the cursor ± 1000); the
    // tree paths' controls keep the viewer's default (their own span); non-series views set
    // no x axis.
    use viz::readback::AxisEnd::Infinite;
    for (name, view) in &rrd.view_layout {
        let expected = (view.class == "TimeSeries" && !name.starts_with("Controls u(t)"))
            .then_some((Infinite, Infinite));
        assert_eq!(view.time_axis, expected, "{name}");
    }
    assert_eq!(
        rrd.view_layout
            .values()
            .filter(|v| v.time_axis.is_some())
            .count(),
        5
    );
}

/// The viewer opens replaying the trees to the first solution and holding there: playing,
/// looping on a one-iteration selection at the first solution, at a speed that takes
/// `OPENING_REPLAY_SECONDS` to get there (30 steps per second at speed 1).
#[test]
fn the_viewer_opens_at_the_first_solution() {
    let dir = scratch_dir("blueprint-span");
    let target = dir.join("osc.rrd");
    let mut rec = ComparisonRecording::create("rrt-control", &target).expect("create");
    log_something(&rec);
    rec.set_tree_span(viz::blueprint::TreeSpan {
        first_solution: 83,
        end: 1000,
    });
    rec.finish().expect("finish");
    let rrd = read(&target);
    assert_eq!(
        rrd.time_panel.timeline.as_deref(),
        Some(paths::TREE_ITERATION)
    );
    assert_eq!(rrd.time_panel.selection, Some((83, 83)));
    // Best cost and gap from iteration 0 to 2% past the end of the trees.
    use viz::readback::AxisEnd::Absolute;
    for view in ["Best cost", "Gap to reference"] {
        assert_eq!(
            rrd.view_layout[view].time_axis,
            Some((Absolute(0), Absolute(1020))),
            "{view}"
        );
    }
    assert_eq!(rrd.time_panel.paused, Some(false));
    assert_eq!(rrd.time_panel.loops_selection, Some(true));
    let speed = rrd.time_panel.speed.expect("a speed");
    let seconds = 83.0 / (30.0 * speed);
    assert!(
        (seconds - viz::blueprint::OPENING_REPLAY_SECONDS).abs() < 1e-9,
        "{seconds}"
    );
    assert_eq!(
        viz::blueprint::open_at_fragment(83),
        "#when=tree_iteration@83"
    );
}

#[test]
fn a_control_far_longer_than_the_others_is_left_out_of_the_static_plot() {
    let dir = scratch_dir("blueprint-outlier");
    let target = dir.join("osc.rrd");
    let rec = ComparisonRecording::create("rrt-control", &target).expect("create");
    let s = rec.stream();
    let steps = |n: usize, u: f64| zoh_samples(0.1, &vec![u; n]);
    for (solver, samples) in [
        ("paper", steps(15, 2.0)),
        ("qp", steps(15, -1.0)),
        ("pontryagin", steps(15, 0.5)),
        ("qp_best_horizon", steps(1000, -50.0)),
    ] {
        series::log_control_series(s, solver, &samples, Interpolation::StepAfter).expect("log");
    }
    rec.finish().expect("finish");
    let rrd = read(&target);
    // Still logged, in both forms, but not in the static view.
    assert!(rrd.entities().contains("/controls_plane/qp_best_horizon"));
    assert!(rrd.entities().contains("/control/qp_best_horizon"));
    assert_eq!(
        rrd.views["Controls u(t) (static)"],
        ["+ /controls_plane/**", "- /controls_plane/qp_best_horizon"]
    );
    // The frame is made for the other three: 1.5 s against u in [-1, 2].
    let axes = rrd
        .last_static("/controls_plane", |r| !r.strips.is_empty())
        .expect("axes");
    assert_eq!(axes.strip_labels, ["t 0 .. 1.5 s", "u -1 .. 2"]);
    let scale = rrd
        .last_static("/controls_plane", |r| r.scale.is_some())
        .and_then(|r| r.scale)
        .expect("scale");
    assert!(
        (f64::from(scale[0]) - ASPECT * 3.0 / 1.5).abs() < 1e-5,
        "{scale:?}"
    );
}

#[test]
fn a_caller_made_blueprint_is_sent_as_is() {
    let dir = scratch_dir("blueprint-custom");
    let target = dir.join("osc.rrd");
    let layout = viz::rerun::blueprint::Blueprint::new(viz::rerun::blueprint::Spatial2DView::new(
        "only the phase",
    ));
    let rec =
        ComparisonRecording::create_with_blueprint("rrt-control", &target, layout).expect("create");
    log_something(&rec);
    rec.finish().expect("finish");
    let rrd = read(&target);
    assert_eq!(rrd.blueprints, 1);
    assert_eq!(rrd.views.keys().collect::<Vec<_>>(), ["only the phase"]);
}
