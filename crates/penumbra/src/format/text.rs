//! Text helpers shared by the line-based readers (`.test`, OBJ, MTL).

/// Splits text into lines at `\n`, `\r\n` or a lone `\r` (old Mac files; mixed endings in one
/// file are fine), without the terminators. A final terminator does not start an empty last
/// line, as with [`str::lines`].
pub(crate) fn lines(text: &str) -> Lines<'_> {
    Lines { rest: Some(text) }
}

/// The iterator of [`lines`].
pub(crate) struct Lines<'a> {
    rest: Option<&'a str>,
}

impl<'a> Iterator for Lines<'a> {
    type Item = &'a str;

    #[inline]
    fn next(&mut self) -> Option<&'a str> {
        let rest = self.rest?;
        let bytes = rest.as_bytes();
        match bytes.iter().position(|&b| b == b'\n' || b == b'\r') {
            None => {
                self.rest = None;
                (!rest.is_empty()).then_some(rest)
            }
            Some(i) => {
                let crlf = bytes[i] == b'\r' && bytes.get(i + 1) == Some(&b'\n');
                // Both terminators are ASCII: the slices stay on character boundaries.
                self.rest = Some(&rest[i + 1 + crlf as usize..]);
                Some(&rest[..i])
            }
        }
    }
}

/// A token for messages: control characters escaped (a hostile file must not drive the
/// terminal) and cut to 40 characters with `...` (a binary file can make a huge token).
pub(crate) fn shown(token: &str) -> std::borrow::Cow<'_, str> {
    const MAX: usize = 40;
    let long = token.chars().nth(MAX).is_some();
    if !long && !token.chars().any(char::is_control) {
        return token.into();
    }
    let mut s = String::new();
    for c in token.chars().take(MAX) {
        if c.is_control() {
            s.extend(c.escape_default());
        } else {
            s.push(c);
        }
    }
    if long {
        s.push_str("...");
    }
    s.into()
}

/// Where the first invalid byte of `bytes` is, as 1-based (line, column), counting lines as
/// [`lines`] does and columns in characters; `valid_up_to` is from [`std::str::Utf8Error`].
pub(crate) fn position(bytes: &[u8], valid_up_to: usize) -> (usize, usize) {
    let valid = std::str::from_utf8(&bytes[..valid_up_to]).unwrap_or("");
    let mut line = 1;
    let mut start = 0;
    let b = valid.as_bytes();
    for (i, &c) in b.iter().enumerate() {
        let lone_cr = c == b'\r' && b.get(i + 1) != Some(&b'\n');
        if c == b'\n' || lone_cr {
            line += 1;
            start = i + 1;
        }
    }
    // A `\r` just before the invalid byte ends a line there too.
    (line, valid[start..].chars().count() + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_are_shown_short_and_escaped() {
        assert_eq!(shown("sphere"), "sphere");
        assert_eq!(shown("a\u{1b}[2Jb"), "a\\u{1b}[2Jb");
        let long = "x".repeat(100);
        assert_eq!(shown(&long), format!("{}...", "x".repeat(40)));
        assert_eq!(shown("é".repeat(40).as_str()), "é".repeat(40));
    }

    #[test]
    fn every_line_ending_and_none() {
        let l: Vec<&str> = lines("a\nb\r\nc\rd\r\r\ne\n\nf").collect();
        assert_eq!(l, ["a", "b", "c", "d", "", "e", "", "f"]);
        assert_eq!(lines("a\n").collect::<Vec<_>>(), ["a"]);
        assert_eq!(lines("a\r").collect::<Vec<_>>(), ["a"]);
        assert_eq!(lines("").count(), 0);
        assert_eq!(lines("\n").collect::<Vec<_>>(), [""]);
        assert_eq!(lines("é\ré").collect::<Vec<_>>(), ["é", "é"]);
    }

    fn at(b: &[u8]) -> (usize, usize) {
        position(b, std::str::from_utf8(b).unwrap_err().valid_up_to())
    }

    #[test]
    fn positions_of_invalid_bytes() {
        assert_eq!(at(b"ab\ncd\r\n\xe9t\rx\xff"), (3, 1));
        assert_eq!(at(b"ab\ncd\r\nxt\rx\xff"), (4, 2));
        assert_eq!(
            at("\u{e9}\u{e9}\u{ff}\u{fffd}"
                .as_bytes()
                .iter()
                .copied()
                .chain([0xff])
                .collect::<Vec<_>>()
                .as_slice()),
            (1, 5)
        );
        assert_eq!(at(b"a\r\xff"), (2, 1));
    }
}
