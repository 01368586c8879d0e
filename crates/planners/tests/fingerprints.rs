//! Golden per-seed fingerprints of every planner of problems/oscillator.toml and
//! problems/oscillator_u2.toml: first and best cost, steps, iterations, tree nodes, the
//! counters, the improvement history and a hash of the whole tree, bit for bit.
//!
//! They were recorded before the planners were restructured (issue 11) and must not change
//! by accident: a change of results needs a reason in the commit and the closing note, and
//! a regenerated file (`UPDATE_FINGERPRINTS=1 cargo test -p planners --test fingerprints`).

use std::fmt::Write as _;
use std::path::Path;

use ocp::AnyProblem;
use planners::{NoObserver, PlanResult, PlannerEntry, Registry, trial_seed};

/// Iteration budget of a fingerprint run (the files' budgets reach 10^5).
const MAX_ITER: usize = 20_000;
/// Seeds per planner.
const SEEDS: u64 = 3;

fn tree_hash<const NX: usize, const NU: usize>(r: &PlanResult<NX, NU>) -> String {
    // FNV-1a over the bits of every node.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |v: u64| {
        for b in v.to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    for n in r.tree.nodes() {
        n.x.iter().for_each(|v| eat(v.to_bits()));
        eat(n.cost.to_bits());
        n.control.iter().for_each(|v| eat(v.to_bits()));
        eat(u64::from(n.parent));
        eat(u64::from(n.depth));
    }
    format!("{h:016x}")
}

fn fingerprint<const NX: usize, const NU: usize>(r: &PlanResult<NX, NU>) -> String {
    let mut s = String::new();
    let bits = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{:016x}", v.to_bits()));
    write!(
        s,
        "first {} {:?} {:?} best {} {:?} it {} nodes {} pruned {} oob {} int {} stop {:?} tree {}",
        bits(r.first.map(|f| f.cost)),
        r.first.map(|f| f.steps),
        r.first.map(|f| f.iteration),
        bits(r.best.as_ref().map(|b| b.cost)),
        r.best.as_ref().map(|b| b.steps),
        r.iterations,
        r.tree.len(),
        r.pruned,
        r.rejected_out_of_bounds,
        r.rejected_integration,
        r.stop_reason,
        tree_hash(r),
    )
    .unwrap();
    for h in &r.history {
        write!(
            s,
            " | {} {:016x} {} {}",
            h.iteration,
            h.cost.to_bits(),
            h.steps,
            h.connected_steps
        )
        .unwrap();
    }
    s
}

fn fingerprints_of(file: &str) -> Vec<String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../problems")
        .join(file);
    let def = ocp::load_problem(&path).unwrap_or_else(|e| panic!("{e}"));
    let AnyProblem::Oscillator(problem) = &def.problem else {
        panic!("{file} is not an oscillator problem")
    };
    let registry = Registry::shipped();
    let mut out = Vec::new();
    for (name, table) in &def.spec.planners {
        let mut entry = PlannerEntry::parse(table, problem.max_iter()).unwrap();
        entry.termination.max_iter = entry.termination.max_iter.min(MAX_ITER);
        let t = entry.termination;
        let planner = registry
            .build(&entry, &def.problem)
            .unwrap()
            .downcast::<2, 1>()
            .unwrap();
        for k in 0..SEEDS {
            let seed = trial_seed(1, k);
            let r = planner.plan_dyn(&problem.x0, seed, &t, &mut NoObserver);
            out.push(format!("{file} {name} seed {k}: {}", fingerprint(&r)));
        }
        // One start away from the origin.
        let x0 = nalgebra::Vector2::new(0.7, -0.9);
        let r = planner.plan_dyn(&x0, trial_seed(2, 0), &t, &mut NoObserver);
        out.push(format!(
            "{file} {name} start (0.7, -0.9): {}",
            fingerprint(&r)
        ));
    }
    out
}

#[test]
fn planners_reproduce_their_golden_fingerprints() {
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/fingerprints.txt");
    let mut now = fingerprints_of("oscillator.toml");
    now.extend(fingerprints_of("oscillator_u2.toml"));
    let text = now.join("\n") + "\n";
    if std::env::var_os("UPDATE_FINGERPRINTS").is_some() {
        std::fs::write(&golden, &text).unwrap();
        return;
    }
    let want = std::fs::read_to_string(&golden).unwrap();
    let mut diffs = Vec::new();
    for (a, b) in want.lines().zip(now.iter()) {
        if a != b {
            diffs.push(format!("golden: {a}\nnow:    {b}"));
        }
    }
    assert_eq!(want.lines().count(), now.len(), "fingerprint count changed");
    assert!(
        diffs.is_empty(),
        "{} fingerprints changed:\n{}",
        diffs.len(),
        diffs.join("\n")
    );
}
