//! [`TreeRecorder`]: a planner [`Observer`] that logs tree growth, best paths and cost.
//!
//! Planners know nothing of Rerun; this adapter turns their events into the entities of
//! [`crate::paths`], on the showcase timeline [`paths::TREE_ITERATION`]:
//!
//! * `NodeAdded`: the edge parent -> child, projected on two state coordinates, is buffered
//!   and flushed as one batch of branch strips per window of iterations (see
//!   [`TreeRecorder::new`] and [`crate::tree::BranchStrips`]), so a tree of 10^5 nodes costs
//!   about a hundred rows, not one per node. Every edge a planner adds is drawn, also those
//!   of nodes SST later prunes (the recording shows the search; its final tree is smaller);
//! * `SolutionImproved`: the best path, its cost and, with a reference, the ratio J / J*
//!   are kept; at the first one the pending edges are flushed, so the tree at the first
//!   solution is complete;
//! * `Finished`: the remaining edges are flushed, and with [`TreeRecorder::with_dt`] the best
//!   path's controls go to `control/<planner>` on the `time` timeline.
//!
//! [`TreeRecorder::finish`] (or [`TreeRecorder::finish_holding_to`]) then writes the best
//! paths to `phase/best/<planner>` (with [`TreeRecorder::with_checker`] and obstacles, their
//! checked states to `phase/checked/<planner>`) and the cost and gap series to
//! `cost/<planner>` and `gap/<planner>`, one chunk each, held flat to the end of the run (or
//! of the timeline).
//!
//! Logging errors cannot be returned from `observe`; the first one stops the recorder and is
//! returned by [`TreeRecorder::finish`].

use nalgebra::SVector;
use planners::{Observer, PlannerEvent, Solution};
use rerun::RecordingStream;

use crate::error::VizError;
use crate::geometry::invalid;
use crate::paths;
use crate::series::{self, Interpolation, zoh_samples};
use crate::tree::{self, BranchStrips, Strip};

/// At most about this many edge batches per planner with the default batching (plus one at
/// the first solution). Each batch is an entity and costs about 4 KB of file (chunk schema
/// and footer manifest) besides its edges: 50 frames of growth cost 200 KB per planner.
pub const DEFAULT_MAX_BATCHES: usize = 50;

/// Which two state coordinates span the phase plane, and which of them are angles shown
/// wrapped to (-pi, pi].
///
/// Points are wrapped; an edge is drawn from its wrapped parent along the true difference,
/// and a path continues from its wrapped first point the same way, so nothing jumps across
/// the plane at the wrap (a path may run a little past pi instead).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Axes {
    /// Index of the horizontal coordinate.
    pub x: usize,
    /// Index of the vertical coordinate.
    pub y: usize,
    /// Whether the horizontal and the vertical coordinate are wrapped angles.
    pub wrap: [bool; 2],
}

impl Default for Axes {
    /// Coordinates 0 and 1 (position and velocity for the oscillator).
    fn default() -> Self {
        Self::new(0, 1)
    }
}

/// `a` wrapped to (-pi, pi].
fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let w = a - TAU * ((a + PI) / TAU).floor();
    if w <= -PI { w + TAU } else { w }
}

impl Axes {
    /// Coordinates `x` and `y`, neither wrapped.
    pub fn new(x: usize, y: usize) -> Self {
        Self {
            x,
            y,
            wrap: [false, false],
        }
    }

    /// The same axes with angle wrapping per coordinate.
    pub fn with_wrap(self, wrap: [bool; 2]) -> Self {
        Self { wrap, ..self }
    }

    /// `state` projected on these axes, as viewer coordinates.
    pub fn project<const NX: usize>(&self, state: &SVector<f64, NX>) -> [f32; 2] {
        let [x, y] = self.project_f64(state);
        [x as f32, y as f32]
    }

    /// `state` projected on these axes, in the problem's units (angles wrapped).
    pub fn project_f64<const NX: usize>(&self, state: &SVector<f64, NX>) -> [f64; 2] {
        let w = |v: f64, k: usize| if self.wrap[k] { wrap_angle(v) } else { v };
        [w(state[self.x], 0), w(state[self.y], 1)]
    }

    /// The edge `from -> to`: `from` projected, `to` at `from` plus the true difference.
    pub fn project_edge<const NX: usize>(
        &self,
        from: &SVector<f64, NX>,
        to: &SVector<f64, NX>,
    ) -> [[f64; 2]; 2] {
        let a = self.project_f64(from);
        let b = [
            a[0] + (to[self.x] - from[self.x]),
            a[1] + (to[self.y] - from[self.y]),
        ];
        [a, b]
    }

    /// The edge `from -> to` in viewer coordinates, as the tree is drawn: from `from`'s
    /// projection, to `to`'s own projection unless the edge crosses an angle's wrap (a jump
    /// of 2 pi), then to `from` plus the true difference. Equal up to rounding otherwise, so
    /// the strips of `to`'s own edges continue this one.
    pub fn edge_points<const NX: usize>(
        &self,
        from: &SVector<f64, NX>,
        to: &SVector<f64, NX>,
    ) -> ([f32; 2], [f32; 2]) {
        let [a, b] = self.project_edge(from, to);
        let start = [a[0] as f32, a[1] as f32];
        let own = self.project(to);
        let end = [b[0] as f32, b[1] as f32];
        let end = if (0..2).all(|k| (own[k] - end[k]).abs() < 1.0) {
            own
        } else {
            end
        };
        (start, end)
    }

    /// A path: its first state projected, every later one along the true differences.
    pub fn project_path<const NX: usize>(&self, states: &[SVector<f64, NX>]) -> Vec<[f64; 2]> {
        let Some(first) = states.first() else {
            return Vec::new();
        };
        let a = self.project_f64(first);
        states
            .iter()
            .map(|x| {
                [
                    a[0] + (x[self.x] - first[self.x]),
                    a[1] + (x[self.y] - first[self.y]),
                ]
            })
            .collect()
    }

    /// An error unless both indices are below `nx`.
    pub fn check(&self, nx: usize) -> Result<(), VizError> {
        if self.x < nx && self.y < nx {
            Ok(())
        } else {
            Err(invalid(
                paths::PHASE,
                format!(
                    "axes ({}, {}) outside a {nx}-dimensional state",
                    self.x, self.y
                ),
            ))
        }
    }
}

/// What a [`TreeRecorder`] logged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RecorderSummary {
    /// Tree edges logged (nodes added; the tree has one more node, its root, unless the
    /// planner removed nodes, as SST does).
    pub edges: usize,
    /// Line strips the edges were drawn with (at most `edges`; fewer the longer the
    /// branches within a batch).
    pub strips: usize,
    /// Edge batches (entities under `phase/tree/<planner>`).
    pub batches: usize,
    /// Best-path improvements logged.
    pub improvements: usize,
    /// Iterations the planner reported at `Finished` (0 if it never finished).
    pub iterations: usize,
}

/// One improvement of the best path, kept until [`TreeRecorder::finish`] writes them all.
struct Improvement {
    iteration: u64,
    path: Strip,
    /// The states at the checked instants between the path's knots (with a checker).
    checked: Strip,
    cost: f64,
    gap: Option<f64>,
}

/// J* for a path of N steps (`None`: no reference at that horizon).
type ReferenceCost<'a> = Box<dyn Fn(usize) -> Option<f64> + 'a>;

/// The states between the knots of a path at a collision checker's checked instants: from
/// the knots (NX numbers each, in order) and the controls (NU each), appended to the output
/// (NX each). Flat, since the recorder is not generic over the dimensions.
type BetweenKnots<'a> = Box<dyn Fn(&[f64], &[f64], &mut Vec<f64>) + 'a>;

/// The checker of [`TreeRecorder::with_checker`], for paths of `nx` states and `nu` inputs.
struct Checked<'a> {
    nx: usize,
    nu: usize,
    between: BetweenKnots<'a>,
    /// Scratch: the flat knots, controls and checked states of the last path.
    knots: Vec<f64>,
    controls: Vec<f64>,
    states: Vec<f64>,
}

/// Logs one planning run of planner `planner` (see the module docs).
pub struct TreeRecorder<'a> {
    rec: &'a RecordingStream,
    planner: String,
    axes: Axes,
    iterations_per_batch: usize,
    dt: Option<f64>,
    reference: Option<ReferenceCost<'a>>,
    checked: Option<Checked<'a>>,
    pending: BranchStrips,
    /// Batch window (`(iteration - 1) / iterations_per_batch`) of the pending edges.
    pending_window: usize,
    /// Iteration of the last pending edge: the batch is stamped with it.
    pending_iteration: usize,
    best: Option<(usize, f64)>,
    best_controls: Vec<Vec<f64>>,
    /// Each improvement: iteration, best path, cost, gap.
    improvements: Vec<Improvement>,
    summary: RecorderSummary,
    axes_checked: bool,
    error: Option<VizError>,
}

impl<'a> TreeRecorder<'a> {
    /// A recorder for `planner` on `rec`, with axes (0, 1) and edge batches of
    /// `ceil(max_iter / DEFAULT_MAX_BATCHES)` iterations (`max_iter`: the planner's budget).
    pub fn new(rec: &'a RecordingStream, planner: impl Into<String>, max_iter: usize) -> Self {
        Self {
            rec,
            planner: planner.into(),
            axes: Axes::default(),
            iterations_per_batch: max_iter.div_ceil(DEFAULT_MAX_BATCHES).max(1),
            dt: None,
            reference: None,
            checked: None,
            pending: BranchStrips::new(),
            pending_window: 0,
            pending_iteration: 0,
            best: None,
            best_controls: Vec::new(),
            improvements: Vec::new(),
            summary: RecorderSummary::default(),
            axes_checked: false,
            error: None,
        }
    }

    /// Project states on coordinates `axes.x` and `axes.y` instead of 0 and 1.
    pub fn with_axes(mut self, axes: Axes) -> Self {
        self.axes = axes;
        self
    }

    /// Flush tree edges every `k` iterations (at least 1); `k = 1` animates every iteration.
    pub fn with_iterations_per_batch(mut self, k: usize) -> Self {
        self.iterations_per_batch = k.max(1);
        self
    }

    /// The planner's step: at `Finished`, log the best path's controls u(t) on `time`.
    pub fn with_dt(mut self, dt: f64) -> Self {
        self.dt = Some(dt);
        self
    }

    /// J*(N) of a reference for paths of N steps: log gap = J / J*(N) at each improvement.
    /// For one fixed reference cost use `|_| Some(j_star)`.
    pub fn with_reference_cost(mut self, reference: impl Fn(usize) -> Option<f64> + 'a) -> Self {
        self.reference = Some(Box::new(reference));
        self
    }

    /// With obstacles, log each best path's checked states (the states strictly between its
    /// knots at the instants `checker` checks) to `phase/checked/<planner>` with the path,
    /// projected as the path is. A checker without obstacles changes nothing. The checker's
    /// dimensions must be the planner's (else the first improvement is an error).
    pub fn with_checker<const NX: usize, const NU: usize, S>(
        mut self,
        checker: ocp::CollisionChecker<NX, NU, S>,
    ) -> Self
    where
        S: ocp::System<NX, NU> + 'a,
    {
        if checker.is_empty() {
            return self;
        }
        let between = move |knots: &[f64], controls: &[f64], out: &mut Vec<f64>| {
            for (x, u) in knots.chunks_exact(NX).zip(controls.chunks_exact(NU)) {
                let x = SVector::<f64, NX>::from_column_slice(x);
                let u = SVector::<f64, NU>::from_column_slice(u);
                checker.for_each_between(&x, &u, |xi| {
                    if let Some(xi) = xi {
                        out.extend(xi.iter());
                    }
                    true
                });
            }
        };
        self.checked = Some(Checked {
            nx: NX,
            nu: NU,
            between: Box::new(between),
            knots: Vec::new(),
            controls: Vec::new(),
            states: Vec::new(),
        });
        self
    }

    /// Writes the best paths and the cost and gap series (held to the run's last
    /// iteration); returns what was logged, or the first logging error.
    pub fn finish(self) -> Result<RecorderSummary, VizError> {
        self.finish_holding_to(0)
    }

    /// [`Self::finish`] with the cost and gap series held flat to iteration `end` if that is
    /// after the run's last iteration: the end of a timeline shared with longer runs, so
    /// every series reaches the right edge of the plot.
    pub fn finish_holding_to(mut self, end: u64) -> Result<RecorderSummary, VizError> {
        if let Some(err) = self.error.take() {
            return Err(err);
        }
        self.flush()?;
        self.log_improvements(end.max(self.summary.iterations as u64))?;
        Ok(self.summary)
    }

    /// After the run, with the tree the planner handed back: if it holds fewer nodes than
    /// were added (SST removes dominated nodes), the recording shows that final tree from the
    /// run's last iteration on: every edge batch under `phase/tree/<planner>` is cleared
    /// there (`Clear`, recursive) and the final tree's edges are logged as the one entity
    /// `phase/final_tree/<planner>` (see [`tree::log_final_tree`]). Before that iteration
    /// the batches show every node added so far, pruned ones included. Returns whether it
    /// was logged.
    pub fn log_final_tree<const NX: usize, const NU: usize>(
        &mut self,
        final_tree: &planners::Tree<NX, NU>,
    ) -> Result<bool, VizError> {
        if let Some(err) = self.error.take() {
            return Err(err);
        }
        if final_tree.len() > self.summary.edges {
            return Ok(false);
        }
        let nodes = final_tree.nodes();
        let mut strips = BranchStrips::new();
        for (i, node) in nodes.iter().enumerate().skip(1) {
            let parent = node.parent as usize;
            let Some(p) = nodes.get(parent) else { continue };
            let (from, to) = self.axes.edge_points(&p.x, &node.x);
            strips.push(parent, i, from, to);
        }
        let iteration = self.summary.iterations as u64;
        tree::log_final_tree(self.rec, &self.planner, iteration, &strips.take_strips())?;
        Ok(true)
    }

    /// Iterations the planner reported at `Finished` so far (0 before).
    pub fn iterations(&self) -> usize {
        self.summary.iterations
    }

    fn try_observe<const NX: usize, const NU: usize>(
        &mut self,
        event: &PlannerEvent<'_, NX, NU>,
    ) -> Result<(), VizError> {
        if !self.axes_checked {
            self.axes.check(NX)?;
            self.axes_checked = true;
        }
        match *event {
            PlannerEvent::NodeAdded {
                iteration,
                index,
                node,
                parent,
            } => {
                let window = iteration.saturating_sub(1) / self.iterations_per_batch;
                if window != self.pending_window {
                    self.flush()?;
                    self.pending_window = window;
                }
                let (from, to) = self.axes.edge_points(&parent.x, &node.x);
                self.pending.push(node.parent as usize, index, from, to);
                self.pending_iteration = iteration;
                self.summary.edges += 1;
            }
            PlannerEvent::SolutionImproved {
                iteration,
                solution,
            } => {
                if self.improvements.is_empty() {
                    self.flush()?;
                }
                self.keep_improvement(iteration, solution)?;
            }
            PlannerEvent::Finished { iterations, .. } => {
                self.flush()?;
                self.summary.iterations = iterations;
                if self.best.is_some() {
                    self.log_controls()?;
                }
            }
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<(), VizError> {
        if self.pending.is_empty() {
            return Ok(());
        }
        let iteration = self.pending_iteration as u64;
        let batch = self.summary.batches;
        let strips = self.pending.take_strips();
        tree::log_tree_strips(self.rec, &self.planner, batch, iteration, &strips)?;
        self.summary.batches += 1;
        self.summary.strips += strips.len();
        Ok(())
    }

    fn keep_improvement<const NX: usize, const NU: usize>(
        &mut self,
        iteration: usize,
        solution: &Solution<NX, NU>,
    ) -> Result<(), VizError> {
        let checked = self.checked_states(solution)?;
        let path = self
            .axes
            .project_path(&solution.states)
            .into_iter()
            .map(|[x, y]| [x as f32, y as f32])
            .collect();
        let gap = self
            .reference
            .as_ref()
            .and_then(|r| r(solution.steps))
            .filter(|j_star| *j_star > 0.0)
            .map(|j_star| solution.cost / j_star);
        self.improvements.push(Improvement {
            iteration: iteration as u64,
            path,
            checked,
            cost: solution.cost,
            gap,
        });
        self.best = Some((solution.steps, solution.cost));
        self.best_controls.clear();
        self.best_controls
            .extend((0..NU).map(|k| solution.controls.iter().map(|u| u[k]).collect::<Vec<f64>>()));
        self.summary.improvements += 1;
        Ok(())
    }

    /// The checked states of `solution`'s path in viewer coordinates, projected as
    /// [`Axes::project_path`] projects the path (empty without a checker).
    fn checked_states<const NX: usize, const NU: usize>(
        &mut self,
        solution: &Solution<NX, NU>,
    ) -> Result<Strip, VizError> {
        let Some(c) = self.checked.as_mut() else {
            return Ok(Strip::new());
        };
        if (c.nx, c.nu) != (NX, NU) {
            return Err(invalid(
                &paths::checked(&self.planner).to_string(),
                format!(
                    "a checker of {} states and {} inputs for paths of {NX} and {NU}",
                    c.nx, c.nu
                ),
            ));
        }
        let Some(first) = solution.states.first() else {
            return Ok(Strip::new());
        };
        c.knots.clear();
        c.knots
            .extend(solution.states.iter().flat_map(|x| x.iter().copied()));
        c.controls.clear();
        c.controls
            .extend(solution.controls.iter().flat_map(|u| u.iter().copied()));
        c.states.clear();
        (c.between)(&c.knots, &c.controls, &mut c.states);
        let (ax, ay) = (self.axes.x, self.axes.y);
        let a = self.axes.project_f64(first);
        Ok(c.states
            .chunks_exact(NX)
            .map(|x| {
                [
                    (a[0] + (x[ax] - first[ax])) as f32,
                    (a[1] + (x[ay] - first[ay])) as f32,
                ]
            })
            .collect())
    }

    /// The best paths (one chunk: a static style, a strip per improvement) and the cost and
    /// gap series held to `end`.
    fn log_improvements(&mut self, end: u64) -> Result<(), VizError> {
        if self.improvements.is_empty() {
            return Ok(());
        }
        let paths: Vec<(u64, &Strip)> = self
            .improvements
            .iter()
            .map(|i| (i.iteration, &i.path))
            .collect();
        tree::log_best_paths(self.rec, &self.planner, &paths)?;
        if self.checked.is_some() {
            let checked: Vec<(u64, &Strip)> = self
                .improvements
                .iter()
                .map(|i| (i.iteration, &i.checked))
                .collect();
            crate::obstacles::log_checked_states(self.rec, &self.planner, &checked)?;
        }
        let costs: Vec<(u64, f64)> = self
            .improvements
            .iter()
            .map(|i| (i.iteration, i.cost))
            .collect();
        series::log_cost_series(self.rec, &self.planner, &costs, end)?;
        let gaps: Vec<(u64, f64)> = self
            .improvements
            .iter()
            .filter_map(|i| Some((i.iteration, i.gap?)))
            .collect();
        series::log_gap_series(self.rec, &self.planner, &gaps, end)?;
        self.improvements.clear();
        Ok(())
    }

    fn log_controls(&self) -> Result<(), VizError> {
        let Some(dt) = self.dt else { return Ok(()) };
        match self.best_controls.as_slice() {
            [u] => series::log_control_series(
                self.rec,
                &self.planner,
                &zoh_samples(dt, u),
                Interpolation::StepAfter,
            ),
            components => {
                for (k, u) in components.iter().enumerate() {
                    series::log_control_component_series(
                        self.rec,
                        &self.planner,
                        k,
                        &zoh_samples(dt, u),
                        Interpolation::StepAfter,
                    )?;
                }
                Ok(())
            }
        }
    }
}

impl<const NX: usize, const NU: usize> Observer<NX, NU> for TreeRecorder<'_> {
    fn observe(&mut self, event: &PlannerEvent<'_, NX, NU>) {
        if self.error.is_some() {
            return;
        }
        if let Err(err) = self.try_observe(event) {
            self.error = Some(err);
        }
    }
}
