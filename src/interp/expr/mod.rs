//! Formulas of time for procedural animation, on the `exmex` expression crate.
//!
//! A [`Formula`] is a scalar expression such as `abs(sin(6*t + 0.3)) * exp(-0.4*t)` over a fixed
//! list of variable names (typically `t` and `frame`, plus names the scene defines); a
//! [`VectorFormula`] is `N` of them written `[f1, f2, f3]`. Parsing validates the text and
//! reports mistakes with the 1-based character column and what was expected; evaluation takes
//! the values in the order of the variable list, allocates nothing (for formulas of up to 32
//! operands, exmex's on-stack size) and calls no `dyn` function. Nothing here knows about scenes,
//! keys or frames: the caller decides what the variables mean.
//!
//! `exmex` (MIT OR Apache-2.0) evaluates. In front of it sits a small validating front end,
//! which exists because of what exmex 0.21 does with some inputs:
//! - it misevaluates a function of a group with several operators of one precedence when two
//!   literal numbers meet: `sin(t + 1 + 2)` gives `t + sin(3)` and `abs(-t*1*1)` gives `-t`
//!   (its flat evaluator runs the number-number operation early but attaches the function to
//!   the last operation); and `max(0, min(t, 1))`, a call inside a second argument, fails with
//!   "parentheses mismatch";
//! - an unknown name silently becomes one more variable; errors carry no position;
//! - a unary sign binds tighter than `^` (`-t^2` is `(-t)^2`), `^` chains from the left
//!   (`2^3^2` is 64), and `a+b-c`, `a*b/c` are evaluated as `a+(b-c)`, `a*(b/c)`.
//!
//! So the front end checks characters, numbers, names and structure (with the 1-based column
//! and what was expected), rejects the ambiguous spellings `-x^2` and `a^b^c` with the fix in
//! the message, and hands exmex a fully parenthesized form, one operation per group, with calls
//! `f(a, b)` in exmex's documented infix form `((a) f (b))`. Evaluation is then left to right
//! within a precedence level, as in Rust: the same formula written in Rust gives the same bits.
//! Also rejected: implicit multiplication (`2t`, `2(t)`), a function without parentheses
//! (`sin t`) and `**`. Numbers may have an exponent (`1.5e-3`), which exmex's default literal
//! syntax lacks.
//!
//! Precedence: `^` above `*` `/` above `+` `-`; a unary sign applies to the value right after
//! it (and must not be followed by `^`, above).
//!
//! Functions (one argument): `abs signum sin cos tan asin acos atan sinh cosh tanh asinh acosh
//! atanh floor round ceil trunc fract exp sqrt cbrt ln log log2 log10` (`log` is the natural
//! logarithm, as `ln`); two arguments: `atan2(y, x)`, `min(a, b)`, `max(a, b)`, and `mod(a, b)`
//! (Euclidean remainder, `a - b*floor(a/b)` for `b > 0`, added here). Constants: `pi` (also `PI`,
//! `π`), `tau` (also `TAU`, `τ`), `e` (also `E`). Angles of the trigonometric functions are in
//! radians. There is no `deg`/`rad` helper and no `clamp` (write `min(max(x, lo), hi)`).

use std::fmt::Write as _;

use exmex::{BinOp, Express, FlatEx, FloatOpsFactory, MakeOperators, MatchLiteral, Operator};

/// The most variables a formula can be parsed with.
mod syntax;
use syntax::*;

pub const MAX_VARIABLES: usize = 16;

/// The longest formula text, in bytes (a [`VectorFormula`] may be `N` times as long).
pub const MAX_FORMULA_LEN: usize = 4096;

/// Functions of one argument.
pub const UNARY_FUNCTIONS: &[&str] = &[
    "abs", "signum", "sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "asinh",
    "acosh", "atanh", "floor", "round", "ceil", "trunc", "fract", "exp", "sqrt", "cbrt", "ln",
    "log", "log2", "log10",
];

/// Functions of two arguments, written `f(a, b)`.
pub const BINARY_FUNCTIONS: &[&str] = &["atan2", "min", "max", "mod"];

/// Named constants.
pub const CONSTANTS: &[&str] = &["pi", "PI", "π", "tau", "TAU", "τ", "e", "E"];

/// exmex's float operators plus `pi`, `tau` and `mod`.
#[derive(Clone, Debug)]
struct Ops;

impl MakeOperators<f64> for Ops {
    fn make<'a>() -> Vec<Operator<'a, f64>> {
        let mut ops = FloatOpsFactory::<f64>::make();
        ops.push(Operator::make_constant("pi", std::f64::consts::PI));
        ops.push(Operator::make_constant("tau", std::f64::consts::TAU));
        ops.push(Operator::make_bin(
            "mod",
            BinOp {
                apply: |a: f64, b: f64| a.rem_euclid(b),
                prio: 0,
                is_commutative: false,
            },
        ));
        ops
    }
}

/// Number literals: `12`, `1.5`, `.5`, `4.`, with an optional exponent `e-3` / `E+7`.
#[derive(Clone, Debug)]
struct Literal;

impl MatchLiteral for Literal {
    fn is_literal(text: &str) -> Option<&str> {
        match scan_number(text.as_bytes()) {
            0 => None,
            n => Some(&text[..n]),
        }
    }
}

/// Length in bytes of the number literal at the start of `b` (0 if there is none).
fn scan_number(b: &[u8]) -> usize {
    let digits = |mut i: usize| {
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
        i
    };
    let int_end = digits(0);
    let mut end = int_end;
    if end < b.len() && b[end] == b'.' {
        let frac_end = digits(end + 1);
        if int_end > 0 || frac_end > end + 1 {
            end = frac_end;
        }
    }
    if end == 0 {
        return 0;
    }
    if end < b.len() && (b[end] == b'e' || b[end] == b'E') {
        let mut k = end + 1;
        if k < b.len() && (b[k] == b'+' || b[k] == b'-') {
            k += 1;
        }
        let exp_end = digits(k);
        if exp_end > k {
            end = exp_end;
        }
    }
    end
}

/// Why a formula could not be parsed or evaluated. Columns are 1-based character positions in
/// the text given to `parse` (for a [`VectorFormula`], in the whole bracketed text).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FormulaError {
    /// Nothing but whitespace.
    #[error("empty formula")]
    Empty,
    /// Longer than [`MAX_FORMULA_LEN`].
    #[error("formula is {len} bytes long; the limit is {max}")]
    TooLong {
        /// The length in bytes.
        len: usize,
        /// The limit.
        max: usize,
    },
    /// More than [`MAX_VARIABLES`] variable names.
    #[error("{count} variables given; at most {max} are supported")]
    TooManyVariables {
        /// How many were given.
        count: usize,
        /// The limit.
        max: usize,
    },
    /// A variable name given to `parse` is unusable.
    #[error("invalid variable name `{name}`: {reason}")]
    InvalidVariable {
        /// The name.
        name: String,
        /// Why.
        reason: &'static str,
    },
    /// A character that is not part of the formula language.
    #[error("column {column}: unexpected character `{found}`")]
    UnexpectedChar {
        /// The character.
        found: char,
        /// Where.
        column: usize,
    },
    /// A number literal out of the range of `f64`.
    #[error("column {column}: number `{text}` is out of range")]
    InvalidNumber {
        /// The literal.
        text: String,
        /// Where.
        column: usize,
    },
    /// A name that is neither an allowed variable, a function nor a constant.
    #[error("column {column}: unknown {what} `{name}`; {allowed}")]
    UnknownName {
        /// The name.
        name: String,
        /// `"name"` or `"function"`.
        what: &'static str,
        /// Where.
        column: usize,
        /// What is allowed instead, e.g. `"allowed variables: t, frame; constants: pi, tau, e"`.
        allowed: String,
    },
    /// A mistake in the structure (missing operand or operator, parentheses, arguments).
    #[error("column {column}: {message}")]
    Syntax {
        /// Where.
        column: usize,
        /// What was expected.
        message: String,
    },
    /// exmex rejected a formula that the validation accepted (a bug to report, never expected).
    #[error("could not parse formula `{formula}`: {message}")]
    Exmex {
        /// The formula text.
        formula: String,
        /// exmex's message.
        message: String,
    },
    /// A vector formula without its brackets.
    #[error("a vector formula is written in brackets, like `[f1, f2, f3]`")]
    MissingBrackets,
    /// A vector formula with the wrong number of components.
    #[error("expected {expected} components, found {found}")]
    ComponentCount {
        /// `N`.
        expected: usize,
        /// Components in the text.
        found: usize,
    },
    /// An error inside one component of a vector formula.
    #[error("component {index}: {source}")]
    Component {
        /// The 0-based component.
        index: usize,
        /// The component's error.
        source: Box<FormulaError>,
    },
    /// The formula evaluated to NaN or an infinity.
    #[error("formula `{formula}` gave {value} at {}", bindings(.at))]
    NonFinite {
        /// The value.
        value: f64,
        /// The formula text.
        formula: String,
        /// The variables and their values.
        at: Vec<(String, f64)>,
    },
}

fn bindings(at: &[(String, f64)]) -> String {
    if at.is_empty() {
        return "no variables".to_owned();
    }
    let mut s = String::new();
    for (i, (name, v)) in at.iter().enumerate() {
        let sep = if i == 0 { "" } else { ", " };
        let _ = write!(s, "{sep}{name} = {v}");
    }
    s
}

fn syntax(column: usize, message: impl Into<String>) -> FormulaError {
    FormulaError::Syntax {
        column,
        message: message.into(),
    }
}

/// A scalar formula over a fixed list of variables, parsed once, evaluated many times.
///
/// `Formula` is `Clone + Send + Sync`; evaluation is `&self`.
#[derive(Clone, Debug)]
pub struct Formula {
    source: String,
    variables: Vec<String>,
    expr: FlatEx<f64, Ops, Literal>,
    /// `perm[k]` is the index in `variables` of exmex's `k`-th (alphabetical) variable.
    perm: [usize; MAX_VARIABLES],
    used: usize,
}

impl Formula {
    /// Parses `src` with the variable names `variables` (e.g. `&["t", "frame"]`); only those
    /// names, the functions and the constants of this module's documentation may appear.
    ///
    /// Never panics, whatever the text. Errors: [`FormulaError::Empty`], `TooLong`,
    /// `TooManyVariables` (more than [`MAX_VARIABLES`]), `InvalidVariable` (a name that is not
    /// an ASCII identifier, is reserved, or is repeated), `UnexpectedChar`, `InvalidNumber`,
    /// `UnknownName` (naming it and listing the allowed variables), and `Syntax` with the column
    /// and what is missing.
    pub fn parse(src: &str, variables: &[&str]) -> Result<Formula, FormulaError> {
        Self::parse_at(src, variables, 0)
    }

    fn parse_at(src: &str, variables: &[&str], col0: usize) -> Result<Formula, FormulaError> {
        validate_variables(variables)?;
        if src.len() > MAX_FORMULA_LEN {
            return Err(FormulaError::TooLong {
                len: src.len(),
                max: MAX_FORMULA_LEN,
            });
        }
        let toks = lex(src, variables, col0)?;
        if toks.is_empty() {
            return Err(FormulaError::Empty);
        }
        let (unary, close_of) = check_structure(&toks, col0 + src.chars().count() + 1)?;
        check_powers(&toks, &unary, &close_of)?;
        let text = rewrite(&toks, variables, &unary);
        let exmex_error = |message: String| FormulaError::Exmex {
            formula: src.to_owned(),
            message,
        };
        let expr = FlatEx::<f64, Ops, Literal>::parse(&text)
            .map_err(|e| exmex_error(e.msg().to_owned()))?;
        let names = expr.var_names();
        if names.len() > MAX_VARIABLES {
            return Err(exmex_error(format!("{} variables", names.len())));
        }
        let mut perm = [0; MAX_VARIABLES];
        for (slot, name) in perm.iter_mut().zip(names) {
            *slot = variables
                .iter()
                .position(|v| v == name)
                .ok_or_else(|| exmex_error(format!("unexpected variable `{name}`")))?;
        }
        Ok(Formula {
            source: src.to_owned(),
            variables: variables.iter().map(|v| (*v).to_owned()).collect(),
            used: names.len(),
            expr,
            perm,
        })
    }

    /// The value for `values`, given in the order of the `variables` passed to
    /// [`Formula::parse`]. NaN and infinities are returned as they come (see
    /// [`Formula::try_eval`]). Allocation-free for formulas of up to 32 operands.
    ///
    /// Panics if `values.len()` differs from the number of variables (a programming error).
    #[inline]
    pub fn eval(&self, values: &[f64]) -> f64 {
        assert_eq!(
            values.len(),
            self.variables.len(),
            "formula `{}` takes {} values ({}), got {}",
            self.source,
            self.variables.len(),
            self.variables.join(", "),
            values.len()
        );
        let mut buf = [0.0; MAX_VARIABLES];
        for (slot, &i) in buf.iter_mut().zip(&self.perm[..self.used]) {
            *slot = values[i];
        }
        // exmex fails only for a wrong slice length, which the permutation rules out.
        self.expr.eval(&buf[..self.used]).unwrap_or(f64::NAN)
    }

    /// As [`Formula::eval`], but a NaN or infinite value is [`FormulaError::NonFinite`], naming
    /// the formula and the variable values.
    pub fn try_eval(&self, values: &[f64]) -> Result<f64, FormulaError> {
        let v = self.eval(values);
        if v.is_finite() {
            Ok(v)
        } else {
            Err(FormulaError::NonFinite {
                value: v,
                formula: self.source.clone(),
                at: self
                    .variables
                    .iter()
                    .cloned()
                    .zip(values.iter().copied())
                    .collect(),
            })
        }
    }

    /// The text as given to `parse`.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The variable names, in the order `eval` takes their values.
    pub fn variables(&self) -> &[String] {
        &self.variables
    }

    /// `true` when the formula uses no variable (its value never changes).
    pub fn is_constant(&self) -> bool {
        self.used == 0
    }

    /// `true` when the formula uses the variable `name`.
    pub fn uses(&self, name: &str) -> bool {
        self.perm[..self.used]
            .iter()
            .any(|&i| self.variables[i] == name)
    }
}

/// `N` formulas written `[f1, f2, ..., fN]`, over one list of variables.
#[derive(Clone, Debug)]
pub struct VectorFormula<const N: usize> {
    source: String,
    components: [Formula; N],
}

impl<const N: usize> VectorFormula<N> {
    /// Parses `"[f1, f2, f3]"`: brackets around `N` formulas separated by top-level commas
    /// (commas inside parentheses belong to function calls, as in `[max(t, 1), 0, 0]`).
    ///
    /// Never panics. Errors: [`FormulaError::MissingBrackets`], `Syntax` for unbalanced
    /// parentheses, `ComponentCount` ("expected 3 components, found 2"), `Component` wrapping a
    /// component's error (whose column counts from the start of the whole text), `TooLong`
    /// (beyond `N` times [`MAX_FORMULA_LEN`]).
    pub fn parse(src: &str, variables: &[&str]) -> Result<Self, FormulaError> {
        let limit = MAX_FORMULA_LEN * N.max(1);
        if src.len() > limit {
            return Err(FormulaError::TooLong {
                len: src.len(),
                max: limit,
            });
        }
        let trimmed = src.trim();
        let lead = src[..src.len() - src.trim_start().len()].chars().count();
        let inner = match trimmed.strip_prefix('[').and_then(|s| s.strip_suffix(']')) {
            Some(inner) => inner,
            None => return Err(FormulaError::MissingBrackets),
        };
        // Split at commas outside parentheses; remember each part's starting column (0-based).
        let mut parts: Vec<(usize, &str)> = Vec::new();
        let mut depth = 0usize;
        let mut opens: Vec<usize> = Vec::new();
        let (mut start_byte, mut start_col) = (0usize, lead + 1);
        for (ci, (bi, c)) in inner.char_indices().enumerate() {
            let column = lead + 1 + ci + 1;
            match c {
                '(' => {
                    depth += 1;
                    opens.push(column);
                }
                ')' => {
                    if depth == 0 {
                        return Err(syntax(column, "unmatched `)`"));
                    }
                    depth -= 1;
                    opens.pop();
                }
                ',' if depth == 0 => {
                    parts.push((start_col, &inner[start_byte..bi]));
                    start_byte = bi + 1;
                    start_col = column;
                }
                _ => {}
            }
        }
        if let Some(&column) = opens.last() {
            return Err(syntax(column, "this `(` is never closed"));
        }
        if !(parts.is_empty() && inner.trim().is_empty()) {
            parts.push((start_col, &inner[start_byte..]));
        }
        if parts.len() != N {
            return Err(FormulaError::ComponentCount {
                expected: N,
                found: parts.len(),
            });
        }
        let mut components = Vec::with_capacity(N);
        for (index, (col0, text)) in parts.into_iter().enumerate() {
            let lead = text.len() - text.trim_start().len();
            let col0 = col0 + text[..lead].chars().count();
            let f = Formula::parse_at(text.trim(), variables, col0).map_err(|e| {
                FormulaError::Component {
                    index,
                    source: Box::new(e),
                }
            })?;
            components.push(f);
        }
        let components: [Formula; N] =
            components
                .try_into()
                .map_err(|v: Vec<Formula>| FormulaError::ComponentCount {
                    expected: N,
                    found: v.len(),
                })?;
        Ok(Self {
            source: src.to_owned(),
            components,
        })
    }

    /// The `N` values for `values` (in the order of the `variables` given to `parse`).
    ///
    /// Panics if `values.len()` differs from the number of variables.
    #[inline]
    pub fn eval(&self, values: &[f64]) -> [f64; N] {
        std::array::from_fn(|i| self.components[i].eval(values))
    }

    /// As [`VectorFormula::eval`], but a non-finite component is an error
    /// ([`FormulaError::Component`] around [`FormulaError::NonFinite`]).
    pub fn try_eval(&self, values: &[f64]) -> Result<[f64; N], FormulaError> {
        let out = self.eval(values);
        match out.iter().position(|v| !v.is_finite()) {
            None => Ok(out),
            Some(index) => Err(FormulaError::Component {
                index,
                source: Box::new(
                    self.components[index]
                        .try_eval(values)
                        .err()
                        .unwrap_or(FormulaError::Empty),
                ),
            }),
        }
    }

    /// The text as given to `parse`.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The component formulas.
    pub fn components(&self) -> &[Formula; N] {
        &self.components
    }

    /// `true` when no component uses a variable.
    pub fn is_constant(&self) -> bool {
        self.components.iter().all(Formula::is_constant)
    }
}

#[cfg(test)]
mod tests;
