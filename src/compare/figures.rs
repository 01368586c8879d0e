//! The SVG figures of the report, drawn by the `plots` crate from the showcase and the rows.

use ocp::{Problem, System};
use plots::{
    Bounds, ControlSeries, ControlShape, ControlsPlot, Curve, Goal, PhasePlot, RatioGroup,
    RatioPlot,
};

use super::results::TrialRow;
use super::showcase::{PlannerRun, ShowcaseReferences};
use viz::Axes;

/// A planner's colour in every figure: its position among the problem file's planners
/// (`planners`, in file-key order) in [`plots::PALETTE`], so one planner keeps its colour
/// across figures whatever subset each shows.
pub fn planner_color(planners: &[&str], name: &str) -> Option<plots::Rgb> {
    planners
        .iter()
        .position(|p| *p == name)
        .map(|i| plots::PALETTE[i % plots::PALETTE.len()])
}

/// The paper's Fig. 2: tree, best path and references in the phase plane of `axes`.
pub fn phase_svg<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    axes: Axes,
    run: &PlannerRun<NX, NU>,
    refs: &ShowcaseReferences<NX, NU>,
) -> anyhow::Result<String> {
    let names = problem.system.state_names();
    let tree = &run.result.tree;
    let edges = tree
        .nodes()
        .iter()
        .filter_map(|n| n.parent().map(|p| axes.project_edge(&tree.node(p).x, &n.x)))
        .collect();
    let mut references = Vec::new();
    if let Some(p) = refs.pmp_ball.as_ref().filter(|p| p.status.is_solved()) {
        let xs: Vec<nalgebra::SVector<f64, 2>> = p.samples.iter().map(|s| s.x).collect();
        let pts = if NX == 2 {
            // The Pontryagin samples are of the 2-state oscillator family.
            viz::Axes::new(0, 1).with_wrap(axes.wrap).project_path(&xs)
        } else {
            Vec::new()
        };
        references.push(Curve {
            name: format!(
                "Pontryagin, goal ball (J* = {:.3})",
                p.cost.unwrap_or(f64::NAN)
            ),
            points: pts,
            markers: false,
            color: None,
        });
    }
    for r in refs.ball.iter().filter(|r| r.solved) {
        references.push(Curve {
            name: format!(
                "{}, goal ball (J* = {:.3})",
                r.label(),
                r.cost.unwrap_or(f64::NAN)
            ),
            points: axes.project_path(&r.states),
            markers: true,
            color: None,
        });
    }
    let best_path = run.result.best.as_ref().map(|b| Curve {
        name: format!(
            "tree path {} ({} steps, J = {:.3})",
            run.name, b.steps, b.cost
        ),
        points: axes.project_path(&b.states),
        markers: false,
        color: None,
    });
    let (box_min, box_max) =
        viz::problem::wrapped_box(axes, &problem.state_box.min, &problem.state_box.max);
    let wrapped = |k: usize| if axes.wrap[k] { " (wrapped)" } else { "" };
    let plot = PhasePlot {
        title: format!(
            "{}: {} tree ({} nodes), best path and references",
            problem.system.name(),
            run.name,
            tree.len()
        ),
        x_label: format!("{}{}", names[axes.x], wrapped(0)),
        y_label: format!("{}{}", names[axes.y], wrapped(1)),
        state_box: Some(Bounds {
            x_min: box_min[0],
            x_max: box_max[0],
            y_min: box_min[1],
            y_max: box_max[1],
        }),
        goal: Some(Goal {
            center: axes.project_f64(&problem.goal),
            radius: problem.goal_tol,
        }),
        start: Some(axes.project_f64(&tree.node(0).x)),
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
    for r in refs.ball.iter().filter(|r| r.solved) {
        series.push(ControlSeries {
            name: format!(
                "{}, goal ball (J* = {:.3})",
                r.label(),
                r.cost.unwrap_or(f64::NAN)
            ),
            ..steps(&r.controls.iter().map(|u| u[0]).collect::<Vec<_>>())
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

/// Push `(name, svg)` onto `svgs` when the figure was drawn; a figure with nothing to draw
/// (no successful trial, so no ratio or anytime point) is left out, and the report says so
/// through its file list, instead of failing the whole comparison.
pub fn push_drawn(
    svgs: &mut Vec<(String, String)>,
    name: String,
    svg: anyhow::Result<String>,
) -> anyhow::Result<()> {
    match svg {
        Ok(svg) => svgs.push((name, svg)),
        Err(e) if matches!(e.downcast_ref(), Some(plots::PlotError::NoData(_))) => {}
        Err(e) => return Err(e.context(format!("figure {name}"))),
    }
    Ok(())
}

/// Distribution of the gap ratios, one row per (experiment, planner); `best` picks the
/// best-horizon ratio instead of the own-horizon one.
pub fn ratios_svg(
    rows: &[TrialRow],
    groups: &[(String, String)],
    planners: &[&str],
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
            color: planner_color(planners, planner),
        })
        .collect::<Vec<RatioGroup>>();
    if groups.iter().all(|g| g.ratios.is_empty()) {
        // No trial succeeded (or none has a reference): no figure, see `push_drawn`.
        return Err(plots::PlotError::NoData("no trial has a ratio".into()).into());
    }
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

/// An anytime figure: one median curve with its 95% band per planner (coloured by
/// [`planner_color`] over `planners`).
pub fn anytime_svg(
    planners: &[&str],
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
            color: planner_color(planners, &c.planner),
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

#[cfg(test)]
mod tests {
    use super::planner_color;

    /// A planner's colour depends on its place in the file, not on the figure's subset.
    #[test]
    fn planner_colours_follow_the_file_order() {
        let all = ["ao-rrt", "paper", "sst"];
        assert_eq!(planner_color(&all, "sst"), Some(plots::PALETTE[2]));
        assert_eq!(planner_color(&all, "paper"), Some(plots::PALETTE[1]));
        assert_eq!(planner_color(&all, "other"), None);
        let many: Vec<String> = (0..12).map(|i| format!("p{i}")).collect();
        let names: Vec<&str> = many.iter().map(String::as_str).collect();
        assert_eq!(planner_color(&names, "p11"), Some(plots::PALETTE[1]));
    }
}
