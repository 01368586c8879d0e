//! End to end: the recording `rrt-control compare` writes, decoded with `viz::readback`, has
//! the entity layout of the design, the whole tree of every showcase planner at its last
//! iteration, one control series per solver, gaps that respect the QP lower bound, and the
//! blueprint.
//!
//! One `compare` run (20 trials) is shared by the tests of this file; its files are read into
//! memory and the temporary directory is deleted before the first test looks at them.

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;
use std::sync::OnceLock;

use ocp::AnyProblem;
use planners::{NoObserver, PlanResult, PlannerConfig};
use serde_json::Value;
use viz::paths::{ITERATION, TIME};
use viz::readback::Rrd;

/// What one `compare oscillator --trials 20` run wrote.
struct Compare {
    rrd: Rrd,
    summary: Value,
}

fn compare() -> &'static Compare {
    static RUN: OnceLock<Compare> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = tempfile::tempdir().expect("temp dir");
        let out = Command::new(env!("CARGO_BIN_EXE_rrt-control"))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args(["compare", "oscillator", "--quiet", "--trials", "20"])
            .arg("--out")
            .arg(dir.path())
            .output()
            .expect("rrt-control runs");
        assert!(
            out.status.success(),
            "compare failed ({:?}):\n{}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        );
        let rrd = viz::readback::read(&dir.path().join("oscillator.rrd"))
            .unwrap_or_else(|e| panic!("{e}"));
        let json = std::fs::read_to_string(dir.path().join("summary.json")).expect("summary.json");
        let summary = serde_json::from_str(&json).expect("summary.json parses");
        Compare { rrd, summary }
    })
}

/// `showcase.paths` of summary.json: (planner, steps, cost, first-solution iteration).
struct ShowcasePath {
    planner: String,
    steps: usize,
    cost: f64,
    first_iteration: usize,
}

fn showcase_paths(summary: &Value) -> Vec<ShowcasePath> {
    let paths = summary["showcase"]["paths"]
        .as_array()
        .expect("showcase.paths");
    assert!(paths.len() >= 2, "the oscillator lists two planners");
    paths
        .iter()
        .map(|p| ShowcasePath {
            planner: p[0].as_str().expect("planner name").to_owned(),
            steps: p[1].as_u64().expect("the showcase trial is solved") as usize,
            cost: p[2].as_f64().expect("cost"),
            first_iteration: p[3].as_u64().expect("first iteration") as usize,
        })
        .collect()
}

/// The showcase run of `planner`, planned again from summary.json's seed and start with the
/// problem file's planner settings (summary.json does not record the tree size).
fn replan(summary: &Value, planner: &str) -> PlanResult<2, 1> {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/oscillator.toml");
    let def = ocp::load_problem(&file).expect("problem file");
    let AnyProblem::Oscillator(problem) = &def.problem;
    let config = PlannerConfig::from_spec(&def.spec.planners[planner], problem.max_iter());
    let showcase = &summary["showcase"];
    let start: Vec<f64> = serde_json::from_value(showcase["start"].clone()).expect("start");
    let seed = showcase["seed"].as_u64().expect("seed");
    let p = problem.with_start(nalgebra::Vector2::new(start[0], start[1]));
    planners::plan(&p, &config, seed, &mut NoObserver).expect("plan")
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
    // Only the two timelines of the design.
    assert_eq!(
        c.rrd.timelines(),
        [ITERATION, TIME].map(String::from).into()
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

#[test]
fn last_iteration_shows_every_tree_edge_of_each_planner() {
    let c = compare();
    for path in showcase_paths(&c.summary) {
        let p = &path.planner;
        let result = replan(&c.summary, p);
        // The same run as the CLI's: same path, cost and first-solution iteration.
        let best = result.best.as_ref().expect("replanned run is solved");
        assert_eq!(best.steps, path.steps, "{p}: steps");
        assert_eq!(best.cost, path.cost, "{p}: cost");
        assert_eq!(
            result.first.as_ref().map(|f| f.iteration),
            Some(path.first_iteration),
            "{p}: first iteration"
        );
        let nodes = result.tree.len();
        assert!(nodes > 10, "{p}: a real tree ({nodes} nodes)");

        // The recorder repeats the cost at the iteration the planner finished.
        let last = result.iterations as i64;
        let cost = c.rrd.scalar_series(&format!("/cost/{p}"), ITERATION);
        assert_eq!(cost.last(), Some(&(last, path.cost)), "{p}: {cost:?}");

        let tree = format!("/phase/tree/{p}");
        assert_eq!(
            c.rrd.strip_count_at(&tree, ITERATION, last),
            nodes - 1,
            "{p}: edges at iteration {last} = tree nodes - 1"
        );
        // Every edge is a parent -> child segment, and none is logged after the end.
        assert!(
            c.rrd
                .strips_at(&tree, ITERATION, last)
                .iter()
                .all(|s| s.len() == 2)
        );
        assert_eq!(
            c.rrd.strip_count_at(&tree, ITERATION, i64::MAX),
            nodes - 1,
            "{p}: no edges after the last iteration"
        );
    }
}

#[test]
fn exactly_one_control_series_per_solver() {
    let c = compare();
    let planners: Vec<String> = showcase_paths(&c.summary)
        .into_iter()
        .map(|p| p.planner)
        .collect();
    let solvers = c.rrd.entities_under("/control");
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
    assert_eq!(plane, solvers);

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

    // The planners' series are their best paths' controls: N steps plus the held last value.
    for path in showcase_paths(&c.summary) {
        let p = &path.planner;
        let u = c.rrd.scalar_series(&format!("/control/{p}"), TIME);
        assert_eq!(u.len(), path.steps + 1, "{p}");
        let result = replan(&c.summary, p);
        let best = result.best.expect("solved");
        for (k, (_, value)) in u.iter().enumerate() {
            assert_eq!(*value, best.controls[k.min(best.steps - 1)][0], "{p} u_{k}");
        }
    }
}

#[test]
fn gaps_respect_the_qp_lower_bound() {
    let c = compare();
    let paths = showcase_paths(&c.summary);
    for path in &paths {
        let p = &path.planner;
        let gap = c.rrd.scalar_series(&format!("/gap/{p}"), ITERATION);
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
        .scalar_series(&format!("/gap/{}", first.planner), ITERATION);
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
    // Phase plane, static controls plot, control series, gap, cost, summary.
    let views = c
        .rrd
        .blueprint_entities
        .iter()
        .filter(|e| e.starts_with("/view/") && e.matches('/').count() == 2)
        .count();
    assert_eq!(views, 6, "{:?}", c.rrd.blueprint_entities);
    assert_eq!(c.rrd.views["Phase plane"], ["+ /phase/**"]);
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
