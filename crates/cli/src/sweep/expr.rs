//! Arithmetic expressions for plant-family spec files (`"= -g*eps"`).
//!
//! Grammar (recursive descent, usual precedence, `^` right-associative and binding tighter than
//! unary minus, so `-x^2 = -(x^2)`):
//!
//! ```text
//! expr   = term (("+" | "-") term)*
//! term   = unary (("*" | "/") unary)*
//! unary  = ("-" | "+") unary | power
//! power  = atom ("^" unary)?
//! atom   = number | name | name "(" expr ")" | "(" expr ")"
//! ```
//!
//! Names are parameters of the family; the functions are `sqrt`, `exp`, `ln`, `sin`, `cos`, `tan`,
//! `abs`, and the constant `pi`. Evaluation never panics: every problem is an [`ExprError`].

use std::collections::BTreeMap;
use thiserror::Error;

/// A malformed or non-evaluable expression.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ExprError {
    /// Syntax error at a byte offset.
    #[error("syntax error at character {pos} of \"{text}\": {what}")]
    Syntax {
        /// The expression.
        text: String,
        /// Byte offset of the problem.
        pos: usize,
        /// What was expected.
        what: String,
    },
    /// A name that is neither a parameter nor a known constant.
    #[error("unknown parameter `{name}` in \"{text}\" (parameters: {known})")]
    UnknownName {
        /// The expression.
        text: String,
        /// The unknown name.
        name: String,
        /// The parameters that exist.
        known: String,
    },
    /// The value is NaN or infinite (e.g. `1/0`, `sqrt(-1)`).
    #[error("\"{text}\" does not evaluate to a finite number (got {value})")]
    NotFinite {
        /// The expression.
        text: String,
        /// The value.
        value: f64,
    },
}

struct Parser<'a> {
    text: &'a str,
    bytes: &'a [u8],
    pos: usize,
    vars: &'a BTreeMap<String, f64>,
}

impl Parser<'_> {
    fn syntax(&self, what: &str) -> ExprError {
        ExprError::Syntax { text: self.text.into(), pos: self.pos, what: what.into() }
    }
    fn skip_ws(&mut self) {
        while self.pos < self.bytes.len() && self.bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
    }
    fn peek(&mut self) -> Option<u8> {
        self.skip_ws();
        self.bytes.get(self.pos).copied()
    }
    fn eat(&mut self, c: u8) -> bool {
        if self.peek() == Some(c) {
            self.pos += 1;
            true
        } else {
            false
        }
    }
    fn expr(&mut self) -> Result<f64, ExprError> {
        let mut v = self.term()?;
        loop {
            if self.eat(b'+') {
                v += self.term()?;
            } else if self.eat(b'-') {
                v -= self.term()?;
            } else {
                return Ok(v);
            }
        }
    }
    fn term(&mut self) -> Result<f64, ExprError> {
        let mut v = self.unary()?;
        loop {
            if self.eat(b'*') {
                v *= self.unary()?;
            } else if self.eat(b'/') {
                v /= self.unary()?;
            } else {
                return Ok(v);
            }
        }
    }
    fn unary(&mut self) -> Result<f64, ExprError> {
        if self.eat(b'-') {
            return Ok(-self.unary()?);
        }
        if self.eat(b'+') {
            return self.unary();
        }
        self.power()
    }
    fn power(&mut self) -> Result<f64, ExprError> {
        let base = self.atom()?;
        if self.eat(b'^') { Ok(base.powf(self.unary()?)) } else { Ok(base) }
    }
    fn atom(&mut self) -> Result<f64, ExprError> {
        match self.peek() {
            Some(b'(') => {
                self.pos += 1;
                let v = self.expr()?;
                if !self.eat(b')') {
                    return Err(self.syntax("expected `)`"));
                }
                Ok(v)
            }
            Some(c) if c.is_ascii_digit() || c == b'.' => self.number(),
            Some(c) if c.is_ascii_alphabetic() || c == b'_' => self.name(),
            Some(_) => Err(self.syntax("expected a number, a parameter name or `(`")),
            None => Err(self.syntax("unexpected end of expression")),
        }
    }
    fn number(&mut self) -> Result<f64, ExprError> {
        let start = self.pos;
        let b = self.bytes;
        while self.pos < b.len() && (b[self.pos].is_ascii_digit() || b[self.pos] == b'.') {
            self.pos += 1;
        }
        if self.pos < b.len() && (b[self.pos] == b'e' || b[self.pos] == b'E') {
            let save = self.pos;
            self.pos += 1;
            if self.pos < b.len() && (b[self.pos] == b'+' || b[self.pos] == b'-') {
                self.pos += 1;
            }
            let digits = self.pos;
            while self.pos < b.len() && b[self.pos].is_ascii_digit() {
                self.pos += 1;
            }
            if self.pos == digits {
                self.pos = save;
            }
        }
        let s = &self.text[start..self.pos];
        s.parse::<f64>().map_err(|_| {
            self.pos = start;
            self.syntax(&format!("`{s}` is not a number"))
        })
    }
    fn name(&mut self) -> Result<f64, ExprError> {
        let start = self.pos;
        let b = self.bytes;
        while self.pos < b.len() && (b[self.pos].is_ascii_alphanumeric() || b[self.pos] == b'_') {
            self.pos += 1;
        }
        let name = &self.text[start..self.pos];
        if self.eat(b'(') {
            let arg = self.expr()?;
            if !self.eat(b')') {
                return Err(self.syntax("expected `)` after the function argument"));
            }
            let f: fn(f64) -> f64 = match name {
                "sqrt" => f64::sqrt,
                "exp" => f64::exp,
                "ln" => f64::ln,
                "sin" => f64::sin,
                "cos" => f64::cos,
                "tan" => f64::tan,
                "abs" => f64::abs,
                _ => {
                    self.pos = start;
                    return Err(
                        self.syntax(&format!("unknown function `{name}` (known: sqrt, exp, ln, sin, cos, tan, abs)"))
                    );
                }
            };
            return Ok(f(arg));
        }
        if let Some(v) = self.vars.get(name) {
            return Ok(*v);
        }
        if name == "pi" {
            return Ok(std::f64::consts::PI);
        }
        Err(ExprError::UnknownName {
            text: self.text.into(),
            name: name.into(),
            known: if self.vars.is_empty() {
                "none".into()
            } else {
                self.vars.keys().cloned().collect::<Vec<_>>().join(", ")
            },
        })
    }
}

/// Evaluates `text` with the parameter values `vars`.
///
/// # Errors
/// [`ExprError`] for syntax errors, unknown names and non-finite results.
pub fn eval(text: &str, vars: &BTreeMap<String, f64>) -> Result<f64, ExprError> {
    let mut p = Parser { text, bytes: text.as_bytes(), pos: 0, vars };
    let v = p.expr()?;
    if p.peek().is_some() {
        return Err(p.syntax("unexpected trailing input"));
    }
    if !v.is_finite() {
        return Err(ExprError::NotFinite { text: text.into(), value: v });
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vars() -> BTreeMap<String, f64> {
        BTreeMap::from([("eps".to_string(), 0.5), ("g".to_string(), 9.81)])
    }

    #[test]
    fn precedence_and_functions() {
        let v = vars();
        // Hand-evaluated; exact in binary floating point except where noted.
        assert_eq!(eval("1 + 2*3", &v).unwrap(), 7.0);
        assert_eq!(eval("(1 + 2)*3", &v).unwrap(), 9.0);
        assert_eq!(eval("-2^2", &v).unwrap(), -4.0);
        assert_eq!(eval("2^3^2", &v).unwrap(), 512.0);
        assert_eq!(eval("2^-1", &v).unwrap(), 0.5);
        assert_eq!(eval("-g*eps", &v).unwrap(), -4.905);
        assert_eq!(eval("sqrt(16) - abs(-3)", &v).unwrap(), 1.0);
        assert_eq!(eval("1.5e2 / 3", &v).unwrap(), 50.0);
        assert!((eval("cos(pi)", &v).unwrap() + 1.0).abs() < 1e-15);
        // Zero of the linearised PVTOL (§6.4): √(g/ε) = 3.3015 for ε = 0.9.
        let z = eval("sqrt(g/eps)", &BTreeMap::from([("g".into(), 9.81), ("eps".into(), 0.9)])).unwrap();
        assert!((z - 3.3015).abs() < 5e-5);
    }

    #[test]
    fn errors_are_typed() {
        let v = vars();
        assert!(matches!(eval("1 +", &v), Err(ExprError::Syntax { .. })));
        assert!(matches!(eval("(1", &v), Err(ExprError::Syntax { .. })));
        assert!(matches!(eval("1 2", &v), Err(ExprError::Syntax { .. })));
        assert!(matches!(eval("foo(1)", &v), Err(ExprError::Syntax { .. })));
        let e = eval("2*epsilon", &v).unwrap_err();
        assert_eq!(e.to_string(), "unknown parameter `epsilon` in \"2*epsilon\" (parameters: eps, g)");
        assert!(matches!(eval("1/0", &v), Err(ExprError::NotFinite { .. })));
        assert!(matches!(eval("sqrt(-1)", &v), Err(ExprError::NotFinite { .. })));
    }
}
