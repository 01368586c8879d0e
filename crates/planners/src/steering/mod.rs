//! Exact steering for linear systems: the two-point boundary-value problems that the
//! kinodynamic optimal planners (`krrt-star`, `kfmt-star`) connect states with.
//!
//! - [`zoh`]: the tree's own steering. Between two states, the least-energy zero-order-hold
//!   control sequence of N steps of the problem's dt (the discrete Gramian of the exact ZOH
//!   step), with N chosen to minimise rho N dt + energy over N <= a stated bound. Every edge
//!   is then a ZOH path of the problem that ends at its target (to rounding) and that the
//!   references price exactly.
//! - [`continuous`]: Webb & van den Berg's continuous-time steering (the optimal arrival
//!   time tau* as the root of dJ/dtau), the dt -> 0 limit of [`zoh`]; for tests and for
//!   comparing the two, never for growing a tree.

pub mod continuous;
pub mod zoh;

pub use continuous::{ContinuousSteering, ContinuousTransfer};
pub use zoh::{SteerError, ZohEdge, ZohSteering};
