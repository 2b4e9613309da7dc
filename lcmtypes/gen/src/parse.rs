//! Recursive-descent parser for `.lcm` files, with the semantic checks `lcm-gen` makes.

use crate::ast::{Const, ConstValue, Dim, File, Member, Primitive, Struct, TypeRef};
use crate::error::Error;
use crate::lex::{tokenize, Kind, Token};

/// Parses one `.lcm` file; `path` is only used in error messages.
pub fn parse(path: &str, src: &str) -> Result<File, Error> {
    let mut p = Parser {
        path,
        toks: tokenize(path, src)?,
        pos: 0,
        doc: Vec::new(),
        package: String::new(),
    };
    let mut structs = Vec::new();
    while let Some(tok) = p.next() {
        match (tok.kind, tok.text.as_str()) {
            (Kind::Word, "package") => {
                let name = p.word("package name")?;
                p.check_name(&name, true, "package name")?;
                p.package = name.text;
                p.punct(";")?;
                p.doc.clear();
            }
            (Kind::Word, "struct") => structs.push(p.parse_struct()?),
            (Kind::Word, "enum") => {
                return Err(p.err(&tok, "enums are not supported (deprecated in LCM)"))
            }
            _ => return Err(p.expected(Some(&tok), "`package` or `struct`")),
        }
    }
    Ok(File {
        path: path.to_string(),
        structs,
    })
}

struct Parser<'a> {
    path: &'a str,
    toks: Vec<Token>,
    pos: usize,
    /// Comments seen since the last declaration, waiting for the next one.
    doc: Vec<String>,
    package: String,
}

impl Parser<'_> {
    /// The next non-comment token; comments on the way are collected into `doc`.
    fn next(&mut self) -> Option<Token> {
        while let Some(tok) = self.toks.get(self.pos).cloned() {
            self.pos += 1;
            if tok.kind != Kind::Comment {
                return Some(tok);
            }
            self.doc.push(tok.text);
        }
        None
    }

    fn peek_punct(&mut self, p: &str) -> bool {
        let save = (self.pos, self.doc.len());
        match self.next() {
            Some(t) if t.kind == Kind::Punct && t.text == p => true,
            _ => {
                self.pos = save.0;
                self.doc.truncate(save.1);
                false
            }
        }
    }

    /// A comment right after the token at `line` (same line) documents what that token ended.
    fn trailing_comment(&mut self, line: usize) -> Option<String> {
        match self.toks.get(self.pos) {
            Some(t) if t.kind == Kind::Comment && t.line == line => {
                self.pos += 1;
                Some(t.text.clone())
            }
            _ => None,
        }
    }

    fn word(&mut self, what: &str) -> Result<Token, Error> {
        match self.next() {
            Some(t) if t.kind == Kind::Word => Ok(t),
            other => Err(self.expected(other.as_ref(), what)),
        }
    }

    fn punct(&mut self, p: &str) -> Result<Token, Error> {
        match self.next() {
            Some(t) if t.kind == Kind::Punct && t.text == p => Ok(t),
            other => Err(self.expected(other.as_ref(), &format!("`{p}`"))),
        }
    }

    fn expected(&self, found: Option<&Token>, what: &str) -> Error {
        let line = found.map_or_else(|| self.toks.last().map_or(1, |t| t.line), |t| t.line);
        let found = found.map_or_else(|| "end of file".to_string(), |t| format!("`{}`", t.text));
        Error::new(self.path, line, format!("expected {what}, found {found}"))
    }

    fn err(&self, tok: &Token, msg: impl Into<String>) -> Error {
        Error::new(self.path, tok.line, msg)
    }

    /// Identifiers are `[A-Za-z_][A-Za-z0-9_]*`, joined by dots where `dotted`.
    fn check_name(&self, tok: &Token, dotted: bool, what: &str) -> Result<(), Error> {
        let ok_part = |s: &str| {
            s.chars()
                .next()
                .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
                && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        };
        let ok = if dotted {
            tok.text.split('.').all(ok_part)
        } else {
            ok_part(&tok.text)
        };
        if ok {
            Ok(())
        } else {
            Err(self.expected(Some(tok), &format!("{what} ([A-Za-z_][A-Za-z0-9_]*)")))
        }
    }

    fn parse_struct(&mut self) -> Result<Struct, Error> {
        let doc = std::mem::take(&mut self.doc);
        let name = self.word("struct name")?;
        self.check_name(&name, false, "struct name")?;
        self.punct("{")?;
        let mut s = Struct {
            package: self.package.clone(),
            name: name.text.clone(),
            members: Vec::new(),
            consts: Vec::new(),
            doc,
            file: self.path.to_string(),
            line: name.line,
        };
        self.doc.clear();
        loop {
            let Some(tok) = self.next() else {
                return Err(self.expected(None, "a member or `}`"));
            };
            match (tok.kind, tok.text.as_str()) {
                (Kind::Punct, "}") => break,
                (Kind::Word, "const") => self.parse_const(&mut s)?,
                (Kind::Word, "struct" | "enum") => {
                    return Err(self.err(&tok, "nested type declarations are not supported"))
                }
                (Kind::Word, _) => self.parse_member(&mut s, &tok)?,
                _ => return Err(self.expected(Some(&tok), "a member type, `const` or `}`")),
            }
            self.doc.clear();
        }
        Ok(s)
    }

    fn check_unique(&self, s: &Struct, tok: &Token) -> Result<(), Error> {
        let taken = s.members.iter().any(|m| m.name == tok.text)
            || s.consts.iter().any(|c| c.name == tok.text);
        if taken {
            return Err(self.err(
                tok,
                format!("duplicate member name `{}` in struct {}", tok.text, s.name),
            ));
        }
        Ok(())
    }

    fn parse_member(&mut self, s: &mut Struct, ty_tok: &Token) -> Result<(), Error> {
        self.check_name(ty_tok, true, "a member type")?;
        let ty = match Primitive::from_lcm_name(&ty_tok.text) {
            Some(p) => TypeRef::Primitive(p),
            None if ty_tok.text.contains('.') || self.package.is_empty() => {
                TypeRef::Struct(ty_tok.text.clone())
            }
            None => TypeRef::Struct(format!("{}.{}", self.package, ty_tok.text)),
        };
        let first = s.members.len();
        let doc = std::mem::take(&mut self.doc);
        loop {
            let name = self.word("a member name")?;
            self.check_name(&name, false, "a member name")?;
            self.check_unique(s, &name)?;
            let mut dims = Vec::new();
            while self.peek_punct("[") {
                dims.push(self.parse_dim(s)?);
                self.punct("]")?;
            }
            s.members.push(Member {
                name: name.text,
                ty: ty.clone(),
                dims,
                doc: doc.clone(),
                line: name.line,
            });
            if !self.peek_punct(",") {
                break;
            }
        }
        if let Some(c) = self.end_statement("member")? {
            s.members[first..]
                .iter_mut()
                .for_each(|m| m.doc.push(c.clone()));
        }
        Ok(())
    }

    /// The `;` ending a declaration of `what`, and a comment after it on the same line.
    fn end_statement(&mut self, what: &str) -> Result<Option<String>, Error> {
        let end = match self.next() {
            Some(t) if t.kind == Kind::Punct && t.text == ";" => t,
            other => {
                return Err(self.expected(other.as_ref(), &format!("`;` or `,` after the {what}")))
            }
        };
        Ok(self.trailing_comment(end.line))
    }

    fn parse_dim(&mut self, s: &Struct) -> Result<Dim, Error> {
        let tok = self.word("an array size (a number or an earlier integer member)")?;
        if tok.text.starts_with(|c: char| c.is_ascii_digit()) {
            return match parse_c_int(&tok.text) {
                Some(n) if n > 0 && n <= i32::MAX as i64 => Ok(Dim::Const {
                    size: n as usize,
                    text: tok.text,
                }),
                _ => Err(self.err(
                    &tok,
                    format!("expected a positive array size, found `{}`", tok.text),
                )),
            };
        }
        self.check_name(&tok, false, "an array size")?;
        let Some(m) = s.members.iter().find(|m| m.name == tok.text) else {
            return Err(self.err(
                &tok,
                format!(
                    "unknown array size `{}`: sizes must be declared before the array",
                    tok.text
                ),
            ));
        };
        let integer = matches!(m.ty, TypeRef::Primitive(p) if p.is_integer());
        if !integer || !m.dims.is_empty() {
            return Err(self.err(
                &tok,
                format!("array size `{}` must be a scalar integer member", tok.text),
            ));
        }
        Ok(Dim::Var(tok.text))
    }

    fn parse_const(&mut self, s: &mut Struct) -> Result<(), Error> {
        let doc = std::mem::take(&mut self.doc);
        let ty_tok = self.word("a const type")?;
        let ty = match Primitive::from_lcm_name(&ty_tok.text) {
            Some(p) if p.is_integer() || matches!(p, Primitive::Float | Primitive::Double) => p,
            _ => {
                return Err(self.expected(
                    Some(&ty_tok),
                    "a const type (int8_t, int16_t, int32_t, int64_t, float, double)",
                ))
            }
        };
        let first = s.consts.len();
        loop {
            let name = self.word("a const name")?;
            self.check_name(&name, false, "a const name")?;
            self.check_unique(s, &name)?;
            self.punct("=")?;
            let val = self.word("a const value")?;
            let value = const_value(ty, &val.text).map_err(|why| self.err(&val, why))?;
            s.consts.push(Const {
                name: name.text,
                ty,
                value,
                doc: doc.clone(),
            });
            if !self.peek_punct(",") {
                break;
            }
        }
        if let Some(c) = self.end_statement("const")? {
            s.consts[first..]
                .iter_mut()
                .for_each(|k| k.doc.push(c.clone()));
        }
        Ok(())
    }
}

/// Parses an integer as C's `strtoll(s, _, 0)` does: optional sign, `0x` hex, leading-`0` octal.
pub(crate) fn parse_c_int(s: &str) -> Option<i64> {
    let (neg, digits) = match s.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, s.strip_prefix('+').unwrap_or(s)),
    };
    let (radix, digits) = if let Some(h) = digits
        .strip_prefix("0x")
        .or_else(|| digits.strip_prefix("0X"))
    {
        (16, h)
    } else if digits.len() > 1 && digits.starts_with('0') {
        (8, &digits[1..])
    } else {
        (10, digits)
    };
    if digits.is_empty() || digits.starts_with(['+', '-']) {
        return None;
    }
    let v = i128::from_str_radix(digits, radix).ok()?;
    i64::try_from(if neg { -v } else { v }).ok()
}

fn const_value(ty: Primitive, text: &str) -> Result<ConstValue, String> {
    if ty.is_integer() {
        let v = parse_c_int(text)
            .ok_or_else(|| format!("expected an integer value, found `{text}`"))?;
        let (lo, hi) = match ty {
            Primitive::Int8 => (i8::MIN as i64, i8::MAX as i64),
            Primitive::Int16 => (i16::MIN as i64, i16::MAX as i64),
            Primitive::Int32 => (i32::MIN as i64, i32::MAX as i64),
            _ => (i64::MIN, i64::MAX),
        };
        if v < lo || v > hi {
            return Err(format!(
                "value {text} is out of range for {}",
                ty.lcm_name()
            ));
        }
        return Ok(ConstValue::Int(v));
    }
    let v: f64 = text
        .parse()
        .map_err(|_| format!("expected a floating-point value, found `{text}`"))?;
    let max = if ty == Primitive::Float {
        f32::MAX as f64
    } else {
        f64::MAX
    };
    if !v.is_finite() || v.abs() > max {
        return Err(format!(
            "value {text} is out of range for {}",
            ty.lcm_name()
        ));
    }
    Ok(ConstValue::Float(v))
}
