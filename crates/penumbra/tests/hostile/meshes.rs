//! Hostile mesh files: million-line OBJ and PLY, truncated and corrupt binary PLY,
//! pathological headers, allocation in proportion to the input.

use super::*;

#[test]
fn a_million_line_obj_and_ascii_ply_parse() {
    let mut obj_text = String::new();
    let mut ply_body = String::new();
    let n = 500_000;
    for i in 0..n {
        let (x, y) = ((i % 1000) as f32, (i / 1000) as f32);
        let _ = writeln!(obj_text, "v {x} {y} {}", i % 2);
        let _ = writeln!(ply_body, "{x} {y} {}", i % 2);
    }
    for i in 0..n - 2 {
        let _ = writeln!(obj_text, "f {} {} {}", i + 1, i + 2, i + 3);
        let _ = writeln!(ply_body, "3 {} {} {}", i, i + 1, i + 2);
    }
    let start = Instant::now();
    let m = obj::parse("big.obj", &obj_text, None).unwrap();
    let t_obj = start.elapsed();
    assert_eq!((m.positions.len(), m.triangle_count()), (n, n - 2));
    let ply_text = format!(
        "ply\nformat ascii 1.0\nelement vertex {n}\nproperty float x\nproperty float y\n\
         property float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n{ply_body}",
        n - 2
    );
    let start = Instant::now();
    let m2 = ply::parse("big.ply", ply_text.as_bytes()).unwrap();
    println!(
        "1M-line OBJ in {t_obj:?}, 1M-line ascii PLY in {:?}",
        start.elapsed()
    );
    assert_eq!(m2.positions, m.positions);
    assert_eq!(m2.triangles, m.triangles);
}

/// A small mesh as binary PLY of either byte order, with the armadillo's layout.
fn binary_ply(big: bool, vertices: &[Vec3], faces: &[[u32; 3]]) -> Vec<u8> {
    let enc = if big {
        "binary_big_endian"
    } else {
        "binary_little_endian"
    };
    let mut out = format!(
        "ply\nformat {enc} 1.0\nelement vertex {}\nproperty float x\nproperty float y\n\
         property float z\nelement face {}\nproperty uchar intensity\n\
         property list uchar int vertex_indices\nend_header\n",
        vertices.len(),
        faces.len()
    )
    .into_bytes();
    let f32b = |v: f32| {
        if big {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        }
    };
    let i32b = |v: i32| {
        if big {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        }
    };
    for v in vertices {
        for c in v.to_array() {
            out.extend(f32b(c));
        }
    }
    for f in faces {
        out.extend([7u8, 3]);
        for &i in f {
            out.extend(i32b(i as i32));
        }
    }
    out
}

#[test]
fn truncated_and_corrupt_ply_fail_at_once() {
    let vertices: Vec<Vec3> = (0..40)
        .map(|i| Vec3::new(i as f32, (i * i) as f32, 1.0))
        .collect();
    let faces: Vec<[u32; 3]> = (0..38).map(|i| [i, i + 1, i + 2]).collect();
    for big in [false, true] {
        let full = binary_ply(big, &vertices, &faces);
        let whole = ply::parse("t.ply", &full).unwrap();
        assert_eq!(whole.triangles, faces);
        let body = full.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
        // Every truncation of the body is refused: where the counts cannot fit in the bytes
        // left, before any item is read; otherwise (lists may be empty, so the check before
        // reading is a lower bound) at the item that runs out, with its byte offset.
        for cut in body..full.len() {
            let e = ply::parse("t.ply", &full[..cut]).unwrap_err().to_string();
            let early = e.contains(": element: the header declares ")
                && e.ends_with("(truncated file or corrupt count)");
            let late = e.starts_with("t.ply:7: face: item ")
                && e.contains("unexpected end of file at byte ");
            assert!(early || late, "cut at {cut}: {e}");
        }
        // A corrupt count that the bytes cannot hold: refused without allocating for it.
        let corrupt = String::from_utf8_lossy(&full[..body])
            .replace("element face 38", "element face 4000000000")
            .into_bytes();
        let mut corrupt = corrupt;
        corrupt.extend_from_slice(&full[body..]);
        let (r, peak) = peak_during(|| ply::parse("t.ply", &corrupt));
        let e = r.unwrap_err().to_string();
        assert!(
            e.starts_with("t.ply:7: element: the header declares 4000000000 items"),
            "{e}"
        );
        assert!(peak < 64 << 10, "{peak} bytes");
        // A face list count of 255 with too few bytes after it.
        let mut bad = full.clone();
        let first_face = body + 40 * 12;
        bad[first_face + 1] = 255;
        let e = ply::parse("t.ply", &bad).unwrap_err().to_string();
        assert!(e.starts_with("t.ply:7: face: item 0 (at byte "), "{e}");
    }
}

#[test]
fn pathological_headers_and_keywords_stay_linear() {
    // 200,000 properties in one PLY element: duplicate names are found with a set.
    let mut h = String::from("ply\nformat ascii 1.0\nelement thing 0\n");
    for i in 0..200_000 {
        let _ = writeln!(h, "property float p{i}");
    }
    h.push_str("end_header\n");
    let start = Instant::now();
    let m = ply::parse("t.ply", h.as_bytes()).unwrap();
    assert_eq!(m.triangle_count(), 0);
    println!("200,000 PLY properties in {:?}", start.elapsed());
    // 200,000 distinct unknown OBJ keywords: reported up to a cap, then counted.
    let mut o = String::new();
    for i in 0..200_000 {
        let _ = writeln!(o, "k{i} 1 2 3");
    }
    o.push_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    let start = Instant::now();
    let (m, peak) = peak_during(|| obj::parse("t.obj", &o, None).unwrap());
    println!("200,000 unknown OBJ keywords in {:?}", start.elapsed());
    assert_eq!(m.triangle_count(), 1);
    assert_eq!(m.warnings.len(), 101);
    assert_eq!(
        m.warnings[100].to_string(),
        "t.obj:200004: warning: 199900 more lines with unknown keywords ignored (is this an OBJ file?)"
    );
    assert!(peak < 1 << 20, "{peak} bytes");
    // One library named 100,000 times is read (and warned about) once.
    let o = "mtllib lib.mtl\n".repeat(100_000);
    let m = obj::parse("t.obj", &o, None).unwrap();
    assert_eq!(m.warnings.len(), 1);
}

#[test]
fn parsed_meshes_allocate_in_proportion_to_their_bytes() {
    // The worst cases: short face corners, and tiny PLY vertices and faces.
    let mut o = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    for _ in 0..20_000 {
        o.push_str("f 1 2 3 1 2 3 1 2 3 1 2 3 1 2 3 1 2 3 1 2 3\n");
    }
    let (m, peak) = peak_during(|| obj::parse("t.obj", &o, None).unwrap());
    assert_eq!(m.triangle_count(), 20_000 * 19);
    let per_byte = peak as f64 / o.len() as f64;
    println!("OBJ fans: {per_byte:.1} bytes held per input byte");
    assert!(per_byte < 64.0, "{per_byte}");
    let mut p = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty uchar x\n\
                  property uchar y\nproperty uchar z\nproperty uchar nx\nproperty uchar ny\n\
                  property uchar nz\nelement face 100000\nproperty list uchar uchar vertex_indices\n\
                  end_header\n"
        .to_vec();
    p.extend([0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 1, 0, 1, 0, 0, 0, 1]);
    for _ in 0..100_000 {
        p.extend([3, 0, 1, 2]);
    }
    let (m, peak) = peak_during(|| ply::parse("t.ply", &p).unwrap());
    assert_eq!(m.triangle_count(), 100_000);
    let per_byte = peak as f64 / p.len() as f64;
    println!("PLY uchar faces: {per_byte:.1} bytes held per input byte");
    assert!(per_byte < 64.0, "{per_byte}");
    let _ = MeshData::default();
}
