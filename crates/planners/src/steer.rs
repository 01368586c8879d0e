//! Goal connection for linear systems: the exact minimum-energy control sequence that takes a
//! node into the goal ball in m steps of the zero-order hold.
//!
//! After m steps from x, x_m = A_d^m x + sum_{j<m} A_d^(m-1-j) B_d u_j. Reaching a point y
//! with least energy sum dt/2 u_j^T R u_j takes u_j = R^-1 (A_d^(m-1-j) B_d)^T W_m^-1 (y - A_d^m x)
//! with the Gramian W_m = sum_j A_d^j B_d R^-1 (A_d^j B_d)^T, at energy
//! dt/2 (y - z)^T W_m^-1 (y - z), z = A_d^m x. The best y in the ball |y - g| <= tol solves a
//! one-dimensional problem in the eigenbasis of W_m (a trust-region subproblem), done here
//! by bisection. Control bounds are checked afterwards; the state box by re-simulation.
//!
//! With a time weight rho the m steps also cost rho m dt, whatever the controls: the least
//! energy connection of m steps is then the cheapest of m steps, and connections of
//! different m are compared (and held against the budget) by energy + rho m dt.

use nalgebra::{SMatrix, SVector};
use ocp::integrator::ZeroOrderHold;
use ocp::{Problem, System};

use crate::steering::zoh::discrete_gramians;

/// Per number of steps m, the eigen-decomposition of W_m.
#[derive(Debug, Clone, Copy)]
struct Horizon<const NX: usize> {
    /// A_d^m.
    ad_m: SMatrix<f64, NX, NX>,
    /// Orthonormal eigenvectors of W_m (columns).
    q: SMatrix<f64, NX, NX>,
    /// Eigenvalues of W_m^-1 (1 / those of W_m); `None` if W_m is singular.
    p: Option<SVector<f64, NX>>,
}

/// Minimum-energy steering into the goal ball in at most `max_steps` steps.
#[derive(Debug, Clone)]
pub(crate) struct GoalSteer<const NX: usize, const NU: usize> {
    dt: f64,
    /// rho dt: the time cost of one step.
    step_time_cost: f64,
    r_inv: SMatrix<f64, NU, NU>,
    /// g[j] = A_d^j B_d, j < max_steps.
    g: Vec<SMatrix<f64, NX, NU>>,
    /// Index m = 0..=max_steps.
    horizons: Vec<Horizon<NX>>,
    goal: SVector<f64, NX>,
    /// The ball's radius shrunk by a relative 1e-6, so re-simulation rounding stays inside.
    tol: f64,
    u_min: SVector<f64, NU>,
    u_max: SVector<f64, NU>,
}

/// A connection: its number of steps, W_m^-1 d (d the displacement to the chosen point of
/// the ball), its energy and its time cost rho m dt.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Connection<const NX: usize> {
    pub(crate) steps: u32,
    pub(crate) lam: SVector<f64, NX>,
    pub(crate) energy: f64,
    time_cost: f64,
}

impl<const NX: usize> Connection<NX> {
    /// Its cost: energy + rho m dt (the energy, to the bit, with rho = 0).
    pub(crate) fn cost(&self) -> f64 {
        self.energy + self.time_cost
    }
}

impl<const NX: usize, const NU: usize> GoalSteer<NX, NU> {
    /// The steering data of `problem` up to `max_steps` steps; `None` unless the system is
    /// linear.
    pub(crate) fn new<S: System<NX, NU>>(
        problem: &Problem<NX, NU, S>,
        max_steps: u32,
    ) -> Option<Self> {
        let lin = problem.system.linear_form()?;
        let zoh = ZeroOrderHold::new(&lin.a, &lin.b, problem.dt);
        let weights = problem.cost.energy_weights();
        let r_inv = SMatrix::<f64, NU, NU>::from_diagonal(&weights.map(|w| 1.0 / w));
        let mut horizons = Vec::with_capacity(max_steps as usize + 1);
        horizons.push(Horizon {
            ad_m: SMatrix::identity(),
            q: SMatrix::identity(),
            p: None,
        });
        let g = discrete_gramians(&zoh, &r_inv, max_steps, |_, gram| {
            horizons.push(Horizon {
                ad_m: gram.ad_n,
                q: gram.q,
                p: gram.regular.then(|| gram.eigenvalues.map(|v| 1.0 / v)),
            });
        });
        Some(Self {
            dt: problem.dt,
            step_time_cost: problem.cost.time_cost(problem.dt),
            r_inv,
            g,
            horizons,
            goal: problem.goal,
            tol: problem.goal_tol * (1.0 - 1e-6),
            u_min: problem.control_box.min,
            u_max: problem.control_box.max,
        })
    }

    /// Most steps a connection may take.
    pub(crate) fn max_steps(&self) -> u32 {
        self.g.len() as u32
    }

    /// The least-energy connection from `x` in `m` steps ignoring the control bounds, if
    /// W_m is regular and its cost (energy + rho m dt) is below `budget`: with the bounds
    /// ignored, a lower bound on every m-step path into the ball.
    pub(crate) fn connect_unbounded(
        &self,
        x: &SVector<f64, NX>,
        m: u32,
        budget: f64,
    ) -> Option<Connection<NX>> {
        let h = self.horizons.get(m as usize)?;
        let p = h.p?;
        // The m steps' time cost is paid whatever the controls (0 with rho = 0).
        let time_cost = self.step_time_cost * f64::from(m);
        let budget = budget - time_cost;
        // e: the free motion's offset from the goal, in the eigenbasis of W_m.
        let e = h.q.transpose() * (h.ad_m * x - self.goal);
        // A cheap lower bound first: the energy is at least dt/2 p_min dist(z, ball)^2.
        let gap = (e.norm() - self.tol).max(0.0);
        if 0.5 * self.dt * p.min() * gap * gap >= budget {
            return None;
        }
        let r2 = self.tol * self.tol;
        let dist2 = |mu: f64| -> f64 {
            (0..NX)
                .map(|i| {
                    let f = p[i] / (p[i] + mu);
                    f * f * e[i] * e[i]
                })
                .sum()
        };
        // The point of the ball nearest in the W_m^-1 metric: y - g = (P + mu)^-1 P e with
        // |y - g| = tol; mu = 0 if the free motion already ends in the ball.
        let mu = if dist2(0.0) <= r2 {
            0.0
        } else {
            let (mut lo, mut hi) = (0.0, 1.0);
            while dist2(hi) > r2 {
                hi *= 4.0;
            }
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if dist2(mid) > r2 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            hi
        };
        // d = y - z = -mu (P + mu)^-1 e; W_m^-1 d = P d (in the eigenbasis).
        let d_eig = SVector::<f64, NX>::from_fn(|i, _| -mu / (p[i] + mu) * e[i]);
        let energy = 0.5 * self.dt * (0..NX).map(|i| p[i] * d_eig[i] * d_eig[i]).sum::<f64>();
        if energy >= budget {
            return None;
        }
        let lam = h.q * d_eig.component_mul(&p);
        Some(Connection {
            steps: m,
            lam,
            energy,
            time_cost,
        })
    }

    /// The least-energy connection from `x` in `m` steps, if W_m is regular, its cost
    /// (energy + rho m dt) is below `budget` and its controls are within the bounds.
    pub(crate) fn connect(
        &self,
        x: &SVector<f64, NX>,
        m: u32,
        budget: f64,
    ) -> Option<Connection<NX>> {
        let c = self.connect_unbounded(x, m, budget)?;
        let within = (0..m).all(|j| {
            let u = self.control(&c, j);
            (0..NU).all(|i| u[i] >= self.u_min[i] && u[i] <= self.u_max[i])
        });
        within.then_some(c)
    }

    /// The control of step `j` (0-based) of connection `c`.
    pub(crate) fn control(&self, c: &Connection<NX>, j: u32) -> SVector<f64, NU> {
        let gj = &self.g[(c.steps - 1 - j) as usize];
        self.r_inv * gj.transpose() * c.lam
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use nalgebra::{DVector, Vector1, Vector2};
    use ocp::{BoxBounds, IntegratorKind, Oscillator, RunningCost};

    /// The oscillator of problems/oscillator_u2.toml with |u| <= `u_max` and the exact step
    /// (shared by the unit tests of this crate).
    pub(crate) fn problem(u_max: f64) -> Problem<2, 1, Oscillator> {
        Problem {
            system: Oscillator { omega: 1.0 },
            cost: RunningCost::control_energy(),
            x0: Vector2::zeros(),
            goal: Vector2::new(1.0, 1.0),
            goal_tol: 0.1,
            state_box: BoxBounds::new(Vector2::repeat(-2.0), Vector2::repeat(2.0)),
            control_box: BoxBounds::new(Vector1::new(-u_max), Vector1::new(u_max)),
            dt: 0.1,
            t_max: 100.0,
            integrator: IntegratorKind::Exact,
            obstacles: Default::default(),
        }
    }

    /// Least energy dt/2 |u|^2 to move the ZOH from x to exactly y in m steps, by the
    /// pseudo-inverse of the stacked input matrix (independent of the Gramian code).
    fn least_norm_energy(
        p: &Problem<2, 1, Oscillator>,
        x: Vector2<f64>,
        y: Vector2<f64>,
        m: usize,
    ) -> f64 {
        let lin = p.system.linear_form().unwrap();
        let zoh = ZeroOrderHold::new(&lin.a, &lin.b, p.dt);
        let mut g = nalgebra::DMatrix::<f64>::zeros(2, m);
        let mut ak = SMatrix::<f64, 2, 2>::identity();
        for j in (0..m).rev() {
            g.set_column(j, &(ak * zoh.bd).column(0).clone_owned());
            ak *= zoh.ad;
        }
        let d = y - ak * x;
        let u = g.pseudo_inverse(1e-14).unwrap() * DVector::from_column_slice(d.as_slice());
        0.5 * p.dt * u.norm_squared()
    }

    /// The connection is the least-energy way into the ball: its energy matches a brute-force
    /// search over the ball's boundary (least-norm controls to each of 20 000 points), its
    /// controls reach the boundary under the exact step and cost exactly that energy.
    #[test]
    fn connection_is_the_least_energy_way_into_the_ball() {
        let p = problem(100.0);
        let st = GoalSteer::new(&p, 30).unwrap();
        let prop = p.propagator().unwrap();
        for (x, m) in [
            (Vector2::new(0.0, 0.0), 18),
            (Vector2::new(0.3, -0.2), 12),
            (Vector2::new(-1.0, 0.5), 30),
            (Vector2::new(0.9, 0.7), 3),
        ] {
            let c = st
                .connect(&x, m, f64::INFINITY)
                .expect("within the wide bounds");
            let brute = (0..20_000)
                .map(|k| {
                    let th = std::f64::consts::TAU * f64::from(k) / 20_000.0;
                    // The steering aims 1e-6 inside the ball.
                    let y = p.goal + st.tol * Vector2::new(th.cos(), th.sin());
                    least_norm_energy(&p, x, y, m as usize)
                })
                .fold(f64::INFINITY, f64::min);
            assert!(
                (c.energy - brute).abs() <= 1e-6 * brute,
                "x = {x:?}, m = {m}: {} against brute force {brute}",
                c.energy
            );
            let (mut xs, mut s) = (x, 0.0);
            for j in 0..m {
                (xs, s) = prop.step(&xs, s, &st.control(&c, j)).unwrap();
            }
            let r = (xs - p.goal).norm();
            assert!(
                r <= p.goal_tol && r >= p.goal_tol * (1.0 - 1e-5),
                "ends at radius {r}"
            );
            assert!(
                (s - c.energy).abs() <= 1e-12 * c.energy.max(1.0),
                "{s} against {}",
                c.energy
            );
        }
    }

    /// No connection when the budget is below its energy, the controls would leave their
    /// bounds, or W_m is singular (one step cannot move a 2-state system anywhere); the free
    /// motion that already ends in the ball needs zero controls.
    #[test]
    fn budget_bounds_and_singular_gramians() {
        let wide = GoalSteer::new(&problem(100.0), 20).unwrap();
        let x = Vector2::new(0.0, 0.0);
        let c = wide.connect(&x, 18, f64::INFINITY).unwrap();
        assert!(wide.connect(&x, 18, c.energy).is_none());
        assert!(wide.connect(&x, 18, c.energy * 1.000_001).is_some());
        assert!(wide.connect(&x, 1, f64::INFINITY).is_none());
        let u_max = (0..18)
            .map(|j| wide.control(&c, j)[0].abs())
            .fold(0.0, f64::max);
        let tight = GoalSteer::new(&problem(0.9 * u_max), 20).unwrap();
        assert!(tight.connect(&x, 18, f64::INFINITY).is_none());
        // Free motion from a point of the ball's rotated image: x = A_d^-5 g ends at g.
        let lin = Oscillator { omega: 1.0 }.linear_form().unwrap();
        let zoh = ZeroOrderHold::new(&lin.a, &lin.b, 0.1);
        let back = zoh.ad.try_inverse().unwrap().pow(5) * Vector2::new(1.0, 1.0);
        let free = wide.connect(&back, 5, f64::INFINITY).unwrap();
        assert_eq!(free.energy, 0.0);
        assert!((0..5).all(|j| wide.control(&free, j)[0] == 0.0));
    }
}
