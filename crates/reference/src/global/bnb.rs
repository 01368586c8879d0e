//! The branch and bound of [`super::global_optimum`] (see the module documentation there).

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::f64::consts::PI;
use std::time::Instant;

use clarabel::solver::SolverStatus;
use nalgebra::SVector;
use ocp::obstacles::{Face, Shape};

use super::faces::{FaceAssignment, HeldFace, assignment_of, polar_angle};
use super::program::{FaceRow, ObstacleQp};
use super::restriction::restrict;
use super::{GlobalSettings, GlobalSolution, GlobalStatus};
use crate::error::ReferenceError;

/// A relaxed optimum whose checked states lie at most this deep inside an obstacle (state
/// units) closes its node: its class's restriction gives the incumbent.
const FREE_TOLERANCE: f64 = 1e-9;

/// A node's optimum is an incumbent as it stands when its checked states clear every
/// obstacle by this much (state units; rounding in another re-simulation cannot put them
/// inside); else the restriction of its class (with [`super::FACE_MARGIN`]) is solved.
const DIRECT_CLEARANCE: f64 = 1e-10;

/// A reduced-accuracy node bound within this relative distance below the pruning level is
/// recomputed at full accuracy.
const NEAR_PRUNE: f64 = 1e-4;

/// Node relaxations after which the first periodic dive starts (then at doubling counts).
const DIVE_EVERY: usize = 256;

/// Re-solves of a restriction with its disc tangents moved to the path's angles.
const TANGENT_UPDATES: usize = 4;

/// The region a node fixes for one pair.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Choice {
    /// Outside face `index` of a box or polygon.
    Face(usize),
    /// A disc: polar angle in [a0, a1] (a1 - a0 < pi) and outside the sector's chord.
    Sector(f64, f64),
}

#[derive(Debug, Clone)]
struct Node {
    bound: f64,
    depth: usize,
    id: u64,
    fixed: Vec<(usize, Choice)>,
    /// The pair to branch on.
    branch: usize,
}

impl PartialEq for Node {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Node {}
impl PartialOrd for Node {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Node {
    /// The max-heap's top is the least bound (then the deepest node, then the oldest).
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .bound
            .total_cmp(&self.bound)
            .then(self.depth.cmp(&other.depth))
            .then(other.id.cmp(&self.id))
    }
}

struct Incumbent<const NX: usize, const NU: usize> {
    cost: f64,
    controls: Vec<SVector<f64, NU>>,
    states: Vec<SVector<f64, NX>>,
    faces: FaceAssignment,
}

/// The state of one search.
pub(crate) struct Search<'a, const NX: usize, const NU: usize> {
    qp: &'a ObstacleQp<NX, NU>,
    settings: &'a GlobalSettings,
    /// Nodes at or above this bound cannot matter to the caller (a better horizon's cost).
    cutoff: f64,
    incumbent: Option<Incumbent<NX, NU>>,
    heap: BinaryHeap<Node>,
    /// Least bound of the nodes closed without children (pruned or resolved).
    closed_min: f64,
    /// Least inherited bound of the nodes whose QP failed numerically.
    unresolved_min: f64,
    unresolved: usize,
    nodes: usize,
    restrictions: usize,
    next_id: u64,
    started: Instant,
}

impl<'a, const NX: usize, const NU: usize> Search<'a, NX, NU> {
    pub(crate) fn new(
        qp: &'a ObstacleQp<NX, NU>,
        settings: &'a GlobalSettings,
        cutoff: f64,
    ) -> Self {
        Self {
            qp,
            settings,
            cutoff,
            incumbent: None,
            heap: BinaryHeap::new(),
            closed_min: f64::INFINITY,
            unresolved_min: f64::INFINITY,
            unresolved: 0,
            nodes: 0,
            restrictions: 0,
            next_id: 0,
            started: Instant::now(),
        }
    }

    /// Nodes with a bound at or above this are pruned.
    fn prune_level(&self) -> f64 {
        let best = self.incumbent.as_ref().map_or(f64::INFINITY, |i| i.cost);
        let top = best.min(self.cutoff);
        top - self.settings.rel_gap * top.abs()
    }

    fn close(&mut self, bound: f64) {
        self.closed_min = self.closed_min.min(bound);
    }

    /// Offer a first incumbent: a given path (its own cost when feasible) and the
    /// restriction of its class.
    pub(crate) fn offer_path(
        &mut self,
        controls: &[SVector<f64, NU>],
    ) -> Result<(), ReferenceError> {
        let qp = self.qp;
        let states = qp.rollout(controls);
        let points = qp.checked_states(&states, controls);
        let faces = assignment_of(&qp.obstacles, &qp.faces, qp.m, qp.n, &points);
        if self.path_feasible(&states, controls, &points) {
            self.offer(qp.cost(controls), controls.to_vec(), states, faces.clone());
        }
        self.try_restriction(&faces)
    }

    /// Whether a path given from outside meets every constraint: the control box, the state
    /// box at the knots, the terminal (the planner's goal test) and the obstacles.
    fn path_feasible(
        &self,
        states: &[SVector<f64, NX>],
        controls: &[SVector<f64, NU>],
        points: &[SVector<f64, NX>],
    ) -> bool {
        let qp = self.qp;
        let slack = |b: f64| 1e-9 * (1.0 + b.abs());
        let ((umin, umax), (xmin, xmax)) = (qp.control_box, qp.state_box);
        let within = |v: f64, lo: f64, hi: f64| v <= hi + slack(hi) && v >= lo - slack(lo);
        let controls_ok = controls
            .iter()
            .all(|u| (0..NU).all(|i| within(u[i], umin[i], umax[i])));
        let states_ok = states
            .iter()
            .skip(1)
            .all(|x| (0..NX).all(|i| within(x[i], xmin[i], xmax[i])));
        let miss = (states[qp.n] - qp.goal).norm();
        let terminal_ok = miss <= qp.terminal.radius().max(1e-9);
        controls_ok && states_ok && terminal_ok && self.strictly_free(points)
    }

    /// No checked state lies in an obstacle's open interior.
    fn strictly_free(&self, points: &[SVector<f64, NX>]) -> bool {
        points
            .iter()
            .all(|x| self.qp.obstacles.iter().all(|o| !o.contains(x)))
    }

    /// The least distance of a checked state outside an obstacle (negative: inside).
    fn clearance(&self, points: &[SVector<f64, NX>]) -> f64 {
        let mut least = f64::INFINITY;
        for x in points {
            for (o, faces) in self.qp.obstacles.iter().zip(&self.qp.faces) {
                let p = o.project(x);
                let clear = match o.shape {
                    Shape::Disc { center, radius } => {
                        (p[0] - center[0]).hypot(p[1] - center[1]) - radius
                    }
                    _ => faces
                        .iter()
                        .map(|f| f.outside_by(p))
                        .fold(f64::NEG_INFINITY, f64::max),
                };
                least = least.min(clear);
            }
        }
        least
    }

    /// A candidate path of the right class: kept when strictly free and cheaper.
    fn offer(
        &mut self,
        cost: f64,
        controls: Vec<SVector<f64, NU>>,
        states: Vec<SVector<f64, NX>>,
        faces: FaceAssignment,
    ) {
        if self.incumbent.as_ref().is_some_and(|i| i.cost <= cost) {
            return;
        }
        let points = self.qp.checked_states(&states, &controls);
        if !self.strictly_free(&points) {
            return;
        }
        self.incumbent = Some(Incumbent {
            cost,
            controls,
            states,
            faces,
        });
    }

    /// Solve the restriction of `faces`; a solved one is a candidate. With discs, the
    /// tangents are then moved to the restricted path's own angles and the restriction solved
    /// again (each a restriction, so each a candidate) while the cost drops.
    fn try_restriction(&mut self, faces: &FaceAssignment) -> Result<(), ReferenceError> {
        let mut faces = faces.clone();
        let mut last = f64::INFINITY;
        for _ in 0..=TANGENT_UPDATES {
            let (solved, _) = restrict(self.qp, &faces)?;
            self.restrictions += 1;
            // A reduced-accuracy solution may miss the goal ball or a box: not a candidate.
            if solved.status != SolverStatus::Solved {
                return Ok(());
            }
            let states = self.qp.rollout(&solved.controls);
            let cost = self.qp.cost(&solved.controls);
            let points = self.qp.checked_states(&states, &solved.controls);
            self.offer(cost, solved.controls, states, faces.clone());
            if cost >= last * (1.0 - 1e-9) {
                return Ok(());
            }
            last = cost;
            let mut moved = false;
            for (p, held) in faces.faces.iter_mut().enumerate() {
                if let HeldFace::Tangent { angle } = held {
                    let pair = self.qp.pair(p);
                    let o = &self.qp.obstacles[pair.obstacle];
                    if let Shape::Disc { center, .. } = o.shape {
                        *angle = polar_angle(center, o.project(&points[pair.instant]));
                        moved = true;
                    }
                }
            }
            if !moved {
                return Ok(());
            }
        }
        Ok(())
    }

    /// The face rows of a node's fixed choices.
    fn rows(&self, fixed: &[(usize, Choice)]) -> Vec<FaceRow> {
        let mut rows = Vec::with_capacity(fixed.len());
        for &(p, choice) in fixed {
            let pair = self.qp.pair(p);
            match choice {
                Choice::Face(i) => rows.push(FaceRow {
                    pair,
                    face: self.qp.faces[pair.obstacle][i],
                    margin: 0.0,
                }),
                Choice::Sector(a0, a1) => {
                    let Shape::Disc { center, radius } = self.qp.obstacles[pair.obstacle].shape
                    else {
                        unreachable!("sectors are of discs")
                    };
                    for face in sector_faces(center, radius, a0, a1) {
                        rows.push(FaceRow {
                            pair,
                            face,
                            margin: 0.0,
                        });
                    }
                }
            }
        }
        rows
    }

    /// Solve a node; close it, or return it open for branching (the caller queues or dives).
    fn evaluate(
        &mut self,
        fixed: Vec<(usize, Choice)>,
        parent_bound: f64,
        depth: usize,
    ) -> Result<Option<Node>, ReferenceError> {
        let qp = self.qp;
        let rows = self.rows(&fixed);
        let mut solved = qp.solve(&rows)?;
        self.nodes += 1;
        // A reduced-accuracy answer bounds the node a little low; where that matters (the
        // node is about to be pruned) it is solved again at full accuracy.
        if solved.status == SolverStatus::AlmostSolved {
            let level = self.prune_level();
            let bound = solved.bound.max(parent_bound);
            if bound < level && bound >= level - NEAR_PRUNE * level.abs() {
                solved = qp.solve_accurate(&rows)?;
            }
        }
        match solved.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {}
            // Only a full-accuracy certificate drops a node; a reduced-accuracy one leaves it
            // unresolved (in the bound at its parent's value).
            SolverStatus::PrimalInfeasible => return Ok(None),
            _ => {
                self.unresolved += 1;
                self.unresolved_min = self.unresolved_min.min(parent_bound);
                return Ok(None);
            }
        }
        let bound = solved.bound.max(parent_bound);
        if bound >= self.prune_level() {
            self.close(bound);
            return Ok(None);
        }
        let states = qp.rollout(&solved.controls);
        let points = qp.checked_states(&states, &solved.controls);
        let mut fixed_of = vec![None; qp.pairs()];
        for &(p, c) in &fixed {
            fixed_of[p] = Some(c);
        }
        let mut deepest: Option<(usize, f64)> = None;
        for (p, fixed) in fixed_of.iter().enumerate() {
            if matches!(fixed, Some(Choice::Face(_))) {
                continue;
            }
            let pair = qp.pair(p);
            let o = &qp.obstacles[pair.obstacle];
            let depth = o.penetration_point(o.project(&points[pair.instant]));
            if deepest.is_none_or(|(_, d)| depth > d) {
                deepest = Some((p, depth));
            }
        }
        // The class of the node's optimum, the node's fixed regions respected.
        let mut class = assignment_of(&qp.obstacles, &qp.faces, qp.m, qp.n, &points);
        for (p, fixed) in fixed_of.iter().enumerate() {
            match *fixed {
                Some(Choice::Face(index)) => class.faces[p] = HeldFace::Face { index },
                Some(Choice::Sector(a0, a1)) => {
                    if let HeldFace::Tangent { angle } = class.faces[p] {
                        class.faces[p] = HeldFace::Tangent {
                            angle: clamp_angle(angle, a0, a1),
                        };
                    }
                }
                None => {}
            }
        }
        match deepest {
            Some((p, d)) if d > FREE_TOLERANCE => {
                if self.incumbent.is_none() || depth.is_power_of_two() || depth == 0 {
                    self.try_restriction(&class)?;
                }
                if bound >= self.prune_level() {
                    self.close(bound);
                } else {
                    let id = self.next_id;
                    self.next_id += 1;
                    return Ok(Some(Node {
                        bound,
                        depth,
                        id,
                        fixed,
                        branch: p,
                    }));
                }
            }
            _ => {
                // Collision-free to tolerance: this node's best is (about) its own optimum,
                // and its bound closes it: at full accuracy, so that it is tight.
                let (solved, bound) = if solved.status == SolverStatus::Solved {
                    (solved, bound)
                } else {
                    let again = qp.solve_accurate(&rows)?;
                    match again.status {
                        SolverStatus::Solved | SolverStatus::AlmostSolved => {
                            let b = again.bound.max(bound);
                            (again, b)
                        }
                        _ => (solved, bound),
                    }
                };
                let states = qp.rollout(&solved.controls);
                let points = qp.checked_states(&states, &solved.controls);
                if solved.status == SolverStatus::Solved
                    && self.clearance(&points) >= DIRECT_CLEARANCE
                {
                    // Its class: the faces it is most outside of (each holds at its state).
                    let own = assignment_of(&qp.obstacles, &qp.faces, qp.m, qp.n, &points);
                    let cost = qp.cost(&solved.controls);
                    self.offer(cost, solved.controls, states, own);
                } else {
                    self.try_restriction(&class)?;
                }
                self.close(bound);
            }
        }
        Ok(None)
    }

    /// The children of a node: its fixed choices plus one region of its branching pair each.
    fn children(&self, node: &Node) -> Vec<Vec<(usize, Choice)>> {
        let p = node.branch;
        let pair = self.qp.pair(p);
        let current = node.fixed.iter().position(|&(q, _)| q == p);
        let choices: Vec<Choice> = match (
            current.map(|i| node.fixed[i].1),
            &self.qp.obstacles[pair.obstacle].shape,
        ) {
            (Some(Choice::Sector(a0, a1)), _) => {
                let split = 0.5 * (a0 + a1);
                vec![Choice::Sector(a0, split), Choice::Sector(split, a1)]
            }
            (_, Shape::Disc { .. }) => {
                let s = self.settings.disc_sides;
                let half = PI / s as f64;
                (0..s)
                    .map(|k| {
                        let a = 2.0 * half * k as f64;
                        Choice::Sector(a - half, a + half)
                    })
                    .collect()
            }
            _ => (0..self.qp.faces[pair.obstacle].len())
                .map(Choice::Face)
                .collect(),
        };
        choices
            .into_iter()
            .map(|c| {
                let mut fixed = node.fixed.clone();
                match current {
                    Some(i) => fixed[i].1 = c,
                    None => fixed.push((p, c)),
                }
                fixed
            })
            .collect()
    }

    /// The node or time limit is reached, or the process-wide deadline of the command
    /// (`--time-limit`, [`crate::deadline`]) has passed: the search stops with the bracket it
    /// has (`gap_open`).
    fn out_of_budget(&self) -> bool {
        self.nodes >= self.settings.node_limit
            || self.started.elapsed().as_secs_f64() >= self.settings.time_limit
            || crate::deadline::expired()
    }

    /// Run the search from the root: best first, with dives (depth first along the least
    /// bound child, the siblings queued) while no incumbent exists and at doubling node
    /// counts after, so that an upper bound is found early and improved.
    pub(crate) fn run(mut self) -> Result<GlobalSolution<NX, NU>, ReferenceError> {
        if let Some(root) = self.evaluate(Vec::new(), f64::NEG_INFINITY, 0)? {
            self.heap.push(root);
        }
        let mut next_dive = DIVE_EVERY;
        while let Some(node) = self.heap.pop() {
            if node.bound >= self.prune_level() {
                // Every open node is at or above this bound.
                self.close(node.bound);
                self.heap.clear();
                break;
            }
            if self.out_of_budget() {
                self.heap.push(node);
                break;
            }
            if self.incumbent.is_none() || self.nodes >= next_dive {
                if self.nodes >= next_dive {
                    next_dive = 2 * self.nodes.max(DIVE_EVERY);
                }
                self.dive(node)?;
            } else {
                self.expand(&node)?;
            }
        }
        Ok(self.finish())
    }

    /// Evaluate the children of `node` and queue the open ones.
    fn expand(&mut self, node: &Node) -> Result<(), ReferenceError> {
        for child in self.children(node) {
            if let Some(open) = self.evaluate(child, node.bound, node.depth + 1)? {
                self.heap.push(open);
            }
        }
        Ok(())
    }

    /// Depth first from `node`: expand it, queue every open child but the least bound one,
    /// and go on from that one, until a node has no open child (each closed: pruned,
    /// infeasible, or resolved, which offers an incumbent), the budget ends, or the dive's
    /// node is pruned by an incumbent it found. Every node stays queued or closed, so the
    /// certificate is that of the plain best-first search.
    fn dive(&mut self, mut node: Node) -> Result<(), ReferenceError> {
        loop {
            let mut best: Option<Node> = None;
            for child in self.children(&node) {
                if let Some(open) = self.evaluate(child, node.bound, node.depth + 1)? {
                    match &best {
                        Some(b) if b.bound <= open.bound => self.heap.push(open),
                        _ => {
                            if let Some(b) = best.replace(open) {
                                self.heap.push(b);
                            }
                        }
                    }
                }
            }
            let Some(next) = best else {
                return Ok(());
            };
            if next.bound >= self.prune_level() || self.out_of_budget() {
                self.heap.push(next);
                return Ok(());
            }
            node = next;
        }
    }

    fn finish(self) -> GlobalSolution<NX, NU> {
        let qp = self.qp;
        let open_min = self.heap.peek().map_or(f64::INFINITY, |n| n.bound);
        let cost = self.incumbent.as_ref().map(|i| i.cost);
        let lower_bound = self
            .closed_min
            .min(self.unresolved_min)
            .min(open_min)
            .min(cost.unwrap_or(f64::INFINITY));
        let status = match cost {
            Some(c) if c - lower_bound <= self.settings.rel_gap * c.abs() => GlobalStatus::Optimal,
            // Every node infeasible: none open, none closed with a bound, none failed.
            None if self.heap.is_empty()
                && self.closed_min == f64::INFINITY
                && self.unresolved == 0 =>
            {
                GlobalStatus::Infeasible
            }
            _ => GlobalStatus::GapOpen,
        };
        let (controls, states, faces) = match self.incumbent {
            Some(i) => (i.controls, i.states, i.faces),
            None => (Vec::new(), Vec::new(), FaceAssignment::default()),
        };
        GlobalSolution {
            status,
            n_steps: qp.n,
            terminal: qp.terminal,
            lower_bound,
            cost,
            time_cost: qp.data.time_cost(qp.n),
            states,
            controls,
            faces,
            nodes: self.nodes,
            restrictions: self.restrictions,
            open_nodes: self.heap.len(),
            unresolved_nodes: self.unresolved,
            solve_time: self.started.elapsed().as_secs_f64(),
        }
    }
}

/// The rows of a disc's sector [a0, a1]: the two rays from the centre and the chord.
fn sector_faces(center: [f64; 2], radius: f64, a0: f64, a1: f64) -> [Face; 3] {
    let through_center = |normal: [f64; 2]| Face {
        normal,
        offset: normal[0] * center[0] + normal[1] * center[1],
    };
    let mid = 0.5 * (a0 + a1);
    let chord = [mid.cos(), mid.sin()];
    [
        // sin(theta - a0) >= 0 and sin(a1 - theta) >= 0: theta in [a0, a1].
        through_center([-a0.sin(), a0.cos()]),
        through_center([a1.sin(), -a1.cos()]),
        Face {
            normal: chord,
            offset: chord[0] * center[0] + chord[1] * center[1] + radius * (0.5 * (a1 - a0)).cos(),
        },
    ]
}

/// `angle` moved into [a0, a1] (modulo 2 pi), clamped to the sector.
fn clamp_angle(angle: f64, a0: f64, a1: f64) -> f64 {
    let mid = 0.5 * (a0 + a1);
    let d = (angle - mid + PI).rem_euclid(2.0 * PI) - PI;
    (mid + d).clamp(a0, a1)
}
