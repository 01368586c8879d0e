//! Expression systems (`kind = "expression"`): the same dynamics, Jacobians and linear form
//! as the built-in systems they restate, and every malformed file refused with the file,
//! the key, the expression and the column, never a panic.

use std::path::Path;

use nalgebra::{SVector, Vector1, Vector2, Vector4};
use ocp::{
    AnyProblem, CartPole, ExpressionProblem, IntegratorKind, Oscillator, Pendulum, Propagator,
    RunningCost, SpecErrorKind, System, parse_problem,
};
use proptest::prelude::*;

/// A problem file around a `[system]` table, with an `[integrator]` of `integrator`.
fn file(system: &str, nx: usize, nu: usize, integrator: &str) -> String {
    let v = |x: f64, n: usize| format!("[{}]", vec![x.to_string(); n].join(", "));
    format!(
        "{system}\n[problem]\nx0 = {x0}\ngoal = {goal}\ngoal_tol = 0.1\nstate_min = {lo}\n\
         state_max = {hi}\nu_min = {ulo}\nu_max = {uhi}\ndt = 0.1\nt_max = 10.0\n\
         [integrator]\nkind = \"{integrator}\"\n",
        x0 = v(0.0, nx),
        goal = v(1.0, nx),
        lo = v(-5.0, nx),
        hi = v(5.0, nx),
        ulo = v(-3.0, nu),
        uhi = v(3.0, nu),
    )
}

const OSCILLATOR: &str = r#"[system]
kind = "expression"
states = ["x1", "x2"]
controls = ["u"]
parameters = { omega = 1.0 }
dynamics = ["x2", "-omega^2 * x1 + u"]
"#;

const PENDULUM: &str = r#"[system]
kind = "expression"
states = ["theta", "omega"]
controls = ["u"]
parameters = { g = 9.81, l = 1.0, b = 0.1 }
dynamics = ["omega", "-g / l * sin(theta) - b * omega + u"]
angles = ["theta"]
"#;

/// The built-in cart-pole's equations (Florian 2007, uniform pole, theta = 0 upright).
const CART_POLE: &str = r#"[system]
kind = "expression"
states = ["x", "v", "theta", "omega"]
controls = ["f"]
parameters = { mc = 1.0, mp = 0.1, l = 0.5, g = 9.8 }
dynamics = [
  "v",
  "(f + mp * l * omega^2 * sin(theta)) / (mc + mp) - mp * l * cos(theta) / (mc + mp) * (g * sin(theta) - cos(theta) * (f + mp * l * omega^2 * sin(theta)) / (mc + mp)) / (l * (4/3 - mp * cos(theta)^2 / (mc + mp)))",
  "omega",
  "(g * sin(theta) - cos(theta) * (f + mp * l * omega^2 * sin(theta)) / (mc + mp)) / (l * (4/3 - mp * cos(theta)^2 / (mc + mp)))",
]
angles = ["theta"]
"#;

fn load(text: &str) -> AnyProblem {
    parse_problem(Path::new("expr.toml"), text)
        .unwrap_or_else(|e| panic!("{e}"))
        .problem
}

fn expression_2x1(text: &str) -> ocp::Problem<2, 1, ocp::ExpressionSystem<2, 1>> {
    match load(text) {
        AnyProblem::Expression(ExpressionProblem::X2U1(p)) => p,
        other => panic!("not a 2 x 1 expression problem: {other:?}"),
    }
}

fn points<const NX: usize, const NU: usize>(n: usize) -> Vec<(SVector<f64, NX>, SVector<f64, NU>)> {
    // A fixed low-discrepancy walk: no RNG needed.
    (0..n)
        .map(|k| {
            let t = k as f64 * 0.618_033_988_75;
            (
                SVector::from_fn(|i, _| 3.0 * ((i as f64 + 1.3) * t).sin()),
                SVector::from_fn(|i, _| 2.5 * ((i as f64 + 0.7) * t).cos()),
            )
        })
        .collect()
}

#[test]
fn expression_oscillator_is_linear_with_the_built_in_form() {
    let p = expression_2x1(&file(OSCILLATOR, 2, 1, "exact"));
    let lin = p.system.linear_form().expect("found linear");
    assert_eq!(Some(lin), Oscillator { omega: 1.0 }.linear_form());
    assert!(p.system.model().is_linear());
    assert_eq!(p.system.state_names(), ["x1", "x2"]);
    assert_eq!(p.system.angle_coordinates(), [false, false]);
    for (x, u) in points::<2, 1>(50) {
        assert_eq!(
            p.system.dynamics(&x, &u),
            Oscillator { omega: 1.0 }.dynamics(&x, &u)
        );
    }
    // A damped oscillator with a non-trivial parameter is linear too; an affine one is not.
    let damped = OSCILLATOR
        .replace("{ omega = 1.0 }", "{ omega = 2.0, zeta = 0.15 }")
        .replace("-omega^2 * x1 + u", "-2*zeta*omega*x2 - omega^2*x1 + 0.5*u");
    let lin = expression_2x1(&file(&damped, 2, 1, "exact"))
        .system
        .linear_form()
        .unwrap();
    assert_eq!(lin.a, nalgebra::Matrix2::new(0.0, 1.0, -4.0, -0.6));
    assert_eq!(lin.b, Vector2::new(0.0, 0.5));
    let affine = OSCILLATOR.replace("-omega^2 * x1 + u", "-omega^2 * x1 + u - 9.81");
    let e = parse_problem(Path::new("a.toml"), &file(&affine, 2, 1, "exact")).unwrap_err();
    assert_eq!(e.key, "integrator.kind", "{e}");
    assert!(e.reason.contains("not linear"), "{e}");
    assert!(
        expression_2x1(&file(&affine, 2, 1, "rk4"))
            .system
            .linear_form()
            .is_none()
    );
}

#[test]
fn expression_pendulum_matches_the_built_in_pendulum() {
    let p = expression_2x1(&file(PENDULUM, 2, 1, "rk4"));
    let builtin = Pendulum {
        g: 9.81,
        l: 1.0,
        b: 0.1,
    };
    assert!(p.system.linear_form().is_none());
    assert_eq!(p.system.angle_coordinates(), [true, false]);
    for (x, u) in points::<2, 1>(200) {
        let (f, g) = (p.system.dynamics(&x, &u), builtin.dynamics(&x, &u));
        assert!((f - g).norm() <= 1e-13 * (1.0 + g.norm()), "{f} vs {g}");
        let (a, b) = p.system.jacobians(&x, &u).unwrap();
        let (a0, b0) = builtin.jacobians(&x, &u).unwrap();
        assert!((a - a0).norm() <= 1e-13 * (1.0 + a0.norm()), "{a} vs {a0}");
        assert_eq!(b, b0);
    }
    // rk4 rollouts of 200 steps agree to 1e-9.
    let controls: Vec<Vector1<f64>> = (0..200)
        .map(|k| Vector1::new((k as f64 * 0.37).sin() * 2.0))
        .collect();
    let cost = RunningCost::control_energy();
    let kind = IntegratorKind::Rk4 { steps: 1 };
    let a = Propagator::new(p.system.clone(), cost, 0.05, kind).unwrap();
    let b = Propagator::new(builtin, cost, 0.05, kind).unwrap();
    let (ra, rb) = (
        a.rollout(&Vector2::new(0.3, 0.0), &controls).unwrap(),
        b.rollout(&Vector2::new(0.3, 0.0), &controls).unwrap(),
    );
    for ((xa, sa), (xb, sb)) in ra.iter().zip(&rb) {
        assert!((xa - xb).norm() < 1e-9, "{xa} vs {xb}");
        assert_eq!(sa, sb);
    }
}

#[test]
fn expression_cart_pole_matches_the_built_in_cart_pole() {
    let t = std::time::Instant::now();
    let AnyProblem::Expression(ExpressionProblem::X4U1(p)) = load(&file(CART_POLE, 4, 1, "rk4"))
    else {
        panic!("not a 4 x 1 expression problem")
    };
    eprintln!("cart-pole loaded in {:?}", t.elapsed());
    let builtin = CartPole {
        cart_mass: 1.0,
        pole_mass: 0.1,
        pole_half_length: 0.5,
        g: 9.8,
    };
    for (x, u) in points::<4, 1>(200) {
        let (f, g) = (p.system.dynamics(&x, &u), builtin.dynamics(&x, &u));
        assert!((f - g).norm() <= 1e-12 * (1.0 + g.norm()), "{f} vs {g}");
        let (a, b) = p.system.jacobians(&x, &u).unwrap();
        let (a0, b0) = builtin.jacobians(&x, &u).unwrap();
        assert!((a - a0).norm() <= 1e-11 * (1.0 + a0.norm()), "{a} vs {a0}");
        assert!((b - b0).norm() <= 1e-12 * (1.0 + b0.norm()), "{b} vs {b0}");
    }
    let x = Vector4::new(0.0, 0.0, 3.0, 0.0);
    eprintln!(
        "cart-pole: at most {} operands",
        p.system.model().max_operands()
    );
    assert_eq!(p.system.state_names(), ["x", "v", "theta", "omega"]);
    assert!(
        p.system
            .dynamics(&x, &Vector1::new(1.0))
            .iter()
            .all(|v| v.is_finite())
    );
}

// ----- refused files -----

fn refused(system: &str, nx: usize, nu: usize) -> ocp::SpecError {
    let e = parse_problem(Path::new("bad.toml"), &file(system, nx, nu, "rk4"))
        .expect_err("must be refused");
    assert!(e.to_string().starts_with("bad.toml: key `"), "{e}");
    e
}

fn assert_refused(system: &str, nx: usize, key: &str, parts: &[&str]) {
    let e = refused(system, nx, 1);
    assert_eq!(e.key, key, "{e}");
    for part in parts {
        assert!(e.reason.contains(part), "`{part}` missing from: {e}");
    }
}

#[test]
fn bad_expressions_name_the_key_the_expression_and_the_column() {
    let with = |dynamics: &str| OSCILLATOR.replace("\"-omega^2 * x1 + u\"", dynamics);
    assert_refused(
        &with("\"-omega^2 * x1 + uu\""),
        2,
        "system.dynamics[1]",
        &[
            "`-omega^2 * x1 + uu`",
            "column 17",
            "unknown symbol `uu`",
            "`x1`, `x2`, `u`",
            "`omega`",
        ],
    );
    assert_refused(
        &with("\"-omega^2 * (x1 + u\""),
        2,
        "system.dynamics[1]",
        &["column 12", "never closed"],
    );
    assert_refused(
        &with("\"x1 +\""),
        2,
        "system.dynamics[1]",
        &["column 5", "ends where"],
    );
    assert_refused(
        &with("\"2 x1\""),
        2,
        "system.dynamics[1]",
        &["column 3", "missing operator"],
    );
    assert_refused(
        &with("\"x1 % 2\""),
        2,
        "system.dynamics[1]",
        &["column 4", "unexpected character `%`"],
    );
    assert_refused(
        &with("\"abs(x1)\""),
        2,
        "system.dynamics[1]",
        &["unknown function `abs`", "sin"],
    );
    assert_refused(&with("\"\""), 2, "system.dynamics[1]", &["empty"]);
    assert_refused(
        &with("\"x1 / 0 * 0 + 1/0\""),
        2,
        "system.dynamics[1]",
        &["inf"],
    );
    // Counts and names.
    assert_refused(
        &OSCILLATOR.replace("dynamics = [\"x2\", ", "dynamics = ["),
        2,
        "system.dynamics",
        &["1 expression(s)", "2 states"],
    );
    assert_refused(
        &OSCILLATOR.replace("controls = [\"u\"]", "controls = [\"x1\"]"),
        2,
        "system.controls[0]",
        &["`x1` is already used by system.states[0]"],
    );
    assert_refused(
        &OSCILLATOR.replace("{ omega = 1.0 }", "{ omega = 1.0, u = 2.0 }"),
        2,
        "system.parameters.u",
        &["already used by system.controls[0]"],
    );
    assert_refused(
        &OSCILLATOR.replace("\"x1\", \"x2\"]", "\"x1\", \"sin\"]"),
        2,
        "system.states[1]",
        &["function name"],
    );
    assert_refused(
        &OSCILLATOR.replace("\"x1\", \"x2\"]", "\"x1\", \"x 2\"]"),
        2,
        "system.states[1]",
        &["not a name"],
    );
    assert_refused(
        &format!("{OSCILLATOR}angles = [\"x3\"]\n"),
        2,
        "system.angles[0]",
        &["`x3` is not a state"],
    );
    assert_refused(
        &OSCILLATOR.replace("{ omega = 1.0 }", "{ omega = nan }"),
        2,
        "system.parameters.omega",
        &["finite"],
    );
    assert_refused(
        &OSCILLATOR.replace("{ omega = 1.0 }", "{ omega = 1.0, mass = 2.0 }"),
        2,
        "system.parameters.mass",
        &["not used"],
    );
    let e = refused(
        &OSCILLATOR.replace("omega = 1.0 }", "omega = 1.0 }\nmass = 2.0"),
        2,
        1,
    );
    assert_eq!(e.kind, SpecErrorKind::Parse, "{e}");
    assert!(e.key.contains("mass"), "{e}");
}

#[test]
fn dimensions_outside_the_built_pairs_are_refused_with_the_list() {
    let five = r#"[system]
kind = "expression"
states = ["a", "b", "c", "d", "e"]
controls = ["u"]
dynamics = ["b", "c", "d", "e", "u"]
"#;
    let e = refused(five, 5, 1);
    assert_eq!(e.key, "system.states", "{e}");
    assert!(
        e.reason
            .contains("5 state(s) and 1 control(s) is not built"),
        "{e}"
    );
    assert!(
        e.reason.contains("(2, 1)") && e.reason.contains("(6, 2)"),
        "{e}"
    );
    let nine = format!(
        "[system]\nkind = \"expression\"\nstates = [{}]\ncontrols = [\"u\"]\ndynamics = [{}]\n",
        (0..9)
            .map(|i| format!("\"s{i}\""))
            .collect::<Vec<_>>()
            .join(", "),
        (0..9)
            .map(|_| "\"u\"".to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    let e = refused(&nine, 9, 1);
    assert!(e.reason.contains("1 to 8 states"), "{e}");
    // Every built pair loads.
    for &(nx, nu) in ocp::EXPRESSION_DIMS {
        let states: Vec<String> = (0..nx).map(|i| format!("\"s{i}\"")).collect();
        let controls: Vec<String> = (0..nu).map(|i| format!("\"u{i}\"")).collect();
        let dynamics: Vec<String> = (0..nx).map(|i| format!("\"u{} - s{i}\"", i % nu)).collect();
        let text = format!(
            "[system]\nkind = \"expression\"\nstates = [{}]\ncontrols = [{}]\ndynamics = [{}]\n",
            states.join(", "),
            controls.join(", "),
            dynamics.join(", ")
        );
        let p = parse_problem(Path::new("dims.toml"), &file(&text, nx, nu, "exact"))
            .unwrap_or_else(|e| panic!("({nx}, {nu}): {e}"));
        ocp::with_problem!(&p.problem, q => {
            assert!(q.system.linear_form().is_some());
            assert_eq!(q.system.state_names().len(), nx);
        });
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    /// Random text as a dynamics expression: a typed problem or an error at
    /// `system.dynamics[1]`, never a panic.
    #[test]
    fn random_expressions_never_panic(text in "[-+*/^() .,%0-9a-z_eE]{0,40}") {
        let system = OSCILLATOR.replace("\"-omega^2 * x1 + u\"", &format!("{text:?}"));
        match parse_problem(Path::new("fuzz.toml"), &file(&system, 2, 1, "rk4")) {
            Ok(def) => ocp::with_problem!(&def.problem, p => {
                let _ = p.system.dynamics(&p.x0, &SVector::from_element(0.5));
                let _ = p.system.jacobians(&p.x0, &SVector::from_element(0.5));
            }),
            Err(e) => prop_assert!(
                e.key == "system.dynamics[1]"
                    || e.key == "system.parameters.omega"
                    || e.kind == SpecErrorKind::Parse,
                "{e}"
            ),
        }
    }

    /// Random well-formed expressions: exmex's value agrees with the same formula computed
    /// in Rust, and its symbolic derivative with a central difference.
    #[test]
    fn random_formulas_evaluate_and_differentiate(
        c in prop::array::uniform4(-2.0f64..2.0),
        x1 in -1.0f64..1.0,
        x2 in -1.0f64..1.0,
        u in -1.0f64..1.0,
    ) {
        let text = format!(
            "{} * sin(x1 * {}) + x2^2 * {} - exp({} * u) * cos(x2) / (2 + x1^2) + 0 * omega",
            c[0], c[1], c[2], c[3]
        );
        let system = OSCILLATOR.replace("\"-omega^2 * x1 + u\"", &format!("{text:?}"));
        let p = expression_2x1(&file(&system, 2, 1, "rk4"));
        let f = |x1: f64, x2: f64, u: f64| {
            c[0] * (x1 * c[1]).sin() + x2.powi(2) * c[2] - (c[3] * u).exp() * x2.cos() / (2.0 + x1 * x1)
        };
        let got = p.system.dynamics(&Vector2::new(x1, x2), &Vector1::new(u))[1];
        prop_assert!((got - f(x1, x2, u)).abs() < 1e-12, "{got} vs {}", f(x1, x2, u));
        let (a, b) = p.system.jacobians(&Vector2::new(x1, x2), &Vector1::new(u)).unwrap();
        let h = 1e-6;
        let fd = [
            (f(x1 + h, x2, u) - f(x1 - h, x2, u)) / (2.0 * h),
            (f(x1, x2 + h, u) - f(x1, x2 - h, u)) / (2.0 * h),
            (f(x1, x2, u + h) - f(x1, x2, u - h)) / (2.0 * h),
        ];
        for (got, want) in [a[(1, 0)], a[(1, 1)], b[(1, 0)]].into_iter().zip(fd) {
            prop_assert!((got - want).abs() < 1e-6, "{got} vs {want}");
        }
    }
}

#[test]
fn shipped_expression_problem_files_load() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems");
    for (file, nx, nu, linear) in [
        ("double_integrator", 2, 1, true),
        ("cart_pole_kelly", 4, 1, false),
        ("planar_quadrotor", 6, 2, false),
    ] {
        let def =
            ocp::load_problem(&dir.join(format!("{file}.toml"))).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(def.problem.system_name(), "expression", "{file}");
        assert_eq!(def.problem.state_names().len(), nx, "{file}");
        ocp::with_problem!(&def.problem, p => {
            assert_eq!(p.control_box.min.len(), nu, "{file}");
            assert_eq!(p.system.linear_form().is_some(), linear, "{file}");
            assert!(p.system.jacobians(&p.x0, &p.control_box.max).is_some());
            assert!(p.propagator().is_ok(), "{file}");
            assert!(!p.goal_reached(&p.x0), "{file}");
        });
    }
}
