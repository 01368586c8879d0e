//! The one collision rule every planner, reference check and re-check uses.
//!
//! A step from knot x_k under a constant control u is checked at the instants
//! t_k + j dt / m, j = 1..m, where m is `[collision] checks_per_step`; the last instant is the
//! knot x_{k+1} itself, which the caller has already integrated. For a linear system with the
//! `exact` integrator the states in between are x(τ_j) = e^{A τ_j} x_k + Γ(τ_j) u with
//! Γ(τ) = ∫_0^τ e^{A s} ds B, precomputed once (the references impose exactly these); other
//! integrators reach them by integrating the sub-intervals of dt / m in turn with the same
//! method. Nothing here allocates per check.

use nalgebra::{SMatrix, SVector};

use crate::integrator::{IntegratorKind, Propagator, ZeroOrderHold};
use crate::obstacles::Obstacles;
use crate::problem::Problem;
use crate::system::System;

/// How the states between two knots are reached.
#[derive(Debug, Clone)]
enum Between<const NX: usize, const NU: usize, S: System<NX, NU>> {
    /// x(τ_j) = E_j x_k + G_j u for j = 1..m-1.
    Exact(Vec<(SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>)>),
    /// m - 1 chained steps of dt / m.
    Substeps(Propagator<NX, NU, S>),
}

/// Checks steps against a problem's obstacles at its checked instants.
#[derive(Debug, Clone)]
pub struct CollisionChecker<const NX: usize, const NU: usize, S: System<NX, NU>> {
    obstacles: Obstacles,
    checks: u32,
    between: Between<NX, NU, S>,
}

impl<const NX: usize, const NU: usize, S: System<NX, NU>> CollisionChecker<NX, NU, S> {
    /// The checker of `problem` for steps taken by `propagator` (the problem's
    /// `checks_per_step`).
    pub fn new(problem: &Problem<NX, NU, S>, propagator: &Propagator<NX, NU, S>) -> Self {
        Self::with_checks(problem, propagator, problem.obstacles.checks_per_step())
    }

    /// The checker at `checks` instants per step (the dense re-check uses
    /// [`crate::obstacles::DENSE_RECHECK_FACTOR`] times the problem's).
    pub fn with_checks(
        problem: &Problem<NX, NU, S>,
        propagator: &Propagator<NX, NU, S>,
        checks: u32,
    ) -> Self {
        let checks = checks.max(1);
        let dt = propagator.dt();
        let between = match (propagator.kind(), problem.system.linear_form()) {
            (IntegratorKind::Exact, Some(lin)) => {
                let mats = if problem.obstacles.is_empty() {
                    Vec::new()
                } else {
                    (1..checks)
                        .map(|j| {
                            let zoh = ZeroOrderHold::new(
                                &lin.a,
                                &lin.b,
                                dt * f64::from(j) / f64::from(checks),
                            );
                            (zoh.ad, zoh.bd)
                        })
                        .collect()
                };
                Between::Exact(mats)
            }
            (kind, _) => {
                let kind = match kind {
                    IntegratorKind::Rk4 { steps } => IntegratorKind::Rk4 {
                        steps: steps.div_ceil(checks).max(1),
                    },
                    other => other,
                };
                let sub = Propagator::new(
                    problem.system.clone(),
                    *propagator.cost(),
                    dt / f64::from(checks),
                    kind,
                )
                .expect("the same integrator as the planner's");
                Between::Substeps(sub)
            }
        };
        Self {
            obstacles: problem.obstacles.clone(),
            checks,
            between,
        }
    }

    /// No obstacle: every step is free.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.obstacles.is_empty()
    }

    /// The obstacles checked.
    pub fn obstacles(&self) -> &Obstacles {
        &self.obstacles
    }

    /// Checked instants per step.
    pub fn checks_per_step(&self) -> u32 {
        self.checks
    }

    /// Whether state `x` collides.
    #[inline]
    pub fn state_collides(&self, x: &SVector<f64, NX>) -> bool {
        self.obstacles.collides(x)
    }

    /// Whether the step from `x` under `u`, which ends at the knot `x_next`, collides at one
    /// of its checked instants (an integration failure in between counts as a collision).
    #[inline]
    pub fn step_collides(
        &self,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        x_next: &SVector<f64, NX>,
    ) -> bool {
        if self.obstacles.is_empty() {
            return false;
        }
        if self.obstacles.collides(x_next) {
            return true;
        }
        let mut hit = false;
        self.for_each_between(x, u, |xi| {
            hit = hit || xi.is_none_or(|xi| self.obstacles.collides(xi));
            !hit
        });
        hit
    }

    /// Calls `f` with each state strictly between the knots, in time order (`None` when an
    /// integration failed); stops early when `f` returns false.
    pub fn for_each_between(
        &self,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        mut f: impl FnMut(Option<&SVector<f64, NX>>) -> bool,
    ) {
        match &self.between {
            Between::Exact(mats) if mats.len() + 1 == self.checks as usize => {
                for (e, g) in mats {
                    let xi = e * x + g * u;
                    if !f(Some(&xi)) {
                        return;
                    }
                }
            }
            Between::Exact(_) => {
                // Built for an obstacle-free problem: no matrices, nothing to check.
            }
            Between::Substeps(sub) => {
                let mut xi = *x;
                for _ in 1..self.checks {
                    match sub.step(&xi, 0.0, u) {
                        Ok((xn, _)) => xi = xn,
                        Err(_) => {
                            f(None);
                            return;
                        }
                    }
                    if !f(Some(&xi)) {
                        return;
                    }
                }
            }
        }
    }

    /// The deepest penetration into an obstacle along a path of knots `states` (N + 1)
    /// driven by `controls` (N), at every checked instant of every step (0 when free).
    pub fn path_penetration(
        &self,
        states: &[SVector<f64, NX>],
        controls: &[SVector<f64, NU>],
    ) -> f64 {
        let mut worst = states
            .first()
            .map_or(0.0, |x| self.obstacles.penetration(x));
        for (k, u) in controls.iter().enumerate() {
            if k + 1 >= states.len() {
                break;
            }
            self.for_each_between(&states[k], u, |xi| {
                if let Some(xi) = xi {
                    worst = worst.max(self.obstacles.penetration(xi));
                }
                true
            });
            worst = worst.max(self.obstacles.penetration(&states[k + 1]));
        }
        worst
    }
}
