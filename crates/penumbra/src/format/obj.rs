//! Wavefront OBJ meshes (polygonal subset) and their MTL material libraries.
//!
//! Read: `v x y z [w]` (also `v x y z r g b`, colour ignored; `w` is a curve weight and does
//! not divide), `vn x y z`, `vt u [v [w]]` (counted, so face indices can be checked), `f` with
//! corners `v`, `v/vt`, `v//vn` or `v/vt/vn`, negative indices counting back from the last
//! declared element, polygons of any size >= 3 (fan-triangulated, see [`super::mesh`]),
//! `usemtl`, and `mtllib` (paths relative to the OBJ file; an unreadable library is a warning).
//! Ignored: `o`, `g`, `s`, `l` and `p` (the last two with one warning each, as their geometry
//! is dropped), and any other keyword with one warning per keyword. Syntax: `#` comments (a
//! token starting with `#` ends the line), blank lines, CRLF, tabs, and a trailing `\` that
//! continues a line. Shading normals are used for a face only when all its corners have one.
//!
//! MTL: `newmtl`, `Kd`, `Ks`, `Ke` (`r g b`, or one value for grey), `Ns`; the rest ignored.
//!
//! Errors name `file:line: keyword:` and say what was expected. Parsing borrows tokens from
//! the file text, so there is no heap allocation per line.

use super::mesh::{parse_error, read_file, MeshData, MeshMaterial, NO_NORMAL};
use super::text::shown;
use super::Warning;
use crate::error::{Error, Result};
use crate::math::Vec3;
use std::collections::HashMap;
use std::path::Path;

/// Reads an OBJ file and the MTL libraries it names.
pub fn load(path: &Path) -> Result<MeshData> {
    let bytes = read_file(path)?;
    let text = decode(&bytes);
    parse(&path.display().to_string(), &text, path.parent())
}

/// The text of a file: stray Latin-1 bytes in comments or names must not make a mesh
/// unreadable, so invalid UTF-8 is replaced; valid UTF-8 (the usual case) is borrowed.
fn decode(bytes: &[u8]) -> std::borrow::Cow<'_, str> {
    // `from_utf8` first: it validates faster than the lossy decoder.
    match std::str::from_utf8(bytes) {
        Ok(text) => text.into(),
        Err(_) => String::from_utf8_lossy(bytes),
    }
}

/// Parses OBJ text; `file` names it in messages. `mtl_dir` is where `mtllib` paths are looked
/// up; with `None` libraries are not read (a warning says so).
pub fn parse(file: &str, text: &str, mtl_dir: Option<&Path>) -> Result<MeshData> {
    let mut p = Parser {
        file,
        mtl_dir,
        ..Default::default()
    };
    statements(text, |line, stmt| p.statement(line, stmt))?;
    // Binary data read as OBJ has an "unknown keyword" on every line and no vertex at all.
    if p.mesh.positions.is_empty() && p.first_unknown.is_some() {
        let (line, kw) = p.first_unknown.take().unwrap_or_default();
        return Err(parse_error(
            file,
            line,
            "(file)",
            format!(
                "not an OBJ file: no vertex (`v`) statement, and unknown keywords such as `{kw}`"
            ),
        ));
    }
    Ok(p.finish())
}

/// Parses MTL text; `file` names it in messages and warnings.
pub fn parse_mtl(file: &str, text: &str, warnings: &mut Vec<Warning>) -> Result<Vec<MeshMaterial>> {
    let mut materials: Vec<MeshMaterial> = Vec::new();
    let (mut kept, mut suppressed, mut last) = (0, 0, 1);
    let mut warn = |w: Warning| {
        if kept < super::MAX_WARNINGS {
            kept += 1;
            warnings.push(w);
        } else {
            suppressed += 1;
        }
    };
    statements(text, |line, stmt| {
        last = line;
        let mut tokens = tokens(stmt);
        let Some(kw) = tokens.next() else {
            return Ok(());
        };
        let st = Statement { file, line, kw };
        if kw == "newmtl" {
            materials.push(MeshMaterial {
                name: st.name(tokens)?,
                ..Default::default()
            });
            return Ok(());
        }
        if !matches!(kw, "Kd" | "Ks" | "Ke" | "Ns") {
            return Ok(());
        }
        let Some(m) = materials.last_mut() else {
            warn(st.warning(format!("`{kw}` before any `newmtl` ignored")));
            return Ok(());
        };
        let mut args = [""; 3];
        let n = collect(tokens, &mut args);
        if kw == "Ns" {
            st.expect_count(n, 1, 1, "exponent")?;
            let s = st.number(args[0], 0)?;
            if s < 0.0 {
                warn(st.warning(format!("negative exponent `Ns {s}` ignored")));
            } else {
                m.shininess = Some(s);
            }
            return Ok(());
        }
        if matches!(args[0], "spectral" | "xyz") {
            warn(st.warning(format!("`{kw} {}` colours not supported; ignored", args[0])));
            return Ok(());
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
            warn(st.warning(format!("`{kw}` with a negative component ignored")));
            return Ok(());
        }
        let slot = match kw {
            "Kd" => &mut m.diffuse,
            "Ks" => &mut m.specular,
            _ => &mut m.emission,
        };
        *slot = Some(c);
        Ok(())
    })?;
    if suppressed > 0 {
        warnings.push(Warning {
            file: file.to_string(),
            line: last,
            message: format!("{suppressed} more warnings not listed"),
        });
    }
    Ok(materials)
}

/// Calls `f(line, statement)` for each logical line: physical lines (ended by `\n`, `\r\n` or a
/// lone `\r`) joined where one ends in `\`, without line terminators; `line` is the 1-based
/// number of the first physical line. A leading byte-order mark is skipped.
fn statements(text: &str, mut f: impl FnMut(usize, &str) -> Result<()>) -> Result<()> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = super::text::lines(text);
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
fn tokens(stmt: &str) -> impl Iterator<Item = &str> {
    stmt.split_ascii_whitespace()
        .take_while(|t| !t.starts_with('#'))
}

/// Fills `out` with the first tokens and returns how many there were in all.
fn collect<'t, const N: usize>(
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
fn split_slash(s: &str) -> (&str, Option<&str>) {
    match s.bytes().position(|b| b == b'/') {
        Some(i) => (&s[..i], Some(&s[i + 1..])),
        None => (s, None),
    }
}

/// A decimal integer; faster than `str::parse` for the short indices of face corners.
#[inline]
fn parse_int(s: &str) -> Option<i64> {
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
struct Statement<'a> {
    file: &'a str,
    line: usize,
    kw: &'a str,
}

impl Statement<'_> {
    fn error(&self, message: String) -> Error {
        parse_error(self.file, self.line, &shown(self.kw), message)
    }

    fn warning(&self, message: String) -> Warning {
        Warning {
            file: self.file.to_string(),
            line: self.line,
            message,
        }
    }

    /// Checks `min <= n <= max`; `usage` names the arguments.
    fn expect_count(&self, n: usize, min: usize, max: usize, usage: &str) -> Result<()> {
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
    fn number(&self, tok: &str, i: usize) -> Result<f32> {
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
    fn vec3(&self, a: &[&str; 3]) -> Result<Vec3> {
        Ok(Vec3::new(
            self.number(a[0], 0)?,
            self.number(a[1], 1)?,
            self.number(a[2], 2)?,
        ))
    }

    /// The rest of the statement as a name (names with spaces are joined by one space).
    fn name<'t>(&self, mut tokens: impl Iterator<Item = &'t str>) -> Result<String> {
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
    fn index(&self, tok: &str, corner: &str, what: [&str; 2], count: usize) -> Result<u32> {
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

/// State while reading one OBJ file.
#[derive(Default)]
struct Parser<'a> {
    file: &'a str,
    mtl_dir: Option<&'a Path>,
    mesh: MeshData,
    /// `vt` lines so far: texture coordinates are not kept, only their indices checked.
    texcoords: usize,
    /// Corners of the current face: position and normal index (`NO_NORMAL` when absent).
    corners: Vec<(u32, u32)>,
    material_ids: HashMap<String, u32>,
    material_defined: Vec<bool>,
    /// Line of the first `usemtl` naming each material (0: never used).
    material_first_use: Vec<usize>,
    current_material: Option<u32>,
    /// Some `mtllib` could not be read (already warned: undefined materials are expected).
    mtl_failed: bool,
    /// Triangles without normals in a file where other triangles have them.
    faces_without_normals: usize,
    /// Line of the first face without normals (0: none yet).
    first_plain_face: usize,
    /// Keywords already warned about (at most [`MAX_UNKNOWN_KEYWORDS`]).
    warned: std::collections::HashSet<String>,
    /// Unknown keywords past that many, not reported one by one.
    unlisted_keywords: usize,
    /// The line of the last statement.
    last_line: usize,
    /// `mtllib` names already read.
    mtl_seen: std::collections::HashSet<String>,
    /// The first unknown keyword (other than `l` and `p`) and its line.
    first_unknown: Option<(usize, String)>,
}

/// Distinct unknown keywords reported by name; the rest are counted in one warning (a
/// binary file read as OBJ has a new "keyword" on almost every line).
const MAX_UNKNOWN_KEYWORDS: usize = 100;

impl Parser<'_> {
    fn statement(&mut self, line: usize, stmt: &str) -> Result<()> {
        let mut tokens = tokens(stmt);
        let Some(kw) = tokens.next() else {
            return Ok(());
        };
        let st = Statement {
            file: self.file,
            line,
            kw,
        };
        self.last_line = line;
        match kw {
            "v" => {
                let mut a = [""; 3];
                let n = collect(tokens, &mut a);
                if !matches!(n, 3 | 4 | 6) {
                    st.expect_count(n, 3, 4, "x y z [w]")?;
                }
                if self.mesh.positions.len() >= u32::MAX as usize {
                    return Err(st.error("too many vertices for 32-bit indices".into()));
                }
                self.mesh.positions.push(st.vec3(&a)?);
            }
            "vn" => {
                let mut a = [""; 3];
                let n = collect(tokens, &mut a);
                st.expect_count(n, 3, 3, "x y z")?;
                self.mesh.normals.push(st.vec3(&a)?);
            }
            "vt" => {
                let mut a = [""; 3];
                let n = collect(tokens, &mut a);
                st.expect_count(n, 1, 3, "u [v [w]]")?;
                for (i, t) in a[..n].iter().enumerate() {
                    st.number(t, i)?;
                }
                self.texcoords += 1;
            }
            "f" => self.face(&st, tokens)?,
            "usemtl" => {
                let name = st.name(tokens)?;
                self.use_material(name, line);
            }
            "mtllib" => {
                let mut any = false;
                for name in tokens {
                    any = true;
                    self.read_mtl(&st, name);
                }
                if !any {
                    return Err(st.error("expected at least 1 argument (file name), got 0".into()));
                }
            }
            "o" | "g" | "s" => {}
            _ => {
                if self.first_unknown.is_none() && !matches!(kw, "l" | "p") {
                    self.first_unknown = Some((line, shown(kw).into_owned()));
                }
                if self.warned.len() >= MAX_UNKNOWN_KEYWORDS {
                    self.unlisted_keywords += !self.warned.contains(kw) as usize;
                } else if self.warned.insert(kw.to_string()) {
                    let message = match kw {
                        "l" => "`l` (polyline) statements ignored: not surfaces".to_string(),
                        "p" => "`p` (point) statements ignored: not surfaces".to_string(),
                        _ => format!("unknown keyword `{}` ignored (reported once)", shown(kw)),
                    };
                    self.mesh.warnings.push(st.warning(message));
                }
            }
        }
        Ok(())
    }

    fn face<'t>(&mut self, st: &Statement, tokens: impl Iterator<Item = &'t str>) -> Result<()> {
        self.corners.clear();
        let (np, nn) = (self.mesh.positions.len(), self.mesh.normals.len());
        for corner in tokens {
            // By hand: `split('/')` was a fifth of the load time of large files.
            let (v, rest) = split_slash(corner);
            let (vt, vn) = split_slash(rest.unwrap_or(""));
            let vn = vn.unwrap_or("");
            if vn.contains('/') {
                return Err(st.error(format!(
                    "corner `{}` has more than 3 parts (expected v, v/vt, v//vn or v/vt/vn)",
                    shown(corner)
                )));
            }
            let v = st.index(v, corner, ["vertex", "vertices"], np)?;
            if !vt.is_empty() {
                st.index(
                    vt,
                    corner,
                    ["texture coordinate", "texture coordinates"],
                    self.texcoords,
                )?;
            }
            let n = if vn.is_empty() {
                NO_NORMAL
            } else {
                st.index(vn, corner, ["normal", "normals"], nn)?
            };
            self.corners.push((v, n));
        }
        if self.corners.len() < 3 {
            return Err(st.error(format!(
                "expected at least 3 vertices, got {}",
                self.corners.len()
            )));
        }
        let with_normals = self.corners.iter().all(|c| c.1 != NO_NORMAL);
        if !with_normals && self.first_plain_face == 0 {
            self.first_plain_face = st.line;
        }
        let tris = self.corners.len() - 2;
        let m = &mut self.mesh;
        if with_normals && m.triangle_normals.is_empty() {
            // First face with normals: earlier triangles had none.
            self.faces_without_normals = m.triangles.len();
            m.triangle_normals.resize(m.triangles.len(), [NO_NORMAL; 3]);
        }
        let c = &self.corners;
        for i in 1..=tris {
            m.triangles.push([c[0].0, c[i].0, c[i + 1].0]);
        }
        if !m.triangle_normals.is_empty() {
            for i in 1..=tris {
                m.triangle_normals.push(if with_normals {
                    [c[0].1, c[i].1, c[i + 1].1]
                } else {
                    [NO_NORMAL; 3]
                });
            }
            if !with_normals {
                self.faces_without_normals += tris;
            }
        }
        if let Some(id) = self.current_material {
            m.triangle_material
                .resize(m.triangle_material.len() + tris, id);
        }
        Ok(())
    }

    /// The id of a material name, adding an (as yet undefined) entry for a new one.
    fn material_id(&mut self, name: String) -> u32 {
        if let Some(&id) = self.material_ids.get(&name) {
            return id;
        }
        let id = self.mesh.materials.len() as u32;
        self.mesh.materials.push(MeshMaterial {
            name: name.clone(),
            ..Default::default()
        });
        self.material_ids.insert(name, id);
        self.material_defined.push(false);
        self.material_first_use.push(0);
        id
    }

    fn use_material(&mut self, name: String, line: usize) {
        if self.current_material.is_none() && !self.mesh.triangles.is_empty() {
            // Faces before the first `usemtl` get the unnamed material.
            let default = self.material_id(String::new());
            self.material_defined[default as usize] = true;
            let n = self.mesh.triangles.len();
            self.mesh.triangle_material.resize(n, default);
        }
        let id = self.material_id(name);
        if self.material_first_use[id as usize] == 0 {
            self.material_first_use[id as usize] = line;
        }
        self.current_material = Some(id);
    }

    /// Reads one MTL library and merges its materials by name (once per name: a file naming
    /// one library a million times must not read it a million times).
    fn read_mtl(&mut self, st: &Statement, name: &str) {
        if !self.mtl_seen.insert(name.to_string()) {
            return;
        }
        let read = |dir: &Path| {
            let path = dir.join(name);
            let bytes = std::fs::read(&path)
                .map_err(|e| format!("cannot read material library {}: {e}", path.display()))?;
            let mut warnings = Vec::new();
            let text = decode(&bytes);
            let m = parse_mtl(&path.display().to_string(), &text, &mut warnings);
            // The geometry is still good: report a broken library and go on.
            m.map(|m| (m, warnings))
                .map_err(|e| format!("material library not used: {e}"))
        };
        let result = match self.mtl_dir {
            Some(dir) => read(dir),
            None => Err(format!(
                "material library `{name}` not read (OBJ parsed from memory)"
            )),
        };
        let materials = match result {
            Ok((materials, warnings)) => {
                self.mesh.warnings.extend(warnings);
                materials
            }
            Err(msg) => {
                self.mesh.warnings.push(st.warning(msg));
                self.mtl_failed = true;
                return;
            }
        };
        for m in materials {
            let id = self.material_id(m.name.clone()) as usize;
            if self.material_defined[id] {
                let msg = format!("material `{}` defined again; the last one counts", m.name);
                self.mesh.warnings.push(st.warning(msg));
            }
            self.material_defined[id] = true;
            self.mesh.materials[id] = m;
        }
    }

    fn finish(mut self) -> MeshData {
        if self.unlisted_keywords > 0 {
            self.mesh.warnings.push(Warning {
                file: self.file.to_string(),
                line: self.last_line,
                message: format!(
                    "{} more lines with unknown keywords ignored (is this an OBJ file?)",
                    self.unlisted_keywords
                ),
            });
        }
        if self.faces_without_normals > 0 {
            let msg = format!(
                "{} of {} triangles have no vertex normals while others do",
                self.faces_without_normals,
                self.mesh.triangles.len()
            );
            self.mesh.warnings.push(Warning {
                file: self.file.to_string(),
                line: self.first_plain_face,
                message: msg,
            });
        }
        if !self.mtl_failed {
            for (i, m) in self.mesh.materials.iter().enumerate() {
                let line = self.material_first_use[i];
                if !self.material_defined[i] && line > 0 {
                    self.mesh.warnings.push(Warning {
                        file: self.file.to_string(),
                        line,
                        message: format!("material `{}` is not defined in any MTL file", m.name),
                    });
                }
            }
        }
        self.mesh
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obj(text: &str) -> MeshData {
        let m = parse("t.obj", text, None).unwrap_or_else(|e| panic!("{e}"));
        m.validate().unwrap();
        m
    }

    fn err(text: &str) -> String {
        parse("t.obj", text, None).unwrap_err().to_string()
    }

    const SQUARE: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

    #[test]
    fn corner_forms_negative_indices_and_fans() {
        let text = format!(
            "{SQUARE}v 0.5 2 0 1.0\nvt 0 0\nvt 1\nvt 1 1 0\nvn 0 0 1\nvn 0 0 -1\n\
             f 1 2 3\nf 1/1 2/2 3/3 4/1\nf 1//1 2//2 3//1\nf 1/1/2 2/2/2 3/3/2 4/3/1 5/1/1\n\
             f -5 -4 -3\nf -1/-1/-1 -2/-2/-2 -3//-1\n"
        );
        let m = obj(&text);
        assert_eq!(m.positions.len(), 5);
        assert_eq!(
            m.positions[4],
            Vec3::new(0.5, 2.0, 0.0),
            "w is not a divisor"
        );
        #[rustfmt::skip]
        let t = [[0, 1, 2], [0, 1, 2], [0, 2, 3], [0, 1, 2], [0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 1, 2], [4, 3, 2]];
        assert_eq!(m.triangles, t);
        let x = [NO_NORMAL; 3];
        #[rustfmt::skip]
        let n = [x, x, x, [0, 1, 0], [1, 1, 1], [1, 1, 0], [1, 0, 0], x, [1, 0, 1]];
        assert_eq!(m.triangle_normals, n);
        assert!(m.triangle_material.is_empty() && m.materials.is_empty());
        let w = &m.warnings;
        assert_eq!(w.len(), 1, "{w:?}");
        assert_eq!(
            w[0].to_string(),
            "t.obj:11: warning: 4 of 9 triangles have no vertex normals while others do"
        );
        let m = obj(&format!("{SQUARE}vn 0 0 1\nf 1//1 2 3//1\n"));
        assert!(
            m.triangle_normals.is_empty(),
            "not every corner has a normal"
        );
    }

    #[test]
    fn syntax_comments_crlf_tabs_continuation() {
        let text =
            "# header\r\n\r\nv\t0 0 0 # trailing comment\r\nv 1 \\\r\n 0 \\\n0\r\n  v 0 1 0 0.5 0.5 0.5\r\n\
                    o thing\ng a b\ns 1\ns off\nf 1 2 3 #c\r\n#f 1 2 3\nf 1 2 \\\n3";
        let m = obj(text);
        assert_eq!(m.positions[1], Vec3::X);
        assert_eq!(m.triangles, vec![[0, 1, 2]; 2]);
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
        // A continued line reports the line it starts on.
        assert_eq!(
            err("v 0 0 0\nv 1 \\\n x 0\n"),
            "t.obj:2: v: argument 2 `x` is not a number"
        );
    }

    #[test]
    fn ignored_keywords_warn_once() {
        let m = obj(&format!(
            "{SQUARE}l 1 2\nl 2 3\np 1\nvp 0.5\ncstype bezier\nvp 1\nf 1 2 3\n"
        ));
        let w: Vec<String> = m.warnings.iter().map(|w| w.to_string()).collect();
        assert_eq!(
            w,
            [
                "t.obj:5: warning: `l` (polyline) statements ignored: not surfaces",
                "t.obj:7: warning: `p` (point) statements ignored: not surfaces",
                "t.obj:8: warning: unknown keyword `vp` ignored (reported once)",
                "t.obj:9: warning: unknown keyword `cstype` ignored (reported once)",
            ]
        );
        assert_eq!(m.triangle_count(), 1);
    }

    /// `input => message`; `\n` in an input is a line break, and `f`, `usemtl` and `mtllib`
    /// inputs come after the four vertices of `SQUARE` (so on line 5).
    const ERRORS: &str = "\
v 1 2 => t.obj:1: v: expected 3 to 4 arguments (x y z [w]), got 2
v 1 2 3 4 5 => t.obj:1: v: expected 3 to 4 arguments (x y z [w]), got 5
\\nv 1 2 zz => t.obj:2: v: argument 3 `zz` is not a number
v 1 nan 3 => t.obj:1: v: argument 2 `nan` is not a finite number in f32 range
v 1e39 0 3 => t.obj:1: v: argument 1 `1e39` is not a finite number in f32 range
vn 1 0 => t.obj:1: vn: expected 3 arguments (x y z), got 2
vt => t.obj:1: vt: expected 1 to 3 arguments (u [v [w]]), got 0
vt 0 inf => t.obj:1: vt: argument 2 `inf` is not a finite number in f32 range
f 1 2 => t.obj:5: f: expected at least 3 vertices, got 2
f 1 0 2 => t.obj:5: f: vertex index 0 in corner `0`: indices start at 1 (or count back from -1)
f 1 2 5 => t.obj:5: f: vertex index 5 in corner `5` is out of range: 4 vertices declared so far
f 1 2 -5 => t.obj:5: f: vertex index -5 in corner `-5` is out of range: 4 vertices declared so far
f 1 2 3/1 => t.obj:5: f: texture coordinate index 1 in corner `3/1` is out of range: 0 texture coordinates declared so far
f 1 2 3//2 => t.obj:5: f: normal index 2 in corner `3//2` is out of range: 0 normals declared so far
f 1 2 x => t.obj:5: f: vertex index `x` in corner `x` is not an integer
f 1 2 3/1/1/1 => t.obj:5: f: corner `3/1/1/1` has more than 3 parts (expected v, v/vt, v//vn or v/vt/vn)
f 1 2 /1 => t.obj:5: f: vertex index `` in corner `/1` is not an integer
usemtl => t.obj:5: usemtl: expected 1 argument (name), got 0
mtllib # none => t.obj:5: mtllib: expected at least 1 argument (file name), got 0";

    #[test]
    fn errors_name_file_line_keyword() {
        for case in ERRORS.lines() {
            let (text, want) = case.split_once(" => ").unwrap();
            let text = text.replace("\\n", "\n");
            let text = if ["f", "usemtl", "mtllib"].contains(&text.split(' ').next().unwrap()) {
                format!("{SQUARE}{text}\n")
            } else {
                text
            };
            assert_eq!(err(&text), want, "{text:?}");
        }
    }
}
