//! The statement layer shared by the OBJ and MTL readers: logical lines (with `\`
//! continuations), tokens, and one statement's location for messages and its argument checks.

use crate::error::{Error, Result};
use crate::format::mesh::parse_error;
use crate::format::text::shown;
use crate::format::Warning;
use crate::math::Vec3;

/// Calls `f(line, statement)` for each logical line: physical lines (ended by `\n`, `\r\n` or a
/// lone `\r`) joined where one ends in `\`, without line terminators; `line` is the 1-based
/// number of the first physical line. A leading byte-order mark is skipped.
pub(super) fn statements(text: &str, mut f: impl FnMut(usize, &str) -> Result<()>) -> Result<()> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = crate::format::text::lines(text);
    let mut joined = String::new();
    let mut number = 0;
    while let Some(line) = lines.next() {
        number += 1;
        let first = number;
        if !line.ends_with('\\') {
            f(first, line)?;
            continue;
        }
        // Rare: only continued lines pay for a copy.
        joined.clear();
        let mut part = line;
        while let Some(head) = part.strip_suffix('\\') {
            joined.push_str(head);
            joined.push(' ');
            let Some(next) = lines.next() else { break };
            number += 1;
            part = next;
            if !part.ends_with('\\') {
                joined.push_str(part);
            }
        }
        f(first, &joined)?;
    }
    Ok(())
}

/// Whitespace-separated tokens up to a comment.
pub(super) fn tokens(stmt: &str) -> impl Iterator<Item = &str> {
    stmt.split_ascii_whitespace()
        .take_while(|t| !t.starts_with('#'))
}

/// Fills `out` with the first tokens and returns how many there were in all.
pub(super) fn collect<'t, const N: usize>(
    tokens: impl Iterator<Item = &'t str>,
    out: &mut [&'t str; N],
) -> usize {
    let mut n = 0;
    for t in tokens {
        if n < N {
            out[n] = t;
        }
        n += 1;
    }
    n
}

/// `a/b` into `a` and `Some(b)`; without a slash, `(a, None)`.
#[inline]
pub(super) fn split_slash(s: &str) -> (&str, Option<&str>) {
    match s.bytes().position(|b| b == b'/') {
        Some(i) => (&s[..i], Some(&s[i + 1..])),
        None => (s, None),
    }
}

/// A decimal integer; faster than `str::parse` for the short indices of face corners.
#[inline]
pub(super) fn parse_int(s: &str) -> Option<i64> {
    let (neg, digits) = match s.as_bytes() {
        [b'-', d @ ..] => (true, d),
        [b'+', d @ ..] => (false, d),
        d => (false, d),
    };
    if digits.is_empty() || digits.len() > 18 {
        // Empty, or long enough to overflow: let the library decide.
        return s.parse().ok();
    }
    let mut v = 0i64;
    for &d in digits {
        let d = d.wrapping_sub(b'0');
        if d > 9 {
            return None;
        }
        v = v * 10 + d as i64;
    }
    Some(if neg { -v } else { v })
}

/// One statement's location, for messages.
pub(super) struct Statement<'a> {
    pub(super) file: &'a str,
    pub(super) line: usize,
    pub(super) kw: &'a str,
}

impl Statement<'_> {
    pub(super) fn error(&self, message: String) -> Error {
        parse_error(self.file, self.line, &shown(self.kw), message)
    }

    pub(super) fn warning(&self, message: String) -> Warning {
        Warning {
            file: self.file.to_string(),
            line: self.line,
            message,
        }
    }

    /// Checks `min <= n <= max`; `usage` names the arguments.
    pub(super) fn expect_count(&self, n: usize, min: usize, max: usize, usage: &str) -> Result<()> {
        if (min..=max).contains(&n) {
            return Ok(());
        }
        let want = if min == max {
            format!("{min}")
        } else {
            format!("{min} to {max}")
        };
        let s = if max == 1 { "" } else { "s" };
        Err(self.error(format!("expected {want} argument{s} ({usage}), got {n}")))
    }

    /// Argument `i` (0-based) as a finite f32.
    pub(super) fn number(&self, tok: &str, i: usize) -> Result<f32> {
        match tok.parse::<f32>() {
            Ok(x) if x.is_finite() => Ok(x),
            Ok(_) => Err(self.error(format!(
                "argument {} `{}` is not a finite number in f32 range",
                i + 1,
                shown(tok)
            ))),
            Err(_) => Err(self.error(format!(
                "argument {} `{}` is not a number",
                i + 1,
                shown(tok)
            ))),
        }
    }

    /// Three arguments as a vector.
    pub(super) fn vec3(&self, a: &[&str; 3]) -> Result<Vec3> {
        Ok(Vec3::new(
            self.number(a[0], 0)?,
            self.number(a[1], 1)?,
            self.number(a[2], 2)?,
        ))
    }

    /// The rest of the statement as a name (names with spaces are joined by one space).
    pub(super) fn name<'t>(&self, mut tokens: impl Iterator<Item = &'t str>) -> Result<String> {
        let mut name = tokens
            .next()
            .ok_or_else(|| self.error("expected 1 argument (name), got 0".into()))?
            .to_string();
        for t in tokens {
            name.push(' ');
            name.push_str(t);
        }
        Ok(name)
    }

    /// Resolves a 1-based or negative index against `count` declared elements.
    /// `what` is the element's name, singular and plural.
    pub(super) fn index(
        &self,
        tok: &str,
        corner: &str,
        what: [&str; 2],
        count: usize,
    ) -> Result<u32> {
        let [what, plural] = what;
        // Tokens are shown short and escaped, worked out only for a message (the hot path).
        let Some(i) = parse_int(tok) else {
            let (tok, corner) = (shown(tok), shown(corner));
            return Err(self.error(format!(
                "{what} index `{tok}` in corner `{corner}` is not an integer"
            )));
        };
        let resolved = if i > 0 { i - 1 } else { count as i64 + i };
        if i == 0 {
            let corner = shown(corner);
            Err(self.error(format!(
                "{what} index 0 in corner `{corner}`: indices start at 1 (or count back from -1)"
            )))
        } else if resolved < 0 || resolved >= count as i64 {
            let corner = shown(corner);
            Err(self.error(format!(
                "{what} index {i} in corner `{corner}` is out of range: {count} {plural} declared so far"
            )))
        } else {
            Ok(resolved as u32)
        }
    }
}
