//! The numeric-expression grammar of `.fis` numeric fields.
//!
//! Old MATLAB `readfis` *evaluates* numeric fields as MATLAB code, so real files contain things
//! like `Range=[-pi/4 pi/4]`. This engine accepts a small, fully defined subset of MATLAB:
//!
//! ```text
//! list    := '[' { element [ ',' ] } ']'  |  expr          (a bare expression = 1 element)
//! expr    := term { ('+' | '-') term }                     (left-associative)
//! term    := unary { ('*' | '/') unary }                   (left-associative)
//! unary   := { '+' | '-' } primary
//! primary := number | 'pi' | 'eps' | 'Inf' | 'inf' | 'NaN' | 'nan' | '(' expr ')'
//! number  := digits [ '.' [digits] ] [ exponent ]  |  '.' digits [ exponent ]
//! exponent:= ('e' | 'E') [ '+' | '-' ] digits
//! ```
//!
//! * Numbers are converted with correct rounding (Rust's `f64` parser, like MATLAB's `str2double`).
//!   `pi` is [`std::f64::consts::PI`], `eps` is `2^-52` ([`f64::EPSILON`]), exactly MATLAB's values.
//! * Arithmetic is IEEE f64 in left-to-right order, as MATLAB evaluates it.
//! * Inside `[...]`, whitespace separates elements as in MATLAB: `[1 -2]` is two elements, while
//!   `[1 - 2]` and `[1-2]` are one (a `+`/`-` preceded by whitespace and directly followed by its
//!   operand starts a new element). Inside parentheses whitespace is insignificant.
//! * `Inf` and `NaN` are accepted as tokens so that the reader can report a *non-finite value*
//!   error rather than a syntax error (ranges and MF parameters must be finite; `1/Inf` = 0 is
//!   fine).
//! * Anything else — other names or functions, `^`, `;` (matrix rows), `:` ranges, complex
//!   literals, hexadecimal, strings — is an error naming the offending text.
//! * Parentheses nest at most 64 deep.

/// Maximum nesting of parentheses (bounds recursion on hostile input).
const MAX_DEPTH: usize = 64;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Tok {
    Num(f64),
    Plus,
    Minus,
    Star,
    Slash,
    LParen,
    RParen,
    LBracket,
    RBracket,
    Comma,
}

#[derive(Debug, Clone, Copy)]
struct Token {
    tok: Tok,
    /// Whitespace immediately before the token.
    space_before: bool,
}

fn tokenize(s: &str) -> Result<Vec<Token>, String> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    let mut space = false;
    while i < b.len() {
        let c = b[i];
        if c == b' ' || c == b'\t' {
            space = true;
            i += 1;
            continue;
        }
        let tok = match c {
            b'+' => Tok::Plus,
            b'-' => Tok::Minus,
            b'*' => Tok::Star,
            b'/' => Tok::Slash,
            b'(' => Tok::LParen,
            b')' => Tok::RParen,
            b'[' => Tok::LBracket,
            b']' => Tok::RBracket,
            b',' => Tok::Comma,
            b'0'..=b'9' | b'.' => {
                let start = i;
                while i < b.len() && b[i].is_ascii_digit() {
                    i += 1;
                }
                if i < b.len() && b[i] == b'.' {
                    i += 1;
                    while i < b.len() && b[i].is_ascii_digit() {
                        i += 1;
                    }
                }
                if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
                    let mut j = i + 1;
                    if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
                        j += 1;
                    }
                    if j < b.len() && b[j].is_ascii_digit() {
                        while j < b.len() && b[j].is_ascii_digit() {
                            j += 1;
                        }
                        i = j;
                    }
                }
                // A number glued to a letter or digit-like char (`2pi`, `1e`, `3i`, `0x1F`) is bad.
                let mut end = i;
                while end < b.len() && (b[end].is_ascii_alphanumeric() || b[end] == b'_') {
                    end += 1;
                }
                let text = &s[start..end];
                if end != i {
                    return Err(format!("'{text}' is not a number"));
                }
                let v: f64 = text
                    .parse()
                    .map_err(|_| format!("'{text}' is not a number"))?;
                out.push(Token {
                    tok: Tok::Num(v),
                    space_before: space,
                });
                space = false;
                continue;
            }
            c if c.is_ascii_alphabetic() => {
                let start = i;
                while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                    i += 1;
                }
                let name = &s[start..i];
                let v = match name {
                    "pi" => std::f64::consts::PI,
                    "eps" => f64::EPSILON,
                    "Inf" | "inf" => f64::INFINITY,
                    "NaN" | "nan" => f64::NAN,
                    _ => {
                        return Err(format!(
                            "unknown name '{name}' (accepted: numbers, pi, eps, Inf, NaN, \
                             + - * / and parentheses)"
                        ));
                    }
                };
                out.push(Token {
                    tok: Tok::Num(v),
                    space_before: space,
                });
                space = false;
                continue;
            }
            _ => {
                let ch = s[i..].chars().next().unwrap_or('?');
                return Err(format!(
                    "unexpected character '{}' (accepted: numbers, pi, eps, Inf, NaN, + - * / \
                     and parentheses)",
                    ch.escape_default()
                ));
            }
        };
        out.push(Token {
            tok,
            space_before: space,
        });
        space = false;
        i += 1;
    }
    Ok(out)
}

struct Parser {
    toks: Vec<Token>,
    pos: usize,
}

impl Parser {
    fn peek(&self) -> Option<Token> {
        self.toks.get(self.pos).copied()
    }
    fn next_space(&self) -> bool {
        self.toks.get(self.pos + 1).is_some_and(|t| t.space_before)
    }
    /// `in_list`: at bracket level (whitespace may end the element); `depth`: paren depth.
    fn expr(&mut self, in_list: bool, depth: usize) -> Result<f64, String> {
        let mut v = self.term(in_list, depth)?;
        while let Some(t) = self.peek() {
            let plus = match t.tok {
                Tok::Plus => true,
                Tok::Minus => false,
                _ => break,
            };
            // `[a -b]`: a sign preceded by space and glued to its operand starts a new element.
            if in_list && depth == 0 && t.space_before && !self.next_space() {
                break;
            }
            self.pos += 1;
            let r = self.term(in_list, depth)?;
            v = if plus { v + r } else { v - r };
        }
        Ok(v)
    }
    fn term(&mut self, in_list: bool, depth: usize) -> Result<f64, String> {
        let mut v = self.unary(in_list, depth)?;
        while let Some(t) = self.peek() {
            let mul = match t.tok {
                Tok::Star => true,
                Tok::Slash => false,
                _ => break,
            };
            self.pos += 1;
            let r = self.unary(in_list, depth)?;
            v = if mul { v * r } else { v / r };
        }
        Ok(v)
    }
    fn unary(&mut self, in_list: bool, depth: usize) -> Result<f64, String> {
        let mut neg = false;
        while let Some(t) = self.peek() {
            match t.tok {
                Tok::Plus => {}
                Tok::Minus => neg = !neg,
                _ => break,
            }
            self.pos += 1;
        }
        let v = self.primary(in_list, depth)?;
        Ok(if neg { -v } else { v })
    }
    fn primary(&mut self, _in_list: bool, depth: usize) -> Result<f64, String> {
        match self.peek().map(|t| t.tok) {
            Some(Tok::Num(v)) => {
                self.pos += 1;
                Ok(v)
            }
            Some(Tok::LParen) => {
                if depth >= MAX_DEPTH {
                    return Err(format!("parentheses nested deeper than {MAX_DEPTH}"));
                }
                self.pos += 1;
                let v = self.expr(false, depth + 1)?;
                match self.peek().map(|t| t.tok) {
                    Some(Tok::RParen) => {
                        self.pos += 1;
                        Ok(v)
                    }
                    _ => Err("missing ')'".to_string()),
                }
            }
            Some(t) => Err(format!("expected a number, found {}", describe(t))),
            None => Err("expected a number, found end of text".to_string()),
        }
    }
}

fn describe(t: Tok) -> &'static str {
    match t {
        Tok::Num(_) => "a number",
        Tok::Plus => "'+'",
        Tok::Minus => "'-'",
        Tok::Star => "'*'",
        Tok::Slash => "'/'",
        Tok::LParen => "'('",
        Tok::RParen => "')'",
        Tok::LBracket => "'['",
        Tok::RBracket => "']'",
        Tok::Comma => "','",
    }
}

/// Evaluates one scalar expression (e.g. a `NumMFs` or `Version` value).
pub fn eval_scalar(text: &str) -> Result<f64, String> {
    let toks = tokenize(text)?;
    let mut p = Parser { toks, pos: 0 };
    let v = p.expr(false, 0)?;
    if let Some(t) = p.peek() {
        return Err(format!("unexpected {} after the number", describe(t.tok)));
    }
    Ok(v)
}

/// Evaluates a bracketed vector `[e1 e2 ...]` (elements separated by whitespace or commas), or a
/// bare scalar expression as a 1-element vector.
pub fn eval_list(text: &str) -> Result<Vec<f64>, String> {
    let toks = tokenize(text)?;
    let mut p = Parser { toks, pos: 0 };
    if p.peek().map(|t| t.tok) != Some(Tok::LBracket) {
        let v = p.expr(false, 0)?;
        if let Some(t) = p.peek() {
            return Err(format!("unexpected {} after the number", describe(t.tok)));
        }
        return Ok(vec![v]);
    }
    p.pos += 1;
    let mut out = Vec::new();
    loop {
        match p.peek() {
            None => return Err("missing ']'".to_string()),
            Some(t) if t.tok == Tok::RBracket => {
                p.pos += 1;
                break;
            }
            Some(t) if t.tok == Tok::Comma => {
                if out.is_empty() {
                    return Err("',' before the first element".to_string());
                }
                p.pos += 1;
                // A comma must be followed by an element.
                match p.peek().map(|t| t.tok) {
                    Some(Tok::RBracket) | Some(Tok::Comma) | None => {
                        return Err("empty element after ','".to_string());
                    }
                    _ => {}
                }
                out.push(p.expr(true, 0)?);
            }
            Some(t) => {
                if !out.is_empty() && !t.space_before {
                    return Err(format!(
                        "unexpected {} (separate elements with spaces or commas)",
                        describe(t.tok)
                    ));
                }
                out.push(p.expr(true, 0)?);
            }
        }
    }
    if let Some(t) = p.peek() {
        return Err(format!("unexpected {} after ']'", describe(t.tok)));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn scalar_table() {
        let ok: &[(&str, f64)] = &[
            ("0", 0.0),
            ("10", 10.0),
            ("-3", -3.0),
            ("1.5", 1.5),
            (".5", 0.5),
            ("5.", 5.0),
            ("1.665e-16", 1.665e-16),
            ("1E3", 1000.0),
            ("2e+2", 200.0),
            ("pi", PI),
            ("-pi/4", -PI / 4.0),
            ("2*pi", 2.0 * PI),
            ("eps", f64::EPSILON),
            ("1 - 2 - 3", -4.0),
            ("8/2/2", 2.0),
            ("2+3*4", 14.0),
            ("(2+3)*4", 20.0),
            ("--2", 2.0),
            ("+2", 2.0),
            ("1/Inf", 0.0),
            ("-(1+(2*(3)))", -7.0),
            ("  7  ", 7.0),
            ("0.1+0.2", 0.1 + 0.2),
        ];
        for &(s, want) in ok {
            let got = eval_scalar(s).unwrap_or_else(|e| panic!("{s}: {e}"));
            assert_eq!(got.to_bits(), want.to_bits(), "{s}");
        }
        assert_eq!(eval_scalar("Inf").unwrap(), f64::INFINITY);
        assert_eq!(eval_scalar("-inf").unwrap(), f64::NEG_INFINITY);
        assert!(eval_scalar("NaN").unwrap().is_nan());
        assert!(eval_scalar("nan").unwrap().is_nan());
        let bad: &[(&str, &str)] = &[
            ("", "expected a number, found end of text"),
            ("abc", "unknown name 'abc'"),
            ("sqrt(2)", "unknown name 'sqrt'"),
            ("2^3", "unexpected character '^'"),
            ("2pi", "'2pi' is not a number"),
            ("1e", "'1e' is not a number"),
            ("3i", "'3i' is not a number"),
            ("0x1F", "'0x1F' is not a number"),
            ("(1+2", "missing ')'"),
            ("1+", "expected a number, found end of text"),
            ("1 2", "unexpected a number after the number"),
            ("'a'", "unexpected character '\\''"),
            ("1;2", "unexpected character ';'"),
            ("1:3", "unexpected character ':'"),
            ("*2", "expected a number, found '*'"),
            ("1..2", "unexpected a number after the number"),
            (".", "'.' is not a number"),
        ];
        for &(s, msg) in bad {
            let e = eval_scalar(s).expect_err(s);
            assert!(e.contains(msg), "{s}: got '{e}', want '{msg}'");
        }
        let deep = format!("{}1{}", "(".repeat(100), ")".repeat(100));
        assert!(eval_scalar(&deep).unwrap_err().contains("nested deeper"));
        let ok_deep = format!("{}1{}", "(".repeat(60), ")".repeat(60));
        assert_eq!(eval_scalar(&ok_deep).unwrap(), 1.0);
    }

    #[test]
    fn list_table() {
        let ok: &[(&str, &[f64])] = &[
            ("[0 10]", &[0.0, 10.0]),
            ("[-pi/4 pi/4]", &[-PI / 4.0, PI / 4.0]),
            ("[1 -2]", &[1.0, -2.0]),
            ("[1 - 2]", &[-1.0]),
            ("[1 -2 - 3]", &[1.0, -5.0]),
            ("[1-2]", &[-1.0]),
            ("[1 +2]", &[1.0, 2.0]),
            ("[1, 2,3]", &[1.0, 2.0, 3.0]),
            ("[ 1.5   0 ]", &[1.5, 0.0]),
            ("[(1 -2) 3]", &[-1.0, 3.0]),
            ("[2 * 3 4]", &[6.0, 4.0]),
            ("[0 0 1 3]", &[0.0, 0.0, 1.0, 3.0]),
            ("[]", &[]),
            ("5", &[5.0]),
            ("[1e-3 -1E+2]", &[1e-3, -100.0]),
        ];
        for &(s, want) in ok {
            let got = eval_list(s).unwrap_or_else(|e| panic!("{s}: {e}"));
            assert_eq!(got, want, "{s}");
        }
        let bad: &[(&str, &str)] = &[
            ("[1 2", "missing ']'"),
            ("[1 2]]", "unexpected ']' after ']'"),
            ("[1;2]", "unexpected character ';'"),
            ("[1,,2]", "empty element after ','"),
            ("[,1]", "',' before the first element"),
            ("[1 2)]", "unexpected ')'"),
            ("[1 foo]", "unknown name 'foo'"),
            ("[1 2] 3", "after ']'"),
        ];
        for &(s, msg) in bad {
            let e = eval_list(s).expect_err(s);
            assert!(e.contains(msg), "{s}: got '{e}', want '{msg}'");
        }
    }
}
