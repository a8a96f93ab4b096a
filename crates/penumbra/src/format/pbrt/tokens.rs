//! pbrt's tokens: words (statement names, numbers, `true`/`false`), quoted strings and
//! brackets; `#` starts a comment that runs to the end of the line.

use std::borrow::Cow;

/// What a token is.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Token<'a> {
    /// A bare word: a statement keyword or a number.
    Word(&'a str),
    /// A quoted string's contents, its escapes resolved.
    Str(Cow<'a, str>),
    /// `[`.
    Open,
    /// `]`.
    Close,
}

impl Token<'_> {
    /// The token as a message shows it.
    pub(super) fn shown(&self) -> String {
        match self {
            Token::Word(w) => super::super::text::shown(w).to_string(),
            Token::Str(s) => format!("\"{}\"", super::super::text::shown(s)),
            Token::Open => "[".to_string(),
            Token::Close => "]".to_string(),
        }
    }
}

/// Splits a file's text into tokens with their lines, one at a time.
pub(super) struct Tokens<'a> {
    text: &'a str,
    pos: usize,
    line: usize,
    peeked: Option<(Token<'a>, usize)>,
}

/// A token that could not be read: its line and what was wrong.
#[derive(Debug)]
pub(super) struct TokenError {
    pub(super) line: usize,
    pub(super) message: String,
}

impl<'a> Tokens<'a> {
    pub(super) fn new(text: &'a str) -> Self {
        Tokens {
            text,
            pos: 0,
            line: 1,
            peeked: None,
        }
    }

    /// The next token without taking it.
    pub(super) fn peek(&mut self) -> Result<Option<(Token<'a>, usize)>, TokenError> {
        if self.peeked.is_none() {
            self.peeked = self.read()?;
        }
        Ok(self.peeked.clone())
    }

    /// Takes the next token, with its line; `None` at the end of the text.
    #[allow(clippy::should_implement_trait)]
    pub(super) fn next(&mut self) -> Result<Option<(Token<'a>, usize)>, TokenError> {
        match self.peeked.take() {
            Some(t) => Ok(Some(t)),
            None => self.read(),
        }
    }

    fn read(&mut self) -> Result<Option<(Token<'a>, usize)>, TokenError> {
        let bytes = self.text.as_bytes();
        loop {
            let Some(&c) = bytes.get(self.pos) else {
                return Ok(None);
            };
            match c {
                b'\n' => {
                    self.line += 1;
                    self.pos += 1;
                }
                b' ' | b'\t' | b'\r' => self.pos += 1,
                b'#' => {
                    while self.pos < bytes.len() && bytes[self.pos] != b'\n' {
                        self.pos += 1;
                    }
                }
                b'[' | b']' => {
                    self.pos += 1;
                    let t = if c == b'[' { Token::Open } else { Token::Close };
                    return Ok(Some((t, self.line)));
                }
                b'"' => return self.string().map(Some),
                _ => {
                    let start = self.pos;
                    while self.pos < bytes.len()
                        && !matches!(
                            bytes[self.pos],
                            b' ' | b'\t' | b'\r' | b'\n' | b'"' | b'[' | b']' | b'#'
                        )
                    {
                        self.pos += 1;
                    }
                    return Ok(Some((Token::Word(&self.text[start..self.pos]), self.line)));
                }
            }
        }
    }

    /// A quoted string; it must end on the line it starts on, as pbrt requires.
    fn string(&mut self) -> Result<(Token<'a>, usize), TokenError> {
        let bytes = self.text.as_bytes();
        let line = self.line;
        let start = self.pos + 1;
        let mut i = start;
        let mut escaped = false;
        let unterminated = || TokenError {
            line,
            message: "unterminated string (a quoted string must end on its line)".to_string(),
        };
        while i < bytes.len() {
            match bytes[i] {
                b'"' => {
                    self.pos = i + 1;
                    let raw = &self.text[start..i];
                    let s = if escaped {
                        Cow::Owned(unescape(raw, line)?)
                    } else {
                        Cow::Borrowed(raw)
                    };
                    return Ok((Token::Str(s), line));
                }
                b'\n' => return Err(unterminated()),
                b'\\' => {
                    escaped = true;
                    i += 2;
                    continue;
                }
                _ => {}
            }
            i += 1;
        }
        Err(unterminated())
    }
}

/// A string's escapes (`\n`, `\t`, `\b`, `\f`, `\r`, `\\`, `\'`, `\"`) resolved.
fn unescape(raw: &str, line: usize) -> Result<String, TokenError> {
    let mut out = String::with_capacity(raw.len());
    let mut chars = raw.chars();
    while let Some(c) = chars.next() {
        if c != '\\' {
            out.push(c);
            continue;
        }
        out.push(match chars.next() {
            Some('n') => '\n',
            Some('t') => '\t',
            Some('b') => '\u{8}',
            Some('f') => '\u{c}',
            Some('r') => '\r',
            Some(c @ ('\\' | '\'' | '"')) => c,
            other => {
                return Err(TokenError {
                    line,
                    message: format!(
                        "unknown escape \\{} in a string",
                        other.map_or(String::new(), |c| c.to_string())
                    ),
                })
            }
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all(text: &str) -> Result<Vec<(Token<'_>, usize)>, TokenError> {
        let mut t = Tokens::new(text);
        let mut out = Vec::new();
        while let Some(tok) = t.next()? {
            out.push(tok);
        }
        Ok(out)
    }

    #[test]
    fn words_strings_brackets_and_comments_with_their_lines() {
        let toks = all("Shape \"sphere\" # a comment \"x\"\n[1 -2.5e1]\"a\\\"b\"").unwrap();
        assert_eq!(
            toks,
            vec![
                (Token::Word("Shape"), 1),
                (Token::Str("sphere".into()), 1),
                (Token::Open, 2),
                (Token::Word("1"), 2),
                (Token::Word("-2.5e1"), 2),
                (Token::Close, 2),
                (Token::Str("a\"b".into()), 2),
            ]
        );
    }

    #[test]
    fn unterminated_strings_and_bad_escapes_name_their_line() {
        let e = all("Shape\n\"sphere\n\"").unwrap_err();
        assert_eq!(e.line, 2);
        assert!(e.message.contains("unterminated"), "{}", e.message);
        let e = all("\n\n\"abc").unwrap_err();
        assert_eq!(e.line, 3);
        assert!(all("\"a\\qb\"").unwrap_err().message.contains("escape"));
    }
}
