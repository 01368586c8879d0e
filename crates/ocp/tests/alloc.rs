//! The rk4 and exact steps allocate nothing (own file: the counting allocator is global to
//! this test binary; the pattern of crates/planners/tests/alloc.rs).

use std::alloc::{GlobalAlloc, Layout, System as SystemAlloc};
use std::cell::Cell;

use nalgebra::{SVector, Vector1, Vector2, Vector4};
use ocp::{
    CartPole, DampedOscillator, IntegratorKind, Pendulum, Propagator, RunningCost, System, Unicycle,
};

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { SystemAlloc.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { SystemAlloc.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { SystemAlloc.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by 1000 steps (the propagator is built before counting).
fn allocations_of_steps<const NX: usize, const NU: usize, S: System<NX, NU>>(
    system: S,
    kind: IntegratorKind,
    x0: SVector<f64, NX>,
    u: SVector<f64, NU>,
) -> u64 {
    let prop = Propagator::new(system, RunningCost::control_energy(), 0.01, kind).unwrap();
    let before = allocations();
    let (mut x, mut s) = (x0, 0.0);
    for _ in 0..1000 {
        (x, s) = prop.step(&x, s, &u).unwrap();
    }
    let n = allocations() - before;
    std::hint::black_box((x, s));
    n
}

#[test]
fn rk4_step_allocates_nothing() {
    for steps in [1, 4] {
        let kind = IntegratorKind::Rk4 { steps };
        let pendulum = Pendulum {
            g: 9.81,
            l: 1.0,
            b: 0.1,
        };
        let cart_pole = CartPole {
            cart_mass: 1.0,
            pole_mass: 0.1,
            pole_half_length: 0.5,
            g: 9.8,
        };
        assert_eq!(
            allocations_of_steps(pendulum, kind, Vector2::new(0.1, 0.0), Vector1::new(1.0)),
            0
        );
        assert_eq!(
            allocations_of_steps(
                cart_pole,
                kind,
                Vector4::new(0.0, 0.0, 3.0, 0.0),
                Vector1::new(2.0)
            ),
            0
        );
        assert_eq!(
            allocations_of_steps(
                Unicycle,
                kind,
                nalgebra::Vector3::zeros(),
                Vector2::new(1.0, 0.5)
            ),
            0
        );
    }
}

#[test]
fn exact_step_allocates_nothing_and_dopri5_does() {
    let d = DampedOscillator {
        omega: 1.0,
        zeta: 0.1,
    };
    let x0 = Vector2::new(0.5, 0.0);
    let u = Vector1::new(1.0);
    assert_eq!(allocations_of_steps(d, IntegratorKind::Exact, x0, u), 0);
    // The counter does see ode_solvers' per-step vectors (so the zeros above are meaningful).
    assert!(allocations_of_steps(d, IntegratorKind::default(), x0, u) > 1000);
}

/// An expression system, loaded from a problem file before counting.
fn expression_problem(system: &str, nx: usize) -> ocp::AnyProblem {
    let v = |x: f64| format!("[{}]", vec![x.to_string(); nx].join(", "));
    let text = format!(
        "{system}\n[problem]\nx0 = {}\ngoal = {}\ngoal_tol = 0.1\nstate_min = {}\n\
         state_max = {}\nu_min = [-3.0]\nu_max = [3.0]\ndt = 0.1\nt_max = 10.0\n\
         [integrator]\nkind = \"rk4\"\n",
        v(0.0),
        v(1.0),
        v(-5.0),
        v(5.0)
    );
    ocp::parse_problem(std::path::Path::new("alloc.toml"), &text)
        .unwrap_or_else(|e| panic!("{e}"))
        .problem
}

#[test]
fn rk4_step_of_expression_systems_allocates_nothing() {
    // A long expression (the cart-pole's x'' has more operands than exmex keeps on the
    // stack): the tape evaluates it without allocating.
    let pendulum = r#"[system]
kind = "expression"
states = ["theta", "omega"]
controls = ["u"]
parameters = { g = 9.81, l = 1.0, b = 0.1 }
dynamics = ["omega", "-g / l * sin(theta) - b * omega + u"]
"#;
    let cart_pole = r#"[system]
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
"#;
    for steps in [1, 4] {
        let kind = IntegratorKind::Rk4 { steps };
        let ocp::AnyProblem::Expression(ocp::ExpressionProblem::X2U1(p)) =
            expression_problem(pendulum, 2)
        else {
            panic!("not a 2 x 1 expression system")
        };
        assert_eq!(
            allocations_of_steps(p.system, kind, Vector2::new(0.1, 0.0), Vector1::new(1.0)),
            0
        );
        let ocp::AnyProblem::Expression(ocp::ExpressionProblem::X4U1(p)) =
            expression_problem(cart_pole, 4)
        else {
            panic!("not a 4 x 1 expression system")
        };
        assert!(p.system.model().max_operands() > ocp::expression::STACK_OPERANDS);
        assert_eq!(
            allocations_of_steps(
                p.system,
                kind,
                Vector4::new(0.0, 0.0, 3.0, 0.0),
                Vector1::new(2.0)
            ),
            0
        );
    }
}
