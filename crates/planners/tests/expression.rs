//! Planners on expression systems: an expression oscillator gives every planner of
//! problems/oscillator.toml the built-in oscillator's results bit for bit (the same linear
//! form, so the same ZOH steps, goal connection and heuristic), and an expression pendulum
//! with rk4 gives the built-in pendulum's tree to 1e-9.

use std::path::{Path, PathBuf};

use ocp::{AnyProblem, ExpressionProblem};
use planners::{NoObserver, PlanResult, PlannerEntry, Registry, Termination, trial_seed};

fn problems() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems")
}

/// `file` as shipped, and with its `[system]` table replaced by `system`.
fn builtin_and_expression(file: &str, system: &str) -> (ocp::ProblemDefinition, AnyProblem) {
    let text = std::fs::read_to_string(problems().join(file)).unwrap();
    let start = text.find("[system]").unwrap();
    let end = start + text[start..].find("\n[problem]").unwrap();
    let replaced = format!("{}{system}{}", &text[..start], &text[end..]);
    let def = ocp::parse_problem(Path::new(file), &text).unwrap();
    let expr = ocp::parse_problem(Path::new(file), &replaced)
        .unwrap_or_else(|e| panic!("{e}"))
        .problem;
    assert!(matches!(
        expr,
        AnyProblem::Expression(ExpressionProblem::X2U1(_))
    ));
    (def, expr)
}

fn run(
    registry: &Registry,
    entry: &PlannerEntry,
    problem: &AnyProblem,
    x0: &nalgebra::Vector2<f64>,
    seed: u64,
) -> PlanResult<2, 1> {
    let planner = registry
        .build(entry, problem)
        .unwrap()
        .downcast::<2, 1>()
        .unwrap();
    planner.plan_dyn(x0, seed, &entry.termination, &mut NoObserver)
}

#[test]
fn expression_oscillator_reproduces_every_planner_bit_for_bit() {
    let (def, expr) = builtin_and_expression(
        "oscillator.toml",
        "[system]\nkind = \"expression\"\nstates = [\"x1\", \"x2\"]\ncontrols = [\"u\"]\n\
         parameters = { omega = 1.0 }\ndynamics = [\"x2\", \"-omega^2 * x1 + u\"]\n",
    );
    let AnyProblem::Oscillator(p) = &def.problem else {
        panic!("not an oscillator")
    };
    let registry = Registry::shipped();
    for (name, table) in &def.spec.planners {
        let mut entry = PlannerEntry::parse(table, p.max_iter()).unwrap();
        entry.termination.max_iter = entry.termination.max_iter.min(3000);
        for k in 0..2 {
            let seed = trial_seed(1, k);
            let a = run(&registry, &entry, &def.problem, &p.x0, seed);
            let b = run(&registry, &entry, &expr, &p.x0, seed);
            assert_eq!(a.iterations, b.iterations, "{name}");
            assert_eq!(a.tree.len(), b.tree.len(), "{name}");
            assert_eq!(
                a.best.as_ref().map(|s| s.cost.to_bits()),
                b.best.as_ref().map(|s| s.cost.to_bits()),
                "{name} seed {k}"
            );
            for (na, nb) in a.tree.nodes().iter().zip(b.tree.nodes()) {
                assert_eq!(na.x, nb.x, "{name} seed {k}");
                assert_eq!(na.cost.to_bits(), nb.cost.to_bits(), "{name} seed {k}");
            }
        }
    }
}

#[test]
fn expression_pendulum_reproduces_the_built_in_pendulum_tree() {
    let (def, expr) = builtin_and_expression(
        "pendulum.toml",
        "[system]\nkind = \"expression\"\nstates = [\"theta\", \"omega\"]\ncontrols = [\"u\"]\n\
         parameters = { g = 9.81, l = 1.0, b = 0.1 }\n\
         dynamics = [\"omega\", \"-g / l * sin(theta) - b * omega + u\"]\nangles = [\"theta\"]\n",
    );
    let AnyProblem::Pendulum(p) = &def.problem else {
        panic!("not a pendulum")
    };
    let registry = Registry::shipped();
    let mut entry = PlannerEntry::parse(&def.spec.planners["paper"], p.max_iter()).unwrap();
    entry.termination = Termination {
        max_iter: 20_000,
        ..entry.termination
    };
    let seed = trial_seed(1, 0);
    let a = run(&registry, &entry, &def.problem, &p.x0, seed);
    let b = run(&registry, &entry, &expr, &p.x0, seed);
    assert_eq!(a.tree.len(), b.tree.len());
    assert!(a.tree.len() > 1000);
    let worst = a
        .tree
        .nodes()
        .iter()
        .zip(b.tree.nodes())
        .map(|(na, nb)| {
            assert_eq!(na.parent, nb.parent);
            (na.x - nb.x).norm().max((na.cost - nb.cost).abs())
        })
        .fold(0.0, f64::max);
    println!(
        "pendulum: {} nodes, worst difference {worst:.1e}",
        a.tree.len()
    );
    assert!(worst <= 1e-9, "{worst}");
    assert_eq!(a.best.map(|s| s.steps), b.best.map(|s| s.steps));
}
