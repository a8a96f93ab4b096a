//! Text helpers shared by the line-based readers (`.test`, OBJ, MTL).

/// Splits text into lines at `\n`, `\r\n` or a lone `\r` (old Mac files; mixed endings in one
/// file are fine), without the terminators. A final terminator does not start an empty last
/// line, as with [`str::lines`].
#[inline]
pub(crate) fn lines(text: &str) -> impl Iterator<Item = &str> {
    // Both terminators are ASCII: the ranges stay on character boundaries.
    line_ranges(text.as_bytes()).map(move |r| &text[r])
}

/// [`lines`] of bytes that need not be UTF-8: the terminators are ASCII bytes, which are
/// never part of a multi-byte UTF-8 sequence (nor of Latin-1 text), so the lines are those
/// of the decoded text.
pub(crate) fn byte_lines(bytes: &[u8]) -> impl Iterator<Item = &[u8]> {
    line_ranges(bytes).map(move |r| &bytes[r])
}

fn line_ranges(bytes: &[u8]) -> LineRanges<'_> {
    LineRanges {
        bytes,
        next_start: Some(0),
    }
}

/// The byte ranges of the lines of [`lines`] and [`byte_lines`].
struct LineRanges<'a> {
    bytes: &'a [u8],
    /// Where the next line starts; `None` once the last line is given.
    next_start: Option<usize>,
}

impl Iterator for LineRanges<'_> {
    type Item = std::ops::Range<usize>;

    #[inline]
    fn next(&mut self) -> Option<Self::Item> {
        let start = self.next_start?;
        let rest = &self.bytes[start..];
        match rest.iter().position(|&b| b == b'\n' || b == b'\r') {
            None => {
                self.next_start = None;
                (!rest.is_empty()).then_some(start..self.bytes.len())
            }
            Some(i) => {
                let crlf = rest[i] == b'\r' && rest.get(i + 1) == Some(&b'\n');
                self.next_start = Some(start + i + 1 + crlf as usize);
                Some(start..start + i)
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

    #[test]
    fn byte_lines_split_like_text_lines() {
        let text = "a\nb\r\nc\rd\r\r\ne\n\nf\u{e9}\r";
        let from_bytes: Vec<&[u8]> = byte_lines(text.as_bytes()).collect();
        let from_text: Vec<&[u8]> = lines(text).map(str::as_bytes).collect();
        assert_eq!(from_bytes, from_text);
        // Latin-1 bytes are not UTF-8 but split the same way.
        let l: Vec<&[u8]> = byte_lines(b"caf\xe9\r\n\xff\rx").collect();
        assert_eq!(l, [&b"caf\xe9"[..], b"\xff", b"x"]);
        assert_eq!(byte_lines(b"").count(), 0);
    }
}
