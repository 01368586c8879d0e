//! The typed, validated problem.

use std::path::{Path, PathBuf};

use nalgebra::SVector;

use crate::bounds::BoxBounds;
use crate::collision::CollisionChecker;
use crate::cost::RunningCost;
use crate::error::{SpecError, SpecErrorKind};
use crate::expression::ExpressionSystem;
use crate::integrator::{IntegratorKind, NotLinear, Propagator};
use crate::obstacles::Obstacles;
use crate::spec::ProblemFile;
use crate::system::System;

/// An optimal-control problem with `NX` states and `NU` controls: reach the goal ball from
/// `x0` with piecewise-constant controls held for `dt` each, staying in the state box and out
/// of the obstacles, at least cost J = ∫ c(u) dt.
///
/// A problem loaded from a file ([`load_problem`]) is validated: `x0` lies in the state box
/// and outside every obstacle, `goal_tol > 0`, `0 < dt <= t_max`, min < max in both boxes.
/// A problem built by hand is not checked.
#[derive(Debug, Clone)]
pub struct Problem<const NX: usize, const NU: usize, S: System<NX, NU>> {
    /// The dynamics x' = f(x, u).
    pub system: S,
    /// The running cost c(u) of J.
    pub cost: RunningCost<NU>,
    /// Start state x0.
    pub x0: SVector<f64, NX>,
    /// Centre of the goal ball.
    pub goal: SVector<f64, NX>,
    /// Radius of the goal ball (Euclidean on the raw state coordinates, > 0).
    pub goal_tol: f64,
    /// The state box: a child whose knot leaves it is discarded.
    pub state_box: BoxBounds<NX>,
    /// The control box [u_min, u_max] controls are drawn from.
    pub control_box: BoxBounds<NU>,
    /// Time step in seconds: every tree edge holds one control for `dt`.
    pub dt: f64,
    /// Time budget in seconds; the paper's iteration budget is [`Problem::max_iter`].
    pub t_max: f64,
    /// The one-step integrator of the problem file's `[integrator]` table.
    pub integrator: IntegratorKind,
    /// The obstacles of the free space (empty: the state box alone).
    pub obstacles: Obstacles,
}

impl<const NX: usize, const NU: usize, S: System<NX, NU>> Problem<NX, NU, S> {
    /// The paper's iteration budget max_iter = floor(t_max / dt) (robust to the rounding of
    /// e.g. 100 / 0.1).
    pub fn max_iter(&self) -> usize {
        ((self.t_max / self.dt) * (1.0 + 1e-12)).floor() as usize
    }

    /// Whether `x` is inside the closed goal ball: ||x - goal|| <= goal_tol.
    #[inline]
    pub fn goal_reached(&self, x: &SVector<f64, NX>) -> bool {
        (x - self.goal).norm_squared() <= self.goal_tol * self.goal_tol
    }

    /// The one-step propagator for this problem's integrator (an error if the integrator is
    /// `exact` and the system is not linear).
    pub fn propagator(&self) -> Result<Propagator<NX, NU, S>, NotLinear> {
        self.propagator_with(self.integrator)
    }

    /// A propagator with another integrator (e.g. `exact` for re-simulation checks).
    pub fn propagator_with(
        &self,
        kind: IntegratorKind,
    ) -> Result<Propagator<NX, NU, S>, NotLinear> {
        Propagator::new(self.system.clone(), self.cost, self.dt, kind)
    }

    /// Whether `x` is a valid state: inside the state box and outside every obstacle (a knot
    /// only; a whole step is checked by [`Problem::collision_checker`]).
    #[inline]
    pub fn is_valid(&self, x: &SVector<f64, NX>) -> bool {
        self.state_box.contains(x) && !self.obstacles.collides(x)
    }

    /// The collision checker of this problem for steps of `propagator`.
    pub fn collision_checker(
        &self,
        propagator: &Propagator<NX, NU, S>,
    ) -> CollisionChecker<NX, NU, S> {
        CollisionChecker::new(self, propagator)
    }

    /// The same problem without its obstacles (the relaxation the plain references solve).
    pub fn without_obstacles(&self) -> Self {
        Self {
            obstacles: Obstacles::default(),
            ..self.clone()
        }
    }

    /// The same problem from another start.
    pub fn with_start(&self, x0: SVector<f64, NX>) -> Self {
        Self { x0, ..self.clone() }
    }
}

macro_rules! define_any_problem {
    ([] $($ty:ident $spec:ident $module:ident $nx:literal $nu:literal,)*) => {
        /// A validated problem of any system (state and control dimensions resolved): one
        /// variant per built-in system of [`crate::builtin_systems!`], and the expression
        /// systems.
        // One value per loaded file: the size difference between variants costs nothing, and
        // boxing would make `with_problem!` bodies see `Box<Problem>` instead of `Problem`.
        #[allow(clippy::large_enum_variant)]
        #[derive(Debug, Clone)]
        pub enum AnyProblem {
            $(
                #[doc = concat!(
                    "The built-in [`", stringify!($ty), "`](crate::systems::", stringify!($ty),
                    ") (", $nx, " state(s), ", $nu, " control(s))."
                )]
                $ty(Problem<$nx, $nu, crate::systems::$ty>),
            )*
            /// A system written in the problem file (`kind = "expression"`).
            Expression(ExpressionProblem),
        }
    };
}
crate::builtin_systems!([define_any_problem]);

/// Calls `$callback! { Variant NX NU, ... }` with every (states, controls) pair an
/// expression system may have: each pair is one more instantiation of everything
/// [`with_problem!`] runs (planners, references, reports), so the list is a subset of
/// 1..=8 x 1..=4 (see [`EXPRESSION_DIMS`]).
macro_rules! expression_dims {
    ($callback:ident) => {
        $callback! {
            X1U1 1 1,
            X2U1 2 1,
            X2U2 2 2,
            X3U1 3 1,
            X3U2 3 2,
            X4U1 4 1,
            X4U2 4 2,
            X6U2 6 2
        }
    };
}
pub(crate) use expression_dims;

macro_rules! define_expression_problem {
    ($($variant:ident $nx:literal $nu:literal),*) => {
        /// A validated problem of an expression system, by its (states, controls).
        #[allow(clippy::large_enum_variant)] // one per file, as AnyProblem
        #[derive(Debug, Clone)]
        pub enum ExpressionProblem {
            $(
                #[doc = concat!("An expression system of ", $nx, " state(s) and ", $nu, " control(s).")]
                $variant(Problem<$nx, $nu, ExpressionSystem<$nx, $nu>>),
            )*
        }

        /// The (states, controls) pairs an expression system may have (each compiles the
        /// whole pipeline once more, so not every pair up to (8, 4) is built).
        pub const EXPRESSION_DIMS: &[(usize, usize)] = &[$(($nx, $nu)),*];
    };
}
expression_dims!(define_expression_problem);

impl AnyProblem {
    /// The system's name (`system.kind`).
    pub fn system_name(&self) -> &'static str {
        crate::with_problem!(self, p => p.system.name())
    }

    /// The system's state names.
    pub fn state_names(&self) -> Vec<&str> {
        crate::with_problem!(self, p => p.system.state_names().to_vec())
    }

    /// The number of controls.
    pub fn control_dim(&self) -> usize {
        crate::with_problem!(self, p => p.control_box.min.len())
    }

    /// Which state coordinates are angles.
    pub fn angle_coordinates(&self) -> Vec<bool> {
        crate::with_problem!(self, p => p.system.angle_coordinates().to_vec())
    }
}

/// Run `$body` with `$p` bound to the typed problem inside an [`AnyProblem`].
///
/// `$body` is compiled once per system (each built-in, and each (states, controls) pair of
/// [`EXPRESSION_DIMS`]), so whatever it calls must accept every system (e.g. be generic over
/// `S: System<NX, NU>`).
#[macro_export]
macro_rules! with_problem {
    ($any:expr, $p:ident => $body:expr) => {
        $crate::builtin_systems!([$crate::__with_problem_match] ($any) $p ($body))
    };
}

/// The `match` of [`with_problem!`], one arm per line of [`crate::builtin_systems!`].
#[doc(hidden)]
#[macro_export]
macro_rules! __with_problem_match {
    (
        [($any:expr) $p:ident ($body:expr)]
        $($ty:ident $spec:ident $module:ident $nx:literal $nu:literal,)*
    ) => {
        match $any {
            $($crate::AnyProblem::$ty($p) => $body,)*
            $crate::AnyProblem::Expression(e) => match e {
                $crate::ExpressionProblem::X1U1($p) => $body,
                $crate::ExpressionProblem::X2U1($p) => $body,
                $crate::ExpressionProblem::X2U2($p) => $body,
                $crate::ExpressionProblem::X3U1($p) => $body,
                $crate::ExpressionProblem::X3U2($p) => $body,
                $crate::ExpressionProblem::X4U1($p) => $body,
                $crate::ExpressionProblem::X4U2($p) => $body,
                $crate::ExpressionProblem::X6U2($p) => $body,
            },
        }
    };
}

/// A problem file after validation: the typed problem plus its planners and experiments.
#[derive(Debug, Clone)]
pub struct ProblemDefinition {
    /// Where it was read from.
    pub file: PathBuf,
    /// Its name (the `name` key, else the file stem).
    pub name: String,
    /// The file as parsed (planners, experiments, assumptions).
    pub spec: ProblemFile,
    /// The typed problem.
    pub problem: AnyProblem,
    /// Indices of the two state coordinates the phase plane and the recording show
    /// (`[plot] plane`, default the first two, [0, 1]).
    pub plane: [usize; 2],
}

impl ProblemDefinition {
    /// The unit of the state called `name` from `[plot] units`, if the file gives one.
    pub fn state_unit(&self, name: &str) -> Option<&str> {
        let units = self.spec.plot.as_ref()?.units.as_ref()?;
        units.get(name).map(String::as_str)
    }

    /// The unit of control `k` from `[plot] control_units`, if the file gives them.
    pub fn control_unit(&self, k: usize) -> Option<&str> {
        let units = self.spec.plot.as_ref()?.control_units.as_ref()?;
        units.get(k).map(String::as_str)
    }
}

/// `name [unit]`, or `name` alone without a unit: an axis label.
pub fn with_unit(name: &str, unit: Option<&str>) -> String {
    match unit {
        Some(u) if !u.is_empty() => format!("{name} [{u}]"),
        _ => name.to_string(),
    }
}

/// Read, parse and validate a problem file.
pub fn load_problem(path: &Path) -> Result<ProblemDefinition, SpecError> {
    let io_err = |reason: String| SpecError {
        file: path.to_path_buf(),
        key: String::new(),
        reason,
        kind: SpecErrorKind::Io,
    };
    let len = std::fs::metadata(path)
        .map_err(|e| io_err(format!("cannot read the file: {e}")))?
        .len();
    if len > crate::limits::MAX_FILE_BYTES {
        return Err(io_err(format!(
            "the file has {len} bytes, beyond the limit of {} (MAX_FILE_BYTES, see ocp::limits)",
            crate::limits::MAX_FILE_BYTES
        )));
    }
    let text =
        std::fs::read_to_string(path).map_err(|e| io_err(format!("cannot read the file: {e}")))?;
    parse_problem(path, &text)
}

/// Parse and validate problem-file text; `path` names the file in errors.
pub fn parse_problem(path: &Path, text: &str) -> Result<ProblemDefinition, SpecError> {
    let spec = parse_spec(path, text)?;
    let name = match &spec.name {
        Some(name) => check_name(name).map_err(|why| {
            SpecError::invalid(path, "name", format!("`{}` {why}", name.escape_debug()))
        })?,
        None => {
            let stem = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "problem".into());
            check_name(&stem).map_err(|why| {
                SpecError::invalid(
                    path,
                    "name",
                    format!(
                        "is not set, and the file stem `{}` {why}; set `name = \"...\"`",
                        stem.escape_debug()
                    ),
                )
            })?
        }
    };
    let (problem, plane) = crate::validate::validate(path, &spec)?;
    Ok(ProblemDefinition {
        file: path.to_path_buf(),
        name,
        spec,
        problem,
        plane,
    })
}

/// A problem name names the report folder and the recording file (an experiment name, its
/// anytime figures): it must be a plain file name of ASCII letters, digits, `-` and `_` (no
/// path separator, no `..`).
pub(crate) fn check_name(name: &str) -> Result<String, String> {
    let max = crate::limits::MAX_NAME_LEN;
    if name.is_empty() {
        return Err("is empty".into());
    }
    if name.len() > max {
        return Err(format!(
            "is longer than {max} characters (MAX_NAME_LEN, see ocp::limits)"
        ));
    }
    if let Some(c) = name
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || *c == '-' || *c == '_'))
    {
        return Err(format!(
            "is not a plain file name: `{}` is not a letter, digit, `-` or `_` (the name \
             becomes the report folder and the recording file)",
            c.escape_debug()
        ));
    }
    Ok(name.to_string())
}

fn parse_spec(path: &Path, text: &str) -> Result<ProblemFile, SpecError> {
    let parse_err = |key: String, reason: String| SpecError {
        file: path.to_path_buf(),
        key,
        reason,
        kind: SpecErrorKind::Parse,
    };
    let de = toml::Deserializer::parse(text).map_err(|e| {
        let key = e
            .span()
            .map_or_else(String::new, |span| key_at(text, span.start));
        parse_err(key, locate(text, &e))
    })?;
    serde_path_to_error::deserialize(tables_only::TablesOnly(de)).map_err(|e| {
        let path = e.path().to_string();
        let path = if path == "." { String::new() } else { path };
        // "missing field `dt`" and "unknown field `dtt`" at `problem` name `problem.dt`.
        let msg = e.inner().message();
        let field = ["missing field `", "unknown field `"]
            .iter()
            .find_map(|p| msg.strip_prefix(p))
            .and_then(|rest| rest.split('`').next());
        let key = match field {
            Some(f) if path.is_empty() => f.to_string(),
            Some(f) if path == f || path.ends_with(&format!(".{f}")) => path,
            Some(f) => format!("{path}.{f}"),
            None if path.is_empty() => e
                .inner()
                .span()
                .map_or_else(String::new, |span| key_at(text, span.start)),
            None => path,
        };
        parse_err(key, locate(text, e.inner()))
    })
}

/// A serde deserializer that refuses an array where a table is expected.
///
/// serde lets a struct (and the struct variant of an enum, and an internally or adjacently
/// tagged enum) deserialize from a sequence, its fields read by position: without this
/// wrapper `problem = [[0.0, 0.0], [1.0, 1.0], 0.1, ...]` or `sst = [1.0, 0.1]` would be
/// read as the table whose keys come in that order. [`TablesOnly`](tables_only::TablesOnly)
/// wraps any deserializer and every deserializer, map, sequence and enum access it hands
/// out, so that wherever the type asks for a struct or a map, an array is refused with
/// [`NOT_AN_ARRAY`](tables_only::NOT_AN_ARRAY) (wrap it in `serde_path_to_error` to name the
/// key). Arrays of tables (`[[obstacles]]`) are arrays of tables, and still read.
pub mod tables_only {
    use std::fmt;

    use serde::de::{
        self, DeserializeSeed, Deserializer, EnumAccess, Expected, MapAccess, SeqAccess,
        VariantAccess, Visitor,
    };

    /// The reason an array is refused where a table is expected.
    pub const NOT_AN_ARRAY: &str = "must be a table, not an array (the entries of an array \
        would be read by position as the table's keys; write `[table]` or `key = { ... }`)";

    /// Wraps a deserializer so that no struct, map or tagged enum is read from an array.
    pub struct TablesOnly<D>(pub D);

    /// Whether a `deserialize_any` visitor is serde's buffering visitor of an internally or
    /// adjacently tagged enum (whose `visit_seq` reads the tag and the fields by position).
    /// serde names no other way to tell; its derived visitors expect "internally tagged enum
    /// NAME" and "adjacently tagged enum NAME" (unless the type sets `expecting`).
    fn is_tagged_enum(expected: &dyn Expected) -> bool {
        let text = expected.to_string();
        text.starts_with("internally tagged enum ") || text.starts_with("adjacently tagged enum ")
    }

    /// A visitor that forwards to `inner`, wrapping what it is handed; with `table` set, a
    /// sequence is refused.
    struct Guard<V> {
        inner: V,
        table: bool,
    }

    impl<V> Guard<V> {
        fn table(inner: V) -> Self {
            Self { inner, table: true }
        }
        fn any(inner: V) -> Self {
            Self {
                inner,
                table: false,
            }
        }
    }

    struct Seed<S>(S);
    struct Map<A>(A);
    struct Seq<A>(A);
    struct Enum<A>(A);
    struct Variant<A>(A);

    macro_rules! forward_deserialize {
        ($($method:ident)*) => {$(
            fn $method<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, D::Error> {
                self.0.$method(Guard::any(visitor))
            }
        )*};
    }

    impl<'de, D: Deserializer<'de>> Deserializer<'de> for TablesOnly<D> {
        type Error = D::Error;

        forward_deserialize! {
            deserialize_bool deserialize_i8 deserialize_i16 deserialize_i32 deserialize_i64
            deserialize_i128 deserialize_u8 deserialize_u16 deserialize_u32 deserialize_u64
            deserialize_u128 deserialize_f32 deserialize_f64 deserialize_char deserialize_str
            deserialize_string deserialize_bytes deserialize_byte_buf deserialize_option
            deserialize_unit deserialize_seq deserialize_identifier deserialize_ignored_any
        }

        fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, D::Error> {
            let table = is_tagged_enum(&visitor);
            self.0.deserialize_any(Guard {
                inner: visitor,
                table,
            })
        }

        fn deserialize_unit_struct<V: Visitor<'de>>(
            self,
            name: &'static str,
            visitor: V,
        ) -> Result<V::Value, D::Error> {
            self.0.deserialize_unit_struct(name, Guard::any(visitor))
        }

        fn deserialize_newtype_struct<V: Visitor<'de>>(
            self,
            name: &'static str,
            visitor: V,
        ) -> Result<V::Value, D::Error> {
            self.0.deserialize_newtype_struct(name, Guard::any(visitor))
        }

        fn deserialize_tuple<V: Visitor<'de>>(
            self,
            len: usize,
            visitor: V,
        ) -> Result<V::Value, D::Error> {
            self.0.deserialize_tuple(len, Guard::any(visitor))
        }

        fn deserialize_tuple_struct<V: Visitor<'de>>(
            self,
            name: &'static str,
            len: usize,
            visitor: V,
        ) -> Result<V::Value, D::Error> {
            self.0
                .deserialize_tuple_struct(name, len, Guard::any(visitor))
        }

        fn deserialize_map<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, D::Error> {
            self.0.deserialize_map(Guard::table(visitor))
        }

        fn deserialize_struct<V: Visitor<'de>>(
            self,
            name: &'static str,
            fields: &'static [&'static str],
            visitor: V,
        ) -> Result<V::Value, D::Error> {
            self.0
                .deserialize_struct(name, fields, Guard::table(visitor))
        }

        fn deserialize_enum<V: Visitor<'de>>(
            self,
            name: &'static str,
            variants: &'static [&'static str],
            visitor: V,
        ) -> Result<V::Value, D::Error> {
            self.0.deserialize_enum(name, variants, Guard::any(visitor))
        }

        fn is_human_readable(&self) -> bool {
            self.0.is_human_readable()
        }
    }

    macro_rules! forward_visit {
        ($($method:ident $ty:ty)*) => {$(
            fn $method<E: de::Error>(self, v: $ty) -> Result<Self::Value, E> {
                self.inner.$method(v)
            }
        )*};
    }

    impl<'de, V: Visitor<'de>> Visitor<'de> for Guard<V> {
        type Value = V::Value;

        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            self.inner.expecting(f)
        }

        forward_visit! {
            visit_bool bool visit_i8 i8 visit_i16 i16 visit_i32 i32 visit_i64 i64
            visit_i128 i128 visit_u8 u8 visit_u16 u16 visit_u32 u32 visit_u64 u64
            visit_u128 u128 visit_f32 f32 visit_f64 f64 visit_char char visit_str &str
            visit_borrowed_str &'de str visit_string String visit_bytes &[u8]
            visit_borrowed_bytes &'de [u8] visit_byte_buf Vec<u8>
        }

        fn visit_none<E: de::Error>(self) -> Result<Self::Value, E> {
            self.inner.visit_none()
        }

        fn visit_unit<E: de::Error>(self) -> Result<Self::Value, E> {
            self.inner.visit_unit()
        }

        fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
            self.inner.visit_some(TablesOnly(d))
        }

        fn visit_newtype_struct<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
            self.inner.visit_newtype_struct(TablesOnly(d))
        }

        fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
            if self.table {
                return Err(de::Error::custom(NOT_AN_ARRAY));
            }
            self.inner.visit_seq(Seq(seq))
        }

        fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
            self.inner.visit_map(Map(map))
        }

        fn visit_enum<A: EnumAccess<'de>>(self, data: A) -> Result<Self::Value, A::Error> {
            self.inner.visit_enum(Enum(data))
        }
    }

    impl<'de, S: DeserializeSeed<'de>> DeserializeSeed<'de> for Seed<S> {
        type Value = S::Value;

        fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<S::Value, D::Error> {
            self.0.deserialize(TablesOnly(d))
        }
    }

    impl<'de, A: MapAccess<'de>> MapAccess<'de> for Map<A> {
        type Error = A::Error;

        fn next_key_seed<K: DeserializeSeed<'de>>(
            &mut self,
            seed: K,
        ) -> Result<Option<K::Value>, A::Error> {
            self.0.next_key_seed(Seed(seed))
        }

        fn next_value_seed<T: DeserializeSeed<'de>>(
            &mut self,
            seed: T,
        ) -> Result<T::Value, A::Error> {
            self.0.next_value_seed(Seed(seed))
        }

        fn size_hint(&self) -> Option<usize> {
            self.0.size_hint()
        }
    }

    impl<'de, A: SeqAccess<'de>> SeqAccess<'de> for Seq<A> {
        type Error = A::Error;

        fn next_element_seed<T: DeserializeSeed<'de>>(
            &mut self,
            seed: T,
        ) -> Result<Option<T::Value>, A::Error> {
            self.0.next_element_seed(Seed(seed))
        }

        fn size_hint(&self) -> Option<usize> {
            self.0.size_hint()
        }
    }

    impl<'de, A: EnumAccess<'de>> EnumAccess<'de> for Enum<A> {
        type Error = A::Error;
        type Variant = Variant<A::Variant>;

        fn variant_seed<T: DeserializeSeed<'de>>(
            self,
            seed: T,
        ) -> Result<(T::Value, Self::Variant), A::Error> {
            let (value, variant) = self.0.variant_seed(Seed(seed))?;
            Ok((value, Variant(variant)))
        }
    }

    impl<'de, A: VariantAccess<'de>> VariantAccess<'de> for Variant<A> {
        type Error = A::Error;

        fn unit_variant(self) -> Result<(), A::Error> {
            self.0.unit_variant()
        }

        fn newtype_variant_seed<T: DeserializeSeed<'de>>(
            self,
            seed: T,
        ) -> Result<T::Value, A::Error> {
            self.0.newtype_variant_seed(Seed(seed))
        }

        fn tuple_variant<V: Visitor<'de>>(
            self,
            len: usize,
            visitor: V,
        ) -> Result<V::Value, A::Error> {
            self.0.tuple_variant(len, Guard::any(visitor))
        }

        fn struct_variant<V: Visitor<'de>>(
            self,
            fields: &'static [&'static str],
            visitor: V,
        ) -> Result<V::Value, A::Error> {
            self.0.struct_variant(fields, Guard::table(visitor))
        }
    }
}

/// The dotted key a byte offset of a TOML text falls in, read from the text itself (for
/// syntax errors, where there is no parsed path): the last table header before it and the
/// key of its line, e.g. `problem.dt`; `(top level)` before any header and key.
fn key_at(text: &str, offset: usize) -> String {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let line_end = text[offset..].find('\n').map_or(text.len(), |i| offset + i);
    let line = text[line_start..line_end].trim();
    let bare = |s: &str| {
        let s = s.trim();
        (!s.is_empty()
            && s.chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.' | '"' | ' ')))
        .then(|| s.replace(['"', ' '], ""))
    };
    let header = |l: &str| {
        let l = l.trim();
        let inner = l.strip_prefix("[[").and_then(|l| l.split("]]").next());
        let inner = inner.or_else(|| l.strip_prefix('[').and_then(|l| l.split(']').next()));
        inner.and_then(bare)
    };
    if line.starts_with('[')
        && let Some(h) = header(line)
    {
        return h;
    }
    let table = before[..line_start]
        .lines()
        .rev()
        .find_map(|l| l.trim().starts_with('[').then(|| header(l)).flatten());
    let key = line.split_once('=').and_then(|(k, _)| bare(k));
    match (table, key) {
        (Some(t), Some(k)) => format!("{t}.{k}"),
        (Some(t), None) => t,
        (None, Some(k)) => k,
        (None, None) => "(top level)".into(),
    }
}

/// The message of a TOML error with its line and column.
fn locate(text: &str, e: &toml::de::Error) -> String {
    let msg = e.message().trim_end();
    match e.span() {
        Some(span) => {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
            format!("{msg} (line {line}, column {col})")
        }
        None => msg.to_string(),
    }
}
