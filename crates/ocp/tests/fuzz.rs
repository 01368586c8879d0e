//! The fuzz campaign of the problem loader: structure-aware mutations of every shipped
//! problem file (keys deleted, numbers set to 0, -1, 1e308, 1e-300, NaN, inf, huge integers,
//! strings, arrays, booleans, wrong vector lengths, swapped bounds, unknown keys, truncation,
//! garbage bytes), each parsed and validated in-process under a counting global allocator
//! with a cap. Every case must end in a typed problem or in an error that names the file
//! and a key; none may panic or allocate beyond the cap. A validated problem must take one
//! integration step without panicking.
//!
//! Fixed seed and case count ([`CASES`]), so CI runs the same campaign every time. Every
//! failure it ever found is a file in `tests/fuzz_corpus/` that [`corpus_replays`] runs
//! (its first line may say `# expect-key: KEY`, the key its error must name).

use std::alloc::{GlobalAlloc, Layout, System as SystemAlloc};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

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

struct Capped;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Capped {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let live = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
        if live > ALLOCATION_CAP {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
            // Null: the standard library reports "memory allocation of N bytes failed" and
            // aborts, which fails the test run.
            return std::ptr::null_mut();
        }
        PEAK.fetch_max(live, Ordering::Relaxed);
        unsafe { SystemAlloc.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        unsafe { SystemAlloc.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if new_size > layout.size() {
            let grow = new_size - layout.size();
            let live = LIVE.fetch_add(grow, Ordering::Relaxed) + grow;
            if live > ALLOCATION_CAP {
                LIVE.fetch_sub(grow, Ordering::Relaxed);
                return std::ptr::null_mut();
            }
            PEAK.fetch_max(live, Ordering::Relaxed);
        } else {
            LIVE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
        }
        unsafe { SystemAlloc.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Capped = Capped;

fn problems_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems")
}

/// The shipped problem files: (file name, text).
fn shipped() -> Vec<(String, String)> {
    let mut files: Vec<(String, String)> = std::fs::read_dir(problems_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    files.sort();
    files
}

/// A path to a value inside a TOML document: table keys and array indices.
#[derive(Debug, Clone)]
enum Step {
    Key(String),
    Index(usize),
}

/// Every value's path in `v` (tables and arrays included), depth first.
fn paths(v: &Value, prefix: &mut Vec<Step>, out: &mut Vec<Vec<Step>>) {
    match v {
        Value::Table(t) => {
            for (k, x) in t {
                prefix.push(Step::Key(k.clone()));
                out.push(prefix.clone());
                paths(x, prefix, out);
                prefix.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                prefix.push(Step::Index(i));
                out.push(prefix.clone());
                paths(x, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

fn get_mut<'a>(v: &'a mut Value, path: &[Step]) -> Option<&'a mut Value> {
    path.iter().try_fold(v, |v, s| match (s, v) {
        (Step::Key(k), Value::Table(t)) => t.get_mut(k),
        (Step::Index(i), Value::Array(a)) => a.get_mut(*i),
        _ => None,
    })
}

/// The values a number (or anything) is replaced by.
fn replacement(pick: u64) -> Value {
    let floats = [
        0.0,
        -1.0,
        1e308,
        -1e308,
        1e-300,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        4294967295.0,
        1e200,
        -0.0,
        1e-10,
    ];
    let n = floats.len() as u64;
    match pick % (n + 8) {
        i if i < n => Value::Float(floats[i as usize]),
        i if i == n => Value::Integer(i64::MAX),
        i if i == n + 1 => Value::Integer(4294967295),
        i if i == n + 2 => Value::Integer(-1),
        i if i == n + 3 => Value::Integer(0),
        i if i == n + 4 => Value::String("x".into()),
        i if i == n + 5 => Value::Array(vec![]),
        i if i == n + 6 => Value::Array(vec![Value::Float(1.0); 3]),
        _ => Value::Boolean(true),
    }
}

/// One structure-aware mutation of `doc`, chosen by `(kind, a, b)`.
fn mutate(doc: &mut Value, kind: u64, a: u64, b: u64) {
    let mut all = Vec::new();
    paths(doc, &mut Vec::new(), &mut all);
    if all.is_empty() {
        return;
    }
    let path = all[(a % all.len() as u64) as usize].clone();
    match kind % 7 {
        // Delete a key or an array entry.
        0 => {
            let (last, parent) = path.split_last().unwrap();
            match (get_mut(doc, parent), last) {
                (Some(Value::Table(t)), Step::Key(k)) => {
                    t.remove(k);
                }
                (Some(Value::Array(v)), Step::Index(i)) => {
                    v.remove(*i);
                }
                _ => {}
            }
        }
        // Replace a value (a number most likely) by an extreme or a wrong type.
        1 | 2 => {
            // Prefer numbers: walk to a numeric path if there is one.
            let numeric: Vec<&Vec<Step>> = all
                .iter()
                .filter(|p| {
                    matches!(
                        get_mut(&mut doc.clone(), p),
                        Some(Value::Float(_) | Value::Integer(_))
                    )
                })
                .collect();
            let target = if kind % 7 == 1 && !numeric.is_empty() {
                numeric[(a % numeric.len() as u64) as usize].clone()
            } else {
                path
            };
            if let Some(v) = get_mut(doc, &target) {
                *v = replacement(b);
            }
        }
        // Wrong vector length: grow or shrink an array.
        3 => {
            let arrays: Vec<Vec<Step>> = all
                .into_iter()
                .filter(|p| matches!(get_mut(&mut doc.clone(), p), Some(Value::Array(_))))
                .collect();
            if let Some(p) = arrays.get((a % arrays.len().max(1) as u64) as usize)
                && let Some(Value::Array(v)) = get_mut(doc, p)
            {
                if b.is_multiple_of(2) && !v.is_empty() {
                    v.pop();
                } else {
                    let x = v.first().cloned().unwrap_or(Value::Float(0.0));
                    v.push(x);
                }
            }
        }
        // Swap the bounds of a pair (state box, controls) or x0 with goal.
        4 => {
            let pairs = [
                ("state_min", "state_max"),
                ("u_min", "u_max"),
                ("x0", "goal"),
                ("x0", "state_max"),
                ("goal", "state_min"),
            ];
            let (p, q) = pairs[(b % pairs.len() as u64) as usize];
            if let Some(Value::Table(t)) = doc.get_mut("problem")
                && let (Some(x), Some(y)) = (t.get(p).cloned(), t.get(q).cloned())
            {
                t.insert(p.into(), y);
                t.insert(q.into(), x);
            }
        }
        // An unknown key in some table.
        5 => {
            let tables: Vec<Vec<Step>> = std::iter::once(Vec::new())
                .chain(all)
                .filter(|p| matches!(get_mut(&mut doc.clone(), p), Some(Value::Table(_))))
                .collect();
            if let Some(Value::Table(t)) = get_mut(doc, &tables[(a % tables.len() as u64) as usize])
            {
                t.insert("unknown_key".into(), replacement(b));
            }
        }
        // Set the goal tolerance huge or the horizon enormous (the sizes the loader bounds).
        _ => {
            if let Some(Value::Table(t)) = doc.get_mut("problem") {
                let keys = ["goal_tol", "t_max", "dt"];
                let k = keys[(a % 3) as usize];
                let values = [10.0, 1e5, 1e9, 1e-9, 2.5e-9, 1e6];
                t.insert(k.into(), Value::Float(values[(b % 6) as usize]));
            }
        }
    }
}

/// Text-level damage: cut the file short, or insert garbage bytes.
fn damage(text: &str, kind: u64, a: u64) -> String {
    let mut at = (a % (text.len() as u64 + 1)) as usize;
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    match kind % 4 {
        0 => text[..at].to_string(),
        1 => format!("{}\u{0}\u{7f}]]=[\"{}", &text[..at], &text[at..]),
        2 => format!("{}[[[{}", &text[..at], &text[at..]),
        _ => format!("{}{}", &text[..at], "[".repeat(10_000)),
    }
}

/// What one case must satisfy: no panic, no allocation beyond the cap, and an error that
/// names the file and a key, or a problem that takes a step.
/// `Ok(true)` when the mutant is a valid problem, `Ok(false)` when it is refused properly.
fn check(file: &str, text: &str) -> Result<bool, String> {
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
            Ok(false)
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
            stepped
                .map(|()| true)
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
    Ok(())
}

/// A mutant: which file, text-level damage or not, and up to three mutations.
fn mutant(files: &[(String, String)], genes: &[u64; 8]) -> (String, String) {
    let (name, text) = &files[(genes[0] % files.len() as u64) as usize];
    let mut doc: Value = toml::from_str(text).expect("shipped files parse");
    let rounds = 1 + genes[1] % 3;
    for r in 0..rounds as usize {
        mutate(
            &mut doc,
            genes[2 + 2 * r],
            genes[3 + 2 * r],
            genes[1].rotate_left(r as u32 * 8),
        );
    }
    let mut out = toml::to_string(&doc).expect("a TOML value serialises");
    if genes[7].is_multiple_of(8) {
        out = damage(&out, genes[7] / 8, genes[6]);
    }
    (name.clone(), out)
}

#[test]
fn fuzz_the_loader() {
    let files = shipped();
    assert_eq!(files.len(), 11, "the campaign covers every shipped file");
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
    let peak = std::cell::Cell::new(0usize);
    let result = runner.run(&proptest::array::uniform8(any::<u64>()), |genes| {
        let (file, text) = mutant(&files, &genes);
        let before = LIVE.load(Ordering::Relaxed);
        PEAK.store(before, Ordering::Relaxed);
        let outcome = check(&file, &text);
        peak.set(
            peak.get()
                .max(PEAK.load(Ordering::Relaxed).saturating_sub(before)),
        );
        match outcome {
            Ok(true) => accepted.set(accepted.get() + 1),
            Ok(false) => refused.set(refused.get() + 1),
            Err(why) => {
                return Err(TestCaseError::fail(format!(
                    "{why}\n--- {file} ---\n{text}"
                )));
            }
        }
        Ok(())
    });
    let (refused, accepted) = (refused.get(), accepted.get());
    if let Err(e) = result {
        panic!("fuzz case failed (add it to tests/fuzz_corpus/): {e}");
    }
    println!(
        "fuzz: {CASES} cases, {refused} refused with file and key, {accepted} accepted, \
         largest allocation peak of one case {} KB",
        peak.get() >> 10
    );
    // The mutations must mostly produce invalid files, or the campaign tests nothing.
    assert_eq!(refused + accepted, CASES);
    assert!(refused > CASES / 2, "{refused} of {CASES} refused");
    assert!(accepted > 0, "no mutant was valid");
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
