//! The least-energy zero-order-hold steering between two states of a linear system.
//!
//! With the exact ZOH step x_{k+1} = A_d x_k + B_d u_k, N steps from x end at
//! x_N = A_d^N x + sum_{j<N} A_d^(N-1-j) B_d u_j. Reaching y exactly with least energy
//! sum_j dt/2 u_j^T R u_j takes u_j = R^-1 (A_d^(N-1-j) B_d)^T W_N^-1 d, d = y - A_d^N x, with
//! the discrete Gramian W_N = sum_{j<N} A_d^j B_d R^-1 (A_d^j B_d)^T, at energy
//! dt/2 d^T W_N^-1 d. With a time weight rho the N steps also cost rho N dt whatever the
//! controls, so the cheapest transfer of N steps is the least-energy one and
//! [`ZohSteering::steer`] picks the N <= `max_steps` of least rho N dt + energy.
//!
//! Pruning the search over N: rho N dt grows with N, so once it reaches the budget (or the
//! best N so far) no longer N can win; and for each N the energy is at least
//! dt/2 |d|^2 / lambda_max(W_N), checked before the quadratic form.
//!
//! Steering ignores the control bounds: [`ZohSteering::steer`] skips an N whose controls
//! leave them (never clips). The state box and obstacles are the caller's (re-simulate the
//! edge through [`crate::Stepper`]). Built once per planner; no query allocates.

use nalgebra::{DMatrix, SMatrix, SVector};
use ocp::integrator::ZeroOrderHold;
use ocp::{Problem, System};

/// Gramians with condition number above this are treated as singular (as the goal
/// connection does).
pub const MAX_CONDITION: f64 = 1e10;

/// Why steering data cannot be built for a problem.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SteerError {
    /// The system has no linear form.
    #[error("the system `{0}` is not linear (exact steering needs x' = A x + B u)")]
    NotLinear(&'static str),
    /// No Gramian up to the bound is regular.
    #[error(
        "the system `{system}` is not controllable in {steps} steps of dt = {dt} (the discrete \
         Gramian W_N is singular, condition number above {MAX_CONDITION:e}, for every N <= \
         {steps})"
    )]
    NotControllable {
        /// The system's name.
        system: &'static str,
        /// The bound on N.
        steps: u32,
        /// The step.
        dt: f64,
    },
    /// The time weight of the steering cost is negative or not finite.
    #[error("the steering time weight must be finite and >= 0 (got {0})")]
    BadTimeWeight(f64),
    /// A bound of zero steps.
    #[error("the bound on the steps of an edge must be at least 1")]
    NoSteps,
}

/// The discrete Gramian W_N = sum_{j<N} A_d^j B_d R^-1 (A_d^j B_d)^T of one N, as
/// [`discrete_gramians`] hands it over.
pub(crate) struct Gramian<const NX: usize> {
    /// A_d^N.
    pub(crate) ad_n: SMatrix<f64, NX, NX>,
    /// Orthonormal eigenvectors of W_N (columns).
    pub(crate) q: SMatrix<f64, NX, NX>,
    /// The eigenvalues of W_N, in the order of `q`'s columns.
    pub(crate) eigenvalues: SVector<f64, NX>,
    /// The largest eigenvalue.
    pub(crate) hi: f64,
    /// W_N is regular: its smallest eigenvalue is > 0 and its condition number below
    /// [`MAX_CONDITION`].
    pub(crate) regular: bool,
}

/// Accumulate the discrete Gramians of the ZOH step `zoh` with weights `r_inv` = R^-1 for
/// N = 1..=`max_steps`, handing each to `each(N, W_N)` in order; the blocks
/// g[j] = A_d^j B_d, j < `max_steps`, that the controls are made of. Set-up only (the
/// exact steering and the goal connection share it).
pub(crate) fn discrete_gramians<const NX: usize, const NU: usize>(
    zoh: &ZeroOrderHold<NX, NU>,
    r_inv: &SMatrix<f64, NU, NU>,
    max_steps: u32,
    mut each: impl FnMut(u32, &Gramian<NX>),
) -> Vec<SMatrix<f64, NX, NU>> {
    let mut g = Vec::with_capacity(max_steps as usize);
    let mut ad_n = SMatrix::<f64, NX, NX>::identity();
    let mut gram = SMatrix::<f64, NX, NX>::zeros();
    for n in 1..=max_steps {
        let gj = ad_n * zoh.bd;
        g.push(gj);
        gram += gj * r_inv * gj.transpose();
        ad_n *= zoh.ad;
        // The dynamic matrix spares the const-generic bounds of the fixed one.
        let eig = DMatrix::from_column_slice(NX, NX, gram.as_slice()).symmetric_eigen();
        let (lo, hi) = eig
            .eigenvalues
            .iter()
            .fold((f64::INFINITY, 0.0_f64), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
        each(
            n,
            &Gramian {
                ad_n,
                q: SMatrix::from_column_slice(eig.eigenvectors.as_slice()),
                eigenvalues: SVector::from_fn(|i, _| eig.eigenvalues[i]),
                hi,
                regular: lo > 0.0 && hi / lo < MAX_CONDITION,
            },
        );
    }
    g
}

/// The data of N steps: A_d^N and W_N^-1.
#[derive(Debug, Clone, Copy)]
struct Horizon<const NX: usize> {
    ad_n: SMatrix<f64, NX, NX>,
    /// W_N^-1 (zero when W_N is singular).
    w_inv: SMatrix<f64, NX, NX>,
    /// The smallest eigenvalue of W_N^-1, 1 / lambda_max(W_N).
    p_min: f64,
    regular: bool,
    /// A_d^-N.
    ad_inv: SMatrix<f64, NX, NX>,
    /// sqrt(diag W_N): the half-widths of the box around A_d^N x holding every state y
    /// with (y - A_d^N x)^T W_N^-1 (y - A_d^N x) <= 1.
    forward: SVector<f64, NX>,
    /// sqrt(diag A_d^-N W_N A_d^-N^T): the same around A_d^-N y for the states x.
    backward: SVector<f64, NX>,
}

/// One steered edge: its number of steps N, the multiplier lambda = W_N^-1 d (its controls
/// are u_j = R^-1 (A_d^(N-1-j) B_d)^T lambda), its energy and its cost energy + rho N dt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZohEdge<const NX: usize> {
    /// Steps N.
    pub steps: u32,
    /// lambda = W_N^-1 (y - A_d^N x).
    pub lam: SVector<f64, NX>,
    /// sum_j dt/2 u_j^T R u_j.
    pub energy: f64,
    /// energy + rho N dt (rho the steering time weight).
    pub cost: f64,
}

/// The least-energy ZOH steering of one problem, for N = 1..=`max_steps`.
#[derive(Debug, Clone)]
pub struct ZohSteering<const NX: usize, const NU: usize> {
    dt: f64,
    rho: f64,
    r_inv: SMatrix<f64, NU, NU>,
    /// g[j] = A_d^j B_d, j < max_steps.
    g: Vec<SMatrix<f64, NX, NU>>,
    /// Index N = 0..=max_steps.
    horizons: Vec<Horizon<NX>>,
    /// The smallest N with a regular W_N.
    min_steps: u32,
    u_min: SVector<f64, NU>,
    u_max: SVector<f64, NU>,
}

impl<const NX: usize, const NU: usize> ZohSteering<NX, NU> {
    /// The steering of `problem` (its A, B, dt, energy weights R and control bounds) for
    /// the cost energy + `rho` N dt, over N <= `max_steps`. An error unless the system is
    /// linear and some W_N, N <= `max_steps`, is regular.
    pub fn new<S: System<NX, NU>>(
        problem: &Problem<NX, NU, S>,
        rho: f64,
        max_steps: u32,
    ) -> Result<Self, SteerError> {
        if !(rho.is_finite() && rho >= 0.0) {
            return Err(SteerError::BadTimeWeight(rho));
        }
        if max_steps == 0 {
            return Err(SteerError::NoSteps);
        }
        let lin = problem
            .system
            .linear_form()
            .ok_or(SteerError::NotLinear(problem.system.name()))?;
        let zoh = ZeroOrderHold::new(&lin.a, &lin.b, problem.dt);
        let weights = problem.cost.energy_weights();
        let r_inv = SMatrix::<f64, NU, NU>::from_diagonal(&weights.map(|w| 1.0 / w));
        let mut horizons = Vec::with_capacity(max_steps as usize + 1);
        horizons.push(Horizon {
            ad_n: SMatrix::identity(),
            w_inv: SMatrix::zeros(),
            p_min: 0.0,
            regular: false,
            ad_inv: SMatrix::identity(),
            forward: SVector::zeros(),
            backward: SVector::zeros(),
        });
        let mut min_steps = None;
        let g = discrete_gramians(&zoh, &r_inv, max_steps, |n, gram| {
            let w_inv = if gram.regular {
                let p = gram.eigenvalues.map(|v| 1.0 / v);
                let w = gram.q * SMatrix::from_diagonal(&p) * gram.q.transpose();
                0.5 * (w + w.transpose())
            } else {
                SMatrix::zeros()
            };
            if gram.regular && min_steps.is_none() {
                min_steps = Some(n);
            }
            let w = gram.q * SMatrix::from_diagonal(&gram.eigenvalues) * gram.q.transpose();
            // A_d = e^(A dt) is always invertible.
            let ad_inv = gram.ad_n.try_inverse().unwrap_or_else(SMatrix::zeros);
            let back = ad_inv * w * ad_inv.transpose();
            horizons.push(Horizon {
                ad_n: gram.ad_n,
                w_inv,
                p_min: if gram.regular { 1.0 / gram.hi } else { 0.0 },
                regular: gram.regular,
                ad_inv,
                forward: SVector::from_fn(|i, _| w[(i, i)].max(0.0).sqrt()),
                backward: SVector::from_fn(|i, _| back[(i, i)].max(0.0).sqrt()),
            });
        });
        let min_steps = min_steps.ok_or(SteerError::NotControllable {
            system: problem.system.name(),
            steps: max_steps,
            dt: problem.dt,
        })?;
        Ok(Self {
            dt: problem.dt,
            rho,
            r_inv,
            g,
            horizons,
            min_steps,
            u_min: problem.control_box.min,
            u_max: problem.control_box.max,
        })
    }

    /// The bound on N.
    pub fn max_steps(&self) -> u32 {
        self.g.len() as u32
    }

    /// The smallest N with a regular Gramian (the controllability index of the ZOH system).
    pub fn min_steps(&self) -> u32 {
        self.min_steps
    }

    /// The steering time weight rho.
    pub fn time_weight(&self) -> f64 {
        self.rho
    }

    /// A lower bound on the cost of every edge: rho N_min dt.
    #[inline]
    pub fn lower_bound(&self) -> f64 {
        self.rho * f64::from(self.min_steps) * self.dt
    }

    /// The least-energy edge from `x` to exactly `y` in `n` steps (`None` if W_n is
    /// singular or n is out of range); the control bounds are not checked.
    #[inline]
    pub fn edge_at(
        &self,
        x: &SVector<f64, NX>,
        y: &SVector<f64, NX>,
        n: u32,
    ) -> Option<ZohEdge<NX>> {
        let h = self.horizons.get(n as usize).filter(|h| h.regular)?;
        let d = y - h.ad_n * x;
        let lam = h.w_inv * d;
        let energy = 0.5 * self.dt * d.dot(&lam);
        Some(ZohEdge {
            steps: n,
            lam,
            energy,
            cost: energy + self.rho * f64::from(n) * self.dt,
        })
    }

    /// The cheapest edge (energy + rho N dt) from `x` to `y` over N <= `max_steps` whose
    /// controls are within the bounds and whose cost is below `budget` (`None`: there is
    /// none). The lowest N wins a tie.
    #[inline]
    pub fn steer(
        &self,
        x: &SVector<f64, NX>,
        y: &SVector<f64, NX>,
        budget: f64,
    ) -> Option<ZohEdge<NX>> {
        let mut best: Option<ZohEdge<NX>> = None;
        let mut bound = budget;
        for n in self.min_steps..=self.max_steps() {
            let time_cost = self.rho * f64::from(n) * self.dt;
            // rho N dt grows with N: no longer edge can beat `bound`.
            if time_cost >= bound {
                break;
            }
            let h = &self.horizons[n as usize];
            if !h.regular {
                continue;
            }
            let d = y - h.ad_n * x;
            // The energy is at least dt/2 |d|^2 / lambda_max(W_N).
            if time_cost + 0.5 * self.dt * h.p_min * d.norm_squared() >= bound {
                continue;
            }
            let lam = h.w_inv * d;
            let energy = 0.5 * self.dt * d.dot(&lam);
            let cost = energy + time_cost;
            if cost >= bound {
                continue;
            }
            let edge = ZohEdge {
                steps: n,
                lam,
                energy,
                cost,
            };
            if self.within_bounds(&edge) {
                bound = cost;
                best = Some(edge);
            }
        }
        best
    }

    /// A lower bound on every ZOH path from `x` to `y` (whatever its controls, obstacles
    /// and states): the least cost over N <= `max_steps` with the control bounds ignored,
    /// or rho (max_steps + 1) dt (what a longer path pays for its time) if that is less;
    /// `budget` (or more) once it is known to reach `budget`.
    #[inline]
    pub fn lower_bound_between(
        &self,
        x: &SVector<f64, NX>,
        y: &SVector<f64, NX>,
        budget: f64,
    ) -> f64 {
        let mut bound = budget.min(self.rho * f64::from(self.max_steps() + 1) * self.dt);
        for n in self.min_steps..=self.max_steps() {
            let time_cost = self.rho * f64::from(n) * self.dt;
            if time_cost >= bound {
                break;
            }
            let h = &self.horizons[n as usize];
            if !h.regular {
                continue;
            }
            let d = y - h.ad_n * x;
            if time_cost + 0.5 * self.dt * h.p_min * d.norm_squared() >= bound {
                continue;
            }
            let cost = time_cost + 0.5 * self.dt * d.dot(&(h.w_inv * d));
            bound = bound.min(cost);
        }
        bound
    }

    /// The cost rho N dt + energy of the least-energy transfer from `x` to `y` in `n` steps,
    /// the control bounds ignored (+inf when W_n is singular or n out of range).
    #[inline]
    pub fn cost_at(&self, x: &SVector<f64, NX>, y: &SVector<f64, NX>, n: u32) -> f64 {
        match self.horizons.get(n as usize).filter(|h| h.regular) {
            Some(h) => {
                let d = y - h.ad_n * x;
                self.rho * f64::from(n) * self.dt + 0.5 * self.dt * d.dot(&(h.w_inv * d))
            }
            None => f64::INFINITY,
        }
    }

    /// The boxes of the cost-to-go ball of radius `r` around `q`: for each N <=
    /// `max_steps` with a regular W_N and rho N dt < r, `each(N, lo, hi)` with a box
    /// holding every state y with `cost_at(q, y, N)` <= r (`forward`), or every state x
    /// with `cost_at(x, q, N)` <= r (backward; see [`Self::cost_at`]). The union of the
    /// boxes holds the ball; the exact cost then sorts their points.
    #[inline]
    pub fn reach_boxes(
        &self,
        q: &SVector<f64, NX>,
        r: f64,
        forward: bool,
        mut each: impl FnMut(u32, &SVector<f64, NX>, &SVector<f64, NX>),
    ) {
        for n in self.min_steps..=self.max_steps() {
            let slack = r - self.rho * f64::from(n) * self.dt;
            if slack <= 0.0 {
                break;
            }
            let h = &self.horizons[n as usize];
            if !h.regular {
                continue;
            }
            let scale = (2.0 * slack / self.dt).sqrt();
            let (centre, half) = if forward {
                (h.ad_n * q, h.forward * scale)
            } else {
                (h.ad_inv * q, h.backward * scale)
            };
            each(n, &(centre - half), &(centre + half));
        }
    }

    /// Whether every control of `edge` is inside the control box.
    #[inline]
    pub fn within_bounds(&self, edge: &ZohEdge<NX>) -> bool {
        (0..edge.steps).all(|j| {
            let u = self.control(edge, j);
            (0..NU).all(|i| u[i] >= self.u_min[i] && u[i] <= self.u_max[i])
        })
    }

    /// The control of step `j` (0-based) of `edge`.
    #[inline]
    pub fn control(&self, edge: &ZohEdge<NX>, j: u32) -> SVector<f64, NU> {
        let gj = &self.g[(edge.steps - 1 - j) as usize];
        self.r_inv * gj.transpose() * edge.lam
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// The edge's controls drive the exact step from x to y, at its energy; the cheapest N
    /// is no worse than every fixed N; a budget at its cost refuses it.
    #[test]
    fn steer_hits_the_target_at_the_least_cost() {
        let mut p = crate::steer::tests::problem(100.0);
        p.cost = p.cost.with_time_weight(1.0);
        let st = ZohSteering::new(&p, 1.0, 40).unwrap();
        assert_eq!(st.min_steps(), 2);
        let prop = p.propagator().unwrap();
        let (x, y) = (Vector2::new(0.0, 0.0), Vector2::new(1.0, 1.0));
        let e = st.steer(&x, &y, f64::INFINITY).unwrap();
        let (mut xs, mut s) = (x, 0.0);
        for j in 0..e.steps {
            (xs, s) = prop.step(&xs, s, &st.control(&e, j)).unwrap();
        }
        assert!((xs - y).norm() < 1e-12, "{xs:?}");
        assert!((s - e.cost).abs() < 1e-12, "{s} against {}", e.cost);
        for n in 2..=40 {
            let c = st.edge_at(&x, &y, n).unwrap().cost;
            assert!(c >= e.cost, "N = {n}: {c} < {}", e.cost);
        }
        assert!(st.steer(&x, &y, e.cost).is_none());
        assert!(st.edge_at(&x, &y, 1).is_none());
    }

    /// Every pair within cost r at some N lies in that N's reach box, forward from x and
    /// backward from y; and cost_at agrees with edge_at.
    #[test]
    fn reach_boxes_hold_the_cost_to_go_ball() {
        use rand::{Rng, SeedableRng};
        let mut p = crate::steer::tests::problem(100.0);
        p.cost = p.cost.with_time_weight(1.0);
        let st = ZohSteering::new(&p, 1.0, 30).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let (mut inside, mut tested) = (0, 0);
        for _ in 0..4000 {
            let x = Vector2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            let y = Vector2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            let r = rng.random_range(0.3..4.0);
            for n in st.min_steps()..=st.max_steps() {
                let c = st.cost_at(&x, &y, n);
                assert!((c - st.edge_at(&x, &y, n).unwrap().cost).abs() <= 1e-12 * c.max(1.0));
                if c > r {
                    continue;
                }
                tested += 1;
                let within = |q: &Vector2<f64>, forward: bool| {
                    let mut hit = false;
                    st.reach_boxes(if forward { &x } else { &y }, r, forward, |m, lo, hi| {
                        if m == n {
                            hit = (0..2).all(|i| q[i] >= lo[i] && q[i] <= hi[i]);
                        }
                    });
                    hit
                };
                assert!(within(&y, true), "y outside the forward box at N = {n}");
                assert!(within(&x, false), "x outside the backward box at N = {n}");
                inside += 1;
            }
        }
        assert!(tested > 1000 && inside == tested, "{inside} of {tested}");
    }
}
