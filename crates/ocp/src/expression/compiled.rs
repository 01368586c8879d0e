//! One expression compiled by exmex: its value and its symbolic partial derivatives,
//! evaluated without allocation.
//!
//! exmex's [`FlatEx`] is its fast evaluation form (a flat list of operands and operators in
//! priority order, on the stack up to [`STACK_OPERANDS`] operands). Its variables are the
//! names that occur in the text, in alphabetical order; [`Compiled`] keeps the map from that
//! order to the system's variable slots and gathers the values into a stack array before
//! each evaluation. A partial derivative whose exmex text names no variable is a constant
//! and is stored as a number.

use std::panic::{AssertUnwindSafe, catch_unwind};

use exmex::prelude::*;

use super::syntax::Expr;
use super::tape::Tape;

/// Operands (numbers and variables) exmex evaluates on the stack; an expression with more
/// spills its operand list to the heap on every evaluation.
pub const STACK_OPERANDS: usize = 32;

/// Stack of the thread that parses and differentiates (reserved address space, touched only
/// as deep as exmex recurses).
const COMPILE_STACK_BYTES: usize = 256 << 20;

/// Most variable slots (states plus controls) of one system.
pub const MAX_SLOTS: usize = 12;

/// A partial derivative: a constant or an expression.
#[derive(Debug, Clone)]
pub enum Partial {
    /// The derivative is this number everywhere.
    Const(f64),
    /// The derivative's expression (same variables as the expression it derives).
    Expr(Box<FlatEx<f64>>),
}

/// An expression with its partial derivatives by every slot.
#[derive(Debug, Clone)]
pub struct Compiled {
    /// The value, as exmex parsed it (its variables define `slots`).
    value: FlatEx<f64>,
    /// The value as a tape (what [`Compiled::eval`] runs: no allocation at any size).
    tape: Tape,
    /// exmex's variable k is slot `slots[k]`.
    slots: Vec<usize>,
    /// d/d slot j, for every slot.
    partials: Vec<Partial>,
    /// The most operands of the value and of the derivatives (exmex's nodes).
    operands: usize,
}

/// An exmex failure on a canonical text (which the syntax module guarantees valid): a
/// defect, reported with the text rather than a panic.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExmexFailure(pub String);

fn guarded<T>(
    what: &str,
    text: &str,
    f: impl FnOnce() -> Result<T, exmex::ExError>,
) -> Result<T, ExmexFailure> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(ExmexFailure(format!(
            "exmex could not {what} `{text}`: {}",
            e.msg()
        ))),
        Err(_) => Err(ExmexFailure(format!(
            "exmex panicked trying to {what} `{text}`"
        ))),
    }
}

/// Operands of an exmex text: its variables `{..}` and its numbers.
fn count_operands(text: &str) -> usize {
    let mut n = 0;
    let mut in_number = false;
    let mut in_braces = false;
    let mut prev_alpha = false;
    for c in text.chars() {
        if in_braces {
            in_braces = c != '}';
            continue;
        }
        let digit = c.is_ascii_digit() || c == '.';
        if digit && !in_number && !prev_alpha {
            n += 1;
        }
        in_number = digit && (in_number || !prev_alpha);
        prev_alpha = c.is_ascii_alphabetic() || (prev_alpha && c.is_ascii_digit());
        if c == '{' {
            n += 1;
            in_braces = true;
        }
    }
    n
}

impl Compiled {
    /// Compile `expr` over the slots named `names`, with its derivatives by every slot.
    ///
    /// exmex parses and differentiates recursively (a long expression needs megabytes of
    /// stack in a debug build), so this runs on a thread of its own with a large stack.
    pub fn new(expr: &Expr, names: &[&str]) -> Result<Self, ExmexFailure> {
        let expr = expr.clone();
        let names: Vec<String> = names.iter().map(|n| n.to_string()).collect();
        let worker = std::thread::Builder::new()
            .name("exmex".into())
            .stack_size(COMPILE_STACK_BYTES)
            .spawn(move || {
                let names: Vec<&str> = names.iter().map(String::as_str).collect();
                Self::compile(&expr, &names)
            })
            .map_err(|e| ExmexFailure(format!("cannot start the exmex thread: {e}")))?;
        worker
            .join()
            .unwrap_or_else(|_| Err(ExmexFailure("exmex panicked".into())))
    }

    fn compile(expr: &Expr, names: &[&str]) -> Result<Self, ExmexFailure> {
        let tape = Tape::new(expr).ok_or_else(|| {
            ExmexFailure(format!(
                "the expression nests too deeply to evaluate on a stack of {} \
                 (TAPE_STACK)",
                super::tape::TAPE_STACK
            ))
        })?;
        let text = expr.canonical(names);
        let value = guarded("parse", &text, || FlatEx::<f64>::parse(&text))?;
        let slots = value
            .var_names()
            .iter()
            .map(|v| {
                names.iter().position(|n| n == v).ok_or_else(|| {
                    ExmexFailure(format!("exmex found an unknown variable `{v}` in `{text}`"))
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        if slots.len() > MAX_SLOTS {
            return Err(ExmexFailure(format!(
                "`{text}` has more than {MAX_SLOTS} variables"
            )));
        }
        let mut operands = expr.operands();
        let zeros = [0.0; MAX_SLOTS];
        let mut partials = Vec::with_capacity(names.len());
        for slot in 0..names.len() {
            let Some(k) = slots.iter().position(|&s| s == slot) else {
                partials.push(Partial::Const(0.0));
                continue;
            };
            let d = guarded("differentiate", &text, || value.clone().partial(k))?;
            let d_text = d.unparse();
            if d_text.contains('{') {
                operands = operands.max(count_operands(d_text));
                partials.push(Partial::Expr(Box::new(d)));
            } else {
                let c = guarded("evaluate", d_text, || d.eval(&zeros[..slots.len()]))?;
                partials.push(Partial::Const(c));
            }
        }
        Ok(Self {
            value,
            tape,
            slots,
            partials,
            operands,
        })
    }

    /// The most operands the value or a derivative has (above [`STACK_OPERANDS`], exmex
    /// allocates per evaluation).
    pub fn operands(&self) -> usize {
        self.operands
    }

    /// The exmex text evaluated.
    pub fn text(&self) -> &str {
        self.value.unparse()
    }

    /// The derivative by `slot`, if it is a constant.
    pub fn constant_partial(&self, slot: usize) -> Option<f64> {
        match self.partials.get(slot)? {
            Partial::Const(c) => Some(*c),
            Partial::Expr(_) => None,
        }
    }

    #[inline]
    fn gather(&self, all: &[f64; MAX_SLOTS]) -> [f64; MAX_SLOTS] {
        let mut vars = [0.0; MAX_SLOTS];
        for (v, &s) in vars.iter_mut().zip(&self.slots) {
            *v = all[s];
        }
        vars
    }

    /// The value at the slot values `all` (by the tape).
    #[inline]
    pub fn eval(&self, all: &[f64; MAX_SLOTS]) -> f64 {
        self.tape.eval(all)
    }

    /// The value at `all` as exmex evaluates it (NaN if exmex refuses, which it does only
    /// for a wrong number of variables: never here); for tests of the tape.
    pub fn eval_exmex(&self, all: &[f64; MAX_SLOTS]) -> f64 {
        let vars = self.gather(all);
        self.value
            .eval(&vars[..self.slots.len()])
            .unwrap_or(f64::NAN)
    }

    /// The derivatives by every slot at `all`, into `out[..slots]`.
    #[inline]
    pub fn eval_partials(&self, all: &[f64; MAX_SLOTS], out: &mut [f64]) {
        let vars = self.gather(all);
        let vars = &vars[..self.slots.len()];
        for (o, p) in out.iter_mut().zip(&self.partials) {
            *o = match p {
                Partial::Const(c) => *c,
                Partial::Expr(d) => d.eval(vars).unwrap_or(f64::NAN),
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expression::syntax::{Names, parse};

    fn compile(text: &str) -> Compiled {
        let names = Names {
            variables: &["x", "y", "u"],
            parameters: &[("w", 2.0)],
        };
        Compiled::new(&parse(text, &names).unwrap(), &["x", "y", "u"]).unwrap()
    }

    fn slots(x: f64, y: f64, u: f64) -> [f64; MAX_SLOTS] {
        let mut a = [0.0; MAX_SLOTS];
        a[..3].copy_from_slice(&[x, y, u]);
        a
    }

    #[test]
    fn value_and_partials() {
        let c = compile("-w^2*x + u*sin(y)");
        let a = slots(0.5, 0.3, 2.0);
        assert_eq!(c.eval(&a), -4.0 * 0.5 + 2.0 * 0.3f64.sin());
        assert_eq!(c.eval_exmex(&a), c.eval(&a));
        let mut d = [0.0; 3];
        c.eval_partials(&a, &mut d);
        assert_eq!(d[0], -4.0);
        assert!((d[1] - 2.0 * 0.3f64.cos()).abs() < 1e-15);
        assert!((d[2] - 0.3f64.sin()).abs() < 1e-15);
        assert_eq!(c.constant_partial(0), Some(-4.0));
        assert_eq!(c.constant_partial(1), None);
        assert_eq!(c.constant_partial(2), None);
    }

    #[test]
    fn linear_partials_are_constants() {
        let c = compile("y");
        assert_eq!(
            (0..3).map(|s| c.constant_partial(s)).collect::<Vec<_>>(),
            [Some(0.0), Some(1.0), Some(0.0)]
        );
        let c = compile("-w*w*x - 0.3*y + u/4");
        assert_eq!(
            (0..3).map(|s| c.constant_partial(s)).collect::<Vec<_>>(),
            [Some(-4.0), Some(-0.3), Some(0.25)]
        );
    }

    #[test]
    fn operand_count() {
        assert_eq!(count_operands("(({x}*2.5)+(sin({long_name2})))"), 3);
        assert_eq!(count_operands("log10({x})"), 1);
    }
}
