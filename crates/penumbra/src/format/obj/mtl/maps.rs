//! The texture map statements of MTL: which [`MeshMaps`] slot each keyword fills, the options
//! written before the file name (`-bm`, `-s`, `-o`, `-clamp` read; the other options of the
//! MTL specification skipped with their arguments, one warning each per file), and the
//! [`MapRef`] of a file that was found.

use super::super::statement::Statement;
use super::resolve::TextureLookup;
use super::WarningLog;
use crate::error::Result;
use crate::format::mesh::{MapRef, MeshMaps, MeshMaterial};
use crate::format::text::shown;
use std::path::Path;

/// Reads the map statements of one MTL file.
pub(super) struct MapReader<'a> {
    file: &'a str,
    /// `None` for text parsed from memory: no folder to look textures up in.
    lookup: Option<TextureLookup<'a>>,
    /// Options already warned about as skipped.
    skipped_options: Vec<&'static str>,
}

impl<'a> MapReader<'a> {
    /// For the MTL file `file` in `dir` (`None`: parsed from memory).
    pub(super) fn new(file: &'a str, dir: Option<&'a Path>) -> Self {
        MapReader {
            file,
            lookup: dir.map(TextureLookup::new),
            skipped_options: Vec::new(),
        }
    }

    /// Reads the statement `st` (`rest` after its keyword) into `slot` of `m`, where its
    /// file is found; warns otherwise.
    pub(super) fn read(
        &mut self,
        st: &Statement,
        slot: MapSlot,
        rest: &str,
        m: &mut MeshMaterial,
        log: &mut WarningLog,
    ) -> Result<()> {
        let map = read(st, rest)?;
        for option in map.skipped_options() {
            if !self.skipped_options.contains(&option) {
                self.skipped_options.push(option);
                let msg =
                    format!("texture option `{option}` not supported; skipped (reported once)");
                log.push(st.warning(msg));
            }
        }
        if map.bump_multiplier.is_some() && slot != MapSlot::Bump {
            let msg = format!("`-bm` applies to bump maps only; ignored for `{}`", st.kw);
            log.push(st.warning(msg));
        }
        let name = shown(map.name);
        let Some(lookup) = &mut self.lookup else {
            let msg = format!(
                "texture `{name}` not looked up (MTL parsed from memory); {}",
                slot.without()
            );
            log.push(st.warning(msg));
            return Ok(());
        };
        match lookup.find(map.name) {
            Ok(path) => {
                let bump = slot == MapSlot::Bump;
                *slot.of(&mut m.maps) = Some(MapRef {
                    path,
                    scale: map.scale,
                    offset: map.offset,
                    clamp: map.clamp,
                    bump_multiplier: map.bump_multiplier.filter(|_| bump).unwrap_or(1.0),
                    file: self.file.to_string(),
                    line: st.line,
                });
            }
            Err(tried) => {
                let msg = format!(
                    "texture `{name}` not found (tried {}, also ignoring case); {}",
                    tried.display(),
                    slot.without()
                );
                log.push(st.warning(msg));
            }
        }
        Ok(())
    }
}

/// The map a keyword fills.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum MapSlot {
    Diffuse,
    Specular,
    Shininess,
    Emission,
    Alpha,
    Bump,
    Normal,
    Roughness,
    Metallic,
}

impl MapSlot {
    /// The field of `maps` this slot names.
    pub(super) fn of(self, maps: &mut MeshMaps) -> &mut Option<MapRef> {
        match self {
            MapSlot::Diffuse => &mut maps.diffuse,
            MapSlot::Specular => &mut maps.specular,
            MapSlot::Shininess => &mut maps.shininess,
            MapSlot::Emission => &mut maps.emission,
            MapSlot::Alpha => &mut maps.alpha,
            MapSlot::Bump => &mut maps.bump,
            MapSlot::Normal => &mut maps.normal,
            MapSlot::Roughness => &mut maps.roughness,
            MapSlot::Metallic => &mut maps.metallic,
        }
    }

    /// What shading does without the map, for the warning that says it is missing.
    pub(super) fn without(self) -> &'static str {
        match self {
            MapSlot::Diffuse | MapSlot::Specular | MapSlot::Emission => {
                "the material's constant colour is used"
            }
            MapSlot::Shininess | MapSlot::Alpha | MapSlot::Roughness | MapSlot::Metallic => {
                "the material's constant value is used"
            }
            MapSlot::Bump | MapSlot::Normal => "the surface is shaded without it",
        }
    }
}

/// A map statement as written: the file name and the options read.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct MapStatement<'t> {
    /// The rest of the line after the options, trimmed (names may contain spaces).
    pub(super) name: &'t str,
    pub(super) scale: [f32; 2],
    pub(super) offset: [f32; 2],
    pub(super) clamp: bool,
    /// `-bm`, where given.
    pub(super) bump_multiplier: Option<f32>,
    /// Bit `i` set: option `OPTIONS[i]` was skipped.
    skipped: u16,
}

impl MapStatement<'_> {
    /// The options skipped (known, but not used by penumbra), in the order of `OPTIONS`.
    pub(super) fn skipped_options(&self) -> impl Iterator<Item = &'static str> + '_ {
        let options = OPTIONS.iter().enumerate();
        options
            .filter(|(i, _)| self.skipped >> i & 1 == 1)
            .map(|(_, o)| o.0)
    }
}

/// What an option does with its values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Action {
    BumpMultiplier,
    Scale,
    Offset,
    Clamp,
    /// Known to the MTL specification, not used by penumbra.
    Skip,
}

/// The options of the MTL specification: name, action, and the least and most values. The
/// values past the least are optional numbers, taken while they parse as numbers.
const OPTIONS: [(&str, Action, usize, usize); 13] = [
    ("-bm", Action::BumpMultiplier, 1, 1),
    ("-s", Action::Scale, 1, 3),
    ("-o", Action::Offset, 1, 3),
    ("-clamp", Action::Clamp, 1, 1),
    ("-blendu", Action::Skip, 1, 1),
    ("-blendv", Action::Skip, 1, 1),
    ("-boost", Action::Skip, 1, 1),
    ("-mm", Action::Skip, 2, 2),
    ("-t", Action::Skip, 1, 3),
    ("-texres", Action::Skip, 1, 1),
    ("-imfchan", Action::Skip, 1, 1),
    ("-type", Action::Skip, 1, 1),
    ("-cc", Action::Skip, 1, 1),
];

/// The first token of `s` and the text after it; `None` at the end or at a comment (a token
/// starting with `#`, as for the other statements).
pub(super) fn split_token(s: &str) -> Option<(&str, &str)> {
    let s = s.trim_start_matches(|c: char| c.is_ascii_whitespace());
    if s.is_empty() || s.starts_with('#') {
        return None;
    }
    let end = s.find(|c: char| c.is_ascii_whitespace()).unwrap_or(s.len());
    Some((&s[..end], &s[end..]))
}

/// `rest` up to a comment, trimmed: the file name that ends a map statement.
fn file_name(rest: &str) -> &str {
    let mut end = rest.len();
    let mut previous_is_space = true;
    for (i, c) in rest.char_indices() {
        if c == '#' && previous_is_space {
            end = i;
            break;
        }
        previous_is_space = c.is_ascii_whitespace();
    }
    rest[..end].trim_matches(|c: char| c.is_ascii_whitespace())
}

/// Reads the options and file name of a map statement; `rest` is the text after the keyword.
pub(super) fn read<'t>(st: &Statement, mut rest: &'t str) -> Result<MapStatement<'t>> {
    let mut map = MapStatement {
        name: "",
        scale: [1.0; 2],
        offset: [0.0; 2],
        clamp: false,
        bump_multiplier: None,
        skipped: 0,
    };
    while let Some((token, after)) = split_token(rest) {
        let Some(k) = OPTIONS.iter().position(|o| o.0.eq_ignore_ascii_case(token)) else {
            // Not an option: the file name starts here (names may begin with `-`).
            break;
        };
        let (option, action, min, max) = OPTIONS[k];
        rest = after;
        let mut values = [0f32; 3];
        let mut n = 0;
        while n < max {
            let Some((arg, after)) = split_token(rest) else {
                break;
            };
            if n >= min {
                // Optional values: numbers only, and never the last token (the file name).
                if arg.parse::<f32>().is_err() || split_token(after).is_none() {
                    break;
                }
            }
            if action == Action::Clamp {
                map.clamp = on_off(st, option, arg)?;
            } else if action != Action::Skip {
                values[n] = option_number(st, option, arg)?;
            }
            rest = after;
            n += 1;
        }
        if n < min {
            let s = if min == 1 { "" } else { "s" };
            return Err(st.error(format!(
                "option `{option}` expects {min} value{s} before the file name"
            )));
        }
        match action {
            Action::BumpMultiplier => map.bump_multiplier = Some(values[0]),
            // The specification's defaults for the values left out: 1 for a scale, 0 for
            // an offset.
            Action::Scale => map.scale = [values[0], if n > 1 { values[1] } else { 1.0 }],
            Action::Offset => map.offset = [values[0], values[1]],
            Action::Clamp => {}
            Action::Skip => map.skipped |= 1 << k,
        }
    }
    map.name = file_name(rest);
    if map.name.is_empty() {
        return Err(st.error("expected a file name after the options".into()));
    }
    Ok(map)
}

fn on_off(st: &Statement, option: &str, arg: &str) -> Result<bool> {
    if arg.eq_ignore_ascii_case("on") {
        Ok(true)
    } else if arg.eq_ignore_ascii_case("off") {
        Ok(false)
    } else {
        Err(st.error(format!(
            "option `{option}` expects on or off, got `{}`",
            shown(arg)
        )))
    }
}

fn option_number(st: &Statement, option: &str, arg: &str) -> Result<f32> {
    match arg.parse::<f32>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(st.error(format!(
            "option `{option}` value `{}` is not a finite number",
            shown(arg)
        ))),
    }
}
