//! `TreeRecorder` on real planning runs of the paper's oscillator: the recording shows the
//! whole tree at the last iteration, the tree as it was at every flush, and the best paths.

mod common;

use std::path::Path;

use common::{Rrd, read, scratch_dir};
use ocp::{AnyProblem, Problem, systems::Oscillator};
use planners::{
    NoObserver, Observer, PaperPlanner, PlanResult, PlannerEvent, PlannerSettings, Termination,
};
use viz::control_plane::strip_of;
use viz::observer::DEFAULT_MAX_BATCHES;
use viz::series::{Interpolation, zoh_samples};
use viz::{Axes, ComparisonRecording, VizError, paths};

fn oscillator() -> Problem<2, 1, Oscillator> {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems/oscillator.toml");
    let def = ocp::load_problem(&file).expect("problem file");
    let AnyProblem::Oscillator(problem) = def.problem else {
        panic!("problems/oscillator.toml is not an oscillator problem")
    };
    problem
}

/// The paper's planner (p = 0.5, k-d tree) for `max_iter` iterations (no stop at the first
/// solution, so paths improve), seeded with `seed`.
fn plan<O: Observer<2, 1> + ?Sized>(
    problem: &Problem<2, 1, Oscillator>,
    max_iter: usize,
    seed: u64,
    observer: &mut O,
) -> PlanResult<2, 1> {
    PaperPlanner::new(problem, &PlannerSettings::default())
        .expect("valid settings")
        .plan(seed, &Termination::iterations(max_iter), observer)
}

/// The first seed whose run improves its path at least twice (searched once per binary).
fn seed_with_improvements(problem: &Problem<2, 1, Oscillator>) -> u64 {
    static SEED: std::sync::OnceLock<u64> = std::sync::OnceLock::new();
    *SEED.get_or_init(|| find_seed(problem))
}

fn find_seed(problem: &Problem<2, 1, Oscillator>) -> u64 {
    (0..100)
        .find(|&seed| {
            let mut count = ImprovementCount(0);
            plan(problem, problem.max_iter(), seed, &mut count);
            count.0 >= 2
        })
        .expect("some seed improves twice")
}

struct ImprovementCount(usize);
impl Observer<2, 1> for ImprovementCount {
    fn observe(&mut self, event: &PlannerEvent<'_, 2, 1>) {
        if let PlannerEvent::SolutionImproved { .. } = event {
            self.0 += 1;
        }
    }
}

/// Iterations of every NodeAdded and every SolutionImproved, in order.
#[derive(Default)]
struct EventLog {
    node_iterations: Vec<usize>,
    improvements: Vec<(usize, f64)>,
}
impl Observer<2, 1> for EventLog {
    fn observe(&mut self, event: &PlannerEvent<'_, 2, 1>) {
        match event {
            PlannerEvent::NodeAdded { iteration, .. } => self.node_iterations.push(*iteration),
            PlannerEvent::SolutionImproved {
                iteration,
                solution,
            } => {
                self.improvements.push((*iteration, solution.cost));
            }
            PlannerEvent::Finished { .. } => {}
        }
    }
}

struct Run {
    rrd: Rrd,
    result: PlanResult<2, 1>,
    events: EventLog,
    summary: viz::RecorderSummary,
}

/// Records the run of the seed found by [`seed_with_improvements`], with `max_iter`
/// iterations (default: the problem's budget) and the recorder's batching (default: its own).
fn record(name: &str, iterations_per_batch: Option<usize>, max_iter: Option<usize>) -> Run {
    let problem = oscillator();
    let max_iter = max_iter.unwrap_or(problem.max_iter());
    let seed = seed_with_improvements(&problem);
    let dir = scratch_dir(name);
    let target = dir.join("osc.rrd");
    let rec = ComparisonRecording::create("rrt-control", &target).expect("create");
    let mut recorder = viz::TreeRecorder::new(rec.stream(), "paper", max_iter)
        .with_dt(problem.dt)
        .with_reference_cost(|_steps| Some(2.0));
    if let Some(k) = iterations_per_batch {
        recorder = recorder.with_iterations_per_batch(k);
    }
    let mut events = EventLog::default();
    let result = plan(&problem, max_iter, seed, &mut (&mut recorder, &mut events));
    let summary = recorder.finish().expect("recorder");
    rec.finish().expect("finish");
    Run {
        rrd: read(&target),
        result,
        events,
        summary,
    }
}

fn sorted(mut edges: Vec<[[f32; 2]; 2]>) -> Vec<[[f32; 2]; 2]> {
    edges.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
    edges
}

#[test]
fn last_iteration_shows_every_edge_of_the_tree() {
    let run = record("observer-all", None, None);
    let nodes = run.result.tree.len();
    assert!(nodes > 50, "a real tree ({nodes} nodes)");
    assert_eq!(run.summary.edges, nodes - 1);
    let last = run.result.iterations as i64;
    let shown = run
        .rrd
        .segments_at("/phase/tree/paper", paths::TREE_ITERATION, last);
    assert_eq!(
        shown.len(),
        nodes - 1,
        "edges at the last iteration = nodes - 1"
    );

    // And they are the tree's edges, parent -> child, projected on (x0, x1).
    let expected: Vec<[[f32; 2]; 2]> = run.result.tree.nodes()[1..]
        .iter()
        .map(|n| {
            let p = run.result.tree.node(n.parent().expect("non-root"));
            [Axes::default().project(&p.x), Axes::default().project(&n.x)]
        })
        .collect();
    assert_eq!(sorted(shown), sorted(expected));

    // Drawn as strips along the branches: fewer strips than edges, fewer points than the
    // 2 (nodes - 1) of one segment per edge.
    let strips = run
        .rrd
        .strips_at("/phase/tree/paper", paths::TREE_ITERATION, last);
    assert_eq!(strips.len(), run.summary.strips);
    let points: usize = strips.iter().map(Vec::len).sum();
    assert_eq!(points, nodes - 1 + strips.len());
    assert!(strips.len() < nodes - 1, "{} strips", strips.len());

    // Batched: a bounded number of entities, not one per node.
    let batches = run
        .rrd
        .entities()
        .into_iter()
        .filter(|e| e.starts_with("/phase/tree/paper/"))
        .count();
    assert_eq!(batches, run.summary.batches);
    assert!(batches <= DEFAULT_MAX_BATCHES + 2, "{batches} batches");
    assert!(batches < nodes / 2, "{batches} batches for {nodes} nodes");
}

#[test]
fn tree_at_each_flush_is_the_tree_at_that_iteration() {
    // k = 1 (one batch per iteration) on a shorter run: each batch is an entity, and
    // writing and decoding ~1000 of them takes seconds in a debug build.
    for (k, max_iter) in [(1, Some(300)), (7, None)] {
        let run = record(&format!("observer-k{k}"), Some(k), max_iter);
        let stamps: std::collections::BTreeSet<i64> = run
            .rrd
            .rows
            .iter()
            .filter(|r| r.entity.starts_with("/phase/tree/paper/"))
            .map(|r| r.times[paths::TREE_ITERATION])
            .collect();
        assert!(stamps.len() > 10);
        // Every stamp up to ~150 of them (debug-mode decoding is slow), always the last.
        let stride = stamps.len().div_ceil(150);
        let last = stamps.last().copied();
        let checked = stamps.iter().copied().step_by(stride).chain(last);
        for t in checked {
            let added = run
                .events
                .node_iterations
                .iter()
                .filter(|&&i| i as i64 <= t)
                .count();
            let shown = run
                .rrd
                .segment_count_at("/phase/tree/paper", paths::TREE_ITERATION, t);
            assert_eq!(shown, added, "k = {k}, iteration {t}");
        }
        if k == 1 {
            let mut distinct = run.events.node_iterations.clone();
            distinct.dedup();
            assert_eq!(
                run.summary.batches,
                distinct.len(),
                "one batch per iteration"
            );
        }
    }
}

#[test]
fn best_path_cost_gap_and_controls_follow_the_improvements() {
    let run = record("observer-best", None, None);
    let best = run.result.best.as_ref().expect("solved");
    assert_eq!(run.summary.improvements, run.events.improvements.len());

    // The best path shown at the end is the result's best path.
    let last = run.result.iterations as i64;
    let shown = run
        .rrd
        .strips_at("/phase/best/paper", paths::TREE_ITERATION, last);
    let expected: Vec<[f32; 2]> = best
        .states
        .iter()
        .map(|x| Axes::default().project(x))
        .collect();
    assert_eq!(shown, vec![expected]);
    // Before the first improvement there is none.
    let first = run.events.improvements[0].0 as i64;
    assert!(
        run.rrd
            .strips_at("/phase/best/paper", paths::TREE_ITERATION, first - 1)
            .is_empty()
    );

    // Cost at each improvement, repeated at the last iteration; gap = J / J* with J* = 2;
    // the improvements alone as markers.
    let series = |e: &str| -> Vec<(i64, f64)> {
        run.rrd
            .rows_of(e)
            .filter(|r| !r.is_static)
            .map(|r| (r.times[paths::TREE_ITERATION], r.scalars[0]))
            .collect()
    };
    let improvements: Vec<(i64, f64)> = run
        .events
        .improvements
        .iter()
        .map(|&(i, c)| (i as i64, c))
        .collect();
    assert!(improvements.last().expect("improved").0 < last);
    let mut expected_cost = improvements.clone();
    expected_cost.push((last, best.cost));
    assert_eq!(series("/cost/paper"), expected_cost);
    assert_eq!(series("/cost/paper/improvements"), improvements);
    let gap: Vec<(i64, f64)> = expected_cost.iter().map(|&(i, c)| (i, c / 2.0)).collect();
    assert_eq!(series("/gap/paper"), gap);
    // The best paths are drawn above the tree.
    let order = |e: &str| {
        run.rrd
            .rows_of(e)
            .find_map(|r| r.draw_order)
            .unwrap_or_else(|| panic!("{e}: no draw order"))
    };
    assert!(order("/phase/best/paper") > order("/phase/tree/paper/00000"));

    // Controls of the best path on `time`: N steps of dt plus the held last value.
    let u: Vec<(i64, f64)> = run
        .rrd
        .rows_of("/control/paper")
        .filter(|r| !r.is_static)
        .map(|r| (r.times[paths::TIME], r.scalars[0]))
        .collect();
    assert_eq!(u.len(), best.steps + 1);
    for (k, (t, v)) in u.iter().enumerate() {
        let expected_t = (k as f64 * 0.1 * 1e9).round() as i64;
        assert_eq!(*t, expected_t, "sample {k}");
        let control = best.controls[k.min(best.steps - 1)][0];
        assert_eq!(*v, control, "sample {k}");
    }
    // And the same controls as the static staircase, shown on `iteration` at any time.
    let u: Vec<f64> = best.controls.iter().map(|c| c[0]).collect();
    let staircase = strip_of(&zoh_samples(0.1, &u), Interpolation::StepAfter);
    assert_eq!(
        run.rrd
            .strips_at("/controls_plane/paper", paths::TREE_ITERATION, 0),
        vec![staircase]
    );
}

#[test]
fn axes_outside_the_state_are_reported_and_log_nothing() {
    let problem = oscillator();
    let dir = scratch_dir("observer-axes");
    let target = dir.join("osc.rrd");
    let rec = ComparisonRecording::create("rrt-control", &target).expect("create");
    let mut recorder =
        viz::TreeRecorder::new(rec.stream(), "paper", 100).with_axes(Axes::new(0, 2));
    plan(&problem, 100, 1, &mut recorder);
    let err = recorder.finish().expect_err("axis 2 of a 2-D state");
    assert!(matches!(err, VizError::InvalidInput { .. }), "{err}");
    rec.finish().expect("finish");
    let rrd = read(&target);
    assert!(!rrd.entities().iter().any(|e| e.starts_with("/phase/tree")));
    // NoObserver and the recorder see the same run: recording changes nothing.
    let a = plan(&problem, 100, 1, &mut NoObserver);
    let disabled = viz::rerun::RecordingStream::disabled();
    let mut quiet = viz::TreeRecorder::new(&disabled, "paper", 100);
    let b = plan(&problem, 100, 1, &mut quiet);
    assert_eq!(a, b);
}

/// SST removes dominated nodes: the tree it hands back is smaller than what it added. The
/// recording shows every node added until the last iteration and, from there on, exactly the
/// tree SST kept (the batches cleared, the final tree's edges in `phase/final_tree/sst`).
/// The paper's planner keeps every node, so nothing is re-logged for it.
#[test]
fn sst_shows_the_tree_it_kept_at_its_last_iteration() {
    let problem = oscillator();
    let settings = PlannerSettings {
        sst: Some(planners::settings::SstParams::default()),
        ..PlannerSettings::default()
    };
    let sst = planners::SstPlanner::new(&problem, &settings).expect("valid settings");
    let max_iter = 3000;
    let dir = scratch_dir("observer-sst-final");
    let target = dir.join("osc.rrd");
    let rec = ComparisonRecording::create("rrt-control", &target).expect("create");
    let mut recorder = viz::TreeRecorder::new(rec.stream(), "sst", max_iter);
    let result = sst.plan_from(
        &problem.x0,
        7,
        &Termination::iterations(max_iter),
        &mut recorder,
    );
    let kept = result.tree.len();
    assert!(recorder.log_final_tree(&result.tree).expect("final tree"));
    let summary = recorder.finish().expect("recorder");
    assert!(
        kept < summary.edges + 1,
        "SST removed nodes: kept {kept} of {}",
        summary.edges + 1
    );
    // The paper's planner: the tree it hands back is the tree it grew.
    let paper_result = plan(&problem, 500, 1, &mut NoObserver);
    let mut paper = viz::TreeRecorder::new(rec.stream(), "paper", 500);
    let replay = plan(&problem, 500, 1, &mut paper);
    assert_eq!(replay.tree.len(), paper_result.tree.len());
    assert!(!paper.log_final_tree(&replay.tree).expect("no final tree"));
    paper.finish().expect("recorder");
    rec.finish().expect("finish");

    let rrd = read(&target);
    let last = result.iterations as i64;
    let t = paths::TREE_ITERATION;
    // Before the last iteration: every node added so far, removed ones included.
    let before = rrd.segment_count_at("/phase/tree/sst", t, last - 1);
    assert!(
        before > kept - 1,
        "{before} edges before the end, {kept} kept"
    );
    // At it: only the kept tree, parent -> child.
    assert_eq!(rrd.segment_count_at("/phase/tree/sst", t, last), 0);
    let shown = rrd.segments_at("/phase/final_tree/sst", t, last);
    let expected: Vec<[[f32; 2]; 2]> = result.tree.nodes()[1..]
        .iter()
        .map(|n| {
            let p = result.tree.node(n.parent().expect("non-root"));
            [Axes::default().project(&p.x), Axes::default().project(&n.x)]
        })
        .collect();
    assert_eq!(sorted(shown), sorted(expected));
    assert_eq!(
        rrd.segment_count_at("/phase/final_tree/sst", t, last - 1),
        0
    );
    assert!(!rrd.entities().contains("/phase/final_tree/paper"));
}
