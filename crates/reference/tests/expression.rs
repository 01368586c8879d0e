//! References on expression systems: the QP of an expression oscillator is the built-in
//! oscillator's, the double integrator's QP converges to the closed form 6/T^3, and SCP on an
//! expression pendulum finds the built-in pendulum's optimum.

use std::path::{Path, PathBuf};

use ocp::{AnyProblem, ExpressionProblem, Problem, System};
use reference::{QpOptions, ScpOptions, Status, Terminal, WarmStart, solve_qp, solve_scp};

fn problems() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../problems")
}

/// `file` with its `[system]` table replaced by `system`.
fn with_system(file: &str, system: &str) -> AnyProblem {
    let text = std::fs::read_to_string(problems().join(file)).unwrap();
    let start = text.find("[system]").unwrap();
    let end = start + text[start..].find("\n[problem]").unwrap();
    let text = format!("{}{system}{}", &text[..start], &text[end..]);
    ocp::parse_problem(Path::new(file), &text)
        .unwrap_or_else(|e| panic!("{e}"))
        .problem
}

fn expression_2x1(any: AnyProblem) -> Problem<2, 1, ocp::ExpressionSystem<2, 1>> {
    match any {
        AnyProblem::Expression(ExpressionProblem::X2U1(p)) => p,
        other => panic!("not a 2 x 1 expression problem: {:?}", other.system_name()),
    }
}

#[test]
fn expression_oscillator_has_the_built_in_qp_optimum() {
    let def = ocp::load_problem(&problems().join("oscillator.toml")).unwrap();
    let AnyProblem::Oscillator(builtin) = def.problem else {
        panic!("oscillator.toml is not an oscillator")
    };
    let expr = expression_2x1(with_system(
        "oscillator.toml",
        "[system]\nkind = \"expression\"\nstates = [\"x1\", \"x2\"]\ncontrols = [\"u\"]\n\
         parameters = { omega = 1.0 }\ndynamics = [\"x2\", \"-omega^2 * x1 + u\"]\n",
    ));
    for n in [18, 25, 60] {
        for terminal in [Terminal::Exact, Terminal::goal_ball(builtin.goal_tol)] {
            let a = solve_qp(&builtin, n, terminal, QpOptions::default()).unwrap();
            let b = solve_qp(&expr, n, terminal, QpOptions::default()).unwrap();
            assert_eq!(a.status, Status::Solved);
            assert_eq!(b.status, Status::Solved);
            let (ja, jb) = (a.cost.unwrap(), b.cost.unwrap());
            assert!((ja - jb).abs() <= 1e-12 * ja, "N = {n}: {ja} vs {jb}");
        }
    }
}

#[test]
fn double_integrator_qp_converges_to_six_over_t_cubed() {
    let def = ocp::load_problem(&problems().join("double_integrator.toml")).unwrap();
    let p = expression_2x1(def.problem);
    assert!(p.system.linear_form().is_some(), "x'' = u is found linear");
    let free = QpOptions { state_box: false };
    // T = 2 s at dt = 0.1, 0.05, 0.025: piecewise-constant controls cost more than the
    // continuous optimum by O(dt^2) (the discrete optimum is 6/T^3 N^2 / (N^2 - 1)).
    let t = 2.0;
    let closed = 6.0 / (t * t * t);
    let mut previous_excess = f64::INFINITY;
    for n in [20, 40, 80] {
        let q = Problem {
            dt: t / n as f64,
            ..p.clone()
        };
        let sol = solve_qp(&q, n, Terminal::Exact, free).unwrap();
        assert_eq!(sol.status, Status::Solved);
        let j = sol.cost.unwrap();
        let excess = j / closed - 1.0;
        let n2 = (n * n) as f64;
        println!("N = {n}: J_QP = {j:.12}, 6/T^3 = {closed}, excess {excess:.3e}");
        assert!(
            excess > 0.0,
            "piecewise-constant controls cannot beat the continuous optimum"
        );
        assert!(
            (excess - 1.0 / (n2 - 1.0)).abs() < 1e-7,
            "N = {n}: excess {excess}"
        );
        assert!(excess < previous_excess / 3.5, "O(dt^2) convergence");
        previous_excess = excess;
    }
}

#[test]
fn expression_pendulum_has_the_built_in_scp_optimum() {
    let def = ocp::load_problem(&problems().join("pendulum.toml")).unwrap();
    let AnyProblem::Pendulum(builtin) = def.problem else {
        panic!("pendulum.toml is not a pendulum")
    };
    let expr = expression_2x1(with_system(
        "pendulum.toml",
        "[system]\nkind = \"expression\"\nstates = [\"theta\", \"omega\"]\ncontrols = [\"u\"]\n\
         parameters = { g = 9.81, l = 1.0, b = 0.1 }\n\
         dynamics = [\"omega\", \"-g / l * sin(theta) - b * omega + u\"]\nangles = [\"theta\"]\n",
    ));
    assert!(expr.system.linear_form().is_none());
    let options = ScpOptions {
        max_iterations: 300,
        ..ScpOptions::default()
    };
    let n = 120;
    let ball = Terminal::goal_ball(builtin.goal_tol);
    let a = solve_scp(&builtin, n, ball, &WarmStart::Naive, &options).unwrap();
    let b = solve_scp(&expr, n, ball, &WarmStart::Naive, &options).unwrap();
    println!(
        "built-in: {} J = {:.12} ({} iterations); expression: {} J = {:.12} ({} iterations)",
        a.status, a.cost, a.iterations, b.status, b.cost, b.iterations
    );
    assert_eq!(a.status, Status::Solved);
    assert_eq!(b.status, a.status);
    assert!(
        (a.cost - b.cost).abs() <= 1e-9 * a.cost,
        "{} vs {}",
        a.cost,
        b.cost
    );
    for (xa, xb) in a.states.iter().zip(&b.states) {
        assert!((xa - xb).norm() <= 1e-9, "{xa} vs {xb}");
    }
}
