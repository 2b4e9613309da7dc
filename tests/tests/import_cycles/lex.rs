//! Rust source as tokens: identifiers, strings and punctuation, with
//! comments, char literals, lifetimes and numbers dropped, so that nothing
//! in a comment or a string is taken for a path.

/// A token of Rust source, comments and whitespace dropped.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Tok {
    Ident(String),
    /// A string literal's contents (only `#[path = "…"]` reads them).
    Str(String),
    /// `::` or one punctuation character.
    Punct(String),
}

#[derive(Clone, Debug)]
pub(crate) struct Token {
    pub(crate) tok: Tok,
    pub(crate) line: usize,
}

/// Splits `src` into identifiers, strings and punctuation; comments, char
/// literals, lifetimes and numbers are dropped.
pub(crate) fn lex(src: &str) -> Vec<Token> {
    let c: Vec<char> = src.chars().collect();
    let at = |i: usize| c.get(i).copied().unwrap_or('\0');
    let (mut i, mut line, mut out) = (0, 1, Vec::new());
    let mut push = |tok: Tok, line: usize| out.push(Token { tok, line });
    while i < c.len() {
        let ch = c[i];
        if ch == '\n' {
            line += 1;
            i += 1;
        } else if ch.is_whitespace() {
            i += 1;
        } else if ch == '/' && at(i + 1) == '/' {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && at(i + 1) == '*' {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && at(i + 1) == '*' {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && at(i + 1) == '/' {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    line += usize::from(c[i] == '\n');
                    i += 1;
                }
            }
        } else if let Some((start, hashes)) = raw_string_start(&c, i) {
            let (from, mut j) = (line, start);
            let closes = |j: usize| c[j] == '"' && (1..=hashes).all(|k| at(j + k) == '#');
            while j < c.len() && !closes(j) {
                line += usize::from(c[j] == '\n');
                j += 1;
            }
            push(Tok::Str(c[start..j.min(c.len())].iter().collect()), from);
            i = j + 1 + hashes;
        } else if ch == '"' || (ch == 'b' && at(i + 1) == '"') {
            let (from, mut j) = (line, i + if ch == 'b' { 2 } else { 1 });
            let mut text = String::new();
            while j < c.len() && c[j] != '"' {
                if c[j] == '\\' {
                    j += 1;
                }
                line += usize::from(at(j) == '\n');
                text.push(at(j));
                j += 1;
            }
            push(Tok::Str(text), from);
            i = j + 1;
        } else if ch == '\'' || (ch == 'b' && at(i + 1) == '\'') {
            let j = if ch == 'b' { i + 1 } else { i };
            if at(j + 1) == '\\' {
                // An escaped char literal: up to its closing quote.
                let mut k = j + 2;
                while k < c.len() && c[k] != '\'' {
                    k += 1;
                }
                i = k + 1;
            } else if at(j + 2) == '\'' {
                i = j + 3;
            } else {
                // A lifetime or a label.
                i = j + 1;
                while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                    i += 1;
                }
            }
        } else if ch.is_alphabetic() || ch == '_' {
            let mut j = i;
            while j < c.len() && (c[j].is_alphanumeric() || c[j] == '_') {
                j += 1;
            }
            let mut word: String = c[i..j].iter().collect();
            if word == "r" && at(j) == '#' && (at(j + 1).is_alphabetic() || at(j + 1) == '_') {
                // A raw identifier, `r#type`.
                let mut k = j + 1;
                while k < c.len() && (c[k].is_alphanumeric() || c[k] == '_') {
                    k += 1;
                }
                word = c[j + 1..k].iter().collect();
                j = k;
            }
            push(Tok::Ident(word), line);
            i = j;
        } else if ch.is_ascii_digit() {
            i += 1;
            while i < c.len()
                && (c[i].is_alphanumeric()
                    || c[i] == '_'
                    || (c[i] == '.' && at(i + 1).is_ascii_digit()))
            {
                i += 1;
            }
        } else if ch == ':' && at(i + 1) == ':' {
            push(Tok::Punct("::".into()), line);
            i += 2;
        } else {
            push(Tok::Punct(ch.to_string()), line);
            i += 1;
        }
    }
    out
}

/// `r"…"`, `r#"…"#`, `br"…"`, …: the index of the contents and the hashes.
pub(crate) fn raw_string_start(c: &[char], i: usize) -> Option<(usize, usize)> {
    let mut j = i;
    if c.get(j) == Some(&'b') {
        j += 1;
    }
    if c.get(j) != Some(&'r') || (j > i && c.get(i) != Some(&'b')) {
        return None;
    }
    if i > 0 && (c[i - 1].is_alphanumeric() || c[i - 1] == '_') {
        return None;
    }
    let mut hashes = 0;
    while c.get(j + 1 + hashes) == Some(&'#') {
        hashes += 1;
    }
    (c.get(j + 1 + hashes) == Some(&'"')).then_some((j + 2 + hashes, hashes))
}

pub(crate) fn is(t: Option<&Token>, s: &str) -> bool {
    match t.map(|t| &t.tok) {
        Some(Tok::Punct(p)) => p == s,
        Some(Tok::Ident(w)) => w == s,
        _ => false,
    }
}

pub(crate) fn ident(t: Option<&Token>) -> Option<&str> {
    match t.map(|t| &t.tok) {
        Some(Tok::Ident(w)) => Some(w),
        _ => None,
    }
}

/// The index of the bracket matching the closing one at `close`, scanning back.
pub(crate) fn matching_open(toks: &[Token], close: usize, open: &str, shut: &str) -> Option<usize> {
    let mut depth = 0usize;
    for j in (0..=close).rev() {
        if is(toks.get(j), shut) {
            depth += 1;
        } else if is(toks.get(j), open) {
            depth -= 1;
            if depth == 0 {
                return Some(j);
            }
        }
    }
    None
}
