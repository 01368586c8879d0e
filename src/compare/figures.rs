//! The SVG figures of the report, drawn by the `plots` crate from the showcase and the rows.

use ocp::{Problem, System};
use plots::{
    Bounds, ControlSeries, ControlShape, ControlsPlot, Curve, Goal, PhasePlot, RatioGroup,
    RatioPlot,
};

use super::results::TrialRow;
use super::showcase::{PlannerRun, ShowcaseReferences};

/// Phase-plane coordinates shown (the first two states).
pub const PLANE: [usize; 2] = [0, 1];

fn pt<const NX: usize>(x: &nalgebra::SVector<f64, NX>) -> [f64; 2] {
    [x[PLANE[0]], x[PLANE[1]]]
}

/// The paper's Fig. 2: tree, best path and references in the phase plane.
pub fn phase_svg<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    run: &PlannerRun<NX, NU>,
    refs: &ShowcaseReferences<NX, NU>,
) -> anyhow::Result<String> {
    let names = problem.system.state_names();
    let tree = &run.result.tree;
    let edges = tree
        .nodes()
        .iter()
        .filter_map(|n| n.parent().map(|p| [pt(&tree.node(p).x), pt(&n.x)]))
        .collect();
    let mut references = Vec::new();
    if let Some(p) = refs.pmp_ball.as_ref().filter(|p| p.status.is_solved()) {
        references.push(Curve {
            name: format!(
                "Pontryagin, goal ball (J* = {:.3})",
                p.cost.unwrap_or(f64::NAN)
            ),
            points: p.samples.iter().map(|s| [s.x[0], s.x[1]]).collect(),
            markers: false,
            color: None,
        });
    }
    if let Some(q) = refs.qp_ball.as_ref().filter(|q| q.status.is_solved()) {
        references.push(Curve {
            name: format!("QP, goal ball (J* = {:.3})", q.cost.unwrap_or(f64::NAN)),
            points: q.states.iter().map(pt).collect(),
            markers: true,
            color: None,
        });
    }
    let best_path = run.result.best.as_ref().map(|b| Curve {
        name: format!(
            "tree path {} ({} steps, J = {:.3})",
            run.name, b.steps, b.cost
        ),
        points: b.states.iter().map(pt).collect(),
        markers: false,
        color: None,
    });
    let plot = PhasePlot {
        title: format!(
            "{}: {} tree ({} nodes), best path and references",
            problem.system.name(),
            run.name,
            tree.len()
        ),
        x_label: names[PLANE[0]].to_string(),
        y_label: names[PLANE[1]].to_string(),
        state_box: Some(Bounds {
            x_min: problem.state_box.min[PLANE[0]],
            x_max: problem.state_box.max[PLANE[0]],
            y_min: problem.state_box.min[PLANE[1]],
            y_max: problem.state_box.max[PLANE[1]],
        }),
        goal: Some(Goal {
            center: pt(&problem.goal),
            radius: problem.goal_tol,
        }),
        start: Some(pt(&tree.node(0).x)),
        edges,
        best_path,
        references,
        ..PhasePlot::default()
    };
    Ok(plots::phase_portrait(&plot)?)
}

/// u(t) of the tree paths, Pontryagin and the QP.
pub fn controls_svg<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    runs: &[PlannerRun<NX, NU>],
    refs: &ShowcaseReferences<NX, NU>,
) -> anyhow::Result<String> {
    let dt = problem.dt;
    let steps = |u: &[f64]| ControlSeries {
        times: (0..=u.len()).map(|k| k as f64 * dt).collect(),
        values: u.to_vec(),
        shape: ControlShape::Steps,
        ..ControlSeries::default()
    };
    let mut series = Vec::new();
    for run in runs {
        if let Some(b) = &run.result.best {
            series.push(ControlSeries {
                name: format!("tree {} (J = {:.3})", run.name, b.cost),
                ..steps(&b.controls.iter().map(|u| u[0]).collect::<Vec<_>>())
            });
        }
    }
    if let Some(p) = refs.pmp_ball.as_ref().filter(|p| p.status.is_solved()) {
        series.push(ControlSeries {
            name: format!(
                "Pontryagin, goal ball (J* = {:.3})",
                p.cost.unwrap_or(f64::NAN)
            ),
            times: p.samples.iter().map(|s| s.t).collect(),
            values: p.samples.iter().map(|s| s.u).collect(),
            shape: ControlShape::Smooth,
            color: None,
        });
    }
    if let Some(q) = refs.qp_ball.as_ref().filter(|q| q.status.is_solved()) {
        series.push(ControlSeries {
            name: format!("QP, goal ball (J* = {:.3})", q.cost.unwrap_or(f64::NAN)),
            ..steps(&q.controls.iter().map(|u| u[0]).collect::<Vec<_>>())
        });
    }
    let plot = ControlsPlot {
        title: if NU == 1 {
            "controls u(t)".to_string()
        } else {
            format!("controls u(t): the first of {NU} inputs")
        },
        series,
        bounds: Some([problem.control_box.min[0], problem.control_box.max[0]]),
        ..ControlsPlot::default()
    };
    Ok(plots::controls_plot(&plot)?)
}

/// Distribution of the gap ratios, one row per (experiment, planner); `best` picks the
/// best-horizon ratio instead of the own-horizon one.
pub fn ratios_svg(
    rows: &[TrialRow],
    groups: &[(String, String)],
    best: bool,
) -> anyhow::Result<String> {
    let groups = groups
        .iter()
        .map(|(exp, planner)| RatioGroup {
            name: format!("{exp} / {planner}"),
            ratios: rows
                .iter()
                .filter(|r| &r.record.experiment == exp && &r.record.planner == planner)
                .filter_map(|r| if best { r.ratio_best } else { r.ratio_own })
                .collect(),
            color: None,
        })
        .collect();
    let plot = RatioPlot {
        title: if best {
            "J_tree / J*_QP at the best horizon N* <= max_iter".into()
        } else {
            "J_tree / J*_QP(N) at each path's own N steps".into()
        },
        groups,
        log_x: true,
        ..RatioPlot::default()
    };
    Ok(plots::ratio_distribution(&plot)?)
}

/// An anytime figure: one median curve with its 95% band per planner.
pub fn anytime_svg(
    title: &str,
    x_label: &str,
    y_label: &str,
    curves: &[super::anytime::Curve],
    reference: Option<(String, f64)>,
    log_y: bool,
) -> anyhow::Result<String> {
    let series = curves
        .iter()
        .map(|c| plots::AnytimeSeries {
            name: c.planner.clone(),
            iterations: c.x.clone(),
            median: c.median.clone(),
            lower: c.lower.clone(),
            upper: c.upper.clone(),
            color: None,
        })
        .collect();
    Ok(plots::anytime_curves(&plots::AnytimePlot {
        title: title.to_string(),
        x_label: x_label.to_string(),
        y_label: y_label.to_string(),
        series,
        reference,
        log_x: true,
        log_y,
        ..Default::default()
    })?)
}
