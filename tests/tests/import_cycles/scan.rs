//! What one file declares (`mod x;`, inline modules, with their `#[path]`
//! and `#[cfg(test)]`) and every path in it that may name a module of its
//! crate (`use` trees, `crate::`, `self::`, `super::`, a child's name).

use super::lex::{ident, is, matching_open, Tok, Token};

/// A `mod name;` declaration found in a file.
#[derive(Clone, Debug)]
pub(crate) struct ModDecl {
    /// Inline modules around it, outermost first.
    pub(crate) inline: Vec<String>,
    pub(crate) name: String,
    pub(crate) path_attr: Option<String>,
    pub(crate) test: bool,
}

/// A path that may name a module of the crate.
#[derive(Clone, Debug)]
pub(crate) struct PathRef {
    pub(crate) inline: Vec<String>,
    pub(crate) segments: Vec<String>,
    pub(crate) line: usize,
}

/// What one file declares and refers to.
#[derive(Debug, Default)]
pub(crate) struct Scan {
    pub(crate) decls: Vec<ModDecl>,
    /// Inline modules (their path inside the file).
    pub(crate) inline_mods: Vec<Vec<String>>,
    pub(crate) refs: Vec<PathRef>,
}

/// The `#[path = "…"]` and `#[cfg(test)]` of the item whose keyword is at `i`.
pub(crate) fn attributes(toks: &[Token], i: usize) -> (Option<String>, bool) {
    let (mut path, mut test) = (None, false);
    let mut j = i;
    if j > 0 && is(toks.get(j - 1), ")") {
        j = matching_open(toks, j - 1, "(", ")").unwrap_or(j);
    }
    if j > 0 && is(toks.get(j - 1), "pub") {
        j -= 1;
    }
    while j > 1 && is(toks.get(j - 1), "]") {
        let Some(open) = matching_open(toks, j - 1, "[", "]") else {
            break;
        };
        if open == 0 || !is(toks.get(open - 1), "#") {
            break;
        }
        let body = &toks[open + 1..j - 1];
        if is(body.first(), "path") && is(body.get(1), "=") {
            if let Some(Tok::Str(s)) = body.get(2).map(|t| &t.tok) {
                path = Some(s.clone());
            }
        }
        let words: Vec<&Tok> = body.iter().map(|t| &t.tok).collect();
        test |= words
            == [
                &Tok::Ident("cfg".into()),
                &Tok::Punct("(".into()),
                &Tok::Ident("test".into()),
                &Tok::Punct(")".into()),
            ];
        j = open - 1;
    }
    (path, test)
}

/// Reads a `use` tree from `i` (after `use`) into full paths, one per leaf.
pub(crate) fn use_tree(
    toks: &[Token],
    i: &mut usize,
    prefix: Vec<String>,
    out: &mut Vec<Vec<String>>,
) {
    let mut path = prefix;
    loop {
        match toks.get(*i).map(|t| &t.tok) {
            Some(Tok::Ident(w)) if w != "as" => {
                path.push(w.clone());
                *i += 1;
                if !is(toks.get(*i), "::") {
                    break;
                }
                *i += 1;
            }
            Some(Tok::Punct(p)) if p == "::" && path.is_empty() => {
                // `use ::name`: always another crate.
                path.push("::".into());
                *i += 1;
            }
            Some(Tok::Punct(p)) if p == "*" => {
                *i += 1;
                break;
            }
            Some(Tok::Punct(p)) if p == "{" => {
                *i += 1;
                while *i < toks.len() && !is(toks.get(*i), "}") {
                    let before = *i;
                    use_tree(toks, i, path.clone(), out);
                    if is(toks.get(*i), ",") {
                        *i += 1;
                    }
                    if *i == before {
                        *i += 1;
                    }
                }
                *i += 1;
                return;
            }
            _ => break,
        }
    }
    if is(toks.get(*i), "as") {
        *i += 2;
    }
    out.push(path);
}

/// Finds the module declarations, inline modules and module paths of a file.
pub(crate) fn scan(toks: &[Token]) -> Scan {
    let mut s = Scan::default();
    let mut stack: Vec<(String, usize)> = Vec::new();
    let mut depth = 0usize;
    let inline = |stack: &[(String, usize)]| stack.iter().map(|x| x.0.clone()).collect::<Vec<_>>();
    let mut i = 0;
    while i < toks.len() {
        let t = &toks[i];
        let prev_is_path = i > 0 && is(toks.get(i - 1), "::");
        match &t.tok {
            Tok::Punct(p) if p == "{" => depth += 1,
            Tok::Punct(p) if p == "}" => {
                if stack.last().is_some_and(|x| x.1 == depth) {
                    stack.pop();
                }
                depth = depth.saturating_sub(1);
            }
            Tok::Ident(w) if w == "mod" => {
                if let Some(name) = ident(toks.get(i + 1)) {
                    let (path_attr, test) = attributes(toks, i);
                    if is(toks.get(i + 2), ";") {
                        s.decls.push(ModDecl {
                            inline: inline(&stack),
                            name: name.to_string(),
                            path_attr,
                            test,
                        });
                    } else if is(toks.get(i + 2), "{") {
                        stack.push((name.to_string(), depth + 1));
                        s.inline_mods.push(inline(&stack));
                    }
                    i += 2;
                    continue;
                }
            }
            Tok::Ident(w) if w == "pub" && is(toks.get(i + 1), "(") => {
                // `pub(in crate::x)` restricts visibility; it uses nothing.
                while i < toks.len() && !is(toks.get(i), ")") {
                    i += 1;
                }
            }
            Tok::Ident(w) if w == "use" => {
                let mut j = i + 1;
                let mut paths = Vec::new();
                use_tree(toks, &mut j, Vec::new(), &mut paths);
                for segments in paths {
                    s.refs.push(PathRef {
                        inline: inline(&stack),
                        segments,
                        line: t.line,
                    });
                }
                i = j;
                continue;
            }
            Tok::Ident(w) if !prev_is_path && is(toks.get(i + 1), "::") => {
                let mut segments = vec![w.clone()];
                let mut j = i + 1;
                while is(toks.get(j), "::") {
                    match ident(toks.get(j + 1)) {
                        Some(next) => segments.push(next.to_string()),
                        None => break,
                    }
                    j += 2;
                }
                s.refs.push(PathRef {
                    inline: inline(&stack),
                    segments,
                    line: t.line,
                });
                i = j;
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    s
}
