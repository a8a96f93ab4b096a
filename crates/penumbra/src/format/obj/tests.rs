//! Tests of the OBJ and MTL readers.

use super::*;
use crate::math::{Vec2, Vec3};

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
    let u = [NO_UV; 3];
    #[rustfmt::skip]
    let uv = [u, [0, 1, 2], [0, 2, 0], u, [0, 1, 2], [0, 2, 2], [0, 2, 0], u, u];
    assert_eq!(
        m.triangle_uvs, uv,
        "a face has texture coordinates when all its corners do"
    );
    assert_eq!(m.uvs, [Vec2::ZERO, Vec2::X, Vec2::ONE]);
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
fn texture_coordinates_by_corner_in_fan_order() {
    // Coordinates stored as given (w dropped, v 0 where absent), not flipped.
    let text = format!(
        "{SQUARE}vt 0.25
vt 1 0.5 7
vt -2 3
vt 0.5 0.75
vn 0 0 1
         f 1/4 2/3 3/2 4/1
f -4/-1/1 -3/-2/1 -2/-3/1 -1/-4/1
f 1/1 2 3
f 4/2 3/3 2/4
"
    );
    let m = obj(&text);
    let want = [[0.25, 0.0], [1.0, 0.5], [-2.0, 3.0], [0.5, 0.75]].map(Vec2::from);
    assert_eq!(m.uvs, want);
    #[rustfmt::skip]
    let uv = [[3, 2, 1], [3, 1, 0], [3, 2, 1], [3, 1, 0], [NO_UV; 3], [1, 2, 3]];
    assert_eq!(m.triangle_uvs, uv);
    assert_eq!(m.triangles[1], [0, 2, 3]);
    assert!(m.warnings.iter().all(|w| !w.message.contains("texture")));
    // Declared but never used by a face: no per-triangle coordinates.
    let m = obj(&format!(
        "{SQUARE}vt 0 0
f 1 2 3
"
    ));
    assert_eq!((m.uvs.len(), m.triangle_uvs.len()), (1, 0));
    // Faces without them before the first face with them.
    let m = obj(&format!(
        "{SQUARE}f 1 2 3 4
vt 0 0
vt 1 0
vt 0 1
f 1/1 2/2 3/3
"
    ));
    assert_eq!(m.triangle_uvs, [[NO_UV; 3], [NO_UV; 3], [0, 1, 2]]);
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
vt 0 0 x => t.obj:1: vt: argument 3 `x` is not a number
vt 0 0 0 0 => t.obj:1: vt: expected 1 to 3 arguments (u [v [w]]), got 4
f 1 2 => t.obj:5: f: expected at least 3 vertices, got 2
f 1 0 2 => t.obj:5: f: vertex index 0 in corner `0`: indices start at 1 (or count back from -1)
f 1 2 5 => t.obj:5: f: vertex index 5 in corner `5` is out of range: 4 vertices declared so far
f 1 2 -5 => t.obj:5: f: vertex index -5 in corner `-5` is out of range: 4 vertices declared so far
f 1 2 3/1 => t.obj:5: f: texture coordinate index 1 in corner `3/1` is out of range: 0 texture coordinates declared so far
f 1 2 3/-1 => t.obj:5: f: texture coordinate index -1 in corner `3/-1` is out of range: 0 texture coordinates declared so far
f 1 2 3/x => t.obj:5: f: texture coordinate index `x` in corner `3/x` is not an integer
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

#[test]
fn the_first_face_keeps_its_normals_and_texture_coordinates() {
    let m =
        obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1\nf 3//1 2//1 1//1\n");
    assert_eq!(m.triangle_normals, [[0; 3]; 2]);
    assert_eq!(m.triangle_uvs, [[0; 3], [NO_UV; 3]]);
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
}
