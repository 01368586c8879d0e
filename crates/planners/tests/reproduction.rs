//! Sanity check against the paper's figures on its own problem (problems/oscillator.toml,
//! planner `paper`: p = 0.5, dopri5, stop at the first solution).
//!
//! The paper reports one run from x0 = (0, 0) (first solution after 83 iterations, 18 steps,
//! J = 3.006) and, over 30 random starts, 80% success with 238 iterations on average. One run
//! cannot be matched seed for seed, so these tests check that our distribution over 200 seeds
//! puts the paper's single run in a plausible place, and that the random-start success rate
//! is near 80%. Ranges are our measured figures with generous margins (several standard
//! errors), so they catch a changed algorithm, not noise; the figures are printed.

mod common;

use planners::{NoObserver, PaperPlanner, PlannerAlgorithm, trial_seed};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const TRIALS: u64 = 200;

struct Stats {
    successes: usize,
    iterations: Vec<f64>,
    costs: Vec<f64>,
    steps: Vec<f64>,
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s[s.len() / 2]
}

fn run(random_starts: bool, experiment_seed: u64) -> Stats {
    let (problem, _) = common::oscillator();
    let config = common::file_config("paper");
    assert_eq!(config.algorithm, PlannerAlgorithm::Paper);
    assert!(config.termination.stop_at_first);
    let planner = PaperPlanner::new(&problem, &config.settings).unwrap();
    let mut starts = ChaCha8Rng::seed_from_u64(experiment_seed);
    let mut s = Stats {
        successes: 0,
        iterations: vec![],
        costs: vec![],
        steps: vec![],
    };
    for k in 0..TRIALS {
        let x0 = if random_starts {
            common::random_start(&problem, &mut starts)
        } else {
            problem.x0
        };
        let r = planner.plan_from(
            &x0,
            trial_seed(experiment_seed, k),
            &config.termination,
            &mut NoObserver,
        );
        if let Some(first) = r.first {
            s.successes += 1;
            s.iterations.push(first.iteration as f64);
            s.costs.push(first.cost);
            s.steps.push(first.steps as f64);
        }
    }
    s
}

fn quantile(v: &[f64], f: f64) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s[((s.len() - 1) as f64 * f).round() as usize]
}

/// Share of values at most `x`.
fn share_at_most(v: &[f64], x: f64) -> f64 {
    v.iter().filter(|&&y| y <= x).count() as f64 / v.len() as f64
}

/// Measured (seeds trial_seed(1, k), k < 200): success 88.0%; first solution at iteration
/// mean 273.3 (median 164, 5-95% 60-748); steps mean 13.1 (10-24); J mean 2.515 (1.29-5.20).
/// The paper's run (83 iterations, 18 steps, J = 3.006) sits at our 15th, 97th and 83rd
/// percentiles. Ranges: about 3 standard errors around the measured means (success rate:
/// SE 2.3 points; iterations: SE 17; steps: SE 0.15; J: SE 0.05), widened to round numbers.
#[test]
fn from_the_origin() {
    let s = run(false, 1);
    let rate = s.successes as f64 / TRIALS as f64;
    eprintln!(
        "x0 = (0, 0), {TRIALS} seeds: success {:.1}%, first solution at iteration mean {:.1} \
         (median {}), steps mean {:.2} (median {}), J mean {:.3} (median {:.3})",
        100.0 * rate,
        mean(&s.iterations),
        median(&s.iterations),
        mean(&s.steps),
        median(&s.steps),
        mean(&s.costs),
        median(&s.costs)
    );
    for (name, v) in [
        ("iterations", &s.iterations),
        ("steps", &s.steps),
        ("J", &s.costs),
    ] {
        eprintln!(
            "  {name}: min {:.3}, 5% {:.3}, 25% {:.3}, 75% {:.3}, 95% {:.3}, max {:.3}",
            quantile(v, 0.0),
            quantile(v, 0.05),
            quantile(v, 0.25),
            quantile(v, 0.75),
            quantile(v, 0.95),
            quantile(v, 1.0)
        );
    }
    let ranks = [
        share_at_most(&s.iterations, 83.0),
        share_at_most(&s.steps, 18.0 - 0.5),
        share_at_most(&s.costs, 3.006),
    ];
    eprintln!(
        "  paper's run (83 iterations, 18 steps, J = 3.006): share of our runs below: {:.3}, {:.3}, {:.3}",
        ranks[0], ranks[1], ranks[2]
    );
    assert!(rate >= 0.80, "success rate {rate}");
    assert!(
        (220.0..=330.0).contains(&mean(&s.iterations)),
        "mean iterations"
    );
    assert!((12.5..=14.0).contains(&mean(&s.steps)), "mean steps");
    assert!((2.3..=2.75).contains(&mean(&s.costs)), "mean J");
    // The paper's single run is one our planner produces: inside our observed range on each
    // figure, not in a 1% tail.
    assert!(
        ranks.iter().all(|&r| (0.01..=0.99).contains(&r)),
        "{ranks:?}"
    );
}

/// Measured (starts and seeds from experiment seed 2): success 85.0% (paper: 80% of 30),
/// first solution at iteration mean 313.3 (paper: 238; our SE about 20, the paper's about 50).
#[test]
fn from_random_starts() {
    let s = run(true, 2);
    let rate = s.successes as f64 / TRIALS as f64;
    eprintln!(
        "random starts, {TRIALS} trials: success {:.1}%, first solution at iteration mean {:.1} \
         (median {}), J mean {:.3}",
        100.0 * rate,
        mean(&s.iterations),
        median(&s.iterations),
        mean(&s.costs)
    );
    assert!((0.75..=0.95).contains(&rate), "success rate {rate}");
    assert!(
        (250.0..=380.0).contains(&mean(&s.iterations)),
        "mean iterations"
    );
}
