//! A seeded sweep over random oscillator transfers with bounded control: the Pontryagin
//! reference (closed form or shooting) against the QP at a small dt. The discrete problem is
//! a restriction of the continuous one, so J*_PMP <= J*_QP always, a QP solution proves the
//! transfer feasible, and a PMP infeasibility certificate must be matched by the QP.

mod common;

use common::oscillator;
use rand::{Rng, SeedableRng};
use reference::{PmpMethod, QpOptions, Status, Terminal, solve_pmp, solve_qp};

#[test]
fn pontryagin_and_qp_agree_on_random_transfers() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let dt = 0.005;
    let (mut agreed, mut shooting, mut infeasible, mut boundary) = (0, 0, 0, 0);
    for case in 0..40 {
        let omega = [0.0, 0.5, 1.0, 2.0][case % 4];
        let x0 = [rng.random_range(-1.5..1.5), rng.random_range(-1.5..1.5)];
        let goal = [rng.random_range(-1.5..1.5), rng.random_range(-1.5..1.5)];
        let t = dt * rng.random_range(200..800) as f64;
        let u_max = rng.random_range(0.3..3.0);
        let terminal = if case % 3 == 0 {
            Terminal::Ball { tol: 0.1 }
        } else {
            Terminal::Exact
        };
        let p = oscillator(omega, x0, goal, u_max, dt);
        let n = (t / dt).round() as usize;
        let pmp = solve_pmp(&p, t, terminal).unwrap();
        let qp = solve_qp(&p, n, terminal, QpOptions { state_box: false }).unwrap();
        let tag = format!(
            "case {case}: w {omega} x0 {x0:?} goal {goal:?} T {t} |u| <= {u_max:.3} {terminal:?}"
        );
        assert!(
            pmp.status == Status::Solved || pmp.status == Status::Infeasible,
            "{tag}: PMP {:?}",
            pmp.status
        );
        match (pmp.status, qp.status) {
            (Status::Solved, Status::Solved) => {
                let (jp, jq) = (pmp.cost.unwrap(), qp.cost.unwrap());
                assert!(
                    jp <= jq + 1e-8 * jq.max(1.0),
                    "{tag}: J_PMP {jp} > J_QP {jq}"
                );
                assert!(
                    jq - jp <= 1e-3 * jp.max(1e-3),
                    "{tag}: J_PMP {jp}, J_QP {jq}"
                );
                agreed += 1;
                if pmp.method == PmpMethod::Shooting {
                    shooting += 1;
                }
            }
            (Status::Infeasible, s) => {
                assert!(s.is_infeasible(), "{tag}: PMP infeasible, QP {s:?}");
                infeasible += 1;
            }
            (Status::Solved, s) if s.is_infeasible() => {
                // Feasible in continuous time but not with piecewise-constant controls: possible
                // only at the edge of the reachable set, so it must be rare.
                println!("{tag}: PMP solved (J {:?}), QP {s:?}", pmp.cost);
                boundary += 1;
            }
            (a, b) => panic!("{tag}: PMP {a:?}, QP {b:?}"),
        }
    }
    println!(
        "{agreed} agreed ({shooting} by shooting), {infeasible} infeasible for both, {boundary} at the reachable set's edge"
    );
    assert!(boundary <= 1);
    assert!(
        shooting >= 5 && infeasible >= 3,
        "the sweep must exercise shooting and infeasibility"
    );
}
