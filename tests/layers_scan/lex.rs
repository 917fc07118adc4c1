//! A lexer of Rust source, as far as paths and item names need it.

/// A token of Rust source, as far as paths and item names need it.
#[derive(Debug, PartialEq)]
pub(crate) enum Tok {
    Ident(String),
    /// `::`
    Sep,
    Punct(char),
}

pub(crate) struct Token {
    pub(crate) tok: Tok,
    pub(crate) line: usize,
}

/// Splits Rust source into identifiers, `::` and other punctuation. Comments, literals and
/// lifetimes are dropped, so that a name in a doc comment or in a message is not code.
pub(crate) fn lex(src: &str) -> Vec<Token> {
    let chars: Vec<char> = src.chars().collect();
    let word_char = |i: usize| {
        chars
            .get(i)
            .is_some_and(|c| c.is_alphanumeric() || *c == '_')
    };
    let mut out = Vec::new();
    let (mut i, mut line, mut counted) = (0, 1, 0);
    while i < chars.len() {
        let (start, c, next) = (i, chars[i], chars.get(i + 1).copied());
        i += 1;
        let tok = match c {
            '/' if next == Some('/') => {
                while i < chars.len() && chars[i] != '\n' {
                    i += 1;
                }
                None
            }
            '/' if next == Some('*') => {
                i = skip_block_comment(&chars, start);
                None
            }
            '"' => {
                i = skip_string(&chars, start);
                None
            }
            '\'' => {
                i = skip_quote(&chars, start);
                None
            }
            '0'..='9' => {
                let fraction = |i: usize| {
                    chars.get(i) == Some(&'.') && chars.get(i + 1).is_some_and(char::is_ascii_digit)
                };
                while word_char(i) || fraction(i) {
                    i += 1;
                }
                None
            }
            ':' if next == Some(':') => {
                i += 1;
                Some(Tok::Sep)
            }
            _ if c.is_alphabetic() || c == '_' => {
                while word_char(i) {
                    i += 1;
                }
                let word: String = chars[start..i].iter().collect();
                match (word.as_str(), chars.get(i)) {
                    ("b" | "c", Some('"')) => {
                        i = skip_string(&chars, i);
                        None
                    }
                    ("b", Some('\'')) => {
                        i = skip_quote(&chars, i);
                        None
                    }
                    ("r" | "br" | "cr", Some('"' | '#')) => match skip_raw_string(&chars, i) {
                        Some(end) => {
                            i = end;
                            None
                        }
                        None => {
                            // A raw identifier, `r#type`.
                            let from = i + 1;
                            i = from;
                            while word_char(i) {
                                i += 1;
                            }
                            Some(Tok::Ident(chars[from..i].iter().collect()))
                        }
                    },
                    _ => Some(Tok::Ident(word)),
                }
            }
            _ if c.is_whitespace() => None,
            _ => Some(Tok::Punct(c)),
        };
        if let Some(tok) = tok {
            line += chars[counted..start].iter().filter(|c| **c == '\n').count();
            counted = start;
            out.push(Token { tok, line });
        }
    }
    out
}

/// The index after the (nested) block comment that opens at `start`.
fn skip_block_comment(chars: &[char], start: usize) -> usize {
    let (mut i, mut depth) = (start, 0);
    while i < chars.len() {
        if chars[i..].starts_with(&['/', '*']) {
            depth += 1;
            i += 2;
        } else if chars[i..].starts_with(&['*', '/']) {
            depth -= 1;
            i += 2;
            if depth == 0 {
                return i;
            }
        } else {
            i += 1;
        }
    }
    i
}

/// The index after the raw string literal whose `#`s or quote start at `start`, right after
/// its `r`; `None` where that is no string but a raw identifier.
fn skip_raw_string(chars: &[char], start: usize) -> Option<usize> {
    let hashes = chars[start..].iter().take_while(|c| **c == '#').count();
    if chars.get(start + hashes) != Some(&'"') {
        return None;
    }
    let close: Vec<char> = std::iter::once('"').chain(vec!['#'; hashes]).collect();
    let end = (start + hashes + 1..chars.len()).find(|&k| chars[k..].starts_with(&close));
    Some(end.map_or(chars.len(), |k| k + close.len()))
}

/// The index after the string literal whose opening quote is at `start`.
fn skip_string(chars: &[char], start: usize) -> usize {
    let mut i = start + 1;
    while i < chars.len() {
        match chars[i] {
            '\\' => i += 2,
            '"' => return i + 1,
            _ => i += 1,
        }
    }
    i
}

/// The index after the char literal, lifetime or label whose quote is at `start`.
fn skip_quote(chars: &[char], start: usize) -> usize {
    match chars.get(start + 1) {
        Some('\\') => (start + 3..chars.len())
            .find(|&i| chars[i] == '\'')
            .map_or(chars.len(), |i| i + 1),
        Some(_) if chars.get(start + 2) == Some(&'\'') => start + 3,
        _ => {
            let mut i = start + 1;
            while chars
                .get(i)
                .is_some_and(|c| c.is_alphanumeric() || *c == '_')
            {
                i += 1;
            }
            i
        }
    }
}

/// The identifier at `toks[i]`, if it is one.
pub(crate) fn ident(toks: &[Token], i: usize) -> Option<&str> {
    match toks.get(i).map(|t| &t.tok) {
        Some(Tok::Ident(name)) => Some(name),
        _ => None,
    }
}

/// Whether `toks[i]` is the punctuation `c`.
pub(crate) fn punct(toks: &[Token], i: usize, c: char) -> bool {
    toks.get(i).is_some_and(|t| t.tok == Tok::Punct(c))
}
