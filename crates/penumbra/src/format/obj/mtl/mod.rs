//! MTL material libraries: the colours, scalars and texture maps of [`MeshMaterial`].
//!
//! Keywords are read in any case (`Kd`, `kd`, `MAP_KD`), as real files write them:
//! - `newmtl name` starts a material;
//! - `Kd`, `Ks`, `Ke`, `Tf`: `r g b`, or one grey value; the `spectral` and `xyz` forms are
//!   warned about and ignored, as are negative components;
//! - `Ns`, `Pr`, `Pm`: one value, a negative one warned about and ignored; `Ni` likewise, and
//!   it must be positive;
//! - `d [-halo] factor` and `Tr factor` (opacity 1 - `Tr`; up to three values, the first
//!   read, as some exporters write `Tr 0 0`): the later of the two counts;
//!   values outside [0, 1] are clamped with a warning, `-halo` is warned about and read as
//!   plain `d`;
//! - `illum n` with n from 0 to 10 (others warned about and ignored);
//! - the maps `map_Kd`, `map_Ks`, `map_Ns`, `map_Ke`, `map_d`, `bump` (or `map_Bump`), `norm`,
//!   `map_Pr`, `map_Pm`, with their options ([`maps`]) and the rest of the line as the file
//!   name, looked up relative to the MTL file's folder ([`resolve`]). A file that is not
//!   found is a warning, and the map is left out.
//!
//! Everything else (`Ka`, `map_Ka`, `refl`, `disp`, `Pc`, unknown keywords) is ignored
//! without a word: MTL files carry much that a renderer may not use. A statement of a
//! material before any `newmtl` is warned about and ignored.

mod maps;
mod resolve;
#[cfg(test)]
mod tests;

use super::statement::{collect, statements, tokens, Statement};
use crate::error::Result;
use crate::format::mesh::MeshMaterial;
use crate::format::Warning;
use crate::math::Vec3;
use maps::{split_token, MapReader, MapSlot};
use std::path::Path;

/// Parses MTL text held in memory; `file` names it in messages and warnings. Texture files
/// cannot be looked up without the file's folder: each map is warned about and left out (see
/// [`parse_mtl_in`]).
pub fn parse_mtl(file: &str, text: &str, warnings: &mut Vec<Warning>) -> Result<Vec<MeshMaterial>> {
    parse(file, text, None, warnings)
}

/// Parses the text of the MTL file `file` in the folder `dir`, where its texture files are
/// looked up.
pub fn parse_mtl_in(
    file: &str,
    text: &str,
    dir: &Path,
    warnings: &mut Vec<Warning>,
) -> Result<Vec<MeshMaterial>> {
    parse(file, text, Some(dir), warnings)
}

fn parse(
    file: &str,
    text: &str,
    dir: Option<&Path>,
    warnings: &mut Vec<Warning>,
) -> Result<Vec<MeshMaterial>> {
    let mut p = MtlParser {
        file,
        materials: Vec::new(),
        log: WarningLog {
            out: warnings,
            kept: 0,
            suppressed: 0,
        },
        maps: MapReader::new(file, dir),
    };
    let mut last = 1;
    statements(text, |line, stmt| {
        last = line;
        p.statement(line, stmt)
    })?;
    if p.log.suppressed > 0 {
        let message = format!("{} more warnings not listed", p.log.suppressed);
        p.log.out.push(Warning {
            file: file.to_string(),
            line: last,
            message,
        });
    }
    Ok(p.materials)
}

/// What a keyword sets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Keyword {
    NewMtl,
    Diffuse,
    Specular,
    Emission,
    TransmissionFilter,
    Shininess,
    Ior,
    Roughness,
    Metallic,
    Dissolve,
    Transparency,
    Illum,
    Map(MapSlot),
}

/// The keywords read, matched ignoring case (`map_Bump` covers `map_bump`).
const KEYWORDS: [(&str, Keyword); 22] = [
    ("newmtl", Keyword::NewMtl),
    ("Kd", Keyword::Diffuse),
    ("Ks", Keyword::Specular),
    ("Ke", Keyword::Emission),
    ("Tf", Keyword::TransmissionFilter),
    ("Ns", Keyword::Shininess),
    ("Ni", Keyword::Ior),
    ("Pr", Keyword::Roughness),
    ("Pm", Keyword::Metallic),
    ("d", Keyword::Dissolve),
    ("Tr", Keyword::Transparency),
    ("illum", Keyword::Illum),
    ("map_Kd", Keyword::Map(MapSlot::Diffuse)),
    ("map_Ks", Keyword::Map(MapSlot::Specular)),
    ("map_Ns", Keyword::Map(MapSlot::Shininess)),
    ("map_Ke", Keyword::Map(MapSlot::Emission)),
    ("map_d", Keyword::Map(MapSlot::Alpha)),
    ("bump", Keyword::Map(MapSlot::Bump)),
    ("map_Bump", Keyword::Map(MapSlot::Bump)),
    ("norm", Keyword::Map(MapSlot::Normal)),
    ("map_Pr", Keyword::Map(MapSlot::Roughness)),
    ("map_Pm", Keyword::Map(MapSlot::Metallic)),
];

impl Keyword {
    fn find(kw: &str) -> Option<Keyword> {
        let found = KEYWORDS.iter().find(|(k, _)| k.eq_ignore_ascii_case(kw));
        found.map(|&(_, k)| k)
    }
}

/// Warnings of one file, up to [`crate::format::MAX_WARNINGS`]; the rest are counted.
struct WarningLog<'w> {
    out: &'w mut Vec<Warning>,
    kept: usize,
    suppressed: usize,
}

impl WarningLog<'_> {
    fn push(&mut self, w: Warning) {
        if self.kept < crate::format::MAX_WARNINGS {
            self.kept += 1;
            self.out.push(w);
        } else {
            self.suppressed += 1;
        }
    }
}

/// State while reading one MTL file.
struct MtlParser<'a> {
    file: &'a str,
    materials: Vec<MeshMaterial>,
    log: WarningLog<'a>,
    maps: MapReader<'a>,
}

impl MtlParser<'_> {
    fn statement(&mut self, line: usize, stmt: &str) -> Result<()> {
        let Some((kw, rest)) = split_token(stmt) else {
            return Ok(());
        };
        let Some(keyword) = Keyword::find(kw) else {
            return Ok(());
        };
        let st = Statement {
            file: self.file,
            line,
            kw,
        };
        if keyword == Keyword::NewMtl {
            self.materials.push(MeshMaterial {
                name: st.name(tokens(rest))?,
                ..Default::default()
            });
            return Ok(());
        }
        let log = &mut self.log;
        let Some(m) = self.materials.last_mut() else {
            log.push(st.warning(format!("`{kw}` before any `newmtl` ignored")));
            return Ok(());
        };
        match keyword {
            Keyword::NewMtl => {} // Read above: it needs no current material.
            Keyword::Diffuse => m.diffuse = colour(&st, rest, log)?.or(m.diffuse),
            Keyword::Specular => m.specular = colour(&st, rest, log)?.or(m.specular),
            Keyword::Emission => m.emission = colour(&st, rest, log)?.or(m.emission),
            Keyword::TransmissionFilter => {
                m.transmission_filter = colour(&st, rest, log)?.or(m.transmission_filter)
            }
            Keyword::Shininess => {
                m.shininess = non_negative(&st, rest, "exponent", log)?.or(m.shininess)
            }
            Keyword::Roughness => {
                m.roughness = non_negative(&st, rest, "roughness", log)?.or(m.roughness)
            }
            Keyword::Metallic => {
                m.metallic = non_negative(&st, rest, "metallic", log)?.or(m.metallic)
            }
            Keyword::Ior => {
                let n = value(&st, rest, "index of refraction")?;
                if n > 0.0 {
                    m.ior = Some(n);
                } else {
                    let msg = format!("index of refraction `{kw} {n}` is not positive; ignored");
                    log.push(st.warning(msg));
                }
            }
            Keyword::Dissolve => {
                let mut rest = rest;
                if let Some((halo, after)) = split_token(rest) {
                    if halo.eq_ignore_ascii_case("-halo") {
                        let msg = format!("`{kw} -halo` not supported; read as plain `{kw}`");
                        log.push(st.warning(msg));
                        rest = after;
                    }
                }
                m.dissolve = Some(unit(&st, rest, 1, log)?);
            }
            // Some exporters write `Tr 0 0` (the teapot of the McGuire archive): up to three
            // values are accepted, the first read.
            Keyword::Transparency => m.dissolve = Some(1.0 - unit(&st, rest, 3, log)?),
            Keyword::Illum => {
                let n = value(&st, rest, "illumination model")?;
                if n.fract() == 0.0 && (0.0..=10.0).contains(&n) {
                    m.illum = Some(n as u32);
                } else {
                    let msg = format!("`{kw} {n}` is not an illumination model (0 to 10); ignored");
                    log.push(st.warning(msg));
                }
            }
            Keyword::Map(slot) => self.maps.read(&st, slot, rest, m, log)?,
        }
        Ok(())
    }
}

/// The one argument of a scalar statement; `usage` names it.
fn value(st: &Statement, rest: &str, usage: &str) -> Result<f32> {
    first_value(st, rest, 1, usage)
}

/// The first of 1 to `max` numbers.
fn first_value(st: &Statement, rest: &str, max: usize, usage: &str) -> Result<f32> {
    let mut args = [""; 3];
    let n = collect(tokens(rest), &mut args);
    st.expect_count(n, 1, max, usage)?;
    for (i, a) in args[..n.min(3)].iter().enumerate().skip(1) {
        st.number(a, i)?;
    }
    st.number(args[0], 0)
}

/// A value that must not be negative: `None` (warned about) when it is.
fn non_negative(
    st: &Statement,
    rest: &str,
    what: &str,
    log: &mut WarningLog,
) -> Result<Option<f32>> {
    let v = value(st, rest, what)?;
    if v < 0.0 {
        log.push(st.warning(format!("negative {what} `{} {v}` ignored", st.kw)));
        return Ok(None);
    }
    Ok(Some(v))
}

/// A value in [0, 1] (the first of up to `max`), clamped there with a warning.
fn unit(st: &Statement, rest: &str, max: usize, log: &mut WarningLog) -> Result<f32> {
    let v = first_value(st, rest, max, "factor")?;
    let clamped = v.clamp(0.0, 1.0);
    if clamped != v {
        let msg = format!("`{} {v}` is outside [0, 1]; clamped to {clamped}", st.kw);
        log.push(st.warning(msg));
    }
    Ok(clamped)
}

/// A colour statement: `r g b` or one grey value; `None` (warned about) for the spectral and
/// CIE XYZ forms and for negative components.
fn colour(st: &Statement, rest: &str, log: &mut WarningLog) -> Result<Option<Vec3>> {
    let kw = st.kw;
    let mut args = [""; 3];
    let n = collect(tokens(rest), &mut args);
    if ["spectral", "xyz"]
        .iter()
        .any(|f| f.eq_ignore_ascii_case(args[0]))
    {
        let msg = format!("`{kw} {}` colours not supported; ignored", args[0]);
        log.push(st.warning(msg));
        return Ok(None);
    }
    if n != 1 {
        st.expect_count(n, 3, 3, "r g b, or one grey value")?;
    }
    let r = st.number(args[0], 0)?;
    let c = if n == 1 {
        Vec3::splat(r)
    } else {
        Vec3::new(r, st.number(args[1], 1)?, st.number(args[2], 2)?)
    };
    if c.min_element() < 0.0 {
        log.push(st.warning(format!("`{kw}` with a negative component ignored")));
        return Ok(None);
    }
    Ok(Some(c))
}
