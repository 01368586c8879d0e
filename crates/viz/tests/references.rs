//! The reference adapters log the solvers' own trajectories and controls.

mod common;

use std::path::Path;

use common::{read, scratch_dir};
use ocp::AnyProblem;
use reference::{Terminal, solve_pmp, solve_qp};
use viz::control_plane::strip_of;
use viz::series::{Interpolation, zoh_samples};
use viz::{Axes, ComparisonRecording, paths, references};

#[test]
fn qp_and_pontryagin_solutions_become_trajectories_and_controls() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems/oscillator.toml");
    let AnyProblem::Oscillator(problem) = ocp::load_problem(&file).expect("problem").problem else {
        panic!("problems/oscillator.toml is not an oscillator problem")
    };
    let ball = Terminal::goal_ball(problem.goal_tol);
    let n = 18;
    let qp = solve_qp(&problem, n, ball, Default::default()).expect("qp");
    let pmp = solve_pmp(&problem, n as f64 * problem.dt, ball).expect("pmp");
    assert!(
        qp.cost.is_some() && pmp.cost.is_some(),
        "both solve the paper's case"
    );

    let dir = scratch_dir("references");
    let target = dir.join("osc.rrd");
    let rec = ComparisonRecording::create("rrt-control", &target).expect("create");
    assert!(references::log_qp(rec.stream(), "qp", &qp, Axes::default()).expect("log qp"));
    assert!(references::log_pmp(rec.stream(), "pontryagin", &pmp, Axes::default()).expect("pmp"));
    rec.finish().expect("finish");
    let rrd = read(&target);

    let strip = |e: &str| {
        rrd.rows_of(e)
            .find(|r| !r.strips.is_empty())
            .expect(e)
            .strips[0]
            .clone()
    };
    // Each carries its label on a point of its own, a vertex of the path, at its own
    // fraction of the way along (1/6 for the first labelled, 2/6 for the second).
    for (k, (e, solver)) in [
        ("/phase/reference/qp", "qp"),
        ("/phase/reference/pontryagin", "pontryagin"),
    ]
    .into_iter()
    .enumerate()
    {
        let tag = rrd.rows_of(e).find(|r| !r.points.is_empty()).expect(e);
        assert_eq!(tag.point_labels, [solver]);
        let path = strip(e);
        let at = viz::labels::anchor(&path, viz::labels::fraction_of(k)).expect("a vertex");
        assert_eq!(tag.points, [at], "{e}");
    }
    let qp_strip = strip("/phase/reference/qp");
    assert_eq!(qp_strip.len(), n + 1, "x_0 .. x_N");
    let last = qp.states[n];
    assert_eq!(qp_strip[n], [last[0] as f32, last[1] as f32]);
    assert_eq!(
        strip("/phase/reference/pontryagin").len(),
        pmp.samples.len()
    );

    let controls = |e: &str| -> Vec<(i64, f64)> {
        rrd.rows_of(e)
            .filter(|r| !r.is_static)
            .map(|r| (r.times[paths::TIME], r.scalars[0]))
            .collect()
    };
    let qp_u = controls("/control/qp");
    assert_eq!(qp_u.len(), n + 1, "N steps plus the held last value");
    assert_eq!(qp_u[3].1, qp.controls[3][0]);
    let pmp_u = controls("/control/pontryagin");
    assert_eq!(pmp_u.len(), pmp.samples.len());
    let horizon_ns = (pmp.horizon * 1e9).round() as i64;
    assert_eq!(pmp_u.last().map(|s| s.0), Some(horizon_ns));

    // The static u(t) strips: Pontryagin's samples as they are, the QP's as a staircase.
    let plane = |e: &str| rrd.strips_at(e, paths::ITERATION, 0).concat();
    let pmp_strip = plane("/controls_plane/pontryagin");
    assert_eq!(pmp_strip.len(), pmp.samples.len());
    let s = &pmp.samples[pmp.samples.len() / 2];
    assert_eq!(
        pmp_strip[pmp.samples.len() / 2],
        [s.t as f32, s.u[0] as f32]
    );
    let u: Vec<f64> = qp.controls.iter().map(|c| c[0]).collect();
    assert_eq!(
        plane("/controls_plane/qp"),
        strip_of(&zoh_samples(qp.dt, &u), Interpolation::StepAfter)
    );
    // Every QP step is drawn: one point per step start, a riser wherever u changes.
    let risers = u.windows(2).filter(|w| w[0] != w[1]).count();
    assert_eq!(plane("/controls_plane/qp").len(), n + 1 + risers);
}
