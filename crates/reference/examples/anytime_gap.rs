//! Anytime gap of the planners on the oscillator with u in [-2, 2]: per planner config, the
//! median over seeds of J_path / J*_QP(N) (the QP with the goal ball at the path's own N),
//! of J and of N after 10^3, 10^4 and 10^5 iterations (read from one 10^5-iteration run per
//! seed with `PlanResult::best_at`), and iterations per second.
//!
//! ```sh
//! cargo run --release -p reference --example anytime_gap            # the built-in configs
//! cargo run --release -p reference --example anytime_gap -- FILE.toml [SEEDS] [ITERATIONS]
//! ```
//!
//! FILE.toml holds `[planners.NAME]` tables as in a problem file (they replace the built-in
//! ones); each is validated when the planner registry builds it (a bad table is printed with
//! its key and skipped). Names must not contain dots unless quoted (`[planners."a.b"]`).
//!
//! Measured with the built-in tables (10 seeds, 10^5 iterations, 2 shared cores), median
//! ratio / J / N:
//!
//! | config | 10^3 | 10^4 | 10^5 |
//! |---|---|---|---|
//! | paper | 1.84 / 1.53 / 14 | 1.87 / 1.28 / 14 | 1.53 / 1.22 / 14 |
//! | ao-rrt | 1.36 / 0.97 / 15 | 1.39 / 0.43 / 46 | 1.58 / 0.28 / 93 |
//! | ao-rrt-ih | 1.19 / 0.97 / 14 | 1.027 / 0.684 / 16 | 1.21 / 0.251 / 76 |
//! | ao-rrt-k16 | 1.24 / 1.04 / 13 (7/10 solved) | 1.79 / 0.38 / 76 | 1.59 / 0.23 / 111 |
//! | sst | 1.29 / 1.03 / 13 | 1.24 / 0.84 / 16 | 1.53 / 0.51 / 43 |
//! | sst-connect | 1.06 / 0.76 / 14 | 1.034 / 0.718 / 15 | 1.92 / 0.62 / 43 |
//! | sst-wide | 1.26 / 1.03 / 13 (9/10) | 1.12 / 0.74 / 16 | 1.37 / 0.47 / 43 |
//! | ao-rrt-T18 | 1.28 / 0.82 / 18 (6/10) | 1.023 / 0.654 / 18 | 1.004 / 0.642 / 18 |
//! | sst-T18 | 2.26 / 1.44 / 18 (7/10) | 1.10 / 0.70 / 18 | 1.025 / 0.656 / 18 |
//!
//! The ratio is against the optimum at the path's own N: with a free horizon the anytime
//! planners trade it for cost, finding ever longer paths (J*_QP falls with N), so their
//! ratio rises while J falls. `ao-rrt-ih` (the incumbent-horizon heuristic) keeps both low;
//! over 30 seeds it is 1.029 / 0.681 at 10^4 and 1.216 / 0.249 at 10^5. `sst-connect`'s last
//! (at most 8) steps are the exact least-energy connection into the ball, not random
//! controls; over 30 seeds it is 1.052 at 10^4.

use std::path::Path;
use std::time::Instant;

use ocp::AnyProblem;
use planners::{DynPlanner, NoObserver, PlanResult, PlannerEntry, Registry, Termination};
use reference::{QpCache, QpOptions, Terminal};

const PROBLEM: &str = r#"
name = "oscillator-u2"
[system]
kind = "oscillator"
omega = 1.0
[problem]
x0 = [0.0, 0.0]
goal = [1.0, 1.0]
goal_tol = 0.1
state_min = [-2.0, -2.0]
state_max = [2.0, 2.0]
u_min = [-2.0]
u_max = [2.0]
dt = 0.1
t_max = 100.0
[integrator]
kind = "exact"
"#;

const CONFIGS: &str = r#"
[planners.paper]
algorithm = "paper"

[planners.ao-rrt]
algorithm = "ao-rrt"
prob_contr = 1.0
controls_per_extension = 4
ao_rrt = { cost_weight = 3.0 }

[planners.ao-rrt-ih]
algorithm = "ao-rrt"
prob_contr = 1.0
controls_per_extension = 4
heuristic = "incumbent-horizon"
ao_rrt = { cost_weight = 3.0 }

[planners.ao-rrt-k16]
algorithm = "ao-rrt"
prob_contr = 1.0
controls_per_extension = 16
ao_rrt = { cost_weight = 3.0 }

[planners.sst]
algorithm = "sst"
prob_contr = 1.0
goal_bias = 0.1
controls_per_extension = 4
sst = { selection_radius = 0.3, pruning_radius = 0.05 }

[planners.sst-connect]
algorithm = "sst"
prob_contr = 1.0
goal_bias = 0.1
controls_per_extension = 8
goal_connection = 8
sst = { selection_radius = 1.0, pruning_radius = 0.1, cost_weight = 1.0 }

[planners.sst-wide]
algorithm = "sst"
prob_contr = 1.0
goal_bias = 0.1
controls_per_extension = 4
sst = { selection_radius = 1.0, pruning_radius = 0.05 }

[planners.ao-rrt-T18]
algorithm = "ao-rrt"
prob_contr = 1.0
goal_bias = 0.1
controls_per_extension = 4
fixed_horizon = 1.8
time_weight = 20.0
ao_rrt = { cost_weight = 3.0 }

[planners.ao-rrt-T18-w5]
algorithm = "ao-rrt"
prob_contr = 1.0
goal_bias = 0.1
controls_per_extension = 4
fixed_horizon = 1.8
time_weight = 5.0
ao_rrt = { cost_weight = 3.0 }

[planners.sst-T18]
algorithm = "sst"
prob_contr = 1.0
goal_bias = 0.3
controls_per_extension = 4
fixed_horizon = 1.8
time_weight = 5.0
sst = { selection_radius = 1.0, pruning_radius = 0.02 }
"#;

const CHECKPOINTS: [usize; 3] = [1_000, 10_000, 100_000];

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let configs = match args.first() {
        Some(file) => std::fs::read_to_string(file).unwrap_or_else(|e| panic!("{file}: {e}")),
        None => CONFIGS.to_string(),
    };
    let seeds: u64 = args.get(1).map_or(10, |s| s.parse().expect("SEEDS"));
    let iterations: usize = args
        .get(2)
        .map_or(100_000, |s| s.parse().expect("ITERATIONS"));
    let def = ocp::parse_problem(
        Path::new("anytime_gap.toml"),
        &format!("{PROBLEM}{configs}"),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let AnyProblem::Oscillator(problem) = &def.problem else {
        panic!("the oscillator")
    };
    let mut qp = QpCache::new(
        problem,
        Terminal::goal_ball(problem.goal_tol),
        QpOptions::default(),
    );
    println!(
        "oscillator, u in [-2, 2], {seeds} seeds, {iterations} iterations; median ratio J / J*_QP(N) \
         (ball) / J / N at each checkpoint; solved = seeds with a path"
    );
    let registry = Registry::shipped();
    for (name, table) in &def.spec.planners {
        let built = PlannerEntry::parse(table, iterations).and_then(|entry| {
            let planner = registry.build(&entry, &def.problem)?;
            Ok((entry, planner))
        });
        let (entry, planner) = match built {
            Ok(b) => b,
            Err(e) => {
                println!("{name}: {e}");
                continue;
            }
        };
        let planner = planner.downcast::<2, 1>().expect("an oscillator planner");
        // Every run gets the whole budget, whatever the table says about stopping.
        let termination = Termination {
            max_iter: iterations,
            stop_at_first: false,
            ..entry.termination
        };
        let (results, seconds) = run_seeds(planner.as_ref(), &problem.x0, &termination, seeds);
        let total_iterations: usize = results.iter().map(|r| r.iterations).sum();
        let mut line = format!("{name:>14}:");
        for &at in CHECKPOINTS.iter().filter(|&&c| c <= iterations) {
            let (mut ratios, mut costs, mut steps) = (vec![], vec![], vec![]);
            for r in &results {
                if let Some(b) = r.best_at(at) {
                    let j_star = match qp.get(b.steps) {
                        Ok(s) => s.cost.unwrap_or(f64::NAN),
                        Err(e) => {
                            eprintln!("QP at N = {}: {e}", b.steps);
                            f64::NAN
                        }
                    };
                    ratios.push(b.cost / j_star);
                    costs.push(b.cost);
                    steps.push(b.steps as f64);
                }
            }
            line += &format!(
                "  {at:>6}: {:.3} / {:.3} / {:>3.0} ({}/{seeds})",
                median(&mut ratios),
                median(&mut costs),
                median(&mut steps),
                ratios.len()
            );
        }
        let nodes: Vec<f64> = results.iter().map(|r| r.tree.len() as f64).collect();
        line += &format!(
            "  | {:.2e} it/s, {:.0} nodes (mean)",
            total_iterations as f64 / seconds,
            nodes.iter().sum::<f64>() / nodes.len() as f64
        );
        println!("{line}");
    }
}

/// One run per seed, on every core; the CPU time of all runs.
fn run_seeds(
    planner: &dyn DynPlanner<2, 1>,
    x0: &nalgebra::Vector2<f64>,
    termination: &Termination,
    seeds: u64,
) -> (Vec<PlanResult<2, 1>>, f64) {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut results: Vec<(u64, PlanResult<2, 1>, f64)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads as u64)
            .map(|t| {
                s.spawn(move || {
                    (t..seeds)
                        .step_by(threads)
                        .map(|seed| {
                            let t0 = Instant::now();
                            let r = planner.plan_dyn(x0, seed, termination, &mut NoObserver);
                            (seed, r, t0.elapsed().as_secs_f64())
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("no panic"))
            .collect()
    });
    results.sort_by_key(|r| r.0);
    let cpu: f64 = results.iter().map(|r| r.2).sum();
    (results.into_iter().map(|r| r.1).collect(), cpu)
}
