//! The formula front end: tokens, structure checks and the rewrite into the fully parenthesized
//! form that exmex evaluates correctly (exmex 0.21 mis-evaluates some unparenthesized inputs,
//! such as `sin(t + 1 + 2)`, and rejects nested two-argument calls; see the module above).

use super::*;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kind {
    Num,
    Var(usize),
    Const,
    Unary,
    Binary,
    Op(u8),
    Open,
    Close,
    Comma,
}

#[derive(Clone, Copy, Debug)]
pub(super) struct Tok<'s> {
    pub(super) kind: Kind,
    pub(super) text: &'s str,
    pub(super) column: usize,
}

pub(super) fn is_ident_start(c: char) -> bool {
    c.is_ascii_alphabetic() || c == '_'
}

pub(super) fn is_ident_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

pub(super) fn is_reserved(name: &str) -> bool {
    UNARY_FUNCTIONS.contains(&name) || BINARY_FUNCTIONS.contains(&name) || CONSTANTS.contains(&name)
}

pub(super) fn validate_variables(variables: &[&str]) -> Result<(), FormulaError> {
    if variables.len() > MAX_VARIABLES {
        return Err(FormulaError::TooManyVariables {
            count: variables.len(),
            max: MAX_VARIABLES,
        });
    }
    for (i, name) in variables.iter().enumerate() {
        let invalid = |reason| {
            Err(FormulaError::InvalidVariable {
                name: (*name).to_owned(),
                reason,
            })
        };
        let mut chars = name.chars();
        if !chars.next().is_some_and(is_ident_start) || !chars.all(is_ident_char) {
            return invalid(
                "a variable name is ASCII letters, digits and `_`, not starting with a digit",
            );
        }
        if is_reserved(name) {
            return invalid("it is the name of a function or constant");
        }
        if variables[..i].contains(name) {
            return invalid("it is given twice");
        }
    }
    Ok(())
}

pub(super) fn allowed_names(variables: &[&str]) -> String {
    let vars = if variables.is_empty() {
        "none".to_owned()
    } else {
        variables.join(", ")
    };
    format!("allowed variables: {vars}; constants: pi, tau, e")
}

/// Splits `src` into tokens, checking characters, numbers and names.
pub(super) fn lex<'s>(
    src: &'s str,
    variables: &[&str],
    col0: usize,
) -> Result<Vec<Tok<'s>>, FormulaError> {
    let mut toks = Vec::new();
    let mut chars = src.char_indices().enumerate().peekable();
    while let Some((ci, (bi, c))) = chars.next() {
        let column = col0 + ci + 1;
        let single = |kind| Tok {
            kind,
            text: &src[bi..bi + c.len_utf8()],
            column,
        };
        let tok = match c {
            c if c.is_whitespace() => continue,
            '+' | '-' | '*' | '/' | '^' => single(Kind::Op(c as u8)),
            '(' => single(Kind::Open),
            ')' => single(Kind::Close),
            ',' => single(Kind::Comma),
            'π' | 'τ' => single(Kind::Const),
            c if c.is_ascii_digit() || c == '.' => {
                let n = scan_number(&src.as_bytes()[bi..]);
                if n == 0 {
                    return Err(FormulaError::UnexpectedChar { found: c, column });
                }
                let text = &src[bi..bi + n];
                // Literals are ASCII: skip the rest of this one.
                for _ in 1..n {
                    chars.next();
                }
                if !text.parse::<f64>().is_ok_and(f64::is_finite) {
                    return Err(FormulaError::InvalidNumber {
                        text: text.to_owned(),
                        column,
                    });
                }
                Tok {
                    kind: Kind::Num,
                    text,
                    column,
                }
            }
            c if is_ident_start(c) => {
                let mut end = bi + 1;
                while let Some(&(_, (bj, cj))) = chars.peek() {
                    if !is_ident_char(cj) {
                        break;
                    }
                    end = bj + 1;
                    chars.next();
                }
                let text = &src[bi..end];
                let kind = if let Some(k) = variables.iter().position(|v| *v == text) {
                    Kind::Var(k)
                } else if CONSTANTS.contains(&text) {
                    Kind::Const
                } else if UNARY_FUNCTIONS.contains(&text) {
                    Kind::Unary
                } else if BINARY_FUNCTIONS.contains(&text) {
                    Kind::Binary
                } else {
                    let is_call = src[end..].trim_start().starts_with('(');
                    let (what, allowed) = if is_call {
                        (
                            "function",
                            format!(
                                "functions: {}; {}",
                                UNARY_FUNCTIONS
                                    .iter()
                                    .chain(BINARY_FUNCTIONS)
                                    .copied()
                                    .collect::<Vec<_>>()
                                    .join(", "),
                                allowed_names(variables)
                            ),
                        )
                    } else {
                        ("name", allowed_names(variables))
                    };
                    return Err(FormulaError::UnknownName {
                        name: text.to_owned(),
                        what,
                        column,
                        allowed,
                    });
                };
                Tok { kind, text, column }
            }
            _ => return Err(FormulaError::UnexpectedChar { found: c, column }),
        };
        toks.push(tok);
    }
    Ok(toks)
}

#[derive(Clone, Copy)]
pub(super) struct Frame<'s> {
    /// Index of the `(` token.
    pub(super) open: usize,
    /// The function whose argument list this is, if any, and whether it takes two arguments.
    pub(super) call: Option<(&'s str, bool)>,
    pub(super) commas: usize,
}

/// The token grammar: operand (op operand)*, with signs, calls and parentheses. Returns, per
/// token, whether it is a unary sign, and for each `(` the index of its `)`.
pub(super) fn check_structure(
    toks: &[Tok<'_>],
    end_column: usize,
) -> Result<(Vec<bool>, Vec<usize>), FormulaError> {
    let mut unary = vec![false; toks.len()];
    let mut close_of = vec![usize::MAX; toks.len()];
    let mut stack: Vec<Frame<'_>> = Vec::new();
    let mut expect_operand = true;
    let mut i = 0;
    while i < toks.len() {
        let tok = toks[i];
        let prev = if i > 0 { Some(toks[i - 1]) } else { None };
        if expect_operand {
            match tok.kind {
                Kind::Num | Kind::Var(_) | Kind::Const => expect_operand = false,
                Kind::Op(b'+' | b'-') => unary[i] = true,
                Kind::Op(op) => {
                    let message = match prev {
                        Some(p) if p.kind == Kind::Op(b'*') && op == b'*' => {
                            "`**` is not an operator; write powers as `a^b`".to_owned()
                        }
                        Some(p) if matches!(p.kind, Kind::Op(_)) => {
                            format!(
                                "`{}` cannot follow `{}`: a value is missing between them",
                                tok.text, p.text
                            )
                        }
                        _ => format!("`{}` needs a value on its left", tok.text),
                    };
                    return Err(syntax(tok.column, message));
                }
                Kind::Unary | Kind::Binary => {
                    if toks.get(i + 1).map(|t| t.kind) != Some(Kind::Open) {
                        return Err(syntax(
                            tok.column,
                            format!(
                                "function `{0}` must be followed by `(`: write `{0}(x)`",
                                tok.text
                            ),
                        ));
                    }
                    stack.push(Frame {
                        open: i + 1,
                        call: Some((tok.text, tok.kind == Kind::Binary)),
                        commas: 0,
                    });
                    i += 1;
                }
                Kind::Open => stack.push(Frame {
                    open: i,
                    call: None,
                    commas: 0,
                }),
                Kind::Close => {
                    let message = match prev.map(|p| p.kind) {
                        Some(Kind::Open) => "empty parentheses: a value is missing".to_owned(),
                        Some(Kind::Comma) => "missing second argument before `)`".to_owned(),
                        Some(_) => {
                            format!("a value is missing after `{}`", prev.map_or("", |p| p.text))
                        }
                        None => "unmatched `)`".to_owned(),
                    };
                    return Err(syntax(tok.column, message));
                }
                Kind::Comma => return Err(syntax(tok.column, "a value is missing before `,`")),
            }
        } else {
            match tok.kind {
                Kind::Op(_) => expect_operand = true,
                Kind::Close => {
                    let frame = stack
                        .pop()
                        .ok_or_else(|| syntax(tok.column, "unmatched `)`"))?;
                    if let Some((name, true)) = frame.call
                        && frame.commas == 0
                    {
                        return Err(syntax(
                            tok.column,
                            format!("`{name}` takes 2 arguments, found 1: write `{name}(a, b)`"),
                        ));
                    }
                    close_of[frame.open] = i;
                }
                Kind::Comma => match stack.last_mut() {
                    Some(Frame {
                        call: Some((name, two)),
                        commas,
                        ..
                    }) => {
                        if !*two {
                            return Err(syntax(tok.column, format!("`{name}` takes 1 argument")));
                        }
                        if *commas > 0 {
                            return Err(syntax(
                                tok.column,
                                format!("`{name}` takes 2 arguments, found more"),
                            ));
                        }
                        *commas += 1;
                        expect_operand = true;
                    }
                    _ => {
                        return Err(syntax(
                            tok.column,
                            "`,` outside a function call (only atan2, min, max and mod take two \
                             arguments; a vector is written `[x, y, z]`)",
                        ));
                    }
                },
                Kind::Num
                | Kind::Var(_)
                | Kind::Const
                | Kind::Unary
                | Kind::Binary
                | Kind::Open => {
                    let p = prev.map_or("", |p| p.text);
                    return Err(syntax(
                        tok.column,
                        format!(
                            "missing operator between `{p}` and `{}` (multiplication is written \
                             out: `2*t`, not `2t`)",
                            tok.text
                        ),
                    ));
                }
            }
        }
        i += 1;
    }
    if let Some(frame) = stack.last() {
        return Err(syntax(
            toks[frame.open].column,
            "this `(` is never closed".to_owned(),
        ));
    }
    if expect_operand {
        return Err(match toks.last() {
            None => FormulaError::Empty,
            Some(last) => syntax(
                end_column,
                format!("the formula ends after `{}`: a value is missing", last.text),
            ),
        });
    }
    Ok((unary, close_of))
}

/// Rejects the spellings that exmex would evaluate differently from ordinary mathematics.
pub(super) fn check_powers(
    toks: &[Tok<'_>],
    unary: &[bool],
    close_of: &[usize],
) -> Result<(), FormulaError> {
    // Index just past the operand starting at `p` (a value, a parenthesis or a call).
    let operand_end = |p: usize| match toks[p].kind {
        Kind::Open => close_of[p] + 1,
        Kind::Unary | Kind::Binary => close_of[p + 1] + 1,
        _ => p + 1,
    };
    let is_pow = |i: usize| toks.get(i).is_some_and(|t| t.kind == Kind::Op(b'^'));
    for i in 0..toks.len() {
        if unary[i] && (i == 0 || !unary[i - 1]) {
            let mut p = i;
            while unary[p] {
                p += 1;
            }
            if is_pow(operand_end(p)) {
                return Err(syntax(
                    toks[i].column,
                    "a sign before a power is ambiguous here (it would apply before `^`): \
                     write `-(x^2)` or `(-x)^2`",
                ));
            }
        }
        if is_pow(i) && !unary[i + 1] && is_pow(operand_end(i + 1)) {
            return Err(syntax(
                toks[operand_end(i + 1)].column,
                "chained powers are ambiguous: write `(a^b)^c` or `a^(b^c)`",
            ));
        }
    }
    Ok(())
}

/// Binding strength of a binary operator.
pub(super) fn precedence(op: u8) -> u8 {
    match op {
        b'+' | b'-' => 1,
        b'*' | b'/' => 2,
        _ => 3,
    }
}

/// The formula in the form handed to exmex: fully parenthesized, one binary operation per pair
/// of parentheses, evaluated left to right within a precedence level; variables in braces,
/// two-argument calls in exmex's documented infix form `((a) f (b))`, constants in ASCII.
///
/// Full parenthesization works around an exmex 0.21 bug: a function applied to a group with
/// several operators of one precedence can be applied to a partial result when two literal
/// numbers meet (`sin(t + 1 + 2)` evaluates as `t + sin(3)`, `abs(-t*1*1)` as `-t`), because
/// exmex runs a number-number operation early while attaching the function to the last one.
/// With one operation per group, exmex's depth priorities alone fix the order.
///
/// `toks` has passed [`check_structure`] (and `unary` is its sign table), so every pop below
/// finds its operands; an inconsistency yields an empty string, which exmex rejects.
pub(super) fn rewrite(toks: &[Tok<'_>], variables: &[&str], unary: &[bool]) -> String {
    enum Pending<'s> {
        Bin(u8),
        Sign(u8),
        Open(Option<(&'s str, bool)>),
    }
    fn reduce(out: &mut Vec<String>, op: u8) {
        let b = out.pop().unwrap_or_default();
        let a = out.pop().unwrap_or_default();
        out.push(format!("({a} {} {b})", op as char));
    }
    fn reduce_to_open(out: &mut Vec<String>, ops: &mut Vec<Pending<'_>>) {
        while let Some(Pending::Bin(op)) = ops.last() {
            let op = *op;
            ops.pop();
            reduce(out, op);
        }
    }
    fn apply_signs(out: &mut Vec<String>, ops: &mut Vec<Pending<'_>>) {
        while let Some(Pending::Sign(sign)) = ops.last() {
            let x = out.pop().unwrap_or_default();
            out.push(format!("({}{x})", *sign as char));
            ops.pop();
        }
    }
    let mut out: Vec<String> = Vec::new();
    let mut ops: Vec<Pending<'_>> = Vec::new();
    let mut i = 0;
    while i < toks.len() {
        let t = toks[i];
        match t.kind {
            Kind::Num | Kind::Var(_) | Kind::Const => {
                out.push(match t.kind {
                    Kind::Var(k) => format!("{{{}}}", variables[k]),
                    Kind::Const if t.text == "π" => "pi".to_owned(),
                    Kind::Const if t.text == "τ" => "tau".to_owned(),
                    _ => t.text.to_owned(),
                });
                apply_signs(&mut out, &mut ops);
            }
            Kind::Op(c) if unary[i] => ops.push(Pending::Sign(c)),
            Kind::Op(c) => {
                while let Some(Pending::Bin(top)) = ops.last() {
                    if precedence(*top) < precedence(c) {
                        break;
                    }
                    let top = *top;
                    ops.pop();
                    reduce(&mut out, top);
                }
                ops.push(Pending::Bin(c));
            }
            Kind::Unary | Kind::Binary => {
                ops.push(Pending::Open(Some((t.text, t.kind == Kind::Binary))));
                i += 1; // its `(`
            }
            Kind::Open => ops.push(Pending::Open(None)),
            Kind::Comma => reduce_to_open(&mut out, &mut ops),
            Kind::Close => {
                reduce_to_open(&mut out, &mut ops);
                match ops.pop() {
                    Some(Pending::Open(Some((name, false)))) => {
                        let x = out.pop().unwrap_or_default();
                        out.push(format!("{name}({x})"));
                    }
                    Some(Pending::Open(Some((name, true)))) => {
                        let b = out.pop().unwrap_or_default();
                        let a = out.pop().unwrap_or_default();
                        out.push(format!("(({a}) {name} ({b}))"));
                    }
                    _ => {}
                }
                apply_signs(&mut out, &mut ops);
            }
        }
        i += 1;
    }
    while let Some(p) = ops.pop() {
        if let Pending::Bin(op) = p {
            reduce(&mut out, op);
        }
    }
    if out.len() == 1 {
        out.pop().unwrap_or_default()
    } else {
        String::new()
    }
}
