//! The mutator: seeded random edits of an input (see the crate's fuzz suite, `main.rs`).

use super::*;

/// Values that break parsers: non-finite, out of every integer range, negative, empty.
pub(super) const NASTY: &[&str] = &[
    "nan",
    "NaN",
    "inf",
    "-inf",
    "infinity",
    "1e39",
    "-1e39",
    "3.4e38",
    "-3.4e38",
    "3.5e38",
    "1e308",
    "1e309",
    "-1e308",
    "1e-45",
    "1e-320",
    "-0",
    "0",
    "-1",
    "-2",
    "1",
    "2",
    "3",
    "-3",
    "255",
    "256",
    "65535",
    "65536",
    "2147483647",
    "2147483648",
    "-2147483649",
    "4294967295",
    "4294967296",
    "9223372036854775807",
    "9223372036854775808",
    "18446744073709551616",
    "99999999999999999999999999",
    "0.5",
    "1e10",
    "-1e10",
    "0x10",
    "1_000",
    "+",
    "-",
    ".",
    "e",
    "1e",
    "1/2",
    "//",
    "1//",
    "/1/",
    "1/1/1",
    "1/1/1/1",
    "-1/-1/-1",
    "#",
    "\\",
    "\u{feff}",
    "\u{0}",
    "é",
    "\u{ffff}",
];

pub(super) struct Mutator {
    rng: Pcg32,
}

impl Mutator {
    pub(super) fn new(seed: u64, stream: u64) -> Self {
        Mutator {
            rng: Pcg32::new(seed, stream),
        }
    }

    /// Uniform in `0..n` (`n > 0`).
    pub(super) fn below(&mut self, n: usize) -> usize {
        ((self.rng.next_u32() as u64 * n as u64) >> 32) as usize
    }

    pub(super) fn chance(&mut self, percent: usize) -> bool {
        self.below(100) < percent
    }

    pub(super) fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }

    /// Byte ranges of whitespace-separated tokens.
    pub(super) fn tokens(data: &[u8]) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        let mut i = 0;
        while i < data.len() {
            while i < data.len() && data[i].is_ascii_whitespace() {
                i += 1;
            }
            let start = i;
            while i < data.len() && !data[i].is_ascii_whitespace() {
                i += 1;
            }
            if i > start {
                out.push((start, i));
            }
        }
        out
    }

    /// Byte ranges of lines, terminators included.
    pub(super) fn lines(data: &[u8]) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        let mut start = 0;
        for (i, &b) in data.iter().enumerate() {
            if b == b'\n' {
                out.push((start, i + 1));
                start = i + 1;
            }
        }
        if start < data.len() {
            out.push((start, data.len()));
        }
        out
    }

    /// A replacement for a numeric token: huge, tiny, NaN, negative, or nearby.
    pub(super) fn number(&mut self, tok: &[u8]) -> Vec<u8> {
        let v: f64 = std::str::from_utf8(tok)
            .ok()
            .and_then(|t| t.parse().ok())
            .unwrap_or(1.0);
        let w = match self.below(9) {
            0 => -v,
            1 => v * 1e30,
            2 => v * 1e-30,
            3 => v + 1.0,
            4 => v - 1.0,
            5 => v * 4294967296.0,
            6 => f64::NAN,
            7 => 0.0,
            _ => return self.pick(NASTY).as_bytes().to_vec(),
        };
        if w.fract() == 0.0 && w.abs() < 1e19 && self.chance(70) {
            format!("{}", w as i64).into_bytes()
        } else {
            format!("{w}").into_bytes()
        }
    }

    /// Applies one to four random mutations; `words` are the format's keywords and
    /// `donors` other inputs to splice from.
    pub(super) fn mutate(&mut self, data: &mut Vec<u8>, words: &[&str], donors: &[Vec<u8>]) {
        for _ in 0..1 + self.below(4) {
            self.mutate_once(data, words, donors);
        }
        data.truncate(256 << 10);
    }

    pub(super) fn mutate_once(&mut self, data: &mut Vec<u8>, words: &[&str], donors: &[Vec<u8>]) {
        let len = data.len();
        let at = |m: &mut Self| if len == 0 { 0 } else { m.below(len + 1) };
        match self.below(16) {
            // Bit flip.
            0 if len > 0 => {
                let i = self.below(len);
                data[i] ^= 1 << self.below(8);
            }
            // Interesting byte.
            1 if len > 0 => {
                let i = self.below(len);
                data[i] = *self.pick(&[
                    0u8, 0xff, b'\n', b'\r', b' ', b'\t', b'#', b'-', b'.', b'e', b'/', b'\\',
                    0x80, 0xc3, b'0', b'9',
                ]);
            }
            // Truncation.
            2 => {
                let i = at(self);
                data.truncate(i);
            }
            // Delete a range.
            3 if len > 0 => {
                let i = self.below(len);
                let n = (1 + self.below(64)).min(len - i);
                data.drain(i..i + n);
            }
            // Insert a nasty value or a keyword as a token.
            4 => {
                let i = at(self);
                let w = if self.chance(50) {
                    *self.pick(NASTY)
                } else {
                    *self.pick(words)
                };
                let mut t = vec![b' '];
                t.extend_from_slice(w.as_bytes());
                t.push(b' ');
                data.splice(i..i, t);
            }
            // Swap two tokens.
            5 => {
                let t = Self::tokens(data);
                if t.len() >= 2 {
                    let (mut a, mut b) = (*self.pick(&t), *self.pick(&t));
                    if a.0 > b.0 {
                        std::mem::swap(&mut a, &mut b);
                    }
                    if a.1 <= b.0 {
                        let (ta, tb) = (data[a.0..a.1].to_vec(), data[b.0..b.1].to_vec());
                        data.splice(b.0..b.1, ta);
                        data.splice(a.0..a.1, tb);
                    }
                }
            }
            // Replace a token by a nasty value or a keyword.
            6 => {
                let t = Self::tokens(data);
                if !t.is_empty() {
                    let (s, e) = *self.pick(&t);
                    let w = if self.chance(60) {
                        *self.pick(NASTY)
                    } else {
                        *self.pick(words)
                    };
                    data.splice(s..e, w.bytes());
                }
            }
            // Mutate a number.
            7 | 8 => {
                let t = Self::tokens(data);
                let nums: Vec<_> = t
                    .into_iter()
                    .filter(|&(s, e)| {
                        data[s..e]
                            .iter()
                            .all(|b| b.is_ascii_digit() || b"+-.eE".contains(b))
                    })
                    .collect();
                if !nums.is_empty() {
                    let (s, e) = *self.pick(&nums);
                    let n = self.number(&data[s..e]);
                    data.splice(s..e, n);
                }
            }
            // Duplicate a line, up to a few hundred times.
            9 => {
                let l = Self::lines(data);
                if !l.is_empty() {
                    let (s, e) = *self.pick(&l);
                    let copies = if self.chance(20) {
                        1 + self.below(300)
                    } else {
                        1 + self.below(3)
                    };
                    let line = data[s..e].to_vec();
                    let mut extra = Vec::new();
                    for _ in 0..copies {
                        extra.extend_from_slice(&line);
                        if !line.ends_with(b"\n") {
                            extra.push(b'\n');
                        }
                    }
                    data.splice(e..e, extra);
                }
            }
            // Delete or swap lines.
            10 => {
                let l = Self::lines(data);
                if l.len() >= 2 {
                    let (a, b) = (*self.pick(&l), *self.pick(&l));
                    if self.chance(50) || a == b {
                        data.drain(a.0..a.1);
                    } else {
                        let (a, b) = if a.0 < b.0 { (a, b) } else { (b, a) };
                        let (la, lb) = (data[a.0..a.1].to_vec(), data[b.0..b.1].to_vec());
                        data.splice(b.0..b.1, la);
                        data.splice(a.0..a.1, lb);
                    }
                }
            }
            // Line endings: some `\n` become `\r\n` or a lone `\r`.
            11 => {
                let lone = self.chance(50);
                let mut out = Vec::with_capacity(data.len() + data.len() / 8);
                for &b in data.iter() {
                    if b == b'\n' && self.chance(50) {
                        out.extend_from_slice(if lone { b"\r" } else { b"\r\n" });
                    } else {
                        out.push(b);
                    }
                }
                *data = out;
            }
            // Byte-order mark.
            12 => {
                data.splice(0..0, *b"\xEF\xBB\xBF");
            }
            // Invalid UTF-8.
            13 => {
                let i = at(self);
                const BAD: [&[u8]; 5] = [
                    b"\xff",
                    b"\xc3\x28",
                    b"\xed\xa0\x80",
                    b"\xf4\x90\x80\x80",
                    b"\xe9",
                ];
                let bad = *self.pick(&BAD);
                data.splice(i..i, bad.iter().copied());
            }
            // Splice a range of another input.
            14 if !donors.is_empty() => {
                let d = self.pick(donors);
                if !d.is_empty() {
                    let s = self.below(d.len());
                    let n = (1 + self.below(256)).min(d.len() - s);
                    let i = at(self);
                    data.splice(i..i, d[s..s + n].iter().copied());
                }
            }
            // Random bytes.
            _ => {
                let i = at(self);
                let n = 1 + self.below(16);
                let bytes: Vec<u8> = (0..n).map(|_| self.rng.next_u32() as u8).collect();
                data.splice(i..i, bytes);
            }
        }
    }
}
