//! Built-in systems.

mod cart_pole;
mod damped_oscillator;
mod duffing;
mod oscillator;
mod pendulum;
mod unicycle;
mod van_der_pol;

pub use cart_pole::CartPole;
pub use damped_oscillator::DampedOscillator;
pub use duffing::Duffing;
pub use oscillator::Oscillator;
pub use pendulum::Pendulum;
pub use unicycle::Unicycle;
pub use van_der_pol::VanDerPol;

/// Names of the built-in systems, as written in the `system.kind` key.
pub const SYSTEM_KINDS: &[&str] = &[
    "oscillator",
    "damped-oscillator",
    "van-der-pol",
    "pendulum",
    "duffing",
    "unicycle",
    "cart-pole",
];
