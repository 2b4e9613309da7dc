//! Splits `.lcm` source into words, punctuation and comments, with line and column.

use crate::error::Error;

/// What a token is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    /// Identifier, keyword, number or type name: a run of anything else.
    Word,
    /// One of `{ } [ ] ; , =`.
    Punct,
    /// A `//` or `/* */` comment; `text` is the cleaned-up content.
    Comment,
}

/// One token with its 1-based position.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Token {
    pub kind: Kind,
    pub text: String,
    pub line: usize,
    pub col: usize,
}

const PUNCT: &[char] = &['{', '}', '[', ']', ';', ',', '='];

/// Tokenizes `src`; the only lexical error is an unterminated `/*` comment.
pub(crate) fn tokenize(path: &str, src: &str) -> Result<Vec<Token>, Error> {
    let chars: Vec<char> = src.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line, mut col) = (0usize, 1usize, 1usize);
    let starts_comment = |j: usize| chars[j] == '/' && matches!(chars.get(j + 1), Some('/' | '*'));
    while i < chars.len() {
        let c = chars[i];
        let (tline, tcol) = (line, col);
        let (kind, text, end) = if c == '\n' {
            line += 1;
            col = 1;
            i += 1;
            continue;
        } else if c.is_whitespace() {
            i += 1;
            col += 1;
            continue;
        } else if starts_comment(i) && chars[i + 1] == '/' {
            let end = (i..chars.len())
                .find(|&j| chars[j] == '\n')
                .unwrap_or(chars.len());
            let body: String = chars[i + 2..end].iter().collect();
            (Kind::Comment, clean_line_comment(&body), end)
        } else if starts_comment(i) {
            let close = (i + 2..chars.len().saturating_sub(1))
                .find(|&j| chars[j] == '*' && chars[j + 1] == '/')
                .ok_or_else(|| {
                    Error::new(
                        path,
                        tline,
                        "expected `*/` to close the comment opened here, found end of file",
                    )
                })?;
            let body: String = chars[i + 2..close].iter().collect();
            (Kind::Comment, clean_block_comment(&body), close + 2)
        } else if PUNCT.contains(&c) {
            (Kind::Punct, c.to_string(), i + 1)
        } else {
            let end = (i..chars.len())
                .find(|&j| {
                    chars[j].is_whitespace() || PUNCT.contains(&chars[j]) || starts_comment(j)
                })
                .unwrap_or(chars.len());
            (Kind::Word, chars[i..end].iter().collect(), end)
        };
        for &ch in &chars[i..end] {
            if ch == '\n' {
                line += 1;
                col = 1;
            } else {
                col += 1;
            }
        }
        i = end;
        out.push(Token {
            kind,
            text,
            line: tline,
            col: tcol,
        });
    }
    Ok(out)
}

fn clean_line_comment(body: &str) -> String {
    let body = body.trim_start_matches('/');
    body.strip_prefix(' ')
        .unwrap_or(body)
        .trim_end()
        .to_string()
}

/// Strips the ` * ` margin of `/** ... */` comments and blank first/last lines.
fn clean_block_comment(body: &str) -> String {
    let body = body.strip_prefix('*').unwrap_or(body);
    let lines: Vec<&str> = body
        .lines()
        .map(|l| {
            let t = l.trim();
            let t = t.strip_prefix('*').unwrap_or(t);
            t.strip_prefix(' ').unwrap_or(t).trim_end()
        })
        .collect();
    let first = lines
        .iter()
        .position(|l| !l.is_empty())
        .unwrap_or(lines.len());
    let last = lines
        .iter()
        .rposition(|l| !l.is_empty())
        .map_or(first, |p| p + 1);
    lines[first..last].join("\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_punct_and_comments_have_positions() {
        let toks = tokenize(
            "x.lcm",
            "struct a_t {\n  double x[3]; // m\n /** doc\n * more */ }",
        )
        .unwrap();
        let texts: Vec<&str> = toks.iter().map(|t| t.text.as_str()).collect();
        assert_eq!(
            texts,
            [
                "struct",
                "a_t",
                "{",
                "double",
                "x",
                "[",
                "3",
                "]",
                ";",
                "m",
                "doc\nmore",
                "}"
            ]
        );
        assert_eq!((toks[3].line, toks[3].col), (2, 3));
        assert_eq!(toks[9].kind, Kind::Comment);
        assert_eq!(toks[11].line, 4);
    }

    #[test]
    fn unterminated_block_comment_names_its_line() {
        let err = tokenize("x.lcm", "struct\n/* open").unwrap_err();
        assert_eq!(err.line, 2);
        assert!(err.to_string().contains("`*/`"), "{err}");
    }
}
