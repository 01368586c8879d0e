//! The QP of [`crate::solve_qp`]'s sparse formulation with extra face rows at checked
//! instants, assembled once per horizon, and its certified lower bound.
//!
//! Variables z = (u_0..u_{N-1}, x_1..x_N) as in the sparse QP; rows: the dynamics (and the
//! exact terminal) as the zero cone, then the control box, the state box on x_1..x_N and the
//! face rows "n · P x(τ) >= offset + margin" as the nonnegative cone, then the goal ball as a
//! second-order cone. The checked state x(τ_j) of step k is E_j x_k + G_j u_k (the exact
//! zero-order hold over τ_j = j dt / m), the knot x_{k+1} itself for j = m.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SecondOrderConeT, SolverStatus,
    SupportedConeT, ZeroConeT,
};
use nalgebra::{SMatrix, SVector};
use ocp::integrator::ZeroOrderHold;
use ocp::obstacles::{Face, Obstacle};
use ocp::{Problem, System};

use crate::error::ReferenceError;
use crate::qp::{QP_TOLERANCE, QpData, Rows, sparse_cost_matrix, sparse_rows};
use crate::terminal::Terminal;

/// One checked instant of one step and one obstacle: `instant = k m + (j - 1)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Pair {
    pub instant: usize,
    pub obstacle: usize,
}

/// A face row: the checked state of `pair` outside `face` by at least `margin`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FaceRow {
    pub pair: Pair,
    pub face: Face,
    pub margin: f64,
}

/// The assembled program of one horizon N: everything but the face rows.
pub(crate) struct ObstacleQp<const NX: usize, const NU: usize> {
    pub n: usize,
    /// Checked instants per step.
    pub m: usize,
    pub data: QpData<NX, NU>,
    pub x0: SVector<f64, NX>,
    pub goal: SVector<f64, NX>,
    pub terminal: Terminal,
    /// (u_min, u_max).
    pub control_box: (SVector<f64, NU>, SVector<f64, NU>),
    /// (x_min, x_max), imposed on x_1..x_N.
    pub state_box: (SVector<f64, NX>, SVector<f64, NX>),
    /// (E_j, G_j) for j = 1..m-1 (index j - 1).
    pub between: Vec<(SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>)>,
    pub obstacles: Vec<Obstacle>,
    /// Each obstacle's faces (empty for a disc).
    pub faces: Vec<Vec<Face>>,
    /// Dynamics (+ exact terminal) rows, then the control and state boxes.
    base: Rows,
    n_zero: usize,
    p: CscMatrix<f64>,
}

/// What one solve of the program returned.
pub(crate) struct Solved<const NU: usize> {
    pub status: SolverStatus,
    /// u_0..u_{N-1} (Clarabel's primal, when it returned one).
    pub controls: Vec<SVector<f64, NU>>,
    /// The certified lower bound on the program's optimum, time cost included (see
    /// [`ObstacleQp::solve`]); -inf unless solved.
    pub bound: f64,
    /// Clarabel's own dual objective plus the time cost (compared with `bound` in tests).
    #[cfg_attr(not(test), allow(dead_code))]
    pub dual_objective: f64,
    pub solve_time: f64,
    pub iterations: u32,
}

impl<const NX: usize, const NU: usize> ObstacleQp<NX, NU> {
    /// Validate and assemble the program of `n` steps.
    pub fn new<S: System<NX, NU>>(
        problem: &Problem<NX, NU, S>,
        n: usize,
        terminal: Terminal,
    ) -> Result<Self, ReferenceError> {
        let data = QpData::new(problem, n, terminal)?;
        let lin = problem
            .system
            .linear_form()
            .ok_or(ReferenceError::NotLinear(problem.system.name()))?;
        let obstacles = problem.obstacles.as_slice().to_vec();
        for o in &obstacles {
            if o.axes[0] >= NX || o.axes[1] >= NX || o.axes[0] == o.axes[1] {
                return Err(ReferenceError::BadProblem(
                    "obstacle axes must be two distinct state coordinates",
                ));
            }
        }
        let m = problem.obstacles.checks_per_step().max(1) as usize;
        let between = if obstacles.is_empty() {
            Vec::new()
        } else {
            (1..m)
                .map(|j| {
                    let zoh = ZeroOrderHold::new(&lin.a, &lin.b, data.dt * j as f64 / m as f64);
                    (zoh.ad, zoh.bd)
                })
                .collect()
        };
        let faces = obstacles.iter().map(Obstacle::faces).collect();
        let mut qp = Self {
            n,
            m,
            data,
            x0: problem.x0,
            goal: problem.goal,
            terminal,
            control_box: (problem.control_box.min, problem.control_box.max),
            state_box: (problem.state_box.min, problem.state_box.max),
            between,
            obstacles,
            faces,
            base: Rows::default(),
            n_zero: 0,
            p: CscMatrix::new_from_triplets(0, 0, vec![], vec![], vec![]),
        };
        qp.assemble(problem);
        Ok(qp)
    }

    /// Column of u_k,i.
    pub fn u(&self, k: usize, i: usize) -> usize {
        k * NU + i
    }

    /// Column of x_k,i, k = 1..=N.
    pub fn x(&self, k: usize, i: usize) -> usize {
        self.n * NU + (k - 1) * NX + i
    }

    fn n_vars(&self) -> usize {
        self.n * (NU + NX)
    }

    /// Checked instants of the horizon (N m).
    pub fn instants(&self) -> usize {
        self.n * self.m
    }

    /// Pairs (instant, obstacle) of the horizon.
    pub fn pairs(&self) -> usize {
        self.instants() * self.obstacles.len()
    }

    /// The pair of index `p` = instant · n_obstacles + obstacle.
    pub fn pair(&self, p: usize) -> Pair {
        let n_obs = self.obstacles.len();
        Pair {
            instant: p / n_obs,
            obstacle: p % n_obs,
        }
    }

    /// The dynamics, the exact terminal, the control and state boxes, and P: the QP's own
    /// sparse assembly ([`crate::qp::sparse_rows`]).
    fn assemble<S: System<NX, NU>>(&mut self, problem: &Problem<NX, NU, S>) {
        let (rows, n_zero) = sparse_rows(problem, &self.data, self.n, self.terminal);
        self.n_zero = n_zero;
        self.p = sparse_cost_matrix(&self.data, self.n);
        self.base = rows;
    }

    /// Append the row "checked state of `row.pair` outside `row.face` by `row.margin`":
    /// s = b - A z >= 0 with A z = -n · P x(τ) and b = -(offset + margin) (+ the x_0 part).
    fn push_face(&self, rows: &mut Rows, row: &FaceRow) {
        let (k, j) = (row.pair.instant / self.m, row.pair.instant % self.m + 1);
        let o = &self.obstacles[row.pair.obstacle];
        let nrm = row.face.normal;
        let rhs = -(row.face.offset + row.margin);
        if j == self.m {
            let entries = [
                (self.x(k + 1, o.axes[0]), -nrm[0]),
                (self.x(k + 1, o.axes[1]), -nrm[1]),
            ];
            rows.push(entries, rhs);
            return;
        }
        let (e, g) = &self.between[j - 1];
        let cx = e.row(o.axes[0]) * nrm[0] + e.row(o.axes[1]) * nrm[1];
        let cu = g.row(o.axes[0]) * nrm[0] + g.row(o.axes[1]) * nrm[1];
        let controls = (0..NU).map(|i| (self.u(k, i), -cu[i]));
        if k == 0 {
            rows.push(controls, rhs + (cx * self.x0)[0]);
        } else {
            let states = (0..NX).map(|i| (self.x(k, i), -cx[i]));
            rows.push(controls.chain(states), rhs);
        }
    }

    /// Solve the program with `face_rows` added.
    ///
    /// The bound is certified independently of Clarabel's accuracy: Clarabel's multipliers of
    /// the inequality rows are projected onto their (self-dual) cones, the multipliers of the
    /// dynamics rows are recomputed by the backward (costate) recursion that makes the
    /// Lagrangian independent of the states, and the Lagrangian's minimum over the controls
    /// is taken in closed form (P = diag(dt r) > 0 on the controls). That value of the dual
    /// function is a lower bound on the program's optimum for any multipliers (weak duality),
    /// up to floating-point rounding; it equals the optimum at Clarabel's optimal ones.
    ///
    /// A solve that ends without an answer (neither solved, almost solved, nor certified
    /// infeasible) is repeated once with Clarabel's equilibration, presolve and iterative
    /// refinement on ([`robust_settings`]): badly scaled scenes (positions of metres, dt of a
    /// second) otherwise leave nodes unresolved, each holding the global bound at its
    /// parent's.
    ///
    /// A reduced-accuracy answer (`AlmostSolved`) is kept: the node's bound does not rest on
    /// the solver's accuracy. [`ObstacleQp::solve_accurate`] repeats that one too.
    pub fn solve(&self, face_rows: &[FaceRow]) -> Result<Solved<NU>, ReferenceError> {
        self.solve_retrying(face_rows, false)
    }

    /// [`ObstacleQp::solve`], repeated with [`robust_settings`] also after an `AlmostSolved`:
    /// for restrictions, whose solution must be accurate to become an incumbent.
    pub fn solve_accurate(&self, face_rows: &[FaceRow]) -> Result<Solved<NU>, ReferenceError> {
        self.solve_retrying(face_rows, true)
    }

    fn solve_retrying(
        &self,
        face_rows: &[FaceRow],
        accurate: bool,
    ) -> Result<Solved<NU>, ReferenceError> {
        let fast = self.solve_with(face_rows, settings())?;
        let answered = match fast.status {
            SolverStatus::Solved | SolverStatus::PrimalInfeasible => true,
            SolverStatus::AlmostSolved => !accurate,
            _ => false,
        };
        if answered {
            return Ok(fast);
        }
        self.solve_with(face_rows, robust_settings())
    }

    /// [`ObstacleQp::solve`] with other Clarabel settings.
    pub fn solve_with(
        &self,
        face_rows: &[FaceRow],
        settings: DefaultSettings<f64>,
    ) -> Result<Solved<NU>, ReferenceError> {
        let mut rows = Rows {
            i: self.base.i.clone(),
            j: self.base.j.clone(),
            v: self.base.v.clone(),
            b: self.base.b.clone(),
        };
        for row in face_rows {
            self.push_face(&mut rows, row);
        }
        let n_nonneg = rows.len() - self.n_zero;
        let mut cones: Vec<SupportedConeT<f64>> =
            vec![ZeroConeT(self.n_zero), NonnegativeConeT(n_nonneg)];
        if let Terminal::Ball { tol } = self.terminal {
            rows.push([], tol);
            for i in 0..NX {
                rows.push([(self.x(self.n, i), -1.0)], -self.goal[i]);
            }
            cones.push(SecondOrderConeT(NX + 1));
        }
        let a = CscMatrix::new_from_triplets(
            rows.len(),
            self.n_vars(),
            rows.i.clone(),
            rows.j.clone(),
            rows.v.clone(),
        );
        let q = vec![0.0; self.n_vars()];
        let mut solver = DefaultSolver::new(&self.p, &q, &a, &rows.b, &cones, settings)
            .map_err(|e| ReferenceError::Solver(e.to_string()))?;
        solver.solve();
        let sol = &solver.solution;
        let time_cost = self.data.time_cost(self.n);
        let solved = matches!(
            sol.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        );
        let controls = if solved {
            (0..self.n)
                .map(|k| SVector::from_fn(|i, _| sol.x[self.u(k, i)]))
                .collect()
        } else {
            Vec::new()
        };
        let bound = if solved {
            self.dual_bound(&rows, n_nonneg, &sol.z) + time_cost
        } else {
            f64::NEG_INFINITY
        };
        Ok(Solved {
            status: sol.status,
            controls,
            bound,
            dual_objective: sol.obj_val_dual + time_cost,
            solve_time: sol.solve_time,
            iterations: sol.iterations,
        })
    }

    /// The dual function at Clarabel's multipliers `z`, repaired to be dual feasible (see
    /// [`ObstacleQp::solve`]); energy only.
    fn dual_bound(&self, rows: &Rows, n_nonneg: usize, z: &[f64]) -> f64 {
        let n = self.n;
        let n_dyn = n * NX;
        let mut z = z.to_vec();
        let nonneg = self.n_zero..self.n_zero + n_nonneg;
        for zi in &mut z[nonneg.clone()] {
            *zi = zi.max(0.0);
        }
        if nonneg.end < z.len() {
            // The second-order cone (t, v): Euclidean projection.
            let (t, v) = z[nonneg.end..].split_first_mut().expect("the ball's rows");
            let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            if norm <= -*t {
                *t = 0.0;
                v.iter_mut().for_each(|x| *x = 0.0);
            } else if norm > *t {
                let s = 0.5 * (*t + norm);
                v.iter_mut().for_each(|x| *x *= s / norm);
                *t = s;
            }
        }
        // w = A' z over every row but the dynamics (whose multipliers are recomputed).
        let mut w = vec![0.0; self.n_vars()];
        let mut constant = 0.0;
        for t in 0..rows.i.len() {
            if rows.i[t] >= n_dyn {
                w[rows.j[t]] += rows.v[t] * z[rows.i[t]];
            }
        }
        for (r, b) in rows.b.iter().enumerate().skip(n_dyn) {
            constant -= b * z[r];
        }
        // Stationarity in x_k: nu_{k-1} - A_d' nu_k + w_{x_k} = 0 (nu_N = 0).
        let (ad, bd) = (self.data.zoh.ad, self.data.zoh.bd);
        let mut nu = SVector::<f64, NX>::zeros();
        let mut energy_part = 0.0;
        for k in (0..n).rev() {
            // nu_k = A_d' nu_{k+1} - w_{x_{k+1}}: the column of x_{k+1} vanishes.
            let wx = SVector::<f64, NX>::from_fn(|i, _| w[self.x(k + 1, i)]);
            nu = ad.transpose() * nu - wx;
            let c = SVector::<f64, NU>::from_fn(|i, _| w[self.u(k, i)]) - bd.transpose() * nu;
            for i in 0..NU {
                energy_part -= 0.5 * c[i] * c[i] / (self.data.dt * self.data.weights[i]);
            }
        }
        // The dynamics rows' constant: b_0 = A_d x_0.
        constant -= nu.dot(&(ad * self.x0));
        constant + energy_part
    }

    /// x_0..x_N from x_0 under the exact zero-order hold.
    pub fn rollout(&self, controls: &[SVector<f64, NU>]) -> Vec<SVector<f64, NX>> {
        let mut states = Vec::with_capacity(controls.len() + 1);
        states.push(self.x0);
        for u in controls {
            let x = *states.last().expect("x_0");
            states.push(self.data.zoh.ad * x + self.data.zoh.bd * u);
        }
        states
    }

    /// The checked states x(t_k + j dt / m), j = 1..m, of every step, in time order.
    pub fn checked_states(
        &self,
        states: &[SVector<f64, NX>],
        controls: &[SVector<f64, NU>],
    ) -> Vec<SVector<f64, NX>> {
        checked_states(self.m, &self.between, states, controls)
    }

    /// The energy and time cost of `controls`.
    pub fn cost(&self, controls: &[SVector<f64, NU>]) -> f64 {
        let energy: f64 = controls
            .iter()
            .map(|u| 0.5 * self.data.dt * u.component_mul(u).dot(&self.data.weights))
            .sum();
        energy + self.data.time_cost(controls.len())
    }
}

/// Clarabel's settings for every node: [`crate::solve_qp`]'s tolerances; without iterative
/// refinement, equilibration and presolve (the programs are small and well scaled: 40% less
/// time per solve, the same iterations; the bounds do not rest on the solver's accuracy).
pub(crate) fn settings() -> DefaultSettings<f64> {
    DefaultSettings {
        verbose: false,
        tol_gap_abs: QP_TOLERANCE,
        tol_gap_rel: QP_TOLERANCE,
        tol_feas: QP_TOLERANCE,
        iterative_refinement_enable: false,
        equilibrate_enable: false,
        presolve_enable: false,
        ..DefaultSettings::default()
    }
}

/// The settings of a second attempt at a node: [`settings`] with Clarabel's equilibration,
/// presolve and iterative refinement as by default.
pub(crate) fn robust_settings() -> DefaultSettings<f64> {
    DefaultSettings {
        verbose: false,
        tol_gap_abs: QP_TOLERANCE,
        tol_gap_rel: QP_TOLERANCE,
        tol_feas: QP_TOLERANCE,
        max_iter: 400,
        ..DefaultSettings::default()
    }
}

/// The checked states of a path: step k at j = 1..m (the knot x_{k+1} for j = m).
pub(crate) fn checked_states<const NX: usize, const NU: usize>(
    m: usize,
    between: &[(SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>)],
    states: &[SVector<f64, NX>],
    controls: &[SVector<f64, NU>],
) -> Vec<SVector<f64, NX>> {
    let mut out = Vec::with_capacity(controls.len() * m);
    for (k, u) in controls.iter().enumerate() {
        for (e, g) in between.iter().take(m - 1) {
            out.push(e * states[k] + g * u);
        }
        out.push(states[k + 1]);
    }
    out
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector1;
    use ocp::IntegratorKind;

    use super::tests_support::problem;
    use super::*;

    #[test]
    fn the_repaired_dual_bound_matches_clarabel_and_stays_below_the_primal() {
        let p = problem();
        for terminal in [Terminal::Exact, Terminal::goal_ball(0.1)] {
            let qp = ObstacleQp::new(&p, 18, terminal).unwrap();
            // No face, then every checked instant of steps 3..8 left of the box (active).
            let left = qp.faces[0][1];
            let rows: Vec<FaceRow> = (12..32)
                .map(|instant| FaceRow {
                    pair: Pair {
                        instant,
                        obstacle: 0,
                    },
                    face: left,
                    margin: 0.0,
                })
                .collect();
            for rows in [&[][..], &rows[..]] {
                let s = qp.solve(rows).unwrap();
                assert_eq!(s.status, SolverStatus::Solved);
                let primal = qp.cost(&s.controls);
                assert!(s.bound <= primal + 1e-12, "{} > {primal}", s.bound);
                assert!(
                    (primal - s.bound) < 1e-7 * primal,
                    "bound {} primal {primal}",
                    s.bound
                );
                assert!((s.dual_objective - s.bound).abs() < 1e-7 * primal);
            }
        }
    }

    #[test]
    fn the_checked_states_are_the_collision_checkers() {
        let p = problem();
        let qp = ObstacleQp::new(&p, 5, Terminal::Exact).unwrap();
        let controls: Vec<_> = (0..5).map(|k| Vector1::new(k as f64 - 2.0)).collect();
        let states = qp.rollout(&controls);
        let points = qp.checked_states(&states, &controls);
        let prop = p.propagator_with(IntegratorKind::Exact).unwrap();
        let checker = p.collision_checker(&prop);
        let mut expected = Vec::new();
        for k in 0..5 {
            checker.for_each_between(&states[k], &controls[k], |x| {
                expected.push(*x.unwrap());
                true
            });
            expected.push(states[k + 1]);
        }
        assert_eq!(points.len(), expected.len());
        for (a, b) in points.iter().zip(&expected) {
            assert!((a - b).amax() < 1e-15);
        }
    }
}

#[cfg(test)]
mod tests_support {
    use nalgebra::{Vector1, Vector2};
    use ocp::obstacles::{Obstacle, Obstacles, Shape};
    use ocp::{BoxBounds, IntegratorKind, Oscillator, Problem, RunningCost};

    pub(super) fn problem() -> Problem<2, 1, Oscillator> {
        Problem {
            system: Oscillator { omega: 1.0 },
            cost: RunningCost::control_energy(),
            x0: Vector2::zeros(),
            goal: Vector2::new(1.0, 1.0),
            goal_tol: 0.1,
            state_box: BoxBounds::new(Vector2::repeat(-2.0), Vector2::repeat(2.0)),
            control_box: BoxBounds::new(Vector1::new(-3.0), Vector1::new(3.0)),
            dt: 0.1,
            t_max: 100.0,
            integrator: IntegratorKind::Exact,
            obstacles: Obstacles::new(
                vec![Obstacle {
                    name: "box".into(),
                    axes: [0, 1],
                    shape: Shape::Box {
                        min: [-0.1, 0.3],
                        max: [0.4, 0.6],
                    },
                }],
                4,
            ),
        }
    }
}
