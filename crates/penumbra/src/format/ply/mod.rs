//! Stanford PLY meshes in `ascii`, `binary_little_endian` and `binary_big_endian`.
//!
//! Header: `ply`, `format`, `comment`, `obj_info`, `element NAME COUNT`, `property TYPE NAME`,
//! `property list COUNTTYPE ITEMTYPE NAME`, `end_header`, with the scalar types `char uchar
//! short ushort int uint float double` and their sized names `int8 ... float64`. From the
//! `vertex` element: `x y z` (any numeric type), where all three are present `nx ny nz`, and
//! texture coordinates from the first complete pair of `u v`, `s t`, `texture_u texture_v` and
//! `texture_s texture_t` (any numeric type; stored as given, (0, 0) being the image's
//! bottom-left corner); from the `face` element: the list `vertex_indices` (or `vertex_index`), fan-triangulated in
//! file order (see [`super::mesh`]). Every other property and element is skipped.
//!
//! Errors: header problems and ascii body problems name their line; binary body problems name
//! the `element` line of the header and give the item index and byte offset. Counts from the
//! header are checked against the bytes that follow it before anything is allocated, so a
//! corrupt count fails at once with a message.

mod body;

use super::mesh::{parse_error, read_file, MeshData};
use super::text::shown;
use super::Warning;
use crate::error::Result;
use std::path::Path;

/// Reads a PLY file.
pub fn load(path: &Path) -> Result<MeshData> {
    let bytes = read_file(path)?;
    parse(&path.display().to_string(), &bytes)
}

/// Parses PLY file contents; `file` names it in messages.
pub fn parse(file: &str, bytes: &[u8]) -> Result<MeshData> {
    let header = Header::parse(file, bytes)?;
    let mut mesh = MeshData::default();
    let layout = Layout::new(file, &header, &mut mesh.warnings)?;
    header.check_size(file, bytes.len() - header.body_offset)?;
    body::read(
        file,
        &header,
        &layout,
        &bytes[header.body_offset..],
        &mut mesh,
    )?;
    Ok(mesh)
}

/// A scalar property type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn from_name(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    /// Bytes in the binary encodings.
    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }
}

/// A property: a scalar, or a list with its count and item types.
#[derive(Clone, Debug)]
struct Property {
    name: String,
    ty: Scalar,
    /// For a list, the type of the leading count (`ty` is then the item type).
    list_count: Option<Scalar>,
    line: usize,
}

/// An element declaration.
#[derive(Clone, Debug)]
struct Element {
    name: String,
    count: u64,
    properties: Vec<Property>,
    line: usize,
}

impl Element {
    /// Least bytes (binary) or values (ascii) one item takes: lists may be empty.
    fn min_item(&self, binary: bool) -> u64 {
        let one = |t: Scalar| if binary { t.size() as u64 } else { 1 };
        let p = self.properties.iter();
        p.map(|p| one(p.list_count.unwrap_or(p.ty))).sum()
    }
}

/// How the body is encoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Encoding {
    Ascii,
    LittleEndian,
    BigEndian,
}

/// A parsed header.
#[derive(Debug)]
struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    /// Where the body starts in the file.
    body_offset: usize,
    /// The line number of the body's first line (ascii messages count on from the header).
    body_line: usize,
    /// The `end_header` line.
    end_line: usize,
}

impl Header {
    fn parse(file: &str, bytes: &[u8]) -> Result<Header> {
        let mut encoding = None;
        let mut elements: Vec<Element> = Vec::new();
        // Property names of the last element: a set, as a header may declare very many.
        let mut names = std::collections::HashSet::new();
        // A byte-order mark is skipped (binary offsets in messages still count it).
        let bom = if bytes.starts_with(b"\xEF\xBB\xBF") {
            3
        } else {
            0
        };
        let magic = [&b"ply\n"[..], b"ply\r\n"]
            .into_iter()
            .find(|m| bytes[bom..].starts_with(m));
        let Some(magic) = magic else {
            let msg = if bytes[bom..].starts_with(b"ply\r") {
                "header lines end in a lone carriage return (old Mac line endings): PLY header \
                 lines must end in `\\n` or `\\r\\n`"
            } else {
                "not a PLY file: the first line must be `ply`"
            };
            return Err(parse_error(file, 1, "(file)", msg.to_string()));
        };
        let mut offset = bom + magic.len();
        let mut line = 1;
        loop {
            line += 1;
            let Some(len) = bytes[offset..].iter().position(|&b| b == b'\n') else {
                let msg = "the header has no `end_header` line".to_string();
                return Err(parse_error(file, line, "end_header", msg));
            };
            let raw = &bytes[offset..offset + len];
            offset += len + 1;
            let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
            let text = std::str::from_utf8(raw).ok().filter(|t| t.is_ascii());
            let Some(text) = text else {
                let msg = "a header line is not ASCII text".to_string();
                return Err(parse_error(file, line, "(header)", msg));
            };
            let mut tokens = text.split_ascii_whitespace();
            let kw = tokens.next().unwrap_or("");
            let err = |msg: String| parse_error(file, line, &shown(kw), msg);
            let mut args = [""; 5];
            let mut n = 0;
            for t in tokens {
                if n < args.len() {
                    args[n] = t;
                }
                n += 1;
            }
            let expect = |usage: &str| {
                let want = usage.split(' ').count();
                if n == want {
                    Ok(())
                } else {
                    Err(err(format!("expected {want} arguments ({usage}), got {n}")))
                }
            };
            let scalar = |name: &str| {
                Scalar::from_name(name).ok_or_else(|| {
                    err(format!(
                        "unknown type `{}` (expected char, uchar, short, ushort, int, uint, \
                         float, double or int8 ... float64)",
                        shown(name)
                    ))
                })
            };
            match kw {
                "" | "comment" | "obj_info" => {}
                "format" => {
                    expect("encoding version")?;
                    if encoding.is_some() {
                        return Err(err("a second `format` line".into()));
                    }
                    encoding = Some(match args[0] {
                        "ascii" => Encoding::Ascii,
                        "binary_little_endian" => Encoding::LittleEndian,
                        "binary_big_endian" => Encoding::BigEndian,
                        e => {
                            return Err(err(format!(
                                "unknown encoding `{}` (expected ascii, binary_little_endian \
                                 or binary_big_endian)",
                                shown(e)
                            )))
                        }
                    });
                }
                "element" => {
                    expect("name count")?;
                    let count = args[1].parse::<u64>().map_err(|_| {
                        err(format!(
                            "count `{}` is not a non-negative integer",
                            shown(args[1])
                        ))
                    })?;
                    names.clear();
                    elements.push(Element {
                        name: args[0].to_string(),
                        count,
                        properties: Vec::new(),
                        line,
                    });
                }
                "property" => {
                    let Some(el) = elements.last_mut() else {
                        return Err(err("`property` before any `element`".into()));
                    };
                    let (ty, list_count, name) = if args[0] == "list" {
                        expect("list count_type item_type name")?;
                        let count = scalar(args[1])?;
                        if !count.is_integer() {
                            return Err(err(format!(
                                "list count type `{}` is not an integer type",
                                args[1]
                            )));
                        }
                        (scalar(args[2])?, Some(count), args[3])
                    } else {
                        expect("type name")?;
                        (scalar(args[0])?, None, args[1])
                    };
                    if !names.insert(name.to_string()) {
                        return Err(err(format!(
                            "property `{name}` declared twice in `{}`",
                            el.name
                        )));
                    }
                    el.properties.push(Property {
                        name: name.to_string(),
                        ty,
                        list_count,
                        line,
                    });
                }
                "end_header" => {
                    let Some(encoding) = encoding else {
                        return Err(err("no `format` line before `end_header`".into()));
                    };
                    return Ok(Header {
                        encoding,
                        elements,
                        body_offset: offset,
                        body_line: line + 1,
                        end_line: line,
                    });
                }
                _ => {
                    return Err(err(format!(
                        "unknown header keyword `{}` (expected format, comment, obj_info, \
                         element, property or end_header)",
                        shown(kw)
                    )))
                }
            }
        }
    }

    /// Fails when the declared counts cannot fit in `body_len` bytes: before anything is
    /// allocated from those counts, and before a long loop over items that cannot be there.
    fn check_size(&self, file: &str, body_len: usize) -> Result<()> {
        let binary = self.encoding != Encoding::Ascii;
        let mut left = body_len as u64;
        for el in &self.elements {
            let min = el.min_item(binary);
            // An ascii value takes a character and a separator, the file's last one excepted.
            let need = el.count.checked_mul(if binary { min } else { 2 * min });
            let need = need.map(|n| if binary { n } else { n.saturating_sub(1) });
            match need {
                Some(need) if need <= left => left -= need.min(left),
                _ => {
                    let unit = if binary { "bytes" } else { "values" };
                    let msg = format!(
                        "the header declares {} items of at least {min} {unit} each, but only \
                         {body_len} bytes follow the header (truncated file or corrupt count)",
                        el.count
                    );
                    return Err(parse_error(file, el.line, "element", msg));
                }
            }
        }
        Ok(())
    }
}

/// What the reader does with each property of an element.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Use {
    /// Position (0..3), normal (3..6) or texture coordinate (6..8) component.
    Coord(usize),
    /// The face's vertex index list.
    Indices,
    Skip,
}

/// The roles of elements and properties, decided from the header.
#[derive(Debug)]
struct Layout {
    /// Per element, per property.
    uses: Vec<Vec<Use>>,
    /// The `vertex` element and its count.
    vertex: Option<(usize, u32)>,
    has_normals: bool,
    has_uvs: bool,
}

/// The vertex property pairs read as texture coordinates, the first present pair counting.
const UV_PAIRS: [[&str; 2]; 4] = [
    ["u", "v"],
    ["s", "t"],
    ["texture_u", "texture_v"],
    ["texture_s", "texture_t"],
];

impl Layout {
    fn new(file: &str, header: &Header, warnings: &mut Vec<Warning>) -> Result<Layout> {
        let mut layout = Layout {
            uses: Vec::new(),
            vertex: None,
            has_normals: false,
            has_uvs: false,
        };
        let mut face_seen = false;
        let mut faces = 0;
        for (i, el) in header.elements.iter().enumerate() {
            let err = |line, msg: String| parse_error(file, line, "element", msg);
            let find = |name: &str| el.properties.iter().position(|p| p.name == name);
            let mut uses = vec![Use::Skip; el.properties.len()];
            match el.name.as_str() {
                "vertex" => {
                    if layout.vertex.is_some() {
                        return Err(err(el.line, "a second `vertex` element".into()));
                    }
                    let count = u32::try_from(el.count).map_err(|_| {
                        err(
                            el.line,
                            format!("{} vertices: more than 32-bit indices reach", el.count),
                        )
                    })?;
                    let normal = ["nx", "ny", "nz"].map(find);
                    layout.has_normals = normal.iter().all(Option::is_some);
                    if !layout.has_normals && normal.iter().any(Option::is_some) {
                        warnings.push(Warning {
                            file: file.to_string(),
                            line: el.line,
                            message: "vertex normals ignored: not all of nx ny nz are present"
                                .into(),
                        });
                    }
                    let pairs = UV_PAIRS.map(|pair| pair.map(find));
                    let uv = pairs.iter().find(|p| p.iter().all(Option::is_some));
                    layout.has_uvs = uv.is_some();
                    let uv = uv.copied().unwrap_or([None; 2]);
                    let half = pairs
                        .iter()
                        .zip(UV_PAIRS)
                        .find(|(p, _)| p[0].is_some() != p[1].is_some());
                    if let (false, Some((p, [a, b]))) = (layout.has_uvs, half) {
                        let (has, lacks) = if p[0].is_some() { (a, b) } else { (b, a) };
                        warnings.push(Warning {
                            file: file.to_string(),
                            line: el.line,
                            message: format!(
                                "texture coordinates ignored: `{has}` without `{lacks}`"
                            ),
                        });
                    }
                    let coords = ["x", "y", "z"].map(find);
                    let all = coords.into_iter().chain(normal).chain(uv);
                    for (k, c) in all.enumerate() {
                        match c {
                            Some(p) if el.properties[p].list_count.is_some() => {
                                let p = &el.properties[p];
                                let msg =
                                    format!("vertex property `{}` must not be a list", p.name);
                                return Err(parse_error(file, p.line, "property", msg));
                            }
                            Some(p) if !(3..6).contains(&k) || layout.has_normals => {
                                uses[p] = Use::Coord(k)
                            }
                            Some(_) => {}
                            None if k < 3 => {
                                let msg = format!(
                                    "the vertex element has no `{}` property",
                                    ["x", "y", "z"][k]
                                );
                                return Err(err(el.line, msg));
                            }
                            None => {}
                        }
                    }
                    layout.vertex = Some((i, count));
                }
                "face" => {
                    if face_seen {
                        return Err(err(el.line, "a second `face` element".into()));
                    }
                    face_seen = true;
                    faces = el.count;
                    let Some(p) = find("vertex_indices").or_else(|| find("vertex_index")) else {
                        let msg = "the face element has no `vertex_indices` list".to_string();
                        return Err(err(el.line, msg));
                    };
                    let prop = &el.properties[p];
                    if prop.list_count.is_none() || !prop.ty.is_integer() {
                        let msg = format!("`{}` must be a list of an integer type", prop.name);
                        return Err(parse_error(file, prop.line, "property", msg));
                    }
                    uses[p] = Use::Indices;
                }
                name if el.count > 0 => warnings.push(Warning {
                    file: file.to_string(),
                    line: el.line,
                    message: format!("element `{name}` ({} items) skipped", el.count),
                }),
                _ => {}
            }
            layout.uses.push(uses);
        }
        if faces > 0 && layout.vertex.is_none() {
            let msg = "faces but no `vertex` element".to_string();
            return Err(parse_error(file, header.end_line, "end_header", msg));
        }
        if !face_seen {
            warnings.push(Warning {
                file: file.to_string(),
                line: header.end_line,
                message: "no `face` element: the mesh has no triangles".into(),
            });
        }
        Ok(layout)
    }
}

#[cfg(test)]
mod tests;
