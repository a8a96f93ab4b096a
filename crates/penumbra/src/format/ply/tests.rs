use super::*;
use crate::math::{Vec2, Vec3};

/// One item as (type, value) pairs; list counts are pairs of their own.
type Item = Vec<(&'static str, f64)>;

/// A PLY file with `format` and the body written in that encoding.
fn file(format: &str, header: &str, items: &[Item]) -> Vec<u8> {
    let mut out = format!("ply\nformat {format} 1.0\n{header}end_header\n").into_bytes();
    let big = format == "binary_big_endian";
    for item in items {
        if format == "ascii" {
            let tokens: Vec<String> = item.iter().map(|(_, v)| v.to_string()).collect();
            out.extend(tokens.join(" ").bytes());
            out.push(b'\n');
            continue;
        }
        for &(ty, v) in item {
            macro_rules! put {
                ($t:ty) => {
                    out.extend(if big {
                        (v as $t).to_be_bytes()
                    } else {
                        (v as $t).to_le_bytes()
                    })
                };
            }
            match ty {
                "char" | "int8" => put!(i8),
                "uchar" | "uint8" => put!(u8),
                "short" | "int16" => put!(i16),
                "ushort" | "uint16" => put!(u16),
                "int" | "int32" => put!(i32),
                "uint" | "uint32" => put!(u32),
                "float" | "float32" => put!(f32),
                "double" | "float64" => put!(f64),
                _ => panic!("type {ty}"),
            }
        }
    }
    out
}

fn mesh(bytes: &[u8]) -> MeshData {
    let m = parse("t.ply", bytes).unwrap_or_else(|e| panic!("{e}"));
    m.validate().unwrap();
    m
}

fn err(bytes: &[u8]) -> String {
    parse("t.ply", bytes).unwrap_err().to_string()
}

const ENCODINGS: [&str; 3] = ["ascii", "binary_little_endian", "binary_big_endian"];

/// Header and body of a mesh with extra elements and properties (lists among them) to skip.
fn rich(index_ty: &'static str, index_name: &str) -> (String, Vec<Item>) {
    let header = format!(
        "comment written by a test\nobj_info nothing\nelement material 2\nproperty uchar r\n\
         property list uint8 float32 weights\nelement vertex 5\nproperty double x\n\
         property float32 y\nproperty int16 z\nproperty uchar confidence\nproperty float nx\n\
         property float ny\nproperty float nz\nproperty list ushort int tags\n\
         element face 3\nproperty int8 flags\nproperty list uchar {index_ty} {index_name}\n\
         property list uchar uint extra\nelement edge 2\nproperty int vertex1\n\
         property uint vertex2\n"
    );
    let mut items: Vec<Item> = vec![
        vec![
            ("uchar", 7.),
            ("uint8", 2.),
            ("float32", 0.5),
            ("float32", 0.25),
        ],
        vec![("uchar", 9.), ("uint8", 0.)],
    ];
    for i in 0..5 {
        let i = i as f64;
        items.push(vec![
            ("double", 0.1 + i),
            ("float32", 0.5 * i),
            ("int16", -i),
            ("uchar", 200.),
            ("float", 0.),
            ("float", 0.),
            ("float", 1.),
            ("ushort", 2.),
            ("int", -5.),
            ("int", 70000.),
        ]);
    }
    let face = |ix: &[f64]| {
        let mut f: Item = vec![("int8", -1.), ("uchar", ix.len() as f64)];
        f.extend(ix.iter().map(|&i| (index_ty, i)));
        f.extend([("uchar", 1.), ("uint", 4e9)]);
        f
    };
    items.extend([
        face(&[0., 1., 2.]),
        face(&[0., 1., 2., 3.]),
        face(&[4., 3., 2., 1., 0.]),
    ]);
    items.extend([
        vec![("int", 1.), ("uint", 2.)],
        vec![("int", 3.), ("uint", 4.)],
    ]);
    (header, items)
}

#[test]
fn all_encodings_and_types_agree() {
    for (ty, name) in [
        ("int", "vertex_indices"),
        ("uint", "vertex_index"),
        ("ushort", "vertex_indices"),
    ] {
        let (header, items) = rich(ty, name);
        let ascii = mesh(&file("ascii", &header, &items));
        assert_eq!(ascii.positions.len(), 5);
        assert_eq!(ascii.positions[2], Vec3::new(2.1, 1.0, -2.0));
        assert_eq!(ascii.normals, vec![Vec3::Z; 5]);
        let t = vec![
            [0, 1, 2],
            [0, 1, 2],
            [0, 2, 3],
            [4, 3, 2],
            [4, 2, 1],
            [4, 1, 0],
        ];
        assert_eq!(ascii.triangles, t);
        assert_eq!(ascii.triangle_normals, t, "per-vertex normals");
        let w: Vec<String> = ascii.warnings.iter().map(|w| w.to_string()).collect();
        assert_eq!(
            w,
            [
                "t.ply:5: warning: element `material` (2 items) skipped",
                "t.ply:21: warning: element `edge` (2 items) skipped",
            ]
        );
        for enc in &ENCODINGS[1..] {
            assert_eq!(mesh(&file(enc, &header, &items)), ascii, "{enc} {ty}");
        }
    }
}

#[test]
fn ascii_syntax_crlf_and_no_normals() {
    let text =
        "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty float x\r\nproperty float y\r\n\
                property float z\r\nproperty float nx\r\nelement face 1\r\n\
                property list uchar int vertex_indices\r\nend_header\r\n0 0 0 9\r\n1 0 0 9\r\n\
                0\t1 0 9\r\n\r\n3 0 1 2\r\n";
    let m = mesh(text.as_bytes());
    assert_eq!(m.positions[2], Vec3::Y);
    assert_eq!(m.triangles, vec![[0, 1, 2]]);
    assert!(m.normals.is_empty() && m.triangle_normals.is_empty());
    assert_eq!(
        m.warnings[0].to_string(),
        "t.ply:3: warning: vertex normals ignored: not all of nx ny nz are present"
    );
    let m = mesh(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3 4\n");
    let w: Vec<String> = m.warnings.iter().map(|w| w.to_string()).collect();
    assert_eq!(
        w,
        [
            "t.ply:7: warning: no `face` element: the mesh has no triangles",
            "t.ply:8: warning: data after the last element ignored",
        ]
    );
}

const XYZ: &str = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";

#[test]
fn header_errors_name_their_line() {
    let face = "element face 1\nproperty list uchar int vertex_indices\n";
    for (text, want) in [
        ("plyx\n", "t.ply:1: (file): not a PLY file: the first line must be `ply`"),
        ("ply\nformat ascii 1.0\n", "t.ply:3: end_header: the header has no `end_header` line"),
        ("ply\nend_header\n", "t.ply:2: end_header: no `format` line before `end_header`"),
        ("ply\nformat text 1.0\n", "t.ply:2: format: unknown encoding `text` (expected ascii, binary_little_endian or binary_big_endian)"),
        ("ply\nformat ascii\n", "t.ply:2: format: expected 2 arguments (encoding version), got 1"),
        ("ply\nformat ascii 1.0\nformat ascii 1.0\n", "t.ply:3: format: a second `format` line"),
        ("ply\nformat ascii 1.0\nproperty float x\n", "t.ply:3: property: `property` before any `element`"),
        ("ply\nformat ascii 1.0\nelement vertex -1\n", "t.ply:3: element: count `-1` is not a non-negative integer"),
        ("ply\nformat ascii 1.0\nelement vertex 1\nproperty real x\n", "t.ply:4: property: unknown type `real` (expected char, uchar, short, ushort, int, uint, float, double or int8 ... float64)"),
        ("ply\nformat ascii 1.0\nelement v 1\nproperty list float int x\n", "t.ply:4: property: list count type `float` is not an integer type"),
        ("ply\nformat ascii 1.0\nelement v 1\nproperty list int x\n", "t.ply:4: property: expected 4 arguments (list count_type item_type name), got 3"),
        ("ply\nformat ascii 1.0\nelement v 1\nproperty int x\nproperty int x\n", "t.ply:5: property: property `x` declared twice in `v`"),
        ("ply\nformat ascii 1.0\nvertices 3\n", "t.ply:3: vertices: unknown header keyword `vertices` (expected format, comment, obj_info, element, property or end_header)"),
        ("ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nend_header\n", "t.ply:3: element: the vertex element has no `z` property"),
        ("ply\nformat ascii 1.0\nelement vertex 0\nproperty list uchar float x\nproperty float y\nproperty float z\nend_header\n", "t.ply:4: property: vertex property `x` must not be a list"),
        ("ply\nformat ascii 1.0\nelement face 0\nproperty int vertex_indices\nend_header\n", "t.ply:4: property: `vertex_indices` must be a list of an integer type"),
        ("ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int corners\nend_header\n", "t.ply:3: element: the face element has no `vertex_indices` list"),
        ("ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n3 0 1 2\n", "t.ply:5: end_header: faces but no `vertex` element"),
        ("ply\nformat ascii 1.0\nelement vertex 5000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n", "t.ply:3: element: 5000000000 vertices: more than 32-bit indices reach"),
        (&format!("ply\nformat ascii 1.0\n{XYZ}{XYZ}end_header\n"), "t.ply:7: element: a second `vertex` element"),
        (&format!("ply\nformat ascii 1.0\n{face}{face}end_header\n"), "t.ply:5: element: a second `face` element"),
    ] {
        assert_eq!(err(text.as_bytes()), want, "{text:?}");
    }
}

#[test]
fn body_errors_name_line_or_item_and_offset() {
    let header = format!("{XYZ}element face 2\nproperty list uchar int vertex_indices\n");
    let v: Vec<Item> = (0..3)
        .map(|i| vec![("float", i as f64), ("float", 0.), ("float", 1.)])
        .collect();
    let face = |ix: &[f64]| -> Item {
        let mut f: Item = vec![("uchar", ix.len() as f64)];
        f.extend(ix.iter().map(|&i| ("int", i)));
        f
    };
    let with_faces = |b: Item| [v.clone(), vec![face(&[0., 1., 2.]), b]].concat();
    let line = "t.ply:14: face: item 1, property `vertex_indices`";
    // The body starts 3 bytes earlier in big-endian files: "big" is shorter than "little".
    let item = "t.ply:7: face: item 1 (at byte OFFSET), property `vertex_indices`";
    for (items, ascii, binary) in [
        (
            with_faces(face(&[0., 1., 3.])),
            format!("{line}: vertex index 3 out of range: 3 vertices declared"),
            format!("{item}: vertex index 3 out of range: 3 vertices declared"),
        ),
        (
            with_faces(face(&[0., -1., 2.])),
            format!("{line}: vertex index -1 out of range: 3 vertices declared"),
            format!("{item}: vertex index -1 out of range: 3 vertices declared"),
        ),
        (
            with_faces(face(&[0., 1.])),
            format!("{line}: 2 vertex indices, expected at least 3"),
            format!("{item}: 2 vertex indices, expected at least 3"),
        ),
    ] {
        assert_eq!(err(&file("ascii", &header, &items)), ascii);
        for enc in &ENCODINGS[1..] {
            let at = if *enc == "binary_big_endian" {
                "215"
            } else {
                "218"
            };
            assert_eq!(
                err(&file(enc, &header, &items)),
                binary.replace("OFFSET", at)
            );
        }
    }
    let mut items = with_faces(face(&[0., 1., 2.]));
    for v in &mut items[..3] {
        v[1].0 = "double";
    }
    items[1][1].1 = 1e300;
    let h = format!(
        "element vertex 3\nproperty float x\nproperty double y\nproperty float z\n{}",
        &header[XYZ.len()..]
    );
    assert_eq!(
        err(&file("binary_big_endian", &h, &items)),
        "t.ply:3: vertex: item 1 (at byte 183), property `y`: value 1e300 is not a finite number in f32 range"
    );
    let text = format!(
        "ply\nformat ascii 1.0\n{header}end_header\n0 0 0\n1 0 x\n0 1 0\n3 0 1 2\n3 0 1 2\n"
    );
    assert_eq!(
        err(text.as_bytes()),
        "t.ply:11: vertex: item 1, property `z`: `x` is not a number"
    );
    let text =
        format!("ply\nformat ascii 1.0\n{header}end_header\n0 0 0\n1 0 0\n0 1 0\n3.5 0 1 2\n");
    assert!(err(text.as_bytes())
        .ends_with("item 0, property `vertex_indices`: `3.5` is not an integer"));
}

#[test]
fn truncated_files_fail_cleanly() {
    let (header, items) = rich("int", "vertex_indices");
    for enc in ENCODINGS {
        let full = file(enc, &header, &items);
        let body = full.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
        // Ascii: any cut before the last token starts loses at least that token.
        let last = full[..full.len() - 1]
            .iter()
            .rposition(|b| b.is_ascii_whitespace())
            .unwrap();
        let end = if enc == "ascii" { last + 1 } else { full.len() };
        for cut in 0..end {
            let e = parse("t.ply", &full[..cut]);
            assert!(e.is_err(), "{enc}: cut at {cut} of {} parsed", full.len());
            if cut >= body {
                let e = e.unwrap_err().to_string();
                // A cut inside an ascii token ("-3" to "-") may leave a bad number instead.
                let ok = ["unexpected end of file", "truncated file", "is not a"];
                let ok = ok.iter().any(|s| e.contains(s));
                assert!(ok, "{enc}, cut at {cut}: {e}");
            }
        }
    }
    let cut = &file("binary_little_endian", &header, &items);
    let e = err(&cut[..cut.len() - 3]);
    assert!(
        e.starts_with("t.ply:21: edge: item 1 (at byte 780), "),
        "{e}"
    );
    assert!(
        e.ends_with(
            "property `vertex2`: unexpected end of file at byte 784: 4 bytes needed, 1 left"
        ),
        "{e}"
    );
}

#[test]
fn huge_counts_fail_fast() {
    for enc in ENCODINGS {
        let text = format!("ply\nformat {enc} 1.0\nelement vertex 1000000000\nproperty float x\nproperty float y\nproperty float z\nelement face 1000000000000\nproperty list uchar int vertex_indices\nend_header\n0 0 0 1 1 1 1 1");
        let unit = if enc == "ascii" {
            "3 values"
        } else {
            "12 bytes"
        };
        let want = format!("t.ply:3: element: the header declares 1000000000 items of at least {unit} each, but only 15 bytes follow the header (truncated file or corrupt count)");
        assert_eq!(err(text.as_bytes()), want);
        let text = text.replace("element vertex 1000000000", "element vertex 1");
        assert!(err(text.as_bytes())
            .starts_with("t.ply:7: element: the header declares 1000000000000 items"));
        // A list count beyond the data, and an element of empty items, are no trouble either.
        let lists = format!("ply\nformat {enc} 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nelement nothing 1000000000000\nelement blob 1\nproperty list uint uchar data\nend_header\n");
        let mut bytes = lists.into_bytes();
        bytes.extend(if enc == "ascii" {
            b"4000000000 0 0".to_vec()
        } else {
            vec![0xff; 6]
        });
        assert!(err(&bytes).contains("unexpected end of file"), "{enc}");
    }
}

#[test]
fn texture_coordinates_from_any_named_pair_and_encoding() {
    let face = "element face 2\nproperty list uchar int vertex_indices\n";
    for (pair, ty) in [
        (["u", "v"], "float"),
        (["s", "t"], "double"),
        (["texture_u", "texture_v"], "float32"),
        (["texture_s", "texture_t"], "float64"),
    ] {
        // The pair between other properties, in reverse order: found by name.
        let header = format!(
            "element vertex 4\nproperty {ty} {}\nproperty float x\nproperty float y\n\
             property float z\nproperty uchar alpha\nproperty {ty} {}\n{face}",
            pair[1], pair[0]
        );
        let items: Vec<Item> = (0..4)
            .map(|i| {
                let i = i as f64;
                let (u, v) = (0.25 * i, 1.0 - 0.5 * i);
                vec![
                    (ty, v),
                    ("float", i),
                    ("float", 0.),
                    ("float", 0.),
                    ("uchar", 9.),
                    (ty, u),
                ]
            })
            .chain([
                vec![("uchar", 3.), ("int", 0.), ("int", 1.), ("int", 2.)],
                vec![
                    ("uchar", 4.),
                    ("int", 3.),
                    ("int", 2.),
                    ("int", 1.),
                    ("int", 0.),
                ],
            ])
            .collect();
        let want: Vec<Vec2> = (0..4)
            .map(|i| Vec2::new(0.25 * i as f32, 1.0 - 0.5 * i as f32))
            .collect();
        for enc in ENCODINGS {
            let m = mesh(&file(enc, &header, &items));
            assert_eq!(m.uvs, want, "{enc} {pair:?}");
            assert_eq!(m.triangles, [[0, 1, 2], [3, 2, 1], [3, 1, 0]]);
            assert_eq!(
                m.triangle_uvs, m.triangles,
                "a corner's coordinates are its vertex's"
            );
            assert!(m.normals.is_empty() && m.triangle_normals.is_empty());
            assert!(m.warnings.is_empty(), "{:?}", m.warnings);
        }
    }
}

#[test]
fn texture_coordinate_pairs_must_be_complete() {
    let tail = "end_header\n0 0 0 1\n1 0 0 1\n0 1 0 1\n";
    // One of a pair: a warning, and no coordinates.
    let text = format!("ply\nformat ascii 1.0\n{XYZ}property float u\n{tail}");
    let m = mesh(text.as_bytes());
    assert!(m.uvs.is_empty() && m.triangle_uvs.is_empty());
    assert_eq!(
        m.warnings[0].to_string(),
        "t.ply:3: warning: texture coordinates ignored: `u` without `v`"
    );
    // A half pair beside a complete one is ignored without a word.
    let text = format!(
        "ply\nformat ascii 1.0\n{XYZ}property float t\nproperty float texture_u\n\
         property float texture_v\nelement face 1\nproperty list uchar int vertex_indices\n\
         end_header\n0 0 0 9 0.5 1\n1 0 0 9 0.5 1\n0 1 0 9 0.5 1\n3 0 1 2\n"
    );
    let m = mesh(text.as_bytes());
    assert_eq!(m.uvs, [Vec2::new(0.5, 1.0); 3]);
    assert_eq!(m.triangle_uvs, [[0, 1, 2]]);
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    let text = format!(
        "ply\nformat ascii 1.0\n{XYZ}property list uchar float u\nproperty float v\nend_header\n"
    );
    assert_eq!(
        err(text.as_bytes()),
        "t.ply:7: property: vertex property `u` must not be a list"
    );
    let text = format!(
        "ply\nformat ascii 1.0\n{XYZ}property double u\nproperty double v\nend_header\n\
         0 0 0 0 0\n1 0 0 1e300 0\n0 1 0 0 0\n"
    );
    assert_eq!(
        err(text.as_bytes()),
        "t.ply:11: vertex: item 1, property `u`: value 1e300 is not a finite number in f32 range"
    );
}
