//! Obstacles in the recording: those of the phase plane drawn under the tree where they lie
//! (swapped when their axes are reversed), the others listed for the summary, and the best
//! paths' checked states logged with the paths; nothing new without obstacles.

mod common;

use std::path::Path;

use common::{Rrd, read, scratch_dir};
use nalgebra::SVector;
use ocp::{
    AnyProblem, CollisionChecker, IntegratorKind, Obstacle, Obstacles, Problem, Propagator, Shape,
    systems::Oscillator,
};
use planners::{Observer, PaperPlanner, PlannerEvent, PlannerSettings, Termination};
use viz::obstacles::{self, DISC_SIDES, FILL_CHORDS};
use viz::series::{self, Interpolation, zoh_samples};
use viz::{Axes, ComparisonRecording, Scene, TreeRecorder, paths, scene, style, tree};

fn oscillator() -> Problem<2, 1, Oscillator> {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems/oscillator.toml");
    let def = ocp::load_problem(&file).expect("problem file");
    let AnyProblem::Oscillator(problem) = def.problem else {
        panic!("problems/oscillator.toml is not an oscillator problem")
    };
    problem
}

fn wall() -> Obstacle {
    Obstacle {
        name: "wall".into(),
        axes: [0, 1],
        shape: Shape::Box {
            min: [-0.5, 0.2],
            max: [0.3, 0.6],
        },
    }
}

/// A disc given in the plane (state 1, state 0): the reverse of the plot's.
fn post() -> Obstacle {
    Obstacle {
        name: "post".into(),
        axes: [1, 0],
        shape: Shape::Disc {
            center: [0.4, -1.0],
            radius: 0.25,
        },
    }
}

/// A triangle in the plane (state 0, state 2), which a plot of (0, 1) cannot show.
fn fin() -> Obstacle {
    Obstacle {
        name: "fin".into(),
        axes: [0, 2],
        shape: Shape::polygon(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]).expect("a triangle"),
    }
}

const SCENE: Scene = Scene {
    box_min: [-2.0, -2.0],
    box_max: [2.0, 2.0],
    goal: [1.0, 1.0],
    goal_radius: 0.1,
    start: [0.0, 0.0],
};

/// The scene, one tree batch and a best-horizon control (so the layout has its view).
fn log_rest(s: &viz::rerun::RecordingStream) {
    scene::log_scene(s, &SCENE).expect("scene");
    tree::log_tree_edges(s, "paper", 0, 3, &[[[0.0, 0.0], [0.1, 0.0]]]).expect("tree");
    let u = zoh_samples(0.1, &[0.5, 0.4]);
    series::log_control_series(
        s,
        paths::BEST_HORIZON_REFERENCE,
        &u,
        Interpolation::StepAfter,
    )
    .expect("best-horizon control");
}

/// A recording of [`log_rest`] and `obstacles` on the plane (0, 1); the obstacles it did not
/// draw, as the summary lists them.
fn obstacle_recording(name: &str, obstacles: &Obstacles) -> (Rrd, Option<String>) {
    let dir = scratch_dir(name);
    let target = dir.join("obstacles.rrd");
    let rec = ComparisonRecording::create("rrt-control", &target).expect("create");
    let s = rec.stream();
    let elsewhere = obstacles::log_obstacles(s, obstacles, Axes::new(0, 1)).expect("obstacles");
    let listed = obstacles::elsewhere_markdown(&elsewhere, &["x", "v", "theta"]);
    log_rest(s);
    rec.finish().expect("finish");
    (read(&target), listed)
}

fn close(a: [f32; 2], b: [f64; 2]) -> bool {
    (f64::from(a[0]) - b[0]).abs() < 1e-6 && (f64::from(a[1]) - b[1]).abs() < 1e-6
}

#[test]
fn obstacles_of_the_plane_are_drawn_under_the_tree_and_the_others_listed() {
    let set = Obstacles::new(vec![wall(), post(), fin()], 4);
    let (rrd, listed) = obstacle_recording("in-plane", &set);
    let drawn = rrd.entities_under("/phase/obstacles");
    let want: Vec<String> = ["post", "wall"]
        .iter()
        .map(|n| paths::obstacle(n).to_string())
        .collect();
    assert_eq!(drawn.into_iter().collect::<Vec<_>>(), want);

    // The box: its closed outline as given, then the hatch chords inside it.
    let wall = rrd
        .last_static("/phase/obstacles/wall", |r| !r.strips.is_empty())
        .expect("the wall, static");
    assert_eq!(wall.strips.len(), 1 + FILL_CHORDS);
    let outline = [
        [-0.5, 0.2],
        [0.3, 0.2],
        [0.3, 0.6],
        [-0.5, 0.6],
        [-0.5, 0.2],
    ];
    assert_eq!(wall.strips[0].len(), outline.len());
    for (got, want) in wall.strips[0].iter().zip(outline) {
        assert!(close(*got, want), "{got:?} vs {want:?}");
    }
    for (k, chord) in wall.strips[1..].iter().enumerate() {
        let y = 0.2 + 0.4 * (k as f64 + 0.5) / FILL_CHORDS as f64;
        assert_eq!(chord.len(), 2);
        assert!(
            close(chord[0], [-0.5, y]) && close(chord[1], [0.3, y]),
            "{chord:?}"
        );
    }
    assert_eq!(wall.strip_labels, vec!["wall".to_owned()]);
    // Under the tree, in a colour of its own (not the state box's grey), the fill fainter.
    let tree_order = rrd
        .rows_of("/phase/tree/paper/00000")
        .find_map(|r| r.draw_order)
        .expect("tree draw order");
    let order = wall.draw_order.expect("obstacle draw order");
    assert!(
        order < tree_order,
        "obstacle at {order}, tree at {tree_order}"
    );
    assert_eq!(wall.strip_colors.len(), 1 + FILL_CHORDS);
    let [r, g, b, a] = wall.strip_colors[0];
    assert_eq!([r, g, b, a], style::OBSTACLE.to_array());
    assert_ne!([r, g, b], style::OUTLINE.to_array()[..3]);
    assert!(
        wall.strip_colors[1][3] < a,
        "the fill is fainter than the outline"
    );

    // The disc of axes (1, 0), swapped onto (0, 1): centre (-1.0, 0.4), radius 0.25.
    let post = rrd
        .last_static("/phase/obstacles/post", |r| !r.strips.is_empty())
        .expect("the post, static");
    let ring = &post.strips[0];
    assert_eq!(ring.len(), DISC_SIDES + 1);
    assert!(close(ring[0], [-1.0, 0.65]), "{:?}", ring[0]);
    assert_eq!(ring.first(), ring.last());
    for p in ring {
        let d = (f64::from(p[0]) + 1.0).hypot(f64::from(p[1]) - 0.4);
        assert!((d - 0.25).abs() < 1e-6, "{p:?} at {d} from the centre");
    }
    for chord in &post.strips[1..] {
        for p in chord {
            let d = (f64::from(p[0]) + 1.0).hypot(f64::from(p[1]) - 0.4);
            assert!(d <= 0.25 + 1e-6, "a chord point {p:?} outside the disc");
        }
    }

    // The fin lives in (x, theta): not drawn, listed for the summary.
    let listed = listed.expect("a list of the others");
    assert!(
        listed.contains("`fin`: polygon in the plane (x, theta)"),
        "{listed}"
    );
    assert!(
        !listed.contains("wall") && !listed.contains("post"),
        "{listed}"
    );

    // The phase view shows them (and the checked states, when there are any), and so does
    // the best-horizon view.
    let phase = &rrd.view_layout["Phase plane"];
    assert!(phase.matches("/phase/obstacles/wall"));
    assert!(phase.matches("/phase/checked/paper"));
    let best = &rrd.view_layout["Best-horizon reference"];
    assert!(best.matches("/phase/obstacles/post"));
    assert!(!best.matches("/phase/checked/paper"));
}

#[test]
fn an_obstacle_free_recording_gains_no_entity() {
    let (with_none, listed) = obstacle_recording("none", &Obstacles::default());
    assert!(listed.is_none());
    assert!(with_none.entities_under("/phase/obstacles").is_empty());

    // The same recording without the obstacle calls has the same rows and the same layout.
    let dir = scratch_dir("plain");
    let target = dir.join("plain.rrd");
    let rec = ComparisonRecording::create("rrt-control", &target).expect("create");
    log_rest(rec.stream());
    rec.finish().expect("finish");
    let plain = read(&target);
    assert_eq!(with_none.entities(), plain.entities());
    assert_eq!(with_none.rows.len(), plain.rows.len());
    let contents = |rrd: &Rrd| {
        rrd.view_layout
            .values()
            .map(|v| v.contents.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(contents(&with_none), contents(&plain));
    assert!(with_none.view_layout.contains_key("Best-horizon reference"));

    // A recorder given the checker of an obstacle-free problem logs no checked states.
    let problem = oscillator();
    let (rrd, runs) = record_plan("free-checker", &problem, 300);
    assert!(
        runs.iter().any(|r| !r.states.is_empty()),
        "no path to check"
    );
    assert!(rrd.entities_under("/phase/checked").is_empty());
}

/// A best path as the planner reported it.
struct Path2 {
    iteration: u64,
    states: Vec<SVector<f64, 2>>,
    controls: Vec<SVector<f64, 1>>,
}

/// Keeps every improvement of the best path.
#[derive(Default)]
struct Paths(Vec<Path2>);

impl Observer<2, 1> for Paths {
    fn observe(&mut self, event: &PlannerEvent<'_, 2, 1>) {
        if let PlannerEvent::SolutionImproved {
            iteration,
            solution,
        } = event
        {
            self.0.push(Path2 {
                iteration: *iteration as u64,
                states: solution.states.clone(),
                controls: solution.controls.clone(),
            });
        }
    }
}

/// The paper's planner on `problem` for `max_iter` iterations (the first seed that improves
/// its path at least twice, among a few), recorded with the problem's collision checker.
fn record_plan(
    name: &str,
    problem: &Problem<2, 1, Oscillator>,
    max_iter: usize,
) -> (Rrd, Vec<Path2>) {
    let dir = scratch_dir(name);
    let target = dir.join("plan.rrd");
    let planner = PaperPlanner::new(problem, &PlannerSettings::default()).expect("settings");
    let seed = (0..50)
        .find(|&seed| {
            let mut kept = Paths::default();
            planner.plan(seed, &Termination::iterations(max_iter), &mut kept);
            kept.0.len() >= 2
        })
        .expect("a seed that improves twice");
    let rec = ComparisonRecording::create("rrt-control", &target).expect("create");
    let propagator = problem.propagator().expect("propagator");
    let recorder = TreeRecorder::new(rec.stream(), "paper", max_iter)
        .with_checker(CollisionChecker::new(problem, &propagator));
    let kept = {
        let mut observers = (recorder, Paths::default());
        planner.plan(seed, &Termination::iterations(max_iter), &mut observers);
        let (recorder, kept) = observers;
        recorder.finish().expect("recorder");
        kept
    };
    rec.finish().expect("finish");
    (read(&target), kept.0)
}

#[test]
fn the_checked_states_of_each_best_path_are_logged_with_it() {
    let mut problem = oscillator();
    // Far from the start and the goal, so the oscillator still finds paths; three checked
    // instants a step: two states between each pair of knots.
    let corner = Obstacle {
        name: "corner".into(),
        axes: [0, 1],
        shape: Shape::Box {
            min: [1.7, 1.7],
            max: [1.9, 1.9],
        },
    };
    problem.obstacles = Obstacles::new(vec![corner], 3);
    let (rrd, runs) = record_plan("checked", &problem, 1000);
    let entity = paths::checked("paper").to_string();
    let rows: Vec<_> = rrd
        .rows_of(&entity)
        .filter(|r| !r.is_static && !r.points.is_empty())
        .collect();
    assert_eq!(rows.len(), runs.len(), "one row per improvement");

    // The states between the knots, independently: steps of dt / 3 from each knot.
    let third = Propagator::new(
        problem.system,
        problem.cost,
        problem.dt / 3.0,
        IntegratorKind::Exact,
    )
    .expect("exact thirds");
    for (row, run) in rows.iter().zip(&runs) {
        assert_eq!(
            row.times.get(paths::TREE_ITERATION),
            Some(&(run.iteration as i64))
        );
        let n = run.controls.len();
        assert_eq!(row.points.len(), 2 * n, "two checked states per step");
        for (k, u) in run.controls.iter().enumerate() {
            let (a, _) = third.step(&run.states[k], 0.0, u).expect("step");
            let (b, _) = third.step(&a, 0.0, u).expect("step");
            for (j, x) in [a, b].iter().enumerate() {
                let got = row.points[2 * k + j];
                let want = [x[0], x[1]];
                assert!(
                    (f64::from(got[0]) - want[0]).abs() < 1e-5
                        && (f64::from(got[1]) - want[1]).abs() < 1e-5,
                    "step {k}, state {j}: {got:?} vs {want:?}"
                );
            }
        }
    }
    // The viewer shows the last path's states from its iteration on, above the paths.
    let last = runs.last().expect("a path");
    let shown = rrd.points_at(&entity, paths::TREE_ITERATION, last.iteration as i64);
    assert_eq!(shown, rows.last().expect("a row").points);
    let order = rrd
        .rows_of(&entity)
        .find_map(|r| r.point_draw_order)
        .expect("a draw order");
    assert!(order > style::BEST_PATH_DRAW_ORDER);
    // The obstacle itself is drawn by the scene, not by the recorder.
    assert!(rrd.entities_under("/phase/obstacles").is_empty());
}
