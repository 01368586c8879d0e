//! Writes a full comparison recording of the paper's oscillator: tree growth of one
//! `paper` run, its best path and controls, the QP and Pontryagin references at the best
//! path's horizon, cost and gap. `cargo run -p viz --example oscillator_recording [OUT.rrd]`
//! then `rerun OUT.rrd`.

use std::path::{Path, PathBuf};

use planners::{PaperPlanner, PlannerSettings, Termination};
use reference::{Terminal, solve_pmp, solve_qp};
use viz::{Axes, ComparisonRecording, TreeRecorder, problem::scene_of, references, scene};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out: PathBuf = std::env::args()
        .nth(1)
        .map_or_else(|| "oscillator.rrd".into(), PathBuf::from);
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems/oscillator.toml");
    let def = ocp::load_problem(&file)?;
    let ocp::AnyProblem::Oscillator(problem) = &def.problem else {
        return Err("problems/oscillator.toml is not an oscillator problem".into());
    };
    let ball = Terminal::goal_ball(problem.goal_tol);

    let rec = ComparisonRecording::create("rrt-control", &out)?;
    let s = rec.stream();
    scene::log_scene(s, &scene_of(problem, Axes::default()))?;

    // The paper's planner (p = 0.5, k-d tree) for all max_iter iterations.
    let planner = PaperPlanner::new(problem, &PlannerSettings::default())?;
    let termination = Termination::iterations(problem.max_iter());
    let qp_cost = |steps: usize| {
        solve_qp(problem, steps, ball, Default::default())
            .ok()?
            .cost
    };
    let mut recorder = TreeRecorder::new(s, "paper", termination.max_iter)
        .with_dt(problem.dt)
        .with_reference_cost(qp_cost);
    let result = planner.plan(1, &termination, &mut recorder);
    let summary = recorder.finish()?;

    let mut text = format!(
        "# {}\n\n{} iterations, {} nodes, {} edge batches, {} improvements.\n",
        def.name,
        result.iterations,
        result.tree.len(),
        summary.batches,
        summary.improvements
    );
    if let Some(best) = &result.best {
        let qp = solve_qp(problem, best.steps, ball, Default::default())?;
        references::log_qp(s, "qp", &qp, Axes::default())?;
        let pmp = solve_pmp(problem, best.duration(problem.dt), ball)?;
        references::log_pmp(s, "pontryagin", &pmp, Axes::default())?;
        text += &format!(
            "\n| solver | J |\n|---|---|\n| paper ({} steps) | {:.4} |\n| qp | {} |\n| pontryagin | {} |\n",
            best.steps,
            best.cost,
            qp.cost.map_or("-".into(), |c| format!("{c:.4}")),
            pmp.cost.map_or("-".into(), |c| format!("{c:.4}")),
        );
    }
    scene::log_summary(s, &text)?;
    let path = rec.finish()?;
    println!("{text}\nwrote {}", path.display());
    Ok(())
}
