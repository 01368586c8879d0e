//! The expression language of `kind = "expression"` systems: tokens, a precedence-climbing
//! parser with positions, and the syntax tree it builds.
//!
//! The grammar is the usual one of mathematics, with `^` binding tighter than a unary minus
//! (`-x^2` is `-(x^2)`) and associating to the right (`2^3^2` is `2^9`):
//!
//! ```text
//! sum     := product (("+" | "-") product)*
//! product := unary (("*" | "/") unary)*
//! unary   := ("-" | "+") unary | power
//! power   := atom ("^" unary)?
//! atom    := number | name | function "(" sum ")" | "(" sum ")"
//! ```
//!
//! Numbers are decimal with an optional exponent (`9.81`, `.5`, `1e-3`). A name is a state,
//! a control, a parameter (replaced by its value) or the constant `pi`. The parser resolves
//! every name and folds every constant sub-expression, so the tree it returns holds numbers,
//! variable slots, and operations on at least one variable. It is written here rather than
//! left to exmex so that errors carry a column, the precedence is the conventional one
//! (exmex's unary minus binds tighter than `^`), and exponents in numbers are accepted;
//! [`Expr::canonical`] then writes the tree as fully parenthesised exmex text.

use std::fmt::Write as _;

/// Deepest nesting of parentheses, unary operators and powers an expression may have (the
/// parser recurses once per level).
pub const MAX_EXPRESSION_DEPTH: usize = 64;

/// Longest expression, in characters.
pub const MAX_EXPRESSION_CHARS: usize = 2000;

/// A syntax or name error in one expression, at a 1-based character column.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SyntaxError {
    /// 1-based character column (one past the end for "ends too early").
    pub column: usize,
    /// What is wrong there.
    pub reason: String,
}

/// The differentiable functions an expression may call.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Func {
    /// Sine.
    Sin,
    /// Cosine.
    Cos,
    /// Tangent.
    Tan,
    /// Arc sine.
    Asin,
    /// Arc cosine.
    Acos,
    /// Arc tangent.
    Atan,
    /// Hyperbolic sine.
    Sinh,
    /// Hyperbolic cosine.
    Cosh,
    /// Hyperbolic tangent.
    Tanh,
    /// Exponential.
    Exp,
    /// Natural logarithm (`ln` or `log`).
    Ln,
    /// Square root.
    Sqrt,
}

impl Func {
    /// Every function with the names it is written as.
    pub const ALL: [(&'static str, Func); 13] = [
        ("sin", Func::Sin),
        ("cos", Func::Cos),
        ("tan", Func::Tan),
        ("asin", Func::Asin),
        ("acos", Func::Acos),
        ("atan", Func::Atan),
        ("sinh", Func::Sinh),
        ("cosh", Func::Cosh),
        ("tanh", Func::Tanh),
        ("exp", Func::Exp),
        ("ln", Func::Ln),
        ("log", Func::Ln),
        ("sqrt", Func::Sqrt),
    ];

    /// The function written `name`, if any.
    pub fn from_name(name: &str) -> Option<Func> {
        Self::ALL.iter().find(|(n, _)| *n == name).map(|(_, f)| *f)
    }

    /// Its name in exmex.
    fn exmex_name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Asin => "asin",
            Func::Acos => "acos",
            Func::Atan => "atan",
            Func::Sinh => "sinh",
            Func::Cosh => "cosh",
            Func::Tanh => "tanh",
            Func::Exp => "exp",
            Func::Ln => "ln",
            Func::Sqrt => "sqrt",
        }
    }

    /// f(a), as exmex computes it.
    pub(crate) fn apply(self, a: f64) -> f64 {
        match self {
            Func::Sin => a.sin(),
            Func::Cos => a.cos(),
            Func::Tan => a.tan(),
            Func::Asin => a.asin(),
            Func::Acos => a.acos(),
            Func::Atan => a.atan(),
            Func::Sinh => a.sinh(),
            Func::Cosh => a.cosh(),
            Func::Tanh => a.tanh(),
            Func::Exp => a.exp(),
            Func::Ln => a.ln(),
            Func::Sqrt => a.sqrt(),
        }
    }
}

/// The constants an expression may name.
pub const CONSTANTS: [(&str, f64); 1] = [("pi", std::f64::consts::PI)];

/// A binary operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
    /// `^`
    Pow,
}

impl BinOp {
    fn symbol(self) -> char {
        match self {
            BinOp::Add => '+',
            BinOp::Sub => '-',
            BinOp::Mul => '*',
            BinOp::Div => '/',
            BinOp::Pow => '^',
        }
    }

    /// a op b, as exmex computes it.
    #[inline]
    pub(crate) fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            BinOp::Add => a + b,
            BinOp::Sub => a - b,
            BinOp::Mul => a * b,
            BinOp::Div => a / b,
            BinOp::Pow => a.powf(b),
        }
    }
}

/// A parsed expression: constants folded, names resolved to variable slots.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// A number.
    Num(f64),
    /// Variable slot `i` (in the order of the names passed to [`parse`]).
    Var(usize),
    /// -a.
    Neg(Box<Expr>),
    /// a op b.
    Bin(BinOp, Box<Expr>, Box<Expr>),
    /// f(a).
    Call(Func, Box<Expr>),
}

impl Expr {
    /// Fully parenthesised exmex text of the tree: variable `i` is `{names[i]}`, so exmex's
    /// own precedence rules never decide anything.
    pub fn canonical(&self, names: &[&str]) -> String {
        let mut out = String::new();
        self.write(names, &mut out);
        out
    }

    fn write(&self, names: &[&str], out: &mut String) {
        match self {
            // Display of f64 is the shortest decimal that round-trips, never in exponent
            // notation (which exmex does not read).
            Expr::Num(v) if v.is_sign_negative() => {
                let _ = write!(out, "(-{})", -v);
            }
            Expr::Num(v) => {
                let _ = write!(out, "{v}");
            }
            Expr::Var(i) => {
                let _ = write!(out, "{{{}}}", names[*i]);
            }
            Expr::Neg(a) => {
                out.push_str("(-");
                a.write(names, out);
                out.push(')');
            }
            Expr::Bin(op, a, b) => {
                out.push('(');
                a.write(names, out);
                out.push(op.symbol());
                b.write(names, out);
                out.push(')');
            }
            Expr::Call(f, a) => {
                out.push('(');
                out.push_str(f.exmex_name());
                out.push('(');
                a.write(names, out);
                out.push_str("))");
            }
        }
    }

    /// Numbers and variables in the tree (exmex's nodes).
    pub fn operands(&self) -> usize {
        match self {
            Expr::Num(_) | Expr::Var(_) => 1,
            Expr::Neg(a) | Expr::Call(_, a) => a.operands(),
            Expr::Bin(_, a, b) => a.operands() + b.operands(),
        }
    }
}

/// What a name in an expression can stand for.
pub struct Names<'a> {
    /// Variables, by slot.
    pub variables: &'a [&'a str],
    /// Parameters and their values.
    pub parameters: &'a [(&'a str, f64)],
}

impl Names<'_> {
    fn describe(&self) -> String {
        let list = |v: &mut dyn Iterator<Item = &str>| {
            v.map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
        };
        let vars = list(&mut self.variables.iter().copied());
        let params = list(&mut self.parameters.iter().map(|(n, _)| *n));
        let consts = list(&mut CONSTANTS.iter().map(|(n, _)| *n));
        if params.is_empty() {
            format!("the variables are {vars}; the constants {consts}")
        } else {
            format!("the variables are {vars}; the parameters {params}; the constants {consts}")
        }
    }
}

/// The functions, for error messages.
pub fn function_list() -> String {
    Func::ALL
        .iter()
        .map(|(n, _)| *n)
        .collect::<Vec<_>>()
        .join(", ")
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Tok<'s> {
    Num(f64),
    Name(&'s str),
    Op(char),
    Open,
    Close,
}

#[derive(Debug, Clone, Copy)]
struct Token<'s> {
    tok: Tok<'s>,
    text: &'s str,
    column: usize,
}

fn err(column: usize, reason: impl Into<String>) -> SyntaxError {
    SyntaxError {
        column,
        reason: reason.into(),
    }
}

fn tokenize(text: &str) -> Result<Vec<Token<'_>>, SyntaxError> {
    let mut tokens = Vec::new();
    let chars: Vec<(usize, char)> = text.char_indices().collect();
    let byte_at = |k: usize| chars.get(k).map_or(text.len(), |c| c.0);
    let mut k = 0;
    while k < chars.len() {
        let (start, c) = chars[k];
        let column = k + 1;
        let begin = k;
        let tok = if c.is_whitespace() {
            k += 1;
            continue;
        } else if c.is_ascii_digit()
            || (c == '.' && chars.get(k + 1).is_some_and(|d| d.1.is_ascii_digit()))
        {
            while k < chars.len() && (chars[k].1.is_ascii_digit() || chars[k].1 == '.') {
                k += 1;
            }
            // An exponent: e or E, an optional sign, at least one digit.
            if k < chars.len() && matches!(chars[k].1, 'e' | 'E') {
                let mut j = k + 1;
                if j < chars.len() && matches!(chars[j].1, '+' | '-') {
                    j += 1;
                }
                if j < chars.len() && chars[j].1.is_ascii_digit() {
                    while j < chars.len() && chars[j].1.is_ascii_digit() {
                        j += 1;
                    }
                    k = j;
                }
            }
            let lit = &text[start..byte_at(k)];
            let v: f64 = lit
                .parse()
                .map_err(|_| err(column, format!("`{lit}` is not a number")))?;
            if !v.is_finite() {
                return Err(err(column, format!("the number `{lit}` is not finite")));
            }
            Tok::Num(v)
        } else if c.is_ascii_alphabetic() || c == '_' {
            while k < chars.len() && (chars[k].1.is_ascii_alphanumeric() || chars[k].1 == '_') {
                k += 1;
            }
            Tok::Name(&text[start..byte_at(k)])
        } else {
            k += 1;
            match c {
                '+' | '-' | '*' | '/' | '^' => Tok::Op(c),
                '(' => Tok::Open,
                ')' => Tok::Close,
                _ => {
                    let hint = match c {
                        ',' => " (functions take one argument)",
                        '[' | ']' | '{' | '}' => " (group with parentheses)",
                        _ => "",
                    };
                    return Err(err(
                        column,
                        format!("unexpected character `{}`{hint}", c.escape_debug()),
                    ));
                }
            }
        };
        debug_assert!(k > begin);
        tokens.push(Token {
            tok,
            text: &text[start..byte_at(k)],
            column,
        });
    }
    Ok(tokens)
}

struct Parser<'s, 'n> {
    tokens: Vec<Token<'s>>,
    pos: usize,
    end_column: usize,
    names: &'n Names<'n>,
}

impl<'s> Parser<'s, '_> {
    fn peek(&self) -> Option<Token<'s>> {
        self.tokens.get(self.pos).copied()
    }

    fn column(&self) -> usize {
        self.peek().map_or(self.end_column, |t| t.column)
    }

    fn depth_check(&self, depth: usize) -> Result<(), SyntaxError> {
        if depth > MAX_EXPRESSION_DEPTH {
            return Err(err(
                self.column(),
                format!(
                    "nested more than {MAX_EXPRESSION_DEPTH} levels deep (MAX_EXPRESSION_DEPTH)"
                ),
            ));
        }
        Ok(())
    }

    fn sum(&mut self, depth: usize) -> Result<Expr, SyntaxError> {
        let mut a = self.product(depth)?;
        while let Some(Token {
            tok: Tok::Op(c @ ('+' | '-')),
            column,
            ..
        }) = self.peek()
        {
            self.pos += 1;
            let b = self.product(depth)?;
            let op = if c == '+' { BinOp::Add } else { BinOp::Sub };
            a = fold(op, a, b, column)?;
        }
        Ok(a)
    }

    fn product(&mut self, depth: usize) -> Result<Expr, SyntaxError> {
        let mut a = self.unary(depth)?;
        while let Some(Token {
            tok: Tok::Op(c @ ('*' | '/')),
            column,
            ..
        }) = self.peek()
        {
            self.pos += 1;
            let b = self.unary(depth)?;
            let op = if c == '*' { BinOp::Mul } else { BinOp::Div };
            a = fold(op, a, b, column)?;
        }
        Ok(a)
    }

    fn unary(&mut self, depth: usize) -> Result<Expr, SyntaxError> {
        self.depth_check(depth)?;
        match self.peek() {
            Some(Token {
                tok: Tok::Op('-'), ..
            }) => {
                self.pos += 1;
                Ok(match self.unary(depth + 1)? {
                    Expr::Num(v) => Expr::Num(-v),
                    a => Expr::Neg(Box::new(a)),
                })
            }
            Some(Token {
                tok: Tok::Op('+'), ..
            }) => {
                self.pos += 1;
                self.unary(depth + 1)
            }
            _ => self.power(depth),
        }
    }

    fn power(&mut self, depth: usize) -> Result<Expr, SyntaxError> {
        let base = self.atom(depth)?;
        if let Some(Token {
            tok: Tok::Op('^'),
            column,
            ..
        }) = self.peek()
        {
            self.pos += 1;
            let exponent = self.unary(depth + 1)?;
            return fold(BinOp::Pow, base, exponent, column);
        }
        Ok(base)
    }

    fn expect_close(&mut self, open_column: usize) -> Result<(), SyntaxError> {
        match self.peek() {
            Some(Token {
                tok: Tok::Close, ..
            }) => {
                self.pos += 1;
                Ok(())
            }
            Some(t) => Err(self.unexpected(t, "`)` or an operator")),
            None => Err(err(open_column, "this `(` is never closed")),
        }
    }

    fn unexpected(&self, t: Token<'_>, wanted: &str) -> SyntaxError {
        match t.tok {
            Tok::Close => err(t.column, "this `)` closes no `(`"),
            Tok::Num(_) | Tok::Name(_) | Tok::Open => err(
                t.column,
                format!(
                    "missing operator before `{}` (write `*` to multiply)",
                    t.text
                ),
            ),
            Tok::Op(_) => err(t.column, format!("expected {wanted}, found `{}`", t.text)),
        }
    }

    fn atom(&mut self, depth: usize) -> Result<Expr, SyntaxError> {
        let Some(t) = self.peek() else {
            return Err(err(
                self.end_column,
                "the expression ends where a number, a name or `(` is expected",
            ));
        };
        match t.tok {
            Tok::Num(v) => {
                self.pos += 1;
                Ok(Expr::Num(v))
            }
            Tok::Open => {
                self.pos += 1;
                let inner = self.sum(depth + 1)?;
                self.expect_close(t.column)?;
                Ok(inner)
            }
            Tok::Name(name) => {
                self.pos += 1;
                let called = matches!(self.peek(), Some(Token { tok: Tok::Open, .. }));
                if let Some(f) = Func::from_name(name) {
                    let Some(open) = self.peek().filter(|_| called) else {
                        return Err(err(
                            t.column,
                            format!("`{name}` is a function: write `{name}(...)`"),
                        ));
                    };
                    self.pos += 1;
                    let arg = self.sum(depth + 1)?;
                    self.expect_close(open.column)?;
                    return Ok(match arg {
                        Expr::Num(v) => Expr::Num(finite(f.apply(v), t.column, name)?),
                        a => Expr::Call(f, Box::new(a)),
                    });
                }
                if called {
                    return Err(err(
                        t.column,
                        format!(
                            "unknown function `{name}`; the functions are {}",
                            function_list()
                        ),
                    ));
                }
                if let Some(i) = self.names.variables.iter().position(|n| *n == name) {
                    return Ok(Expr::Var(i));
                }
                if let Some((_, v)) = self.names.parameters.iter().find(|(n, _)| *n == name) {
                    return Ok(Expr::Num(*v));
                }
                if let Some((_, v)) = CONSTANTS.iter().find(|(n, _)| *n == name) {
                    return Ok(Expr::Num(*v));
                }
                Err(err(
                    t.column,
                    format!("unknown symbol `{name}`; {}", self.names.describe()),
                ))
            }
            Tok::Op(_) | Tok::Close => Err(self.unexpected(t, "a number, a name or `(`")),
        }
    }
}

fn finite(v: f64, column: usize, what: &str) -> Result<f64, SyntaxError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(err(
            column,
            format!("the constant part at `{what}` evaluates to {v}"),
        ))
    }
}

/// a op b, computed now when both are numbers.
fn fold(op: BinOp, a: Expr, b: Expr, column: usize) -> Result<Expr, SyntaxError> {
    Ok(match (a, b) {
        (Expr::Num(x), Expr::Num(y)) => {
            Expr::Num(finite(op.apply(x, y), column, &op.symbol().to_string())?)
        }
        (a, b) => Expr::Bin(op, Box::new(a), Box::new(b)),
    })
}

/// Parse `text`, resolving names with `names`.
pub fn parse(text: &str, names: &Names<'_>) -> Result<Expr, SyntaxError> {
    let n_chars = text.chars().count();
    if n_chars > MAX_EXPRESSION_CHARS {
        return Err(err(
            MAX_EXPRESSION_CHARS + 1,
            format!(
                "the expression has {n_chars} characters, beyond the limit of \
                 {MAX_EXPRESSION_CHARS} (MAX_EXPRESSION_CHARS)"
            ),
        ));
    }
    let tokens = tokenize(text)?;
    if tokens.is_empty() {
        return Err(err(1, "the expression is empty"));
    }
    let mut p = Parser {
        tokens,
        pos: 0,
        end_column: n_chars + 1,
        names,
    };
    let e = p.sum(0)?;
    if let Some(t) = p.peek() {
        return Err(p.unexpected(t, "an operator"));
    }
    Ok(e)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names() -> Names<'static> {
        Names {
            variables: &["x", "y"],
            parameters: &[("w", 2.0)],
        }
    }

    fn value(e: &Expr, x: f64, y: f64) -> f64 {
        match e {
            Expr::Num(v) => *v,
            Expr::Var(0) => x,
            Expr::Var(_) => y,
            Expr::Neg(a) => -value(a, x, y),
            Expr::Bin(op, a, b) => op.apply(value(a, x, y), value(b, x, y)),
            Expr::Call(f, a) => f.apply(value(a, x, y)),
        }
    }

    fn eval(text: &str) -> f64 {
        value(&parse(text, &names()).unwrap(), 3.0, 0.5)
    }

    #[test]
    fn conventional_precedence() {
        assert_eq!(eval("-x^2"), -9.0);
        assert_eq!(eval("2^3^2"), 512.0);
        assert_eq!(eval("2^-1*x"), 1.5);
        assert_eq!(eval("8-2-1"), 5.0);
        assert_eq!(eval("1/2/4*x"), 0.375);
        assert_eq!(eval("-w^2*x + y"), -11.5);
        assert_eq!(eval("x - -y"), 3.5);
        assert_eq!(eval("-cos(y)"), -(0.5f64.cos()));
        assert_eq!(eval("1.5e1*x + 2E-1"), 45.2);
        assert_eq!(eval(".5 * x"), 1.5);
        assert_eq!(eval("pi * y"), std::f64::consts::PI * 0.5);
    }

    #[test]
    fn constants_fold() {
        assert_eq!(parse("-w^2*x", &names()).unwrap(), {
            Expr::Bin(
                BinOp::Mul,
                Box::new(Expr::Num(-4.0)),
                Box::new(Expr::Var(0)),
            )
        });
        assert_eq!(parse("sin(0)*w + 1", &names()).unwrap(), Expr::Num(1.0));
    }

    #[test]
    fn errors_have_columns() {
        let e = |t: &str| parse(t, &names()).unwrap_err();
        assert_eq!(e("x + uu").column, 5);
        assert!(e("x + uu").reason.contains("unknown symbol `uu`"));
        assert_eq!(e("sin(x").column, 4);
        assert_eq!(e("x)").column, 2);
        assert_eq!(e("x +").column, 4);
        assert_eq!(e("2 x").column, 3);
        assert!(e("2 x").reason.contains("missing operator"));
        assert_eq!(e("x % 2").column, 3);
        assert!(e("foo(x)").reason.contains("unknown function `foo`"));
        assert!(e("sin x").reason.contains("is a function"));
        assert!(e("1/0 + x").reason.contains("inf"));
        assert!(e("1e999").reason.contains("not finite"));
        assert_eq!(e("").column, 1);
        assert_eq!(e("x * * y").column, 5);
        let deep = format!("{}x{}", "(".repeat(100), ")".repeat(100));
        assert!(e(&deep).reason.contains("MAX_EXPRESSION_DEPTH"));
    }

    #[test]
    fn canonical_text_is_parenthesised() {
        let e = parse("-x^2 + sin(y) * -w", &names()).unwrap();
        assert_eq!(e.canonical(&["x", "y"]), "((-({x}^2))+((sin({y}))*(-2)))");
        assert_eq!(e.operands(), 4);
    }
}
