//! The fuzz campaign of the problem loader: structure-aware mutations of every shipped
//! problem file (keys deleted, numbers set to 0, -1, 1e308, 1e-300, NaN, inf, huge integers,
//! strings, arrays, booleans, wrong vector lengths, swapped bounds, unknown keys, tables
//! written as arrays, truncation, garbage bytes) and of its obstacles (`[[obstacles]]` of
//! every shape added, valid or about the start or over the goal, broken shapes, bad axes,
//! extreme and non-finite sizes, counts beyond the limits, clashing names, `[collision]
//! checks_per_step` beyond its range), each parsed and validated in-process under a counting global allocator
//! with a cap. Every case must end in a typed problem or in an error that names the file
//! and a key; none may panic or allocate beyond the cap. A validated problem must take one
//! integration step without panicking.
//!
//! Fixed seed and case count ([`CASES`]), so CI runs the same campaign every time. Every
//! failure it ever found is a file in `tests/fuzz_corpus/` that [`corpus_replays`] runs
//! (its first line may say `# expect-key: KEY`, the key its error must name).

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

mod fuzz_support;

use fuzz_support::capped::Capped;
use fuzz_support::{Step, mutant_with_obstacles, paths, shipped};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use toml::Value;

/// Cases of the campaign (each one to three mutations of one shipped file).
const CASES: u32 = 3000;

/// The campaign's seed.
const SEED: [u8; 32] = *b"rrt-control issue 14 fuzz seed 1";

/// Most bytes live at once in this test binary: no mutant may make the loader allocate
/// more (a step count of 1e10 would ask for gigabytes; the loader must refuse it first).
const ALLOCATION_CAP: usize = 256 << 20;

#[global_allocator]
static GLOBAL: Capped = Capped::new(ALLOCATION_CAP);

/// How a case ended, when it ended properly.
enum Outcome {
    /// A valid problem with this many obstacles.
    Accepted { obstacles: usize },
    /// Refused with an error naming the file and this key.
    Refused { key: String },
}

/// What one case must satisfy: no panic, no allocation beyond the cap, and an error that
/// names the file and a key, or a problem that takes a step.
fn check(file: &str, text: &str) -> Result<Outcome, String> {
    let path = Path::new("problems").join(file);
    let outcome = catch_unwind(AssertUnwindSafe(|| ocp::parse_problem(&path, text)));
    let result = outcome.map_err(|p| {
        let msg = p
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        format!("panicked: {msg}")
    })?;
    match result {
        Err(e) => {
            let shown = e.to_string();
            if !shown.starts_with(&path.display().to_string()) {
                return Err(format!("error does not name the file: {shown}"));
            }
            if e.key.is_empty() {
                return Err(format!("error names no key: {shown}"));
            }
            Ok(Outcome::Refused { key: e.key })
        }
        Ok(def) => {
            accepted_is_sane(&def, text)?;
            let max_iter = ocp::with_problem!(&def.problem, p => p.max_iter());
            if max_iter > ocp::limits::MAX_HORIZON_STEPS {
                return Err(format!("accepted t_max / dt = {max_iter} steps"));
            }
            let stepped = catch_unwind(AssertUnwindSafe(|| {
                ocp::with_problem!(&def.problem, p => {
                    let prop = p.propagator().expect("validated integrator");
                    let u = (p.control_box.min + p.control_box.max) * 0.5;
                    let _ = prop.step(&p.x0, 0.0, &u);
                })
            }));
            let obstacles = def.spec.obstacles.len();
            stepped
                .map(|()| Outcome::Accepted { obstacles })
                .map_err(|_| "a validated problem panicked in its first step".to_string())
        }
    }
}

/// What a validated problem must be: no unknown key, finite values within the limits, a goal
/// ball that leaves part of the box outside it, distinct planners per experiment.
fn accepted_is_sane(def: &ocp::ProblemDefinition, text: &str) -> Result<(), String> {
    use ocp::limits;
    let fail = |what: &str| Err(format!("accepted {what}"));
    // `assumptions` is a free map of notes; planner tables are read and checked by the
    // planners crate's registry, not by this loader.
    if let Ok(doc) = toml::from_str::<Value>(text) {
        let mut all = Vec::new();
        paths(&doc, &mut Vec::new(), &mut all);
        let strict = all.iter().find(|p| {
            matches!(p.last(), Some(Step::Key(k)) if k == "unknown_key")
                && !matches!(p.first(), Some(Step::Key(k)) if k == "assumptions" || k == "planners")
        });
        if let Some(p) = strict {
            return fail(&format!("an unknown key at {p:?}"));
        }
    }
    let p = &def.spec.problem;
    let state = p
        .state_min
        .iter()
        .chain(&p.state_max)
        .chain(&p.x0)
        .chain(&p.goal);
    if !state
        .clone()
        .all(|v| v.is_finite() && v.abs() <= limits::MAX_STATE_MAGNITUDE)
    {
        return fail("a state bound, start or goal beyond MAX_STATE_MAGNITUDE");
    }
    if !p
        .u_min
        .iter()
        .chain(&p.u_max)
        .all(|v| v.is_finite() && v.abs() <= limits::MAX_CONTROL_MAGNITUDE)
    {
        return fail("a control bound beyond MAX_CONTROL_MAGNITUDE");
    }
    if !(p.dt >= limits::MIN_DT && p.t_max <= limits::MAX_DURATION && p.goal_tol.is_finite()) {
        return fail("a dt or t_max beyond the limits");
    }
    let far = (0..p.goal.len())
        .map(|i| {
            let d = (p.state_min[i] - p.goal[i])
                .abs()
                .max((p.state_max[i] - p.goal[i]).abs());
            d * d
        })
        .sum::<f64>()
        .sqrt();
    if p.goal_tol >= far {
        return fail("a goal ball covering the state box");
    }
    for (name, e) in &def.spec.experiments {
        if e.trials > limits::MAX_TRIALS {
            return fail(&format!("experiments.{name}.trials beyond MAX_TRIALS"));
        }
        if let Some(list) = &e.planners {
            let mut sorted = list.clone();
            sorted.sort();
            sorted.dedup();
            if sorted.len() != list.len() {
                return fail(&format!("a planner twice in experiments.{name}"));
            }
        }
        if let Some(f) = &e.paper {
            let all = [f.success_rate, f.iterations, f.steps, f.cost];
            if !all.iter().flatten().all(|v| v.is_finite()) {
                return fail(&format!("a non-finite figure in experiments.{name}.paper"));
            }
        }
    }
    if let ocp::IntegratorKind::Rk4 { steps } = def.spec.integrator
        && steps > limits::MAX_RK4_STEPS
    {
        return fail("rk4 steps beyond MAX_RK4_STEPS");
    }
    ocp::with_problem!(&def.problem, p => obstacles_are_sane(p))
}

/// Whether a polygon encloses an area above round-off of its extent (not points on a line).
fn has_area(vertices: &[[f64; 2]]) -> bool {
    let o = vertices[0];
    let twice: f64 = vertices
        .windows(2)
        .map(|w| (w[0][0] - o[0]) * (w[1][1] - o[1]) - (w[0][1] - o[1]) * (w[1][0] - o[0]))
        .sum();
    let extent = vertices
        .iter()
        .map(|v| (v[0] - o[0]).abs().max((v[1] - o[1]).abs()))
        .fold(0.0, f64::max);
    twice.abs() > 1e-12 * extent * extent
}

/// What validated obstacles must be: within the limits, well-formed shapes on two distinct
/// states, distinct names, the start outside every one and the goal ball not wholly inside.
fn obstacles_are_sane<const NX: usize, const NU: usize, S: ocp::System<NX, NU>>(
    p: &ocp::Problem<NX, NU, S>,
) -> Result<(), String> {
    use ocp::{Shape, limits};
    let fail = |what: String| Err(format!("accepted {what}"));
    let set = &p.obstacles;
    if set.len() > limits::MAX_OBSTACLES {
        return fail(format!("{} obstacles", set.len()));
    }
    if !(1..=limits::MAX_CHECKS_PER_STEP).contains(&set.checks_per_step()) {
        return fail(format!("checks_per_step = {}", set.checks_per_step()));
    }
    let sane = |v: f64| v.is_finite() && v.abs() <= limits::MAX_STATE_MAGNITUDE;
    for (k, o) in set.iter().enumerate() {
        if o.axes[0] == o.axes[1] || o.axes.iter().any(|&a| a >= NX) {
            return fail(format!("obstacle {k} on axes {:?}", o.axes));
        }
        let ok = match &o.shape {
            Shape::Box { min, max } => {
                (0..2).all(|i| sane(min[i]) && sane(max[i]) && min[i] < max[i])
            }
            Shape::Disc { center, radius } => {
                center.iter().all(|&c| sane(c)) && sane(*radius) && *radius > 0.0
            }
            Shape::Polygon { vertices, faces } => {
                vertices.len() >= 3
                    && vertices.len() <= limits::MAX_POLYGON_VERTICES
                    && faces.len() == vertices.len()
                    && vertices.iter().flatten().all(|&c| sane(c))
                    && faces.iter().all(|f| f.normal.iter().all(|n| n.is_finite()))
                    && has_area(vertices)
            }
        };
        if !ok {
            return fail(format!("a malformed obstacle {k}: {:?}", o.shape));
        }
        if set.as_slice()[..k].iter().any(|q| q.name == o.name) {
            return fail(format!("the name `{}` twice", o.name));
        }
        if o.contains(&p.x0) {
            return fail(format!("a start inside obstacle {k}"));
        }
        if o.penetration_point(o.project(&p.goal)) > p.goal_tol * (1.0 + 1e-9) {
            return fail(format!("a goal ball wholly inside obstacle {k}"));
        }
    }
    Ok(())
}

#[test]
fn fuzz_the_loader() {
    let files = shipped();
    // Every shipped file (12 before the obstacle problems; new files join the campaign).
    assert!(files.len() >= 12, "the campaign covers every shipped file");
    let config = Config {
        cases: CASES,
        failure_persistence: None,
        max_shrink_iters: 2000,
        ..Config::default()
    };
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &SEED));
    let refused = std::cell::Cell::new(0u32);
    let accepted = std::cell::Cell::new(0u32);
    // Accepted with obstacles; refused at an obstacle or collision key.
    let with_obstacles = std::cell::Cell::new(0u32);
    let at_obstacles = std::cell::Cell::new(0u32);
    let peak = std::cell::Cell::new(0usize);
    let result = runner.run(&proptest::array::uniform8(any::<u64>()), |genes| {
        let (file, text) = mutant_with_obstacles(&files, &genes);
        let before = GLOBAL.live();
        GLOBAL.reset_peak();
        let outcome = check(&file, &text);
        peak.set(peak.get().max(GLOBAL.peak().saturating_sub(before)));
        match outcome {
            Ok(Outcome::Accepted { obstacles }) => {
                accepted.set(accepted.get() + 1);
                if obstacles > 0 {
                    with_obstacles.set(with_obstacles.get() + 1);
                }
            }
            Ok(Outcome::Refused { key }) => {
                refused.set(refused.get() + 1);
                if key.starts_with("obstacles") || key.starts_with("collision") {
                    at_obstacles.set(at_obstacles.get() + 1);
                }
            }
            Err(why) => {
                return Err(TestCaseError::fail(format!(
                    "{why}\n--- {file} ---\n{text}"
                )));
            }
        }
        Ok(())
    });
    let (refused, accepted) = (refused.get(), accepted.get());
    let (with_obstacles, at_obstacles) = (with_obstacles.get(), at_obstacles.get());
    if let Err(e) = result {
        panic!("fuzz case failed (add it to tests/fuzz_corpus/): {e}");
    }
    println!(
        "fuzz: {CASES} cases, {refused} refused with file and key ({at_obstacles} at an \
         obstacle or collision key), {accepted} accepted ({with_obstacles} with obstacles), \
         largest allocation peak of one case {} KB",
        peak.get() >> 10
    );
    // The mutations must mostly produce invalid files, or the campaign tests nothing.
    assert_eq!(refused + accepted, CASES);
    assert!(refused > CASES / 2, "{refused} of {CASES} refused");
    assert!(accepted > 0, "no mutant was valid");
    // The obstacle mutations reach both ends: valid obstacles, and errors at their keys.
    assert!(
        with_obstacles >= 20,
        "{with_obstacles} accepted mutants with obstacles"
    );
    assert!(
        at_obstacles >= 100,
        "{at_obstacles} refused at an obstacle key"
    );
}

#[test]
fn corpus_replays() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz_corpus");
    let mut n = 0;
    let mut entries: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    entries.sort();
    for path in entries {
        let bytes = std::fs::read(&path).unwrap();
        let text = String::from_utf8_lossy(&bytes).into_owned();
        let file = path.file_name().unwrap().to_string_lossy().into_owned();
        check(&file, &text).unwrap_or_else(|why| panic!("{}: {why}", path.display()));
        if let Some(key) = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# expect-key: "))
        {
            let e = ocp::parse_problem(&Path::new("problems").join(&file), &text)
                .expect_err("a corpus case with an expected key is refused");
            assert_eq!(e.key, key.trim(), "{}: {e}", path.display());
        }
        n += 1;
    }
    assert!(n >= 10, "the corpus has {n} cases");
}
