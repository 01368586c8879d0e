//! Built-in systems.

mod oscillator;

pub use oscillator::Oscillator;

/// Names of the built-in systems, as written in the `system.kind` key.
pub const SYSTEM_KINDS: &[&str] = &["oscillator"];
