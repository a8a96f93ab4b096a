//! Lines and typed arguments of the `.test` format, with errors that name file and line.

use crate::error::Error;
use crate::format::text::{byte_lines, shown};
use glam::DVec3;
use std::borrow::Cow;

/// One command line split into tokens.
pub(super) struct Line<'a> {
    pub file: &'a str,
    pub number: usize,
    pub command: &'a str,
    pub args: Vec<&'a str>,
}

/// Splits text into command lines (ended by `\n`, `\r\n` or a lone `\r`): whitespace-separated
/// tokens; blank lines and lines whose first token starts with `#` are skipped, and a token
/// starting with `#` ends the line.
pub(super) fn lines<'a>(file: &'a str, text: &'a str) -> impl Iterator<Item = Line<'a>> + 'a {
    crate::format::text::lines(text)
        .enumerate()
        .filter_map(move |(i, raw)| {
            let mut tokens = raw.split_whitespace().take_while(|t| !t.starts_with('#'));
            let command = tokens.next()?;
            Some(Line {
                file,
                number: i + 1,
                command,
                args: tokens.collect(),
            })
        })
}

impl Line<'_> {
    /// An error about this line.
    pub fn error(&self, message: impl Into<String>) -> Error {
        Error::Parse {
            file: self.file.to_string(),
            line: self.number,
            command: shown(self.command).into_owned(),
            message: message.into(),
        }
    }

    /// Checks the argument count; `usage` names the arguments, e.g. "x y z r".
    pub fn expect_args(&self, usage: &str) -> Result<(), Error> {
        let want = usage.split_whitespace().count();
        if self.args.len() == want {
            Ok(())
        } else {
            let usage = if usage.is_empty() {
                "no arguments".to_string()
            } else {
                usage.into()
            };
            Err(self.error(format!(
                "expected {want} argument{} ({usage}), got {}",
                if want == 1 { "" } else { "s" },
                self.args.len()
            )))
        }
    }

    /// Argument `i` as a finite number.
    pub fn number(&self, i: usize) -> Result<f64, Error> {
        let tok = || shown(self.args[i]);
        match self.args[i].parse::<f64>() {
            Ok(x) if x.is_finite() && x.abs() < f32::MAX as f64 => Ok(x),
            Ok(_) => Err(self.error(format!(
                "argument {} `{}` is not a finite number in f32 range",
                i + 1,
                tok()
            ))),
            Err(_) => Err(self.error(format!("argument {} `{}` is not a number", i + 1, tok()))),
        }
    }

    /// Argument `i` as f32.
    pub fn f32(&self, i: usize) -> Result<f32, Error> {
        self.number(i).map(|x| x as f32)
    }

    /// Arguments `i..i+3` as a vector.
    pub fn dvec3(&self, i: usize) -> Result<DVec3, Error> {
        Ok(DVec3::new(
            self.number(i)?,
            self.number(i + 1)?,
            self.number(i + 2)?,
        ))
    }

    /// Arguments `i..i+3` as an f32 vector.
    pub fn vec3(&self, i: usize) -> Result<glam::Vec3, Error> {
        self.dvec3(i).map(|v| v.as_vec3())
    }

    /// Arguments `i..i+3` as a non-negative colour.
    pub fn color(&self, i: usize) -> Result<glam::Vec3, Error> {
        let c = self.vec3(i)?;
        if c.min_element() < 0.0 {
            return Err(self.error("colour components must not be negative"));
        }
        Ok(c)
    }

    /// Argument `i` as an integer (no fraction, no exponent).
    pub fn integer(&self, i: usize) -> Result<i64, Error> {
        let tok = || shown(self.args[i]);
        self.args[i].parse::<i64>().map_err(|e| match e.kind() {
            std::num::IntErrorKind::PosOverflow | std::num::IntErrorKind::NegOverflow => self
                .error(format!(
                    "argument {} `{}` is out of the 64-bit integer range",
                    i + 1,
                    tok()
                )),
            _ => self.error(format!("argument {} `{}` is not an integer", i + 1, tok())),
        })
    }

    /// Argument `i` as an integer of at least `min`.
    pub fn integer_at_least(&self, i: usize, min: i64) -> Result<i64, Error> {
        let v = self.integer(i)?;
        if v < min {
            return Err(self.error(format!(
                "argument {} must be at least {min}, got {v}",
                i + 1
            )));
        }
        Ok(v)
    }

    /// Argument `i` as one of `choices`, returning its position.
    pub fn keyword(&self, i: usize, choices: &[&str]) -> Result<usize, Error> {
        let tok = self.args[i];
        choices.iter().position(|c| *c == tok).ok_or_else(|| {
            self.error(format!(
                "argument {} `{}` must be one of {}",
                i + 1,
                shown(tok),
                choices.join(", ")
            ))
        })
    }
}

/// Decodes file bytes: commands are UTF-8 text, while a comment may hold any bytes (files
/// written on other systems carry Latin-1 comments; the course's own parser reads bytes).
/// Bytes that are not UTF-8 inside a comment become U+FFFD; anywhere else they are an error
/// naming the line and column of the first one. A leading byte-order mark is dropped, and
/// valid UTF-8 (the usual case) is borrowed.
pub fn decode<'a>(file: &str, bytes: &'a [u8]) -> Result<Cow<'a, str>, Error> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    // One pass over the whole file first: it validates faster than line by line.
    if let Ok(text) = std::str::from_utf8(bytes) {
        return Ok(text.into());
    }
    for (i, line) in byte_lines(bytes).enumerate() {
        let Err(e) = std::str::from_utf8(line) else {
            continue;
        };
        let valid = std::str::from_utf8(&line[..e.valid_up_to()]).unwrap_or_default();
        // Once a token starting with `#` is complete or begun, the rest of the line is comment.
        if !valid.split_whitespace().any(|t| t.starts_with('#')) {
            return Err(Error::Parse {
                file: file.to_string(),
                line: i + 1,
                command: "(file)".to_string(),
                message: format!(
                    "byte 0x{:02x} at column {} is not valid UTF-8 (scene files are UTF-8 \
                     text; other bytes may appear only in comments)",
                    line[e.valid_up_to()],
                    valid.chars().count() + 1
                ),
            });
        }
    }
    // Every invalid byte is in a comment: replacing them changes no command.
    Ok(String::from_utf8_lossy(bytes))
}
