//! The reference at a path's own horizon N, for any system: the QP for a linear system (its
//! optimum at N is global — a true lower bound on every path of N steps), sequential convex
//! programming otherwise (a local optimum: the best of the runs from a naive start and from
//! the planner's own path, so not a lower bound — a ratio below 1 means the planner found a
//! better local optimum than SCP).

use nalgebra::SVector;
use ocp::{Problem, System};
use reference::{QpOptions, ScpOptions, Terminal, WarmStart};

/// Which solver gives the own-horizon reference of a problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ReferenceKind {
    /// The QP on the exact zero-order hold (linear systems): a global optimum.
    Qp,
    /// SCP (nonlinear systems): a local optimum.
    Scp,
}

impl ReferenceKind {
    /// The solver for `problem`'s system.
    pub fn of<const NX: usize, const NU: usize, S: System<NX, NU>>(
        problem: &Problem<NX, NU, S>,
    ) -> Self {
        if problem.system.linear_form().is_some() {
            Self::Qp
        } else {
            Self::Scp
        }
    }

    /// `qp` or `scp`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Qp => "qp",
            Self::Scp => "scp",
        }
    }

    /// `QP` or `SCP`, for titles.
    pub fn title(self) -> &'static str {
        match self {
            Self::Qp => "QP",
            Self::Scp => "SCP",
        }
    }

    /// Whether the reference bounds every path of the same N from below.
    pub fn is_lower_bound(self) -> bool {
        self == Self::Qp
    }
}

/// A reference trajectory over N steps of dt (QP or SCP).
#[derive(Debug, Clone)]
pub struct DiscreteRef<const NX: usize, const NU: usize> {
    /// `qp` or `scp`.
    pub solver: ReferenceKind,
    /// How it was started (`naive`, `path`) for SCP; empty for the QP.
    pub warm_start: &'static str,
    /// Solver status name.
    pub status: String,
    /// Whether a usable optimum came out.
    pub solved: bool,
    /// J (re-simulated for SCP).
    pub cost: Option<f64>,
    /// x_0..x_N.
    pub states: Vec<SVector<f64, NX>>,
    /// u_0..u_{N-1}.
    pub controls: Vec<SVector<f64, NU>>,
    /// Steps N.
    pub n_steps: usize,
    /// dt.
    pub dt: f64,
    /// max |u|.
    pub max_abs_control: f64,
    /// Solve time (s).
    pub solve_time: f64,
    /// Among obstacles: whether this solve ignores them (the plain QP: a relaxation, a lower
    /// bound, its path may cross them) or is the certified global optimum (`global`).
    pub among_obstacles: AmongObstacles,
}

/// What a discrete reference is when the problem has obstacles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AmongObstacles {
    /// The problem has none.
    NoObstacles,
    /// It ignores them: a relaxation (lower bound), drawn and labelled as such.
    Relaxation,
    /// The branch and bound over the faces: the global optimum (or a bracket).
    Global,
    /// The local trap: the local optimum reached from the obstacle-free optimum by pushing
    /// it out through the nearest faces (linear systems).
    LocalTrap,
    /// SCP among the obstacles from a planner's path (nonlinear systems): best known.
    BestKnown,
}

impl<const NX: usize, const NU: usize> DiscreteRef<NX, NU> {
    /// The legend and table label, e.g. `qp`, `scp (from path)`, `qp (relaxation)`, `global`.
    pub fn label(&self) -> String {
        match self.among_obstacles {
            AmongObstacles::Global => "global".into(),
            AmongObstacles::LocalTrap => "local trap (from the relaxation)".into(),
            AmongObstacles::BestKnown => "scp among obstacles (from path, best known)".into(),
            AmongObstacles::Relaxation => match self.solver {
                ReferenceKind::Qp => "qp (relaxation)".into(),
                // A local optimum of the relaxed problem bounds nothing.
                ReferenceKind::Scp => format!("scp (from {}, ignores obstacles)", self.warm_start),
            },
            AmongObstacles::NoObstacles if self.warm_start.is_empty() => self.solver.to_string(),
            AmongObstacles::NoObstacles => format!("{} (from {})", self.solver, self.warm_start),
        }
    }

    /// The name of its entity in the recording (`qp`, `scp_path`, `qp_relaxation`, `global`).
    pub fn entity_name(&self) -> String {
        match (self.among_obstacles, self.warm_start) {
            (AmongObstacles::Global, _) => "global".into(),
            (AmongObstacles::LocalTrap, _) => "local_trap".into(),
            (AmongObstacles::BestKnown, _) => "scp_best_known".into(),
            (AmongObstacles::Relaxation, _) => format!("{}_relaxation", self.solver),
            (AmongObstacles::NoObstacles, "") => self.solver.to_string(),
            (AmongObstacles::NoObstacles, w) => format!("{}_{w}", self.solver),
        }
    }

    /// Whether it prices the problem's own constraints (not a relaxation).
    pub fn is_reference(&self) -> bool {
        self.among_obstacles != AmongObstacles::Relaxation
    }
}

/// The certified global optimum among the obstacles at `n` steps from `problem.x0` (linear
/// systems), `path` (a planner's controls of `n` steps) as its first incumbent.
pub fn global<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    n: usize,
    terminal: Terminal,
    path: Option<&[SVector<f64, NU>]>,
) -> anyhow::Result<DiscreteRef<NX, NU>> {
    let path = path.filter(|c| c.len() == n);
    let settings = super::obstacle_gaps::settings();
    let g = reference::global_optimum(problem, n, terminal, path, &settings)?;
    Ok(global_of(&g, problem.dt))
}

/// The reference of a branch and bound already solved (`g`, at steps of `dt`): what
/// [`global`] returns for it.
pub fn global_of<const NX: usize, const NU: usize>(
    g: &reference::GlobalSolution<NX, NU>,
    dt: f64,
) -> DiscreteRef<NX, NU> {
    DiscreteRef {
        solver: ReferenceKind::Qp,
        warm_start: "",
        status: g.status.name().to_string(),
        solved: g.cost.is_some(),
        cost: g.cost,
        max_abs_control: g.controls.iter().map(|u| u.amax()).fold(0.0, f64::max),
        states: g.states.clone(),
        controls: g.controls.clone(),
        n_steps: g.n_steps,
        dt,
        solve_time: g.solve_time,
        among_obstacles: AmongObstacles::Global,
    }
}

/// The local trap at `n` steps from `problem.x0` (linear systems among obstacles).
pub fn local_trap<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    n: usize,
    terminal: Terminal,
) -> anyhow::Result<DiscreteRef<NX, NU>> {
    let started = std::time::Instant::now();
    let l = reference::local_from_relaxation(problem, n, terminal, reference::LOCAL_TRAP_ROUNDS)?;
    Ok(local_trap_of(
        &l,
        n,
        problem.dt,
        started.elapsed().as_secs_f64(),
    ))
}

/// The reference of a local trap already found (`l`, `n` steps of `dt`, found in `seconds`):
/// what [`local_trap`] returns for it.
pub fn local_trap_of<const NX: usize, const NU: usize>(
    l: &reference::LocalTrap<NX, NU>,
    n: usize,
    dt: f64,
    seconds: f64,
) -> DiscreteRef<NX, NU> {
    DiscreteRef {
        solver: ReferenceKind::Qp,
        warm_start: "",
        status: l.outcome.clone(),
        solved: l.cost.is_some(),
        cost: l.cost,
        max_abs_control: l.controls.iter().map(|u| u.amax()).fold(0.0, f64::max),
        states: l.states.clone(),
        controls: l.controls.clone(),
        n_steps: n,
        dt,
        solve_time: seconds,
        among_obstacles: AmongObstacles::LocalTrap,
    }
}

/// SCP among the obstacles at `n` steps from `problem.x0`, warm-started from `controls` (a
/// planner's path) and holding its class: a best known cost (nonlinear systems).
pub fn scp_among_obstacles<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    n: usize,
    terminal: Terminal,
    controls: &[SVector<f64, NU>],
) -> anyhow::Result<DiscreteRef<NX, NU>> {
    let s = reference::solve_scp_among_obstacles(
        problem,
        n,
        terminal,
        controls,
        &super::obstacle_gaps::scp_options(),
        &super::obstacle_gaps::obstacle_scp_options(),
    )?;
    Ok(DiscreteRef {
        solver: ReferenceKind::Scp,
        warm_start: "path",
        status: if s.best_known {
            "best_known".to_string()
        } else {
            s.scp.status.name().to_string()
        },
        solved: s.best_known,
        cost: s.cost,
        max_abs_control: s.scp.max_abs_control,
        states: s.scp.states,
        controls: s.scp.controls,
        n_steps: n,
        dt: problem.dt,
        solve_time: s.solve_time,
        among_obstacles: AmongObstacles::BestKnown,
    })
}

/// How a solve that ignores obstacles stands in `problem`.
fn ignoring_obstacles<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
) -> AmongObstacles {
    if problem.obstacles.is_empty() {
        AmongObstacles::NoObstacles
    } else {
        AmongObstacles::Relaxation
    }
}

/// The QP at `n` steps from `problem.x0`.
pub fn qp<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    n: usize,
    terminal: Terminal,
) -> anyhow::Result<DiscreteRef<NX, NU>> {
    let q = reference::solve_qp(problem, n, terminal, QpOptions { state_box: true })?;
    let solved = q.status.is_solved();
    Ok(DiscreteRef {
        solver: ReferenceKind::Qp,
        warm_start: "",
        status: q.status.name().to_string(),
        solved,
        cost: q.cost.filter(|_| solved),
        states: q.states,
        controls: q.controls,
        n_steps: n,
        dt: q.dt,
        max_abs_control: q.max_abs_control,
        solve_time: q.solve_time,
        among_obstacles: ignoring_obstacles(problem),
    })
}

/// SCP at `n` steps from `problem.x0`, from a naive start or from `controls` (a path).
pub fn scp<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    n: usize,
    terminal: Terminal,
    controls: Option<&[SVector<f64, NU>]>,
) -> anyhow::Result<DiscreteRef<NX, NU>> {
    let warm = match controls {
        Some(c) => WarmStart::Controls(c.to_vec()),
        None => WarmStart::Naive,
    };
    let s = reference::solve_scp(problem, n, terminal, &warm, &ScpOptions::default())?;
    let solved = s.status.is_solved() && s.feasible;
    Ok(DiscreteRef {
        solver: ReferenceKind::Scp,
        warm_start: if controls.is_some() { "path" } else { "naive" },
        status: s.status.name().to_string(),
        solved,
        cost: solved.then_some(s.cost),
        states: s.states,
        controls: s.controls,
        n_steps: n,
        dt: s.dt,
        max_abs_control: s.max_abs_control,
        solve_time: s.solve_time,
        among_obstacles: ignoring_obstacles(problem),
    })
}

/// The own-horizon reference from a naive start: the QP, or SCP from zero controls.
pub fn own_naive<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    n: usize,
) -> anyhow::Result<DiscreteRef<NX, NU>> {
    let ball = Terminal::goal_ball(problem.goal_tol);
    match ReferenceKind::of(problem) {
        ReferenceKind::Qp => qp(problem, n, ball),
        ReferenceKind::Scp => scp(problem, n, ball, None),
    }
}

impl std::fmt::Display for ReferenceKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
