//! Parameter lists: `"type name" value` or `"type name" [ values ]` pairs after a statement's
//! own arguments, read once and then looked up by name; what no lookup asked for is reported
//! as not read.

use super::tokens::{Token, Tokens};
use super::Fail;
use std::cell::Cell;

/// The types a parameter may be declared with (pbrt-v4's, with its older synonyms).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum ParamType {
    Integer,
    Float,
    Point2,
    Vector2,
    Point3,
    Vector3,
    Normal,
    Rgb,
    Spectrum,
    Blackbody,
    Bool,
    String,
    Texture,
}

impl ParamType {
    fn named(name: &str) -> Option<ParamType> {
        Some(match name {
            "integer" => ParamType::Integer,
            "float" => ParamType::Float,
            "point2" => ParamType::Point2,
            "vector2" => ParamType::Vector2,
            "point3" | "point" => ParamType::Point3,
            "vector3" | "vector" => ParamType::Vector3,
            "normal3" | "normal" => ParamType::Normal,
            "rgb" | "color" => ParamType::Rgb,
            "spectrum" => ParamType::Spectrum,
            "blackbody" => ParamType::Blackbody,
            "bool" => ParamType::Bool,
            "string" => ParamType::String,
            "texture" => ParamType::Texture,
            _ => return None,
        })
    }

    /// How many numbers make one value (0: strings or bools).
    fn arity(self) -> usize {
        match self {
            ParamType::Integer | ParamType::Float | ParamType::Blackbody => 1,
            ParamType::Point2 | ParamType::Vector2 => 2,
            ParamType::Point3 | ParamType::Vector3 | ParamType::Normal | ParamType::Rgb => 3,
            ParamType::Spectrum => 2,
            ParamType::Bool | ParamType::String | ParamType::Texture => 0,
        }
    }
}

/// A parameter's values.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Values {
    Numbers(Vec<f64>),
    Strings(Vec<String>),
    Bools(Vec<bool>),
}

/// One parameter as declared.
#[derive(Debug)]
pub(super) struct Param {
    pub(super) ty: ParamType,
    pub(super) name: String,
    pub(super) values: Values,
    pub(super) line: usize,
    used: Cell<bool>,
}

/// A spectrum-valued parameter as given.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum SpectrumValue {
    Rgb([f64; 3]),
    /// A constant (a `float` where a spectrum is expected, such as `eta`).
    Constant(f64),
    Blackbody(f64),
    /// A named spectrum (`metal-Cu-eta`) or a file of samples.
    Named(String),
    /// (wavelength in nm, value) pairs.
    Samples(Vec<(f64, f64)>),
}

/// A statement's parameters.
#[derive(Debug, Default)]
pub(super) struct Params {
    list: Vec<Param>,
}

impl Params {
    /// Reads the pairs that follow, up to the first token that is not a quoted declaration.
    pub(super) fn read(tokens: &mut Tokens) -> Result<Params, Fail> {
        let mut list: Vec<Param> = Vec::new();
        while let Some((Token::Str(decl), line)) = tokens.peek().map_err(Fail::from)? {
            tokens.next().map_err(Fail::from)?;
            let mut words = decl.split_whitespace();
            let (Some(ty), Some(name), None) = (words.next(), words.next(), words.next()) else {
                return Err(Fail::at(
                    line,
                    format!("parameter declaration \"{decl}\": give it as \"TYPE NAME\""),
                ));
            };
            let ty = ParamType::named(ty).ok_or_else(|| {
                Fail::at(
                    line,
                    format!(
                        "parameter \"{decl}\": unknown parameter type `{ty}` (pbrt-v4 has \
                         integer, float, point2, vector2, point3, vector3, normal3, rgb, \
                         spectrum, blackbody, bool, string, texture)"
                    ),
                )
            })?;
            let raw = read_values(tokens, line, &decl)?;
            let values = typed(ty, raw, line, &decl)?;
            let name = name.to_string();
            // A parameter given twice: the later one counts (pbrt-v4 refuses; a warning
            // would be noise for files that override on purpose).
            list.retain(|p| p.name != name);
            list.push(Param {
                ty,
                name,
                values,
                line,
                used: Cell::new(false),
            });
        }
        Ok(Params { list })
    }

    /// The parameter `name`, marked as read.
    pub(super) fn get(&self, name: &str) -> Option<&Param> {
        let p = self.list.iter().find(|p| p.name == name)?;
        p.used.set(true);
        Some(p)
    }

    /// Marks every parameter as read (for what is skipped whole, warned once as a kind).
    pub(super) fn skip_all(&self) {
        for p in &self.list {
            p.used.set(true);
        }
    }

    /// The parameters no lookup asked for.
    pub(super) fn unread(&self) -> impl Iterator<Item = &Param> {
        self.list.iter().filter(|p| !p.used.get())
    }

    /// The numbers of `name` if it has type `ty` (an error names it if it has another).
    pub(super) fn numbers(&self, name: &str, ty: ParamType) -> Result<Option<&[f64]>, Fail> {
        let Some(p) = self.get(name) else {
            return Ok(None);
        };
        let same = p.ty == ty
            || (ty == ParamType::Float && p.ty == ParamType::Integer)
            || matches!(
                (ty, p.ty),
                (
                    ParamType::Point3 | ParamType::Vector3 | ParamType::Normal,
                    ParamType::Point3 | ParamType::Vector3 | ParamType::Normal
                ) | (
                    ParamType::Point2 | ParamType::Vector2,
                    ParamType::Point2 | ParamType::Vector2
                )
            );
        match (&p.values, same) {
            (Values::Numbers(v), true) => Ok(Some(v)),
            _ => Err(p.mismatch(&format!("{ty:?}").to_lowercase())),
        }
    }

    /// The single number of `name` (a float or integer), or `default`.
    pub(super) fn float(&self, name: &str, default: f64) -> Result<f64, Fail> {
        match self.numbers(name, ParamType::Float)? {
            None => Ok(default),
            Some(&[v]) => Ok(v),
            Some(_) => Err(self.get(name).expect("found above").one_value()),
        }
    }

    /// The single integer of `name`, or `default`.
    pub(super) fn int(&self, name: &str, default: i64) -> Result<i64, Fail> {
        let v = self.float(name, default as f64)?;
        if v.fract() != 0.0 || v.abs() > 1e15 {
            let p = self.get(name).expect("a value was read");
            return Err(p.mismatch("integer"));
        }
        Ok(v as i64)
    }

    /// The single bool of `name`, or `default`.
    pub(super) fn bool(&self, name: &str, default: bool) -> Result<bool, Fail> {
        let Some(p) = self.get(name) else {
            return Ok(default);
        };
        match &p.values {
            Values::Bools(b) if b.len() == 1 => Ok(b[0]),
            Values::Bools(_) => Err(p.one_value()),
            _ => Err(p.mismatch("bool")),
        }
    }

    /// The single string of `name` (a `string` or, for `texture`, a texture's name).
    pub(super) fn string(&self, name: &str, ty: ParamType) -> Result<Option<&str>, Fail> {
        let Some(p) = self.get(name) else {
            return Ok(None);
        };
        match &p.values {
            Values::Strings(s) if p.ty == ty && s.len() == 1 => Ok(Some(&s[0])),
            Values::Strings(_) if p.ty == ty => Err(p.one_value()),
            _ => Err(p.mismatch(&format!("{ty:?}").to_lowercase())),
        }
    }

    /// A spectrum-valued parameter (`rgb`, `blackbody`, `spectrum` or a constant `float`),
    /// or the name of the texture that drives it (`Err` for other types).
    pub(super) fn spectrum_or_texture(&self, name: &str) -> Result<Option<Spectral>, Fail> {
        let Some(p) = self.get(name) else {
            return Ok(None);
        };
        let value = match (&p.ty, &p.values) {
            (ParamType::Texture, Values::Strings(s)) if s.len() == 1 => {
                return Ok(Some(Spectral::Texture(s[0].clone())))
            }
            (ParamType::Rgb, Values::Numbers(v)) if v.len() == 3 => {
                SpectrumValue::Rgb([v[0], v[1], v[2]])
            }
            (ParamType::Float | ParamType::Integer, Values::Numbers(v)) if v.len() == 1 => {
                SpectrumValue::Constant(v[0])
            }
            (ParamType::Blackbody, Values::Numbers(v)) if v.len() == 1 => {
                SpectrumValue::Blackbody(v[0])
            }
            (ParamType::Spectrum, Values::Strings(s)) if s.len() == 1 => {
                SpectrumValue::Named(s[0].clone())
            }
            (ParamType::Spectrum, Values::Numbers(v)) => {
                SpectrumValue::Samples(v.chunks_exact(2).map(|c| (c[0], c[1])).collect())
            }
            (ParamType::Rgb | ParamType::Blackbody | ParamType::Float, _) => {
                return Err(p.one_value())
            }
            _ => return Err(p.mismatch("rgb, spectrum, blackbody, float or texture")),
        };
        Ok(Some(Spectral::Value(value)))
    }
}

/// A spectrum or a texture's name.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Spectral {
    Value(SpectrumValue),
    Texture(String),
}

impl Param {
    fn mismatch(&self, expected: &str) -> Fail {
        Fail::at(
            self.line,
            format!(
                "parameter \"{}\" is given as {:?}; it takes {expected}",
                self.name, self.ty
            )
            .to_lowercase(),
        )
    }

    fn one_value(&self) -> Fail {
        Fail::at(
            self.line,
            format!("parameter \"{}\" takes a single value", self.name),
        )
    }
}

/// A value as written, before its type says what it is.
enum Raw<'a> {
    Word(&'a str),
    Str(String),
}

/// One value or a bracketed array of them.
fn read_values<'a>(tokens: &mut Tokens<'a>, line: usize, decl: &str) -> Result<Vec<Raw<'a>>, Fail> {
    let missing = || Fail::at(line, format!("parameter \"{decl}\" has no value"));
    let mut out = Vec::new();
    match tokens.next().map_err(Fail::from)? {
        Some((Token::Word(w), _)) => out.push(Raw::Word(w)),
        Some((Token::Str(s), _)) => out.push(Raw::Str(s.into_owned())),
        Some((Token::Open, _)) => loop {
            match tokens.next().map_err(Fail::from)? {
                Some((Token::Close, _)) => break,
                Some((Token::Word(w), _)) => out.push(Raw::Word(w)),
                Some((Token::Str(s), _)) => out.push(Raw::Str(s.into_owned())),
                Some((Token::Open, l)) => {
                    return Err(Fail::at(
                        l,
                        format!("parameter \"{decl}\": `[` inside an array"),
                    ))
                }
                None => {
                    return Err(Fail::at(
                        line,
                        format!("parameter \"{decl}\": the array's `[` is never closed"),
                    ))
                }
            }
        },
        Some((Token::Close, l)) => {
            return Err(Fail::at(
                l,
                format!("parameter \"{decl}\": `]` without `[`"),
            ))
        }
        None => return Err(missing()),
    }
    Ok(out)
}

/// The values read as the declared type says.
fn typed(ty: ParamType, raw: Vec<Raw>, line: usize, decl: &str) -> Result<Values, Fail> {
    let bad = |what: &str| Fail::at(line, format!("parameter \"{decl}\": {what}"));
    let values = match ty {
        ParamType::Bool => Values::Bools(
            raw.iter()
                .map(|r| match r {
                    Raw::Word("true") => Ok(true),
                    Raw::Word("false") => Ok(false),
                    Raw::Str(s) if s == "true" => Ok(true),
                    Raw::Str(s) if s == "false" => Ok(false),
                    _ => Err(bad("a bool is true or false")),
                })
                .collect::<Result<_, _>>()?,
        ),
        ParamType::String | ParamType::Texture => Values::Strings(
            raw.into_iter()
                .map(|r| match r {
                    Raw::Str(s) => Ok(s),
                    Raw::Word(w) => Err(bad(&format!(
                        "`{}` is not a quoted string",
                        super::super::text::shown(w)
                    ))),
                })
                .collect::<Result<_, _>>()?,
        ),
        ParamType::Spectrum if matches!(raw.first(), Some(Raw::Str(_))) => {
            return typed(ParamType::String, raw, line, decl);
        }
        _ => {
            let numbers: Vec<f64> = raw
                .iter()
                .map(|r| match r {
                    Raw::Word(w) => {
                        w.parse::<f64>()
                            .ok()
                            .filter(|v| v.is_finite())
                            .ok_or_else(|| {
                                bad(&format!(
                                    "`{}` is not a finite number",
                                    super::super::text::shown(w)
                                ))
                            })
                    }
                    Raw::Str(_) => Err(bad("a number was expected, not a string")),
                })
                .collect::<Result<_, _>>()?;
            let arity = ty.arity();
            if numbers.is_empty() || !numbers.len().is_multiple_of(arity) {
                return Err(bad(&format!(
                    "{} numbers; it takes a multiple of {arity}",
                    numbers.len()
                )));
            }
            if ty == ParamType::Integer && numbers.iter().any(|v| v.fract() != 0.0) {
                return Err(bad("an integer parameter takes whole numbers"));
            }
            Values::Numbers(numbers)
        }
    };
    Ok(values)
}
