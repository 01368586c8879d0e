//! The local trap: pushing the obstacle-free optimum out through the nearest faces ends in a
//! local optimum that the certified global optimum is never above, and strictly below on a
//! scene built so that the naive class is the dear one.

mod common;

use common::paper_problem;
use ocp::obstacles::{Obstacle, Obstacles, Shape};
use ocp::{Oscillator, Problem};
use reference::{
    GlobalSettings, GlobalStatus, LOCAL_TRAP_ROUNDS, Terminal, global_optimum,
    local_from_relaxation,
};

fn scene(min: [f64; 2], max: [f64; 2]) -> Problem<2, 1, Oscillator> {
    Problem {
        obstacles: Obstacles::new(
            vec![Obstacle {
                name: "box".into(),
                axes: [0, 1],
                shape: Shape::Box { min, max },
            }],
            4,
        ),
        ..paper_problem()
    }
}

/// A box across part of the obstacle-free optimum's path (x in [0.2, 0.8], v in [0.3, 0.6]):
/// pushed out through its nearest faces, that path ends in a local optimum 4.7% above the
/// certified one at N = 18 (measured 0.67880 against 0.64802).
#[test]
fn the_naive_class_is_a_trap_and_the_global_optimum_is_below_every_local_one() {
    let p = scene([0.2, 0.3], [0.8, 0.6]);
    let ball = Terminal::goal_ball(p.goal_tol);
    let settings = GlobalSettings::default();
    let mut reached = 0;
    for n in [12, 14, 16, 18, 20, 25, 30] {
        let g = global_optimum(&p, n, ball, None, &settings).unwrap();
        assert_eq!(g.status, GlobalStatus::Optimal, "N = {n}");
        let l = local_from_relaxation(&p, n, ball, LOCAL_TRAP_ROUNDS).unwrap();
        let (Some(j), Some(local)) = (g.cost, l.cost) else {
            continue;
        };
        reached += 1;
        assert_eq!(l.outcome, "collision_free");
        assert!(
            local >= j * (1.0 - 1e-6),
            "N = {n}: local {local} < global {j}"
        );
        assert!(local >= g.lower_bound, "N = {n}");
        assert!(local >= l.relaxation.unwrap() * (1.0 - 1e-9), "N = {n}");
        // The local optimum is a real path: collision-free at every checked instant.
        let prop = p.propagator().unwrap();
        let checker = p.collision_checker(&prop);
        assert!(
            (0..n).all(|k| !checker.step_collides(&l.states[k], &l.controls[k], &l.states[k + 1])),
            "N = {n}"
        );
        if n == 18 {
            assert!(local > j * 1.02, "N = 18: local {local} against global {j}");
        }
    }
    assert!(reached >= 6, "{reached}");
    // Where the obstacle-free optimum already clears the box, all three agree.
    let g = global_optimum(&p, 12, ball, None, &settings).unwrap();
    let l = local_from_relaxation(&p, 12, ball, LOCAL_TRAP_ROUNDS).unwrap();
    assert_eq!(l.rounds, 0);
    assert!((l.cost.unwrap() - g.cost.unwrap()).abs() <= 1e-6 * g.cost.unwrap());
}
