//! The showcase figures of the report (phase plane and controls), drawn by the `plots` crate.
//!
//! What every figure of every report keeps: one colour per planner name
//! ([`plots::planner_color`]); a polished planner drawn polished (solid) with its raw path
//! dashed; each planner's path beside the optimum at its own N (or, when it is polished, with
//! its ratio to it), never beside another planner's reference; "SCP" where the reference is
//! SCP. The ratio, anytime and summary figures are in `summary_figures`.

use nalgebra::SVector;
use ocp::{Problem, System};
use plots::{Bounds, ControlSeries, ControlShape, ControlsPlot, Curve, Goal, PhasePlot};
use reference::Terminal;

use super::local_ref::{self, DiscreteRef, ReferenceKind};
use super::showcase::{PlannerRun, ShowcaseReferences};
use crate::roster::RosterEntry;
use viz::Axes;

/// Colour of the continuous-time (Pontryagin) reference.
const PONTRYAGIN_COLOR: plots::Rgb = [90, 90, 90];
/// Figure size of the phase plane and the controls (wide enough for the legend's labels).
const PHASE_SIZE: (u32, u32) = (1150, 700);
/// See [`PHASE_SIZE`].
const CONTROLS_SIZE: (u32, u32) = (1150, 480);

/// A polished path: the polished controls re-simulated with the problem's propagator.
pub struct PolishedPath<const NX: usize, const NU: usize> {
    /// x_0..x_N.
    pub states: Vec<SVector<f64, NX>>,
    /// u_0..u_{N-1}.
    pub controls: Vec<SVector<f64, NU>>,
    /// Its cost.
    pub cost: f64,
}

/// One planner's showcase path as the figures draw it.
pub struct FigurePath<const NX: usize, const NU: usize> {
    /// Planner name.
    pub planner: String,
    /// Steps N of the raw best path.
    pub steps: usize,
    /// The raw best path's states.
    pub states: Vec<SVector<f64, NX>>,
    /// Its controls.
    pub controls: Vec<SVector<f64, NU>>,
    /// Its cost.
    pub cost: f64,
    /// The polished path, for a planner with `polish = true` whose polish was accepted.
    pub polished: Option<PolishedPath<NX, NU>>,
    /// A planner with `polish = true` whose polished path was not accepted (the raw path is
    /// its result, and the legend says so).
    pub polish_rejected: bool,
    /// The optimum at the path's own N with the goal ball (the QP, or the better SCP run).
    pub reference: Option<DiscreteRef<NX, NU>>,
}

impl<const NX: usize, const NU: usize> FigurePath<NX, NU> {
    /// The legend text of the raw path: "ao-rrt raw: J 0.275 (1.79 J*), N 106".
    fn raw_label(&self) -> String {
        let what = if self.polished.is_some() {
            " raw"
        } else if self.polish_rejected {
            " (polish rejected)"
        } else {
            ""
        };
        format!(
            "{}{what}: J {:.3}{}, N {}",
            self.planner,
            self.cost,
            self.ratio_text(self.cost),
            self.steps
        )
    }

    /// J / J*(N) of a cost `j` of this path, when the reference is solved and positive.
    fn ratio(&self, j: f64) -> Option<f64> {
        self.reference
            .as_ref()
            .and_then(|r| r.cost)
            .filter(|c| *c > 0.0)
            .map(|c| j / c)
    }

    /// " (1.79 J*)" or "".
    fn ratio_text(&self, j: f64) -> String {
        self.ratio(j)
            .map_or(String::new(), |r| format!(" ({r:.2} J*)"))
    }
}

/// The better of the solved references in `refs` (lowest cost).
fn best_of<const NX: usize, const NU: usize>(
    refs: impl IntoIterator<Item = DiscreteRef<NX, NU>>,
) -> Option<DiscreteRef<NX, NU>> {
    refs.into_iter()
        .filter(|r| r.solved && r.cost.is_some() && r.is_reference())
        .min_by(|a, b| {
            a.cost
                .unwrap_or(f64::INFINITY)
                .total_cmp(&b.cost.unwrap_or(f64::INFINITY))
        })
}

/// The optimum at `n` steps from `problem.x0` with the goal ball: the QP, or the better of
/// SCP from a naive start and from `controls`.
fn own_reference<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    n: usize,
    controls: &[SVector<f64, NU>],
) -> anyhow::Result<Option<DiscreteRef<NX, NU>>> {
    let ball = Terminal::goal_ball(problem.goal_tol);
    Ok(match ReferenceKind::of(problem) {
        ReferenceKind::Qp if !problem.obstacles.is_empty() => {
            best_of([local_ref::global(problem, n, ball, Some(controls))?])
        }
        ReferenceKind::Qp => best_of([local_ref::qp(problem, n, ball)?]),
        ReferenceKind::Scp => best_of([
            local_ref::scp(problem, n, ball, None)?,
            local_ref::scp(problem, n, ball, Some(controls))?,
        ]),
    })
}

/// Each showcase planner's path, polished where the planner polishes, with the optimum at its
/// own N. `problem` starts at the showcase start; `refs` are the first planner's references
/// (reused for it).
pub fn showcase_paths<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    planners: &[&RosterEntry<NX, NU>],
    runs: &[PlannerRun<NX, NU>],
    refs: &ShowcaseReferences<NX, NU>,
) -> anyhow::Result<Vec<FigurePath<NX, NU>>> {
    let mut out = Vec::new();
    for (i, (entry, run)) in planners.iter().zip(runs).enumerate() {
        let Some(best) = run.result.best.as_ref() else {
            continue;
        };
        let mut polish_rejected = false;
        let polished = if entry.entry.polish {
            let p = crate::polish::polish(problem, best);
            polish_rejected = !p.accepted;
            if p.accepted {
                let controls: Vec<SVector<f64, NU>> = p
                    .controls
                    .iter()
                    .map(|u| SVector::<f64, NU>::from_iterator(u.iter().copied()))
                    .collect();
                let states = problem
                    .propagator()?
                    .rollout(&problem.x0, &controls)?
                    .into_iter()
                    .map(|(x, _)| x)
                    .collect();
                Some(PolishedPath {
                    states,
                    controls,
                    cost: p.cost,
                })
            } else {
                None
            }
        } else {
            None
        };
        let reference = if i == 0 && refs.ball.iter().all(|r| r.n_steps == best.steps) {
            best_of(refs.ball.iter().cloned())
        } else {
            own_reference(problem, best.steps, &best.controls)?
        };
        out.push(FigurePath {
            planner: run.name.clone(),
            steps: best.steps,
            states: best.states.clone(),
            controls: best.controls.clone(),
            cost: best.cost,
            polished,
            polish_rejected,
            reference,
        });
    }
    Ok(out)
}

/// The axes of the figures: an angle is wrapped to (-pi, pi] only where its box side is
/// unbounded. A planner that does not wrap angles works in the raw angle, and so does its
/// box (e.g. the cart-pole's theta in [-pi/2, 5 pi/2]): wrapping would cut the drawn box to
/// [-pi, pi] and split the paths and the tree.
pub fn figure_axes<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    axes: Axes,
) -> Axes {
    let bounded =
        |i: usize| problem.state_box.min[i].is_finite() && problem.state_box.max[i].is_finite();
    axes.with_wrap([
        axes.wrap[0] && !bounded(axes.x),
        axes.wrap[1] && !bounded(axes.y),
    ])
}

/// The paper's Fig. 2 for the showcase: the obstacles of its plane, the first planner's tree,
/// every planner's best path (polished solid, raw dashed; an unpolished one with its own-N
/// optimum, thin), and the continuous-time optimum at the first planner's N where the system
/// has one.
pub fn phase_svg<const NX: usize, const NU: usize, S: System<NX, NU>>(
    def: &ocp::ProblemDefinition,
    problem: &Problem<NX, NU, S>,
    axes: Axes,
    run: &PlannerRun<NX, NU>,
    paths: &[FigurePath<NX, NU>],
    refs: &ShowcaseReferences<NX, NU>,
) -> anyhow::Result<String> {
    let axes = figure_axes(problem, axes);
    let names = problem.system.state_names();
    // Among obstacles a path's own-N optimum is the certified global one (branch and bound).
    let kind = if problem.obstacles.is_empty() {
        ReferenceKind::of(problem).title()
    } else {
        "global"
    };
    let tree = &run.result.tree;
    let edges = tree
        .nodes()
        .iter()
        .filter_map(|n| n.parent().map(|p| axes.project_edge(&tree.node(p).x, &n.x)))
        .collect();
    let mut curves = Vec::new();
    let mut references = Vec::new();
    for f in paths {
        let color = Some(plots::planner_color(&f.planner));
        let planner = Some(f.planner.clone());
        if let Some(p) = &f.polished {
            curves.push(Curve {
                name: format!(
                    "{} polished: J {:.3}{}",
                    f.planner,
                    p.cost,
                    f.ratio_text(p.cost)
                ),
                points: axes.project_path(&p.states),
                color,
                planner: planner.clone(),
                ..Curve::default()
            });
        }
        curves.push(Curve {
            name: f.raw_label(),
            points: axes.project_path(&f.states),
            color,
            dashed: f.polished.is_some(),
            planner: planner.clone(),
            ..Curve::default()
        });
        if f.polished.is_none()
            && let Some(r) = &f.reference
        {
            references.push(Curve {
                name: format!(
                    "J*_{kind}({}) = {:.3}, {}'s N",
                    r.n_steps,
                    r.cost.unwrap_or(f64::NAN),
                    f.planner
                ),
                points: axes.project_path(&r.states),
                markers: true,
                color,
                planner,
                ..Curve::default()
            });
        }
    }
    if let (Some(p), Some(first)) = (
        refs.pmp_ball.as_ref().filter(|p| p.status.is_solved()),
        paths.first(),
    ) {
        let xs: Vec<SVector<f64, NX>> = p.samples.iter().map(|s| s.x).collect();
        references.push(Curve {
            name: format!(
                "Pontryagin{} at {}'s T: J* {:.3}",
                if problem.obstacles.is_empty() {
                    ""
                } else {
                    " (relaxation)"
                },
                first.planner,
                p.cost.unwrap_or(f64::NAN)
            ),
            points: axes.project_path(&xs),
            color: Some(PONTRYAGIN_COLOR),
            ..Curve::default()
        });
    }
    let (box_min, box_max) =
        viz::problem::wrapped_box(axes, &problem.state_box.min, &problem.state_box.max);
    let wrapped = |k: usize| if axes.wrap[k] { " (wrapped)" } else { "" };
    let plot = PhasePlot {
        title: format!("{}: the {} tree, every best path", def.name, run.name),
        x_label: format!("{}{}", state_label(def, names[axes.x]), wrapped(0)),
        y_label: format!("{}{}", state_label(def, names[axes.y]), wrapped(1)),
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
        obstacles: plane_obstacles(problem, axes),
        edges,
        paths: curves,
        references,
        size: PHASE_SIZE,
        ..PhasePlot::default()
    };
    Ok(plots::phase_portrait(&plot)?)
}

/// The obstacles of `problem` that live in the plane of `axes` (their coordinates swapped
/// when their axes are reversed), for the phase figure; the others are not drawn.
fn plane_obstacles<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    axes: Axes,
) -> Vec<plots::Obstacle> {
    problem
        .obstacles
        .iter()
        .filter_map(|o| {
            Some(plots::Obstacle {
                name: o.name.clone(),
                outline: viz::obstacles::outline_in_plane(o, axes)?,
            })
        })
        .collect()
}

/// u(t) of every planner's best path (polished solid, raw dashed; an unpolished one with its
/// own-N optimum, thin) and the continuous-time optimum at the first planner's N.
pub fn controls_svg<const NX: usize, const NU: usize, S: System<NX, NU>>(
    def: &ocp::ProblemDefinition,
    problem: &Problem<NX, NU, S>,
    paths: &[FigurePath<NX, NU>],
    refs: &ShowcaseReferences<NX, NU>,
) -> anyhow::Result<String> {
    let dt = problem.dt;
    // Among obstacles a path's own-N optimum is the certified global one (branch and bound).
    let kind = if problem.obstacles.is_empty() {
        ReferenceKind::of(problem).title()
    } else {
        "global"
    };
    let steps = |u: &[SVector<f64, NU>]| ControlSeries {
        times: (0..=u.len()).map(|k| k as f64 * dt).collect(),
        values: u.iter().map(|u| u[0]).collect(),
        shape: ControlShape::Steps,
        ..ControlSeries::default()
    };
    let mut series = Vec::new();
    for f in paths {
        let color = Some(plots::planner_color(&f.planner));
        let planner = Some(f.planner.clone());
        if let Some(p) = &f.polished {
            series.push(ControlSeries {
                name: format!(
                    "{} polished: J {:.3}{}",
                    f.planner,
                    p.cost,
                    f.ratio_text(p.cost)
                ),
                color,
                planner: planner.clone(),
                ..steps(&p.controls)
            });
        }
        series.push(ControlSeries {
            name: f.raw_label(),
            color,
            dashed: f.polished.is_some(),
            planner: planner.clone(),
            ..steps(&f.controls)
        });
        if f.polished.is_none()
            && let Some(r) = &f.reference
        {
            series.push(ControlSeries {
                name: format!(
                    "J*_{kind}({}) = {:.3}, {}'s N",
                    r.n_steps,
                    r.cost.unwrap_or(f64::NAN),
                    f.planner
                ),
                color,
                thin: true,
                ..steps(&r.controls)
            });
        }
    }
    if let (Some(p), Some(first)) = (
        refs.pmp_ball.as_ref().filter(|p| p.status.is_solved()),
        paths.first(),
    ) {
        series.push(ControlSeries {
            name: format!(
                "Pontryagin{} at {}'s T: J* {:.3}",
                if problem.obstacles.is_empty() {
                    ""
                } else {
                    " (relaxation)"
                },
                first.planner,
                p.cost.unwrap_or(f64::NAN)
            ),
            times: p.samples.iter().map(|s| s.t).collect(),
            values: p.samples.iter().map(|s| s.u[0]).collect(),
            shape: ControlShape::Smooth,
            color: Some(PONTRYAGIN_COLOR),
            thin: true,
            ..ControlSeries::default()
        });
    }
    let input = if NU == 1 {
        String::new()
    } else {
        format!(" (the first of {NU} inputs)")
    };
    let plot = ControlsPlot {
        title: format!("controls u(t){input}; J* = the optimum at the path's own N ({kind})"),
        y_label: ocp::with_unit(if NU == 1 { "u" } else { "u1" }, def.control_unit(0)),
        series,
        bounds: Some([problem.control_box.min[0], problem.control_box.max[0]]),
        size: CONTROLS_SIZE,
        ..ControlsPlot::default()
    };
    Ok(plots::controls_plot(&plot)?)
}

/// A state's axis label: its name and its `[plot] units` entry.
fn state_label(def: &ocp::ProblemDefinition, name: &str) -> String {
    ocp::with_unit(name, def.state_unit(name))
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
