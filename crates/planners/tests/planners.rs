//! AO-RRT, SST and the paper's planner with its options (goal bias, best of k controls,
//! fixed horizon): feasible paths, monotone anytime curves, pruning that keeps the best
//! path, reproducibility, exact horizons.

mod common;

use common::{oscillator, oscillator_with};
use ocp::{IntegratorKind, Oscillator, Problem};
use planners::{
    AoRrtParams, DynPlanner, NoObserver, PlanError, PlanResult, PlannerAlgorithm, PlannerEntry,
    PlannerSettings, RankingHeuristic, Registry, ShippedPlanner, SstParams, StopReason,
    Termination,
};

type Osc = Problem<2, 1, Oscillator>;
type Planner = ShippedPlanner<2, 1, Oscillator>;

/// A planner of these tests: a shipped algorithm, its settings and its iteration budget.
#[derive(Debug, Clone, Copy)]
struct PlannerConfig {
    algorithm: PlannerAlgorithm,
    settings: PlannerSettings,
    max_iter: usize,
}

impl PlannerConfig {
    /// `algorithm` at the default settings (the paper's p = 0.5, k-d tree).
    fn new(algorithm: PlannerAlgorithm, max_iter: usize) -> Self {
        Self {
            algorithm,
            settings: PlannerSettings::default(),
            max_iter,
        }
    }

    fn paper(max_iter: usize) -> Self {
        Self::new(PlannerAlgorithm::Paper, max_iter)
    }

    fn ao_rrt(max_iter: usize) -> Self {
        Self::new(PlannerAlgorithm::AoRrt, max_iter)
    }

    fn sst(max_iter: usize) -> Self {
        Self::new(PlannerAlgorithm::Sst, max_iter)
    }

    /// The same with some settings changed.
    fn with(mut self, change: impl FnOnce(&mut PlannerSettings)) -> Self {
        change(&mut self.settings);
        self
    }

    /// The same with `ao_rrt = { ... }` changed from what it is (or its defaults).
    fn with_ao_rrt(self, change: impl FnOnce(&mut AoRrtParams)) -> Self {
        self.with(|s| {
            let mut p = s.ao_rrt_params();
            change(&mut p);
            s.ao_rrt = Some(p);
        })
    }

    /// The same with `sst = { ... }` changed from what it is (or its defaults).
    fn with_sst(self, change: impl FnOnce(&mut SstParams)) -> Self {
        self.with(|s| {
            let mut p = s.sst_params();
            change(&mut p);
            s.sst = Some(p);
        })
    }

    fn planner(&self, problem: &Osc) -> Result<Planner, PlanError> {
        ShippedPlanner::new(self.algorithm, problem, &self.settings)
    }

    fn termination(&self) -> Termination {
        Termination::iterations(self.max_iter)
    }
}

/// The tuning problem: the oscillator with u in [-2, 2] and the exact integrator.
fn problem() -> Osc {
    let mut p = oscillator_with(IntegratorKind::Exact);
    p.control_box.min[0] = -2.0;
    p.control_box.max[0] = 2.0;
    p
}

fn ao_rrt(iterations: usize) -> PlannerConfig {
    PlannerConfig::ao_rrt(iterations).with(|s| {
        s.goal_bias = 0.05;
        s.controls_per_extension = 4;
    })
}

fn sst(iterations: usize) -> PlannerConfig {
    PlannerConfig::sst(iterations).with(|s| {
        s.goal_bias = 0.05;
        s.controls_per_extension = 4;
    })
}

/// A fixed horizon with the tuned time weight, goal bias and one control per extension.
fn fixed(config: PlannerConfig, seconds: f64) -> PlannerConfig {
    config.with(|s| {
        s.fixed_horizon = Some(seconds);
        s.time_weight = Some(5.0);
        s.goal_bias = 0.1;
        s.controls_per_extension = 1;
    })
}

/// Every tree node is one propagator step from its parent under its control (bitwise: the
/// same propagator), inside the state box with an admissible control.
fn check_tree(planner: &Planner, r: &PlanResult<2, 1>, what: &str) {
    let p = planner.problem();
    let nodes = r.tree.nodes();
    assert!(nodes[0].is_root() && nodes[0].cost == 0.0);
    for (i, n) in nodes.iter().enumerate().skip(1) {
        let j = n.parent().expect("only the root has no parent");
        assert!(j < i, "{what}: node {i} has a later parent {j}");
        let parent = &nodes[j];
        assert_eq!(n.depth, parent.depth + 1, "{what}: depth of node {i}");
        assert!(
            p.state_box.contains(&n.x),
            "{what}: node {i} outside the box"
        );
        assert!(
            p.control_box.contains(&n.control),
            "{what}: control of node {i}"
        );
        let step = planner
            .propagator()
            .step(&parent.x, parent.cost, &n.control)
            .expect("re-stepping an edge succeeds");
        assert_eq!(
            step,
            (n.x, n.cost),
            "{what}: node {i} is not its parent's step"
        );
        if let Some(n_fixed) = planner.horizon_steps() {
            assert!(n.depth <= n_fixed, "{what}: node {i} beyond the horizon");
        }
    }
}

/// The best path: re-simulated from x0 with an independent propagator (dopri5, tight) it
/// matches states and costs to 1e-9; inside the bounds; in the goal ball; still in the tree
/// (path_to reproduces it); the anytime curve strictly decreases and ends at it.
fn check_solution(planner: &Planner, r: &PlanResult<2, 1>, what: &str) {
    let p = planner.problem();
    let best = r.best.as_ref().expect("solved");
    let n = best.steps;
    assert_eq!(
        (best.states.len(), best.costs.len(), best.controls.len()),
        (n + 1, n + 1, n)
    );
    assert_eq!(best.states[0], r.tree.root().x);
    assert!(
        p.goal_reached(&best.states[n]),
        "{what}: ends outside the goal ball"
    );
    assert!(
        best.states.iter().all(|x| p.state_box.contains(x)),
        "{what}: state bounds"
    );
    assert!(
        best.controls.iter().all(|u| p.control_box.contains(u)),
        "{what}: control bounds"
    );
    let tight = p
        .propagator_with(IntegratorKind::Dopri5 {
            rtol: 1e-12,
            atol: 1e-12,
        })
        .unwrap();
    let z = tight.rollout(&best.states[0], &best.controls).unwrap();
    for (k, (x, s)) in z.iter().enumerate() {
        assert!((x - best.states[k]).norm() <= 1e-9, "{what}: state {k}");
        assert!((s - best.costs[k]).abs() <= 1e-9, "{what}: cost {k}");
    }
    let j: f64 = best.controls.iter().map(|u| 0.5 * u[0] * u[0] * p.dt).sum();
    assert!((j - best.cost).abs() <= 1e-12, "{what}: J = dt/2 sum u^2");
    // Pruning kept the best path: its nodes are in the returned tree, linked to the root.
    let path = r.tree.path_to(best.node);
    let states: Vec<_> = path.iter().map(|&i| r.tree.node(i).x).collect();
    let costs: Vec<_> = path.iter().map(|&i| r.tree.node(i).cost).collect();
    assert_eq!(states, best.states, "{what}: path_to(best.node)");
    assert_eq!(costs, best.costs, "{what}: path_to(best.node) costs");
    // The anytime curve.
    assert!(
        r.history
            .windows(2)
            .all(|w| w[1].cost < w[0].cost && w[1].iteration > w[0].iteration),
        "{what}: history not strictly decreasing: {:?}",
        r.history
    );
    let last = r.history.last().expect("an improvement");
    assert_eq!(
        (last.cost, last.steps, last.iteration),
        (best.cost, best.steps, best.iteration)
    );
    let first = r.first.expect("first solution");
    assert_eq!(
        (first.cost, first.iteration),
        (r.history[0].cost, r.history[0].iteration)
    );
    if let Some(n_fixed) = planner.horizon_steps() {
        assert_eq!(best.steps, n_fixed as usize, "{what}: fixed horizon");
        assert!(
            r.history.iter().all(|h| h.steps == n_fixed as usize),
            "{what}: horizon"
        );
    }
}

fn run_checked(problem: &Osc, config: PlannerConfig, seeds: u64, what: &str) -> usize {
    let planner = config
        .planner(problem)
        .unwrap_or_else(|e| panic!("{what}: {e}"));
    let mut solved = 0;
    for seed in 0..seeds {
        let r = planner.plan(seed, &config.termination(), &mut NoObserver);
        let what = format!("{what} seed {seed}");
        check_tree(&planner, &r, &what);
        assert_eq!(r.iterations, config.max_iter);
        if r.best.is_some() {
            check_solution(&planner, &r, &what);
            solved += 1;
        }
    }
    solved
}

#[test]
fn ao_rrt_paths_are_feasible_and_improve_monotonically() {
    let p = problem();
    assert_eq!(run_checked(&p, ao_rrt(4000), 8, "ao-rrt"), 8);
    let c = ao_rrt(4000).with_ao_rrt(|a| {
        a.c_max = Some(3.0);
        a.cost_weight = 0.5;
    });
    assert_eq!(run_checked(&p, c, 4, "ao-rrt c_max"), 4);
    // The paper's sampler and one control per extension, no goal bias.
    assert!(run_checked(&p, PlannerConfig::ao_rrt(4000), 4, "ao-rrt plain") >= 3);
    // The incumbent-horizon heuristic re-ranks the index at each improvement.
    let heuristic = ao_rrt(4000).with(|s| s.heuristic = RankingHeuristic::IncumbentHorizon);
    assert_eq!(run_checked(&p, heuristic, 8, "ao-rrt incumbent-horizon"), 8);
}

#[test]
fn sst_paths_are_feasible_and_improve_monotonically() {
    let p = problem();
    assert_eq!(run_checked(&p, sst(4000), 8, "sst"), 8);
    let c = sst(4000).with_sst(|p| {
        p.max_steps = 5;
        p.cost_weight = Some(0.5);
    });
    assert!(run_checked(&p, c, 4, "sst multi-step") >= 3);
    assert!(run_checked(&p, PlannerConfig::sst(4000), 4, "sst plain") >= 3);
}

#[test]
fn fixed_horizon_paths_have_exactly_n_steps() {
    let p = problem();
    for (name, config) in [
        (
            "paper",
            PlannerConfig::paper(6000).with(|s| s.goal_bias = 0.05),
        ),
        ("ao-rrt", ao_rrt(6000)),
        ("sst", sst(6000)),
    ] {
        let config = fixed(config, 1.8);
        let planner = config.planner(&p).unwrap();
        assert_eq!(planner.horizon_steps(), Some(18));
        let solved = run_checked(&p, config, 6, &format!("{name} T = 1.8"));
        assert!(solved >= 3, "{name}: {solved} of 6 solved");
    }
    // Multi-step SST edges are cut at depth N.
    let c = fixed(sst(6000), 1.8).with_sst(|p| p.max_steps = 4);
    run_checked(&p, c, 3, "sst max_steps 4, T = 1.8");
    // T must be a whole number of steps.
    let bad = fixed(ao_rrt(100), 1.85);
    assert!(matches!(
        bad.planner(&p),
        Err(PlanError::InvalidConfig {
            field: "fixed_horizon",
            ..
        })
    ));
}

#[test]
fn same_seed_same_result() {
    let p = problem();
    let multi = sst(3000).with_sst(|p| p.max_steps = 3);
    for config in [
        ao_rrt(3000),
        sst(3000),
        multi,
        fixed(ao_rrt(3000), 1.8),
        fixed(sst(3000), 1.8),
        sst(3000).with(|s| s.goal_connection = Some(8)),
        ao_rrt(3000).with(|s| s.heuristic = RankingHeuristic::IncumbentHorizon),
        PlannerConfig::paper(3000).with(|s| {
            s.goal_bias = 0.1;
            s.controls_per_extension = 3;
        }),
    ] {
        let planner = config.planner(&p).unwrap();
        let t = config.termination();
        let a = planner.plan(11, &t, &mut NoObserver);
        let b = planner.plan(11, &t, &mut NoObserver);
        assert_eq!(a, b, "{config:?}");
        common::assert_trees_bitwise_equal(&a.tree, &b.tree, "same seed");
        let c = planner.plan(12, &t, &mut NoObserver);
        assert_ne!(a.tree, c.tree, "{config:?}");
    }
}

/// Cost keeps falling after the first solution, and pruning is real: SST's tree is sparse,
/// AO-RRT drops children that cannot beat the best.
#[test]
fn anytime_planners_keep_improving_and_prune() {
    let p = problem();
    for (name, config) in [("ao-rrt", ao_rrt(20_000)), ("sst", sst(20_000))] {
        let planner = config.planner(&p).unwrap();
        let (mut improved, mut pruned, mut nodes) = (0, 0, 0);
        for seed in 0..4 {
            let r = planner.plan(seed, &config.termination(), &mut NoObserver);
            let first = r.first.expect("solved");
            if r.best_cost() < 0.8 * first.cost {
                improved += 1;
            }
            pruned += r.pruned;
            nodes += r.tree.len();
            assert_eq!(r.stop_reason, StopReason::MaxIterations);
        }
        eprintln!("{name}: {improved}/4 improved by 20%, {pruned} pruned, {nodes} nodes");
        assert!(
            improved >= 3,
            "{name}: {improved} of 4 runs improved by 20%"
        );
        assert!(pruned > 1000, "{name}: {pruned} pruned");
        if name == "sst" {
            assert!(nodes < 4 * 20_000 / 2, "sst kept {nodes} nodes in 4 runs");
        }
    }
}

/// `ShippedPlanner` dispatches on the algorithm; the paper's planner with every option at
/// its default is Algorithm 1 (the same result as before the options existed, see
/// reproduction.rs and determinism.rs), whichever way it is built: by algorithm, directly,
/// or from a problem-file table through the registry.
#[test]
fn planner_dispatch_and_the_paper_at_its_defaults() {
    let (p, _) = oscillator();
    let config = PlannerConfig::paper(1000);
    let t = config.termination();
    let a = config.planner(&p).unwrap().plan(3, &t, &mut NoObserver);
    let b = planners::PaperPlanner::new(&p, &config.settings)
        .unwrap()
        .plan(3, &t, &mut NoObserver);
    let table: toml::Table = "algorithm = \"paper\"".parse().unwrap();
    let entry = PlannerEntry::parse(&table, p.max_iter()).unwrap();
    assert_eq!(entry.termination, t);
    let c = Registry::shipped()
        .build(&entry, &ocp::AnyProblem::Oscillator(p.clone()))
        .unwrap()
        .downcast::<2, 1>()
        .unwrap()
        .plan_dyn(&p.x0, 3, &entry.termination, &mut NoObserver);
    let d = config
        .planner(&p)
        .unwrap()
        .plan_dyn(&p.x0, 3, &t, &mut NoObserver);
    assert_eq!(a, b);
    assert_eq!(a, c);
    assert_eq!(a, d);
    assert_eq!(a.pruned, 0);
    assert_eq!(
        a.tree.len() + a.rejected_out_of_bounds + a.rejected_integration,
        1001
    );
    for (algorithm, name) in [
        (PlannerAlgorithm::Paper, "paper"),
        (PlannerAlgorithm::AoRrt, "ao-rrt"),
        (PlannerAlgorithm::Sst, "sst"),
    ] {
        let planner = PlannerConfig {
            algorithm,
            ..config
        }
        .planner(&p)
        .unwrap();
        assert_eq!(planner.algorithm().name(), name);
        assert_eq!(planner.settings(), &config.settings);
        let matches = matches!(
            (&planner, algorithm),
            (Planner::Paper(_), PlannerAlgorithm::Paper)
                | (Planner::AoRrt(_), PlannerAlgorithm::AoRrt)
                | (Planner::Sst(_), PlannerAlgorithm::Sst)
        );
        assert!(matches, "{name}");
    }
}

#[test]
fn bad_options_are_errors() {
    let p = problem();
    for (config, field) in [
        (ao_rrt(10).with(|s| s.goal_bias = 2.0), "goal_bias"),
        (
            sst(10).with(|s| s.controls_per_extension = 0),
            "controls_per_extension",
        ),
        (
            sst(10).with(|s| s.heuristic = RankingHeuristic::IncumbentHorizon),
            "heuristic",
        ),
        (
            fixed(ao_rrt(10), 1.8).with(|s| s.heuristic = RankingHeuristic::IncumbentHorizon),
            "heuristic",
        ),
        // 0 was "off" in code and an error in files; it is an error everywhere now.
        (
            sst(10).with(|s| s.goal_connection = Some(0)),
            "goal_connection",
        ),
        // A parameter table of another algorithm is an error, not ignored.
        (sst(10).with_ao_rrt(|_| {}), "ao_rrt"),
        (ao_rrt(10).with_sst(|_| {}), "sst"),
    ] {
        assert!(
            matches!(config.planner(&p), Err(PlanError::InvalidConfig { field: f, .. }) if f == field),
            "{field}"
        );
    }
}

/// J*(18) with the goal ball for [`problem`]: the minimum-energy ZOH transfer into the ball
/// in 18 steps, min over y in the ball of dt/2 y^T W^-1 y (W the 18-step Gramian), computed
/// independently by a dense scan of the ball's boundary (its controls peak at |u| = 0.995, so
/// the bound u in [-2, 2] is inactive; the median ratio 1.004 of the anytime_gap example
/// against reference::solve_qp agrees). A lower bound on every 18-step path.
const J_STAR_18: f64 = 0.639_432_77;

/// The tuned fixed-horizon AO-RRT of crates/reference/examples/anytime_gap.rs converges to the
/// QP optimum at N = 18 and never beats it.
#[test]
fn fixed_horizon_ao_rrt_approaches_the_optimum() {
    let p = problem();
    let config = PlannerConfig::ao_rrt(20_000)
        .with(|s| {
            s.prob_contr = 1.0;
            s.goal_bias = 0.1;
            s.controls_per_extension = 4;
            s.fixed_horizon = Some(1.8);
            s.time_weight = Some(20.0);
        })
        .with_ao_rrt(|a| a.cost_weight = 3.0);
    let planner = config.planner(&p).unwrap();
    let mut costs: Vec<f64> = (0..5)
        .map(|seed| {
            planner
                .plan(seed, &config.termination(), &mut NoObserver)
                .best_cost()
        })
        .collect();
    costs.sort_by(f64::total_cmp);
    eprintln!("J at 20 000 iterations: {costs:?} (J*_QP(18) = {J_STAR_18})");
    assert!(
        costs[0] >= J_STAR_18 * (1.0 - 1e-7),
        "below the optimum: {costs:?}"
    );
    assert!(
        costs[2] <= 1.05 * J_STAR_18,
        "median {} > 1.05 J*",
        costs[2]
    );
}

/// Goal connection: the paths with an exact minimum-energy tail are feasible (every node one
/// step of the propagator, inside the bounds, re-simulated by dopri5), their curves fall,
/// the tails are at most `goal_connection` steps, and at least some improvements use one.
#[test]
fn goal_connection_paths_are_feasible() {
    let p = problem();
    for (name, config, m) in [
        ("sst", sst(3000), 8),
        ("ao-rrt", ao_rrt(3000), 8),
        ("sst T = 1.8", fixed(sst(3000), 1.8), 18),
        ("paper", PlannerConfig::paper(3000), 5),
    ] {
        let config = config.with(|s| s.goal_connection = Some(m));
        let planner = config.planner(&p).unwrap();
        let (mut connected, mut improvements) = (0, 0);
        for seed in 0..4 {
            let r = planner.plan(seed, &config.termination(), &mut NoObserver);
            let what = format!("{name} + connection {m}, seed {seed}");
            check_tree(&planner, &r, &what);
            check_solution(&planner, &r, &what);
            for h in &r.history {
                assert!(
                    h.connected_steps <= m as usize && h.connected_steps < h.steps,
                    "{what}: {h:?}"
                );
                connected += usize::from(h.connected_steps > 0);
                improvements += 1;
            }
        }
        eprintln!("{name}: {connected} of {improvements} improvements by a connection");
        assert!(connected > 0, "{name}: no improvement used a connection");
    }
}

/// With a fixed horizon and connections as long as the horizon, every node is tried with
/// the exact tail over its remaining steps: the cost never beats the QP optimum J*(18) and
/// gets within 1% of it in 2000 iterations.
#[test]
fn goal_connection_at_a_fixed_horizon_approaches_the_optimum() {
    let p = problem();
    let config = fixed(sst(2000), 1.8).with(|s| s.goal_connection = Some(18));
    let planner = config.planner(&p).unwrap();
    let mut costs: Vec<f64> = (0..5)
        .map(|seed| {
            planner
                .plan(seed, &config.termination(), &mut NoObserver)
                .best_cost()
        })
        .collect();
    costs.sort_by(f64::total_cmp);
    eprintln!("J at 2000 iterations with connections: {costs:?} (J* = {J_STAR_18})");
    assert!(
        costs[0] >= J_STAR_18 * (1.0 - 1e-7),
        "below the optimum: {costs:?}"
    );
    assert!(
        costs[2] <= 1.01 * J_STAR_18,
        "median {} > 1.01 J*",
        costs[2]
    );
}

/// The connection is the exact steering of linear dynamics: a nonlinear system is an error.
#[test]
fn goal_connection_needs_a_linear_system() {
    let lin = problem();
    let p = Problem {
        system: ocp::VanDerPol { mu: 1.0 },
        cost: lin.cost,
        x0: lin.x0,
        goal: lin.goal,
        goal_tol: lin.goal_tol,
        state_box: lin.state_box,
        control_box: lin.control_box,
        dt: lin.dt,
        t_max: lin.t_max,
        integrator: IntegratorKind::Rk4 { steps: 1 },
        obstacles: Default::default(),
    };
    let config = sst(10).with(|s| s.goal_connection = Some(5));
    assert!(matches!(
        ShippedPlanner::new(config.algorithm, &p, &config.settings),
        Err(PlanError::InvalidConfig {
            field: "goal_connection",
            ..
        })
    ));
    let heuristic = ao_rrt(10).with(|s| s.heuristic = RankingHeuristic::IncumbentHorizon);
    assert!(matches!(
        ShippedPlanner::new(heuristic.algorithm, &p, &heuristic.settings),
        Err(PlanError::InvalidConfig {
            field: "heuristic",
            ..
        })
    ));
}

#[test]
fn a_control_range_without_integers_is_refused_once_naming_prob_contr() {
    let mut p = problem();
    p.control_box.min[0] = 0.2;
    p.control_box.max[0] = 0.8;
    match PlannerConfig::paper(100).planner(&p) {
        Err(PlanError::InvalidConfig { field, reason }) => {
            assert_eq!(field, "prob_contr");
            assert_eq!(
                reason,
                "is below 1, so integer controls are drawn, but [u_min[0], u_max[0]] = \
                 [0.2, 0.8] contains no integer"
            );
        }
        Err(other) => panic!("wrong error: {other}"),
        Ok(_) => panic!("a range without integers was accepted at p = 0.5"),
    }
    // At p = 1 no integer is drawn, so the same range is fine.
    assert!(
        PlannerConfig::paper(100)
            .with(|s| s.prob_contr = 1.0)
            .planner(&p)
            .is_ok()
    );
}
