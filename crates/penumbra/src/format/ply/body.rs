//! The PLY body: one item loop over the elements, generic over the ascii and binary sources so
//! that every encoding skips and checks exactly the same way.

use super::{Element, Encoding, Header, Layout, Scalar, Use};
use crate::error::Error;
use crate::error::Result;
use crate::format::mesh::{parse_error, MeshData};
use crate::format::Warning;
use crate::math::{Vec2, Vec3};

/// Reads the body (the bytes after `end_header`) into `mesh`.
pub(super) fn read(
    file: &str,
    header: &Header,
    layout: &Layout,
    body: &[u8],
    mesh: &mut MeshData,
) -> Result<()> {
    match header.encoding {
        Encoding::Ascii => {
            let mut s = Ascii {
                data: body,
                pos: 0,
                line: header.body_line,
            };
            items(&mut s, file, header, layout, body.len(), mesh)
        }
        Encoding::LittleEndian => {
            let mut s = Binary::<false> {
                data: body,
                pos: 0,
                base: header.body_offset,
                item: 0,
            };
            items(&mut s, file, header, layout, body.len(), mesh)
        }
        Encoding::BigEndian => {
            let mut s = Binary::<true> {
                data: body,
                pos: 0,
                base: header.body_offset,
                item: 0,
            };
            items(&mut s, file, header, layout, body.len(), mesh)
        }
    }
}

/// A stream of values; errors are bare messages that [`Source::locate`] places.
trait Source {
    /// Whether values are counted in bytes (for capacity estimates).
    const BINARY: bool;
    /// Marks the start of an item, for messages.
    fn start(&mut self);
    /// The next value (every type converts exactly to f64).
    fn value(&mut self, ty: Scalar) -> std::result::Result<f64, String>;
    /// Skips `n` values.
    fn skip(&mut self, ty: Scalar, n: u64) -> std::result::Result<(), String>;
    /// An error in item `index` of `el`, property `prop`.
    fn locate(&self, file: &str, el: &Element, index: u64, prop: &str, msg: String) -> Error;
    /// A warning for data after the last element, if there is some.
    fn trailing(&mut self, file: &str, end_line: usize) -> Option<Warning>;
}

fn items<S: Source>(
    s: &mut S,
    file: &str,
    header: &Header,
    layout: &Layout,
    body_len: usize,
    mesh: &mut MeshData,
) -> Result<()> {
    let vertices = layout.vertex.map_or(0, |v| v.1);
    let mut corners: Vec<u32> = Vec::new();
    for (ei, el) in header.elements.iter().enumerate() {
        // Items without properties take no space: nothing to loop over.
        if el.properties.is_empty() {
            continue;
        }
        let uses = &layout.uses[ei];
        let is_vertex = layout.vertex.is_some_and(|v| v.0 == ei);
        // `check_size` bounded the counts by the file size; faces are capped again by what a
        // triangle needs, as the reservation is 12 bytes per face.
        if is_vertex {
            mesh.positions.reserve(el.count as usize);
            if layout.has_normals {
                mesh.normals.reserve(el.count as usize);
            }
            if layout.has_uvs {
                mesh.uvs.reserve(el.count as usize);
            }
        } else if let Some(p) = uses.iter().position(|&u| u == Use::Indices) {
            // Bytes of the smallest item holding a triangle (ascii: a character and a space
            // per value).
            let index = el.properties[p].ty;
            let per_face = if S::BINARY {
                el.min_item(true) + 3 * index.size() as u64
            } else {
                2 * (el.min_item(false) + 3)
            };
            mesh.triangles
                .reserve(el.count.min(body_len as u64 / per_face) as usize);
        }
        for index in 0..el.count {
            s.start();
            let mut c = [0f32; 8];
            for (p, &u) in el.properties.iter().zip(uses) {
                let r = property(s, p.ty, p.list_count, u, &mut c, &mut corners, vertices);
                r.map_err(|msg| s.locate(file, el, index, &p.name, msg))?;
                if u == Use::Indices {
                    for k in 1..corners.len() - 1 {
                        mesh.triangles
                            .push([corners[0], corners[k], corners[k + 1]]);
                    }
                }
            }
            if is_vertex {
                mesh.positions.push(Vec3::new(c[0], c[1], c[2]));
                if layout.has_normals {
                    mesh.normals.push(Vec3::new(c[3], c[4], c[5]));
                }
                if layout.has_uvs {
                    mesh.uvs.push(Vec2::new(c[6], c[7]));
                }
            }
        }
    }
    if layout.has_normals {
        // PLY normals are per vertex: a corner's normal index is its position index.
        mesh.triangle_normals = mesh.triangles.clone();
    }
    if layout.has_uvs {
        // So are its texture coordinates.
        mesh.triangle_uvs = mesh.triangles.clone();
    }
    mesh.warnings.extend(s.trailing(file, header.end_line));
    Ok(())
}

/// Reads one property of an item: a coordinate into `c`, a face's indices into `corners`
/// (checked against `vertices`), anything else skipped.
fn property<S: Source>(
    s: &mut S,
    ty: Scalar,
    list_count: Option<Scalar>,
    u: Use,
    c: &mut [f32; 8],
    corners: &mut Vec<u32>,
    vertices: u32,
) -> std::result::Result<(), String> {
    let Some(count_ty) = list_count else {
        if let Use::Coord(k) = u {
            let v = s.value(ty)?;
            if !(v.abs() <= f32::MAX as f64) {
                return Err(format!("value {v:e} is not a finite number in f32 range"));
            }
            c[k] = v as f32;
            return Ok(());
        }
        return s.skip(ty, 1);
    };
    let n = s.value(count_ty)?;
    if !(n >= 0.0) {
        return Err(format!("list count {n} is negative"));
    }
    let n = n as u64;
    if u != Use::Indices {
        return s.skip(ty, n);
    }
    if n < 3 {
        return Err(format!("{n} vertex indices, expected at least 3"));
    }
    corners.clear();
    for _ in 0..n {
        let v = s.value(ty)?;
        if !(v >= 0.0 && v < vertices as f64 && v.fract() == 0.0) {
            return Err(format!(
                "vertex index {v} out of range: {vertices} vertices declared"
            ));
        }
        corners.push(v as u32);
    }
    Ok(())
}

/// Binary values, read with `from_le_bytes` / `from_be_bytes` over the body slice.
struct Binary<'a, const BIG: bool> {
    data: &'a [u8],
    pos: usize,
    /// File offset of the body, for messages.
    base: usize,
    /// Body offset of the current item.
    item: usize,
}

impl<const BIG: bool> Binary<'_, BIG> {
    #[inline]
    fn take<const N: usize>(&mut self) -> std::result::Result<[u8; N], String> {
        match self.data.get(self.pos..self.pos + N) {
            Some(b) => {
                self.pos += N;
                Ok(b.try_into().expect("slice of N bytes"))
            }
            None => Err(self.eof(N as u64)),
        }
    }

    fn eof(&self, need: u64) -> String {
        format!(
            "unexpected end of file at byte {}: {need} bytes needed, {} left",
            self.base + self.pos,
            self.data.len() - self.pos
        )
    }
}

macro_rules! read_as {
    ($s:ident, $t:ty) => {{
        let b = $s.take::<{ std::mem::size_of::<$t>() }>()?;
        (if BIG {
            <$t>::from_be_bytes(b)
        } else {
            <$t>::from_le_bytes(b)
        }) as f64
    }};
}

impl<const BIG: bool> Source for Binary<'_, BIG> {
    const BINARY: bool = true;

    fn start(&mut self) {
        self.item = self.pos;
    }

    #[inline]
    fn value(&mut self, ty: Scalar) -> std::result::Result<f64, String> {
        Ok(match ty {
            Scalar::I8 => read_as!(self, i8),
            Scalar::U8 => read_as!(self, u8),
            Scalar::I16 => read_as!(self, i16),
            Scalar::U16 => read_as!(self, u16),
            Scalar::I32 => read_as!(self, i32),
            Scalar::U32 => read_as!(self, u32),
            Scalar::F32 => read_as!(self, f32),
            Scalar::F64 => read_as!(self, f64),
        })
    }

    fn skip(&mut self, ty: Scalar, n: u64) -> std::result::Result<(), String> {
        let need = n.saturating_mul(ty.size() as u64);
        if need > (self.data.len() - self.pos) as u64 {
            return Err(self.eof(need));
        }
        self.pos += need as usize;
        Ok(())
    }

    fn locate(&self, file: &str, el: &Element, index: u64, prop: &str, msg: String) -> Error {
        let at = self.base + self.item;
        let msg = format!("item {index} (at byte {at}), property `{prop}`: {msg}");
        parse_error(file, el.line, &el.name, msg)
    }

    fn trailing(&mut self, file: &str, end_line: usize) -> Option<Warning> {
        let left = self.data.len() - self.pos;
        (left > 0).then(|| Warning {
            file: file.to_string(),
            line: end_line,
            message: format!("{left} bytes after the last element ignored"),
        })
    }
}

/// Whitespace-separated ascii values; tokens are borrowed, lines counted for messages.
struct Ascii<'a> {
    data: &'a [u8],
    pos: usize,
    line: usize,
}

impl<'a> Ascii<'a> {
    /// The next token, or `None` at the end.
    fn token(&mut self) -> Option<&'a [u8]> {
        let d = self.data;
        while self.pos < d.len() && d[self.pos].is_ascii_whitespace() {
            self.line += (d[self.pos] == b'\n') as usize;
            self.pos += 1;
        }
        let start = self.pos;
        while self.pos < d.len() && !d[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        (self.pos > start).then(|| &d[start..self.pos])
    }
}

impl Source for Ascii<'_> {
    const BINARY: bool = false;

    fn start(&mut self) {}

    fn value(&mut self, ty: Scalar) -> std::result::Result<f64, String> {
        let t = self.token().ok_or("unexpected end of file")?;
        let text = String::from_utf8_lossy(t);
        let v: f64 = text
            .parse()
            .map_err(|_| format!("`{text}` is not a number"))?;
        if ty.is_integer() && v.fract() != 0.0 {
            return Err(format!("`{text}` is not an integer"));
        }
        Ok(v)
    }

    fn skip(&mut self, ty: Scalar, n: u64) -> std::result::Result<(), String> {
        for _ in 0..n {
            self.value(ty)?;
        }
        Ok(())
    }

    fn locate(&self, file: &str, el: &Element, index: u64, prop: &str, msg: String) -> Error {
        let msg = format!("item {index}, property `{prop}`: {msg}");
        parse_error(file, self.line, &el.name, msg)
    }

    fn trailing(&mut self, file: &str, _: usize) -> Option<Warning> {
        self.token()?;
        Some(Warning {
            file: file.to_string(),
            line: self.line,
            message: "data after the last element ignored".into(),
        })
    }
}
