//! Built-in systems: one file each, listed once in [`builtin_systems!`](crate::builtin_systems!).
//!
//! A built-in system's file holds everything it needs: the type with its [`System`]
//! implementation (dynamics, Jacobians, linear form, state names, angle coordinates) and its
//! [`BuiltinSystem`] implementation (the `kind` name, the `[system]` table as a serde type,
//! the parameter checks). Adding a built-in system is that file plus one line in
//! [`builtin_systems!`](crate::builtin_systems!); the rest follows from the line: the module and its re-exports,
//! [`SYSTEM_KINDS`], the `[system]` enum [`crate::spec::SystemSpec`], the validation, the
//! [`crate::AnyProblem`] variant and its arm of [`crate::with_problem!`] (and so every
//! planner, reference, report and recording; the reference crate's `PontryaginReference`
//! covers every system by a blanket implementation).

use std::path::Path;

use crate::error::SpecError;
use crate::system::System;
use crate::validate::{Ctx, Range};

/// The registry of the built-in systems: calls `$callback! { [extra tokens] line, ... }` with
/// one line `Type SpecType module NX NU,` per system (the type and its `[system]` table type,
/// both defined in `systems/<module>.rs`, and the state and control dimensions).
///
/// The order is the order of the `kind` names in error messages.
#[macro_export]
macro_rules! builtin_systems {
    ([$($callback:tt)+] $($extra:tt)*) => {
        $($callback)+! {
            [$($extra)*]
            Oscillator OscillatorSpec oscillator 2 1,
            DampedOscillator DampedOscillatorSpec damped_oscillator 2 1,
            VanDerPol VanDerPolSpec van_der_pol 2 1,
            Pendulum PendulumSpec pendulum 2 1,
            Duffing DuffingSpec duffing 2 1,
            Unicycle UnicycleSpec unicycle 3 2,
            CartPole CartPoleSpec cart_pole 4 1,
        }
    };
}

/// What a built-in system adds to [`System`]: its `kind` and its `[system]` table.
pub trait BuiltinSystem<const NX: usize, const NU: usize>: System<NX, NU> + Sized {
    /// The `system.kind` name (the kebab-case of the type name, which the `[system]` enum's
    /// serde names use; a test checks they agree).
    const KIND: &'static str;
    /// The `[system]` table's keys besides `kind` (serde, unknown keys refused).
    type Spec;
    /// The system from its table, every parameter checked (errors name `system.<key>`).
    fn from_spec(spec: &Self::Spec, check: &ParameterCheck<'_>) -> Result<Self, SpecError>;
}

/// Checks of a `[system]` parameter: finite, within `MAX_PARAMETER_MAGNITUDE`, in range;
/// errors name the file and `system.<name>`.
pub struct ParameterCheck<'a> {
    ctx: &'a Ctx<'a>,
}

impl<'a> ParameterCheck<'a> {
    pub(crate) fn new(ctx: &'a Ctx<'a>) -> Self {
        Self { ctx }
    }

    /// A parameter that may take any finite value.
    pub fn any(&self, name: &str, v: f64) -> Result<f64, SpecError> {
        self.ctx.param(name, v, Range::Any)
    }

    /// A parameter that must be > 0.
    pub fn positive(&self, name: &str, v: f64) -> Result<f64, SpecError> {
        self.ctx.param(name, v, Range::Positive)
    }

    /// A parameter that must be >= 0.
    pub fn non_negative(&self, name: &str, v: f64) -> Result<f64, SpecError> {
        self.ctx.param(name, v, Range::NonNegative)
    }

    /// The file being checked.
    pub fn file(&self) -> &Path {
        self.ctx.file()
    }
}

macro_rules! declare_systems {
    ([] $($ty:ident $spec:ident $module:ident $nx:literal $nu:literal,)*) => {
        $(
            mod $module;
            pub use $module::{$spec, $ty};
        )*

        /// Names of the built-in systems, as written in the `system.kind` key.
        pub const SYSTEM_KINDS: &[&str] = &[$(<$ty as BuiltinSystem<$nx, $nu>>::KIND),*];
    };
}
builtin_systems!([declare_systems]);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::SystemSpec;

    #[test]
    fn every_kind_is_the_serde_name_of_its_variant() {
        for kind in SYSTEM_KINDS {
            // A known kind fails on the unknown key, never on the kind.
            let e = toml::from_str::<SystemSpec>(&format!("kind = \"{kind}\"\nno_such_key = 1.0"))
                .unwrap_err()
                .to_string();
            assert!(e.contains("unknown field `no_such_key`"), "{kind}: {e}");
        }
        let e = toml::from_str::<SystemSpec>("kind = \"rocket\"")
            .unwrap_err()
            .to_string();
        let listed: Vec<String> = SYSTEM_KINDS.iter().map(|k| format!("`{k}`")).collect();
        assert!(e.contains(&listed.join(", ")), "{e}");
    }
}
