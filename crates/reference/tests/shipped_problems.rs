//! Every problem file in problems/ with a `paper` planner: its first path re-simulates feasibly,
//! and SCP from that path converges
//! (status solved), to a path that re-simulates feasibly — states equal the propagator's
//! rollout, inside the state and control boxes, ending in the goal ball — and costs no more
//! than the path it started from.

use std::path::PathBuf;

use ocp::{Problem, System, with_problem};
use planners::{DynPlanner, NoObserver, PlannerEntry, Registry, Termination};
use reference::{ScpOptions, Terminal, WarmStart};

fn problem_files() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../problems");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("problems/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

fn check<const NX: usize, const NU: usize, S: System<NX, NU>>(
    name: &str,
    problem: &Problem<NX, NU, S>,
    planner: &dyn DynPlanner<NX, NU>,
    termination: &Termination,
) {
    // The first of a few seeds that reaches the goal (every file's success rate is >= 90%).
    let path = (1..=5)
        .find_map(|seed| {
            planner
                .plan_dyn(&problem.x0, seed, termination, &mut NoObserver)
                .best
        })
        .unwrap_or_else(|| panic!("{name}: no path in 5 seeds"));
    // The planner's own path re-simulates: its controls, rolled out with the propagator,
    // give its states and costs, inside the bounds, ending in the goal ball.
    let replay = problem
        .propagator()
        .expect("propagator")
        .rollout(&problem.x0, &path.controls)
        .expect("rollout");
    assert_eq!(replay.len(), path.states.len(), "{name}");
    for (k, ((x, c), (y, d))) in replay
        .iter()
        .zip(path.states.iter().zip(&path.costs))
        .enumerate()
    {
        assert!(
            (x - y).norm() <= 1e-9,
            "{name}: path state {k} differs from the replay"
        );
        assert!(
            (c - d).abs() <= 1e-9,
            "{name}: path cost {k} differs from the replay"
        );
        assert!(
            problem.state_box.contains(x),
            "{name}: path state {k} leaves the box"
        );
    }
    assert!(
        problem.goal_reached(&replay[replay.len() - 1].0),
        "{name}: path misses the goal"
    );
    for u in &path.controls {
        assert!(
            problem.control_box.contains(u),
            "{name}: a path control is out of bounds"
        );
    }
    let ball = Terminal::goal_ball(problem.goal_tol);
    let s = reference::solve_scp(
        problem,
        path.steps,
        ball,
        &WarmStart::Controls(path.controls.clone()),
        &ScpOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(
        s.status.is_solved() && s.feasible,
        "{name}: SCP from the path ended {} (feasible {})",
        s.status.name(),
        s.feasible
    );
    assert!(
        s.cost <= path.cost * (1.0 + 1e-12),
        "{name}: SCP {} above the path's {}",
        s.cost,
        path.cost
    );
    // Feasibility by re-simulation with the problem's own propagator.
    let rollout = problem
        .propagator()
        .expect("propagator")
        .rollout(&problem.x0, &s.controls)
        .expect("rollout");
    assert_eq!(rollout.len(), s.states.len());
    for ((x, _), y) in rollout.iter().zip(&s.states) {
        assert!(
            (x - y).norm() <= 1e-12,
            "{name}: states differ from the rollout"
        );
    }
    let (x_end, j) = rollout[rollout.len() - 1];
    assert!((j - s.cost).abs() <= 1e-12 * j.max(1.0), "{name}: cost");
    assert!(
        (x_end - problem.goal).norm() <= problem.goal_tol * (1.0 + 1e-6),
        "{name}: ends {} from the goal",
        (x_end - problem.goal).norm()
    );
    let slack = 1e-6;
    for (x, _) in &rollout {
        for i in 0..NX {
            assert!(
                x[i] >= problem.state_box.min[i] - slack
                    && x[i] <= problem.state_box.max[i] + slack,
                "{name}: x[{i}] = {} leaves the box",
                x[i]
            );
        }
    }
    for u in &s.controls {
        for i in 0..NU {
            assert!(
                u[i] >= problem.control_box.min[i] - slack
                    && u[i] <= problem.control_box.max[i] + slack,
                "{name}: u[{i}] = {} outside the bounds",
                u[i]
            );
        }
    }
    eprintln!(
        "{name}: path {} steps J = {:.4} -> SCP J = {:.4} ({} iterations, {:.2} s)",
        path.steps, path.cost, s.cost, s.iterations, s.solve_time
    );
}

#[test]
fn scp_converges_from_the_planners_path_on_every_shipped_problem() {
    let files = problem_files();
    assert!(files.len() >= 7, "{files:?}");
    let registry = Registry::shipped();
    for file in files {
        let def = ocp::load_problem(&file).unwrap_or_else(|e| panic!("{e}"));
        // A file without the paper's planner (e.g. a fixed-horizon problem that only the
        // anytime planners solve) is covered by its own `compare --check`.
        let Some(table) = def.spec.planners.get("paper") else {
            eprintln!("{}: no `paper` planner, skipped", def.name);
            continue;
        };
        with_problem!(&def.problem, p => {
            let entry = PlannerEntry::parse(table, p.max_iter())
                .unwrap_or_else(|e| panic!("{}: {e}", def.name));
            let planner = registry
                .build(&entry, &def.problem)
                .unwrap_or_else(|e| panic!("{}: {e}", def.name))
                .downcast()
                .expect("built for the file's problem");
            check(&def.name, p, planner.as_ref(), &entry.termination)
        });
    }
}
