//! Bounds on what the command line and the trial setup may ask for, checked before any
//! work: flag ranges, a comparison's preconditions, and the bounded rejection sampler of
//! random starts.

use anyhow::{Result, bail};
use nalgebra::SVector;
use ocp::{Problem, ProblemDefinition, System};
use rand::Rng;

/// Most worker threads (`--threads`).
pub const MAX_THREADS: usize = 1024;

/// Most draws from the state box for one trial's start outside the goal ball
/// (`starts = "uniform"`). If the ball leaves a fraction f of the box outside it, a draw
/// fails 10 000 times in a row with probability (1 - f)^10000: 4.5e-5 at f = 0.1%.
pub const MAX_START_DRAWS: u32 = 10_000;

/// `--threads N`: 1..=[`MAX_THREADS`].
pub fn check_threads(n: usize) -> Result<usize> {
    if n == 0 {
        bail!("--threads must be at least 1");
    }
    if n > MAX_THREADS {
        bail!("--threads {n} is beyond the limit of {MAX_THREADS} worker threads");
    }
    Ok(n)
}

/// `--trials N`: 1..=[`ocp::limits::MAX_TRIALS`] (checked before any setup is allocated).
pub fn check_trials(trials: Option<u32>) -> Result<()> {
    match trials {
        Some(0) => bail!("--trials must be at least 1"),
        Some(n) if n > ocp::limits::MAX_TRIALS => bail!(
            "--trials {n} is beyond the limit of {} trials per planner (ocp::limits::MAX_TRIALS)",
            ocp::limits::MAX_TRIALS
        ),
        _ => Ok(()),
    }
}

/// What `compare` needs of a problem file beyond validation: an experiment, and a planner
/// in each; checked before any trial runs.
pub fn check_comparable(def: &ProblemDefinition) -> Result<()> {
    let file = def.file.display();
    if def.spec.experiments.is_empty() {
        bail!(
            "{file}: key `experiments`: `compare` needs at least one [experiments.NAME] table \
             (starts, trials); this file has none"
        );
    }
    for (name, exp) in &def.spec.experiments {
        if exp.planners.is_none() && def.spec.planners.is_empty() {
            bail!(
                "{file}: key `experiments.{name}.planners`: the experiment runs every planner of \
                 the file, and the file has no [planners.NAME] table"
            );
        }
    }
    Ok(())
}

/// A state drawn uniformly from the state box outside the goal ball, in at most
/// [`MAX_START_DRAWS`] draws.
pub fn start_outside_goal<const NX: usize, const NU: usize, S: System<NX, NU>, R: Rng>(
    problem: &Problem<NX, NU, S>,
    rng: &mut R,
    trial: u64,
) -> Result<SVector<f64, NX>> {
    for _ in 0..MAX_START_DRAWS {
        let x = problem.state_box.sample(rng);
        // Among obstacles a start is a free state (the draw is the same without them).
        if !problem.goal_reached(&x) && !problem.obstacles.collides(&x) {
            return Ok(x);
        }
    }
    bail!(
        "starts = \"uniform\": no free state outside the goal ball in {MAX_START_DRAWS} uniform \
         draws from the state box (trial {trial}); the goal ball (problem.goal_tol = {}) and the \
         obstacles cover nearly all of the box: make them smaller, the box larger, or use \
         starts = \"x0\"",
        problem.goal_tol
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn oscillator(goal_tol: &str) -> ocp::ProblemDefinition {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/oscillator.toml");
        let text = std::fs::read_to_string(&path).unwrap().replacen(
            "\ngoal_tol = 0.1\n",
            &format!("\ngoal_tol = {goal_tol}\n"),
            1,
        );
        ocp::parse_problem(&path, &text).unwrap()
    }

    #[test]
    fn flags_are_bounded() {
        assert_eq!(check_threads(4).unwrap(), 4);
        assert!(check_threads(0).is_err());
        let e = check_threads(100_000).unwrap_err().to_string();
        assert!(e.contains("1024"), "{e}");
        assert!(check_trials(None).is_ok());
        assert!(check_trials(Some(1_000_000)).is_ok());
        let e = check_trials(Some(1_000_000_000)).unwrap_err().to_string();
        assert!(e.contains("MAX_TRIALS"), "{e}");
        assert!(check_trials(Some(0)).is_err());
    }

    #[test]
    fn the_start_sampler_gives_up_with_a_reason() {
        // Box [-2, 2]^2, goal (1, 1): radius 4.24 reaches the far corner (refused at load);
        // 4.2 leaves only slivers near (-2, -2), about 1e-4 of the box.
        let def = oscillator("4.2");
        let ocp::AnyProblem::Oscillator(p) = &def.problem else {
            panic!("oscillator")
        };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut failures = 0;
        for k in 0..20 {
            match start_outside_goal(p, &mut rng, k) {
                Ok(x) => assert!(!p.goal_reached(&x)),
                Err(e) => {
                    failures += 1;
                    assert!(e.to_string().contains("problem.goal_tol = 4.2"), "{e}");
                }
            }
        }
        assert!(
            failures > 0,
            "the sliver outside the ball is too thin to hit reliably"
        );
        // The paper's ball: a start in a handful of draws, outside the ball.
        let def = oscillator("0.1");
        let ocp::AnyProblem::Oscillator(p) = &def.problem else {
            panic!("oscillator")
        };
        for k in 0..100 {
            let x = start_outside_goal(p, &mut rng, k).unwrap();
            assert!((x - p.goal).norm() > 0.1);
        }
    }

    #[test]
    fn compare_needs_an_experiment() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/oscillator.toml");
        let text = std::fs::read_to_string(&path).unwrap();
        let cut = &text[..text.find("[experiments.").unwrap()];
        let def = ocp::parse_problem(&path, cut).unwrap();
        let e = check_comparable(&def).unwrap_err().to_string();
        assert!(e.contains("key `experiments`"), "{e}");
        assert!(check_comparable(&oscillator("0.1")).is_ok());
    }
}
