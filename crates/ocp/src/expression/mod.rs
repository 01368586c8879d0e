//! Systems whose dynamics a problem file writes itself (`[system] kind = "expression"`).
//!
//! ```toml
//! [system]
//! kind = "expression"
//! states = ["x1", "x2"]
//! controls = ["u"]
//! parameters = { omega = 1.0 }
//! dynamics = ["x2", "-omega^2 * x1 + u"]
//! angles = []
//! ```
//!
//! [`syntax`] parses each expression (conventional precedence, errors with a column) and
//! folds the parameters in; exmex compiles the result and differentiates it symbolically
//! ([`compiled`]); [`ExpressionModel`] checks the names and finds whether the system is linear;
//! [`ExpressionSystem`] is the typed [`crate::System`].
//!
//! The dynamics are evaluated by a postfix [`tape::Tape`] over a fixed-size stack (no
//! allocation at any size); the Jacobians by exmex's compiled derivatives, which allocate
//! nothing up to [`STACK_OPERANDS`] numbers and variables (exmex keeps them on the stack;
//! the Jacobians are evaluated by SCP, not in the planners' loop).

pub mod compiled;
mod model;
pub mod syntax;
mod system;
pub mod tape;

pub use compiled::STACK_OPERANDS;
pub use model::{
    ExpressionError, ExpressionModel, ExpressionSource, MAX_EXPRESSION_CONTROLS,
    MAX_EXPRESSION_STATES, MAX_SYMBOL_LEN,
};
pub use system::ExpressionSystem;
