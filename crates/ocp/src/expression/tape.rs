//! The value of an expression as a postfix tape over a fixed-size stack: what the planners'
//! integration steps evaluate, with no allocation whatever the expression's size (exmex's
//! own evaluation spills to the heap beyond [`super::STACK_OPERANDS`] operands).

use super::compiled::MAX_SLOTS;
use super::syntax::{BinOp, Expr, Func};

/// Deepest evaluation stack a tape may need.
pub const TAPE_STACK: usize = 128;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Op {
    Num(f64),
    Var(usize),
    Neg,
    Bin(BinOp),
    Call(Func),
}

/// An expression in postfix order.
#[derive(Debug, Clone, PartialEq)]
pub struct Tape {
    ops: Vec<Op>,
}

impl Tape {
    /// The tape of `expr`, None if it would need more than [`TAPE_STACK`] stack entries.
    pub fn new(expr: &Expr) -> Option<Self> {
        let mut ops = Vec::new();
        emit(expr, &mut ops);
        let mut depth: usize = 0;
        let mut max = 0;
        for op in &ops {
            match op {
                Op::Num(_) | Op::Var(_) => depth += 1,
                Op::Bin(_) => depth -= 1,
                Op::Neg | Op::Call(_) => {}
            }
            max = max.max(depth);
        }
        (max <= TAPE_STACK).then_some(Self { ops })
    }

    /// The value at the slot values `all`.
    #[inline]
    pub fn eval(&self, all: &[f64; MAX_SLOTS]) -> f64 {
        let mut stack = [0.0f64; TAPE_STACK];
        let mut sp = 0;
        for op in &self.ops {
            match *op {
                Op::Num(v) => {
                    stack[sp] = v;
                    sp += 1;
                }
                Op::Var(i) => {
                    stack[sp] = all[i];
                    sp += 1;
                }
                Op::Neg => stack[sp - 1] = -stack[sp - 1],
                Op::Call(f) => stack[sp - 1] = f.apply(stack[sp - 1]),
                Op::Bin(op) => {
                    sp -= 1;
                    stack[sp - 1] = op.apply(stack[sp - 1], stack[sp]);
                }
            }
        }
        stack[0]
    }
}

fn emit(e: &Expr, ops: &mut Vec<Op>) {
    match e {
        Expr::Num(v) => ops.push(Op::Num(*v)),
        Expr::Var(i) => ops.push(Op::Var(*i)),
        Expr::Neg(a) => {
            emit(a, ops);
            ops.push(Op::Neg);
        }
        Expr::Call(f, a) => {
            emit(a, ops);
            ops.push(Op::Call(*f));
        }
        Expr::Bin(op, a, b) => {
            emit(a, ops);
            emit(b, ops);
            ops.push(Op::Bin(*op));
        }
    }
}
