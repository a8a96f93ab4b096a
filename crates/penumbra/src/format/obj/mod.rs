//! Wavefront OBJ meshes (polygonal subset) and their MTL material libraries.
//!
//! Read: `v x y z [w]` (also `v x y z r g b`, colour ignored; `w` is a curve weight and does
//! not divide), `vn x y z`, `vt u [v [w]]` (`v` 0 where absent, `w` ignored; stored as given,
//! (0, 0) being the image's bottom-left corner), `f` with corners `v`, `v/vt`, `v//vn` or
//! `v/vt/vn`, negative indices counting back from the last declared element, polygons of any
//! size >= 3 (fan-triangulated, see [`super::mesh`]), `usemtl`, and `mtllib` (paths relative to
//! the OBJ file; an unreadable library is a warning). Ignored: `o`, `g`, `s`, `l` and `p` (the
//! last two with one warning each, as their geometry is dropped), and any other keyword with
//! one warning per keyword. Syntax: `#` comments (a token starting with `#` ends the line),
//! blank lines, CRLF, tabs, and a trailing `\` that continues a line. Shading normals and
//! texture coordinates are each used for a face only when all its corners have them; the other
//! faces get `NO_NORMAL` / `NO_UV` where some face has them.
//!
//! MTL ([`parse_mtl_in`], described in the `mtl` module): colours, scalars and texture maps,
//! the maps looked up relative to the MTL file.
//!
//! Errors name `file:line: keyword:` and say what was expected. Parsing borrows tokens from
//! the file text, so there is no heap allocation per line.

mod mtl;
mod statement;
#[cfg(test)]
mod tests;

pub use mtl::{parse_mtl, parse_mtl_in};

use super::mesh::{parse_error, read_file, MeshData, MeshMaterial, NO_NORMAL, NO_UV};
use super::text::shown;
use super::Warning;
use crate::error::Result;
use crate::math::Vec2;
use statement::{collect, split_slash, statements, tokens, Statement};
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

/// State while reading one OBJ file.
#[derive(Default)]
struct Parser<'a> {
    file: &'a str,
    mtl_dir: Option<&'a Path>,
    mesh: MeshData,
    /// Corners of the current face: position, texture coordinate and normal index (`NO_UV`
    /// and `NO_NORMAL` where absent).
    corners: Vec<Corner>,
    material_ids: HashMap<String, u32>,
    material_defined: Vec<bool>,
    /// Line of the first `usemtl` naming each material (0: never used).
    material_first_use: Vec<usize>,
    current_material: Option<u32>,
    /// Some `mtllib` could not be read (already warned: undefined materials are expected).
    mtl_failed: bool,
    /// Some face had normals (texture coordinates): `triangle_normals` (`triangle_uvs`) has
    /// an entry per triangle from then on.
    normals_started: bool,
    uvs_started: bool,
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

/// One corner of a face: indices of its position, texture coordinate and normal.
#[derive(Clone, Copy, Debug)]
struct Corner {
    v: u32,
    uv: u32,
    n: u32,
}

/// How face-corner messages name texture coordinates, singular and plural.
const UV_NAMES: [&str; 2] = ["texture coordinate", "texture coordinates"];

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
                // `v` defaults to 0; `w` (a depth into 3D textures) has no use here.
                let u = st.number(a[0], 0)?;
                let v = if n > 1 { st.number(a[1], 1)? } else { 0.0 };
                if n > 2 {
                    st.number(a[2], 2)?;
                }
                if self.mesh.uvs.len() >= u32::MAX as usize {
                    return Err(st.error("too many texture coordinates for 32-bit indices".into()));
                }
                self.mesh.uvs.push(Vec2::new(u, v));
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
        let m = &self.mesh;
        let (np, nt, nn) = (m.positions.len(), m.uvs.len(), m.normals.len());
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
            let uv = match vt {
                "" => NO_UV,
                vt => st.index(vt, corner, UV_NAMES, nt)?,
            };
            let n = if vn.is_empty() {
                NO_NORMAL
            } else {
                st.index(vn, corner, ["normal", "normals"], nn)?
            };
            self.corners.push(Corner { v, uv, n });
        }
        if self.corners.len() < 3 {
            return Err(st.error(format!(
                "expected at least 3 vertices, got {}",
                self.corners.len()
            )));
        }
        let with_normals = self.corners.iter().all(|c| c.n != NO_NORMAL);
        let with_uvs = self.corners.iter().all(|c| c.uv != NO_UV);
        if !with_normals && self.first_plain_face == 0 {
            self.first_plain_face = st.line;
        }
        let tris = self.corners.len() - 2;
        let m = &mut self.mesh;
        // The first face with normals (texture coordinates) starts the per-triangle vector:
        // the triangles before it had none. (Emptiness cannot tell, when that face is first.)
        if with_normals && !self.normals_started {
            self.normals_started = true;
            self.faces_without_normals = m.triangles.len();
            m.triangle_normals.resize(m.triangles.len(), [NO_NORMAL; 3]);
        }
        if with_uvs && !self.uvs_started {
            self.uvs_started = true;
            m.triangle_uvs.resize(m.triangles.len(), [NO_UV; 3]);
        }
        let c = &self.corners;
        // The fan of `super::mesh`; texture coordinates and normals follow the same corners.
        let fan = |i: usize, of: fn(&Corner) -> u32| [of(&c[0]), of(&c[i]), of(&c[i + 1])];
        for i in 1..=tris {
            m.triangles.push(fan(i, |c| c.v));
        }
        if self.uvs_started {
            for i in 1..=tris {
                m.triangle_uvs.push(if with_uvs {
                    fan(i, |c| c.uv)
                } else {
                    [NO_UV; 3]
                });
            }
        }
        if self.normals_started {
            for i in 1..=tris {
                m.triangle_normals.push(if with_normals {
                    fan(i, |c| c.n)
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
        if let Some(dir) = self.mtl_dir {
            // Recorded even when unreadable: creating it is a change a viewer reloads on.
            self.mesh.files.push(dir.join(name));
        }
        let read = |dir: &Path| {
            let path = dir.join(name);
            let bytes = std::fs::read(&path)
                .map_err(|e| format!("cannot read material library {}: {e}", path.display()))?;
            let mut warnings = Vec::new();
            let text = decode(&bytes);
            // Texture files are named relative to the library's own folder.
            let textures = path.parent().unwrap_or(dir);
            let file = path.display().to_string();
            let m = parse_mtl_in(&file, &text, textures, &mut warnings);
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
