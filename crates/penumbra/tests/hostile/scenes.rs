//! Hostile scene files: truncation, garbage, huge numbers, nesting, line endings, encodings,
//! bad indices, transforms, triangles, radii and lights, empty scenes, missing mesh files.

use super::*;

#[test]
fn truncated_scenes_fail_with_file_and_line_or_parse() {
    // Cut at every byte: never a panic; an error always names the file and a line in range.
    let lines = SCENE.lines().count();
    for cut in 0..SCENE.len() {
        match parse(&SCENE[..cut]) {
            Ok(_) => {}
            Err(e) => {
                let msg = e.to_string();
                let line: usize = msg
                    .strip_prefix("t.test:")
                    .and_then(|r| r.split(':').next())
                    .and_then(|n| n.parse().ok())
                    .unwrap_or_else(|| panic!("no file:line in {msg:?}"));
                assert!((1..=lines).contains(&line), "{msg}");
            }
        }
    }
    assert_eq!(
        err("size 8 6\ncamera 0 0 5 0 0"),
        "t.test:2: camera: expected 10 arguments (fromx fromy fromz atx aty atz upx upy upz \
         fovy), got 5"
    );
    assert_eq!(
        err(&format!("{HEADER}sphere 0 0 0 1\ntri 0 1")),
        "t.test:4: tri: expected 3 arguments (i j k), got 2"
    );
    // Cut before the camera: parses, but cannot be built.
    let e = parse_ok("size 8 6\n").builder.build().unwrap_err();
    assert_eq!(
        e.to_string(),
        "the scene has no camera (add a `camera` command)"
    );
}

#[test]
fn binary_garbage_is_refused_with_line_and_column() {
    let mut rng = Pcg32::new(9, 9);
    let bytes: Vec<u8> = (0..65536).map(|_| rng.next_u32() as u8).collect();
    let e = test_scene::parse_bytes("g.test", &bytes, ParseOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("g.test:"), "{e}");
    assert!(
        e.contains("is not valid UTF-8 (scene files are UTF-8 text; other bytes may appear only in comments)"),
        "{e}"
    );
    assert!(e.contains(" at column "), "{e}");
    // Printable garbage is UTF-8: every line is an unknown command, warned about up to the
    // cap, then counted.
    let text: String = (0..200_000)
        .map(|i| {
            let c = (b'a' + (rng.next_u32() % 26) as u8) as char;
            if i % 7 == 6 {
                '\n'
            } else {
                c
            }
        })
        .collect();
    let (p, peak) = peak_during(|| parse(&text));
    let p = p.unwrap();
    let w = warnings(&p);
    assert_eq!(w.len(), MAX_WARNINGS + 2, "capped, plus two closing notes");
    assert!(
        w[0].starts_with("t.test:1: warning: unknown command `"),
        "{}",
        w[0]
    );
    let lines = text.lines().count();
    assert!(
        w[MAX_WARNINGS].ends_with(&format!(
            "warning: {} more warnings not listed (only the first {MAX_WARNINGS} are kept)",
            lines - MAX_WARNINGS
        )),
        "{}",
        w[MAX_WARNINGS]
    );
    assert!(w[MAX_WARNINGS + 1].contains("the scene has no geometry"));
    assert!(peak < 1 << 20, "warnings take bounded memory: {peak} bytes");
    // In strict mode the first line is an error.
    let e = test_scene::parse("t.test", &text, ParseOptions { strict: true }).unwrap_err();
    assert!(e.to_string().starts_with("t.test:1: "), "{e}");
    assert!(
        e.to_string().ends_with(": unknown command (strict mode)"),
        "{e}"
    );
}

#[test]
fn huge_and_non_finite_numbers_are_named() {
    for (text, want) in [
        ("size 99999999999999999999 10\n", "t.test:1: size: argument 1 `99999999999999999999` is out of the 64-bit integer range"),
        ("size 4294967296 1\n", "t.test:1: size: image dimensions must fit in 32 bits"),
        ("size 10 -5\n", "t.test:1: size: argument 2 must be at least 1, got -5"),
        ("sphere 0 0 0 1e39\n", "t.test:1: sphere: argument 4 `1e39` is not a finite number in f32 range"),
        ("sphere nan 0 0 1\n", "t.test:1: sphere: argument 1 `nan` is not a finite number in f32 range"),
        ("vertex 0 inf 0\n", "t.test:1: vertex: argument 2 `inf` is not a finite number in f32 range"),
        ("vertex 0 -infinity 0\n", "t.test:1: vertex: argument 2 `-infinity` is not a finite number in f32 range"),
        ("translate 1e400 0 0\n", "t.test:1: translate: argument 1 `1e400` is not a finite number in f32 range"),
        ("camera 0 0 5 0 0 0 0 1 0 NaN\n", "t.test:1: camera: argument 10 `NaN` is not a finite number in f32 range"),
        ("maxverts 99999999999999999999\n", "t.test:1: maxverts: argument 1 `99999999999999999999` is out of the 64-bit integer range"),
        ("spp 1e3\n", "t.test:1: spp: argument 1 `1e3` is not an integer"),
        // Each factor is in range; their product overflows f32, where rendering happens.
        ("scale 1e30 1e30 1e30\nscale 1e30 1e30 1e30\nsphere 0 0 0 1\n", "t.test:3: sphere: the current transform is out of single-precision range (scales or translations too large or too small)"),
        ("translate 3e38 0 0\ntranslate 3e38 0 0\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\ntri 0 1 2\n", "t.test:6: tri: the current transform is out of single-precision range (scales or translations too large or too small)"),
        ("scale 1e-30 1e-30 1e-30\nscale 1e-30 1e-30 1e-30\nsphere 0 0 0 1\n", "t.test:3: sphere: the current transform is out of single-precision range (scales or translations too large or too small)"),
        ("translate 3e38 0 0\nsphere 3e38 0 0 1\n", "t.test:2: sphere: sphere centre in world space is not a finite number"),
        ("sphere 0 0 0 3e38\nscale 2 2 2\nsphere 0 0 0 3e38\n", "t.test:3: sphere: sphere radius must be a positive finite number, got inf"),
        ("scale 1 2 1\nsphere 0 0 0 3e38\n", "t.test:2: sphere: sphere extent in world space is not a finite number"),
    ] {
        assert_eq!(err(text), want, "{text:?}");
    }
    // Finite points whose difference overflows: named at the camera's line.
    assert_eq!(
        err("size 8 6\ncamera 3e38 0 0 -3e38 0 0 0 1 0 45\nsphere 0 0 0 1\n"),
        "t.test:2: camera: camera view direction is not a finite number"
    );
    // A huge but finite scene renders: the image is finite (black or lit), never NaN.
    let s = build(&format!(
        "{HEADER}point 1 1 3 1 1 1\nvertex -3e37 -3e37 0\nvertex 3e37 -3e37 0\nvertex 0 3e37 -1\ntri 0 1 2\n"
    ));
    assert!(render(&s).pixels.iter().all(|p| p.is_finite()));
}

#[test]
fn maxverts_and_maxdepth_cannot_make_us_allocate_or_stall() {
    let text = format!(
        "{HEADER}maxverts 9223372036854775807\nmaxvertnorms 9223372036854775807\nsphere 0 0 0 1\n"
    );
    let (p, peak) = peak_during(|| parse(&text));
    assert!(p.unwrap().warnings.is_empty());
    assert!(peak < 64 << 10, "maxverts allocates nothing: {peak} bytes");
    // Two facing perfect mirrors, a camera ray along their normal, and an absurd depth: cut
    // at MAX_DEPTH with a warning.
    let text = "size 1 1\ncamera 0 0 0 0 0 -1 0 1 0 30\nmaxdepth 2147483647\nspecular 1 1 1\n\
                ambient 0.1 0.1 0.1\nvertex -9 -9 -1\nvertex 9 -9 -1\nvertex 0 9 -1\ntri 0 1 2\n\
                vertex -9 -9 1\nvertex 9 -9 1\nvertex 0 9 1\ntri 3 4 5\n";
    let p = parse_ok(text);
    assert_eq!(
        warnings(&p),
        [format!(
            "t.test:3: warning: maxdepth 2147483647 is more than {MAX_DEPTH}; using {MAX_DEPTH}"
        )]
    );
    let scene = p.builder.build().unwrap();
    assert_eq!(scene.settings.max_depth, MAX_DEPTH);
    let start = Instant::now();
    let (image, stats) =
        penumbra::render(&scene, &RenderOptions::default(), &|_, _| {}, None).unwrap();
    println!(
        "a pixel between two mirrors: {} rays in {:?}",
        stats.rays,
        start.elapsed()
    );
    assert_eq!(
        stats.rays,
        MAX_DEPTH as u64 + 1,
        "the camera ray and MAX_DEPTH reflections"
    );
    assert!(image.pixels.iter().all(|p| p.is_finite()));
}

#[test]
fn deep_push_nesting_is_capped_in_bounded_memory() {
    let text = "pushTransform\n".repeat(1_000_000);
    let start = Instant::now();
    let (r, peak) = peak_during(|| parse(&text));
    let e = r.unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "t.test:{}: pushTransform: more than {MAX_TRANSFORM_DEPTH} nested pushTransform \
             (popTransform missing?)",
            MAX_TRANSFORM_DEPTH + 1
        )
    );
    assert!(peak < 8 << 20, "the stack is capped: {peak} bytes");
    println!("1,000,000 pushTransform: refused in {:?}", start.elapsed());
    // The cap itself is fine, balanced or not.
    let mut ok = String::from(HEADER);
    ok += &"pushTransform\ntranslate 0 0 0.0001\n".repeat(MAX_TRANSFORM_DEPTH);
    ok += "sphere 0 0 0 1\n";
    ok += &"popTransform\n".repeat(MAX_TRANSFORM_DEPTH);
    ok += "sphere 0 0 0 1\n";
    let s = build(&ok);
    assert_eq!(s.counts().spheres, 2);
    assert_eq!(
        err(&format!(
            "{HEADER}pushTransform\npopTransform\npopTransform\n"
        )),
        "t.test:5: popTransform: transform stack is empty (more popTransform than pushTransform)"
    );
}

#[test]
fn a_million_line_scene_parses_builds_and_renders() {
    // 250,000 vertices and triangles, with comments, blank lines and repeated state between.
    let mut text = String::from(
        "# a million lines\nsize 16 12\ncamera 0 0 3 0 0 0 0 1 0 45\npoint 0 0 3 1 1 1\n",
    );
    let n = 250_000;
    for i in 0..n {
        let x = (i % 500) as f32 / 250.0 - 1.0;
        let y = (i / 500) as f32 / 250.0 - 1.0;
        let _ = writeln!(text, "vertex {x} {y} {}", (i % 3) as f32 * 0.01);
        if i % 2 == 0 {
            text.push_str("# comment\n");
        } else {
            text.push('\n');
        }
        text.push_str("diffuse 0.5 0.5 0.5\n");
        if i >= 2 {
            let _ = writeln!(text, "tri {} {} {}", i - 2, i - 1, i);
        } else {
            text.push_str("ambient 0 0 0\n");
        }
    }
    let lines = text.lines().count();
    assert!(lines >= 1_000_000, "{lines} lines");
    let start = Instant::now();
    let p = parse_ok(&text);
    let parsed = start.elapsed();
    let degenerate = p.builder.degenerate_triangles();
    let scene = p.builder.build().unwrap();
    let image = render(&scene);
    println!(
        "{lines} lines: parsed in {parsed:?}, built and rendered in {:?}",
        start.elapsed() - parsed
    );
    assert_eq!(scene.counts().triangles + degenerate, n - 2);
    assert!(image.pixels.iter().any(|p| p.max_element() > 0.0));
    // No timing assertion beyond a sanity bound: quadratic work would take hours.
    assert!(start.elapsed().as_secs() < 120);
}

#[test]
fn mixed_line_endings_read_as_lines() {
    let plain = build(SCENE);
    // Every third line ends in \r\n, every third in a lone \r.
    let mixed: String = SCENE
        .lines()
        .enumerate()
        .map(|(i, l)| format!("{l}{}", ["\n", "\r\n", "\r"][i % 3]))
        .collect();
    let s = build(&mixed);
    assert_eq!(s.counts(), plain.counts());
    assert_eq!(s.bounds(), plain.bounds());
    assert_eq!(render(&s), render(&plain));
    // Line numbers count every kind of ending.
    assert_eq!(
        err("size 8 6\r\ncamera 0 0 5 0 0 0 0 1 0 45\rsphere 0 0 0\nvertex 0 0 0\n"),
        "t.test:3: sphere: expected 4 arguments (x y z radius), got 3"
    );
    // Only lone \r (old Mac files).
    let mac = SCENE.replace('\n', "\r");
    assert_eq!(build(&mac).counts(), plain.counts());
    // OBJ and MTL too.
    let m = obj::parse("t.obj", "v 0 0 0\rv 1 0 0\r\nv 0 1 0\nf 1 2 3\r", None).unwrap();
    assert_eq!((m.positions.len(), m.triangles.len()), (3, 1));
    assert_eq!(
        obj::parse("t.obj", "v 0 0 0\rv 1 0\r\nf 1 2 3\r", None)
            .unwrap_err()
            .to_string(),
        "t.obj:2: v: expected 3 to 4 arguments (x y z [w]), got 2"
    );
    let mtl = obj::parse_mtl(
        "t.mtl",
        "newmtl a\rKd 1 0 0\r\nnewmtl b\nKs 0 1 0\r",
        &mut Vec::new(),
    )
    .unwrap();
    assert_eq!(mtl[0].diffuse, Some(Vec3::X));
    assert_eq!(mtl[1].specular, Some(Vec3::Y));
    // A PLY header needs \n (its binary body starts right after it): a lone \r is named.
    let e = ply::parse("t.ply", b"ply\rformat ascii 1.0\r")
        .unwrap_err()
        .to_string();
    assert!(e.contains("lone carriage return"), "{e}");
    let crlf = ply::parse("t.ply", b"ply\r\nformat ascii 1.0\r\nelement vertex 1\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\nend_header\r\n1 2 3\r\n").unwrap();
    assert_eq!(crlf.positions, [Vec3::new(1.0, 2.0, 3.0)]);
}

#[test]
fn byte_order_marks_are_skipped() {
    let plain = build(SCENE);
    let with_bom = format!("\u{feff}{SCENE}");
    let p = parse_ok(&with_bom);
    assert!(p.warnings.is_empty(), "{:?}", p.warnings);
    assert_eq!(p.builder.build().unwrap().counts(), plain.counts());
    let p =
        test_scene::parse_bytes("t.test", with_bom.as_bytes(), ParseOptions::default()).unwrap();
    assert!(p.warnings.is_empty());
    let m = obj::parse(
        "t.obj",
        "\u{feff}v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        None,
    )
    .unwrap();
    assert!(m.warnings.is_empty() && m.triangles.len() == 1);
    let m = ply::parse("t.ply", b"\xEF\xBB\xBFply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n").unwrap();
    assert_eq!(m.positions.len(), 1);
}

#[test]
fn non_utf8_bytes_are_named_or_tolerated() {
    // In a comment (the whole line or its end), other bytes are tolerated; in a command they
    // are named.
    let latin1 = [
        HEADER.as_bytes(),
        b"# caf\xe9\nsphere 0 0 0 1 # \xe9t\xe9\n",
    ]
    .concat();
    let p = test_scene::parse_bytes("t.test", &latin1, ParseOptions { strict: true }).unwrap();
    assert_eq!(p.builder.build().unwrap().counts().spheres, 1);
    let e = test_scene::parse_bytes("t.test", b"size 8 6\ncaf\xe9\n", ParseOptions::default())
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "t.test:2: (file): byte 0xe9 at column 4 is not valid UTF-8 (scene files are UTF-8 \
         text; other bytes may appear only in comments)"
    );
    let e = test_scene::parse_bytes(
        "t.test",
        b"size 8 6\r\rsphere 0 0 \xff 1",
        ParseOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("t.test:3: (file): byte 0xff at column 12 "),
        "{e}"
    );
    // OBJ: stray Latin-1 in names and comments is replaced, not fatal; in a number it is named.
    let m = obj::parse(
        "t.obj",
        &String::from_utf8_lossy(b"# caf\xe9\ng caf\xe9\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
        None,
    )
    .unwrap();
    assert_eq!(m.triangles.len(), 1);
    let e = obj::parse("t.obj", &String::from_utf8_lossy(b"v 0 \xff 0\n"), None)
        .unwrap_err()
        .to_string();
    assert_eq!(e, "t.obj:1: v: argument 2 `\u{fffd}` is not a number");
    let e = ply::parse("t.ply", b"ply\nformat ascii 1.0\ncomment caf\xe9\n")
        .unwrap_err()
        .to_string();
    assert_eq!(e, "t.ply:3: (header): a header line is not ASCII text");
}

#[test]
fn indices_out_of_range_are_named() {
    assert_eq!(
        err(&format!(
            "{HEADER}vertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\ntri 0 1 3\n"
        )),
        "t.test:6: tri: vertex index 3 out of range (3 vertexs declared so far)"
    );
    assert_eq!(
        err(&format!("{HEADER}vertex 0 0 0\ntri 0 -1 0\n")),
        "t.test:4: tri: vertex index -1 out of range (1 vertexs declared so far)"
    );
    assert_eq!(
        err(&format!("{HEADER}trinormal 0 0 9223372036854775807\n")),
        "t.test:3: trinormal: vertexnormal index 0 out of range (0 vertexnormals declared so far)"
    );
    assert_eq!(
        obj::parse("t.obj", "v 0 0 0\nf 1 1 99999999999999999999\n", None).unwrap_err().to_string(),
        "t.obj:2: f: vertex index `99999999999999999999` in corner `99999999999999999999` is not an integer"
    );
    let e = ply::parse("t.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n").unwrap_err().to_string();
    assert_eq!(e, "t.ply:13: face: item 0, property `vertex_indices`: vertex index 7 out of range: 3 vertices declared");
}

#[test]
fn singular_transforms_are_refused() {
    for (text, want) in [
        ("scale 0 1 1\n", "t.test:1: scale: scale factors must be non-zero (the transform would be singular)"),
        ("rotate 0 0 0 45\n", "t.test:1: rotate: rotation axis must not be zero"),
        ("scale 1e-300 1 1\nsphere 0 0 0 1\n", "t.test:1: scale: argument 1 `1e-300` is not a finite number in f32 range"),
        ("scale 1e-30 1e-30 1e-30\nscale 1e-30 1e-30 1e-30\nscale 1e-30 1e-30 1e-30\nscale 1e-30 1e-30 1e-30\nsphere 0 0 0 1\n", "t.test:5: sphere: the current transform is singular (a zero scale?)"),
    ] {
        let got = err(text);
        // 1e-300 is a finite f64 within f32's magnitude: it is accepted and makes the matrix
        // singular at the object.
        if text.starts_with("scale 1e-300") {
            assert_eq!(got, "t.test:2: sphere: the current transform is singular (a zero scale?)");
        } else {
            assert_eq!(got, want, "{text:?}");
        }
    }
}

#[test]
fn degenerate_triangles_are_skipped_counted_or_never_hit() {
    let mut text = String::from(HEADER);
    text += "vertex 0 0 0\nvertex 1 0 0\nvertex 2 0 0\nvertex 0 1 0\n";
    text += &"tri 0 1 2\n".repeat(3000);
    text += "tri 0 1 3\n";
    let p = parse_ok(&text);
    let w = warnings(&p);
    assert_eq!(p.builder.degenerate_triangles(), 3000);
    assert_eq!(w.len(), MAX_WARNINGS + 2);
    assert_eq!(
        w[0],
        "t.test:7: warning: degenerate triangle (zero area) skipped"
    );
    assert!(
        w[MAX_WARNINGS].ends_with("2000 more warnings not listed (only the first 1000 are kept)")
    );
    assert!(w[MAX_WARNINGS + 1].ends_with("3000 degenerate triangles (zero area) skipped in all"));
    assert_eq!(p.builder.build().unwrap().counts().triangles, 1);
    // Meshes keep them (triangle numbers are the file's) but a ray through one never hits.
    let m = obj::parse(
        "t.obj",
        "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\nf 2 2 2\n",
        None,
    )
    .unwrap();
    let tm = TriangleMesh::new(m.positions.clone(), m.triangles.clone()).unwrap();
    for kind in penumbra::accel::AccelKind::ALL {
        let accel = MeshAccel::build(&tm, kind);
        // Along the degenerate triangle's segment (y = 0): only triangle 1's edge is there.
        let h = accel
            .intersect(&tm, &Ray::new(Vec3::new(0.5, 0.5, 1.0), -Vec3::Z))
            .unwrap();
        assert_eq!(h.prim, 1, "{kind:?}");
        let grazing = accel.intersect(&tm, &Ray::new(Vec3::new(1.5, 0.0, 1.0), -Vec3::Z));
        assert!(grazing.is_none_or(|h| h.prim == 1), "{kind:?}: {grazing:?}");
    }
}

#[test]
fn bad_radii_and_lights_are_refused() {
    for (text, want) in [
        (
            "sphere 0 0 0 0\n",
            "t.test:1: sphere: radius must be positive, got 0",
        ),
        (
            "sphere 0 0 0 -1\n",
            "t.test:1: sphere: radius must be positive, got -1",
        ),
        (
            "sphere 0 0 0 -0\n",
            "t.test:1: sphere: radius must be positive, got -0",
        ),
        (
            "point 0 0 0 -1 1 1\n",
            "t.test:1: point: colour components must not be negative",
        ),
        (
            "directional 0 0 1 1 -0.5 1\n",
            "t.test:1: directional: colour components must not be negative",
        ),
        (
            "directional 0 0 0 1 1 1\n",
            "t.test:1: directional: light direction must not be zero",
        ),
        (
            "quadLight 0 0 0 1 0 0 0 1 0 1 1 -1\n",
            "t.test:1: quadLight: colour components must not be negative",
        ),
        (
            "quadLight 0 0 0 1 0 0 2 0 0 1 1 1\n",
            "t.test:1: quadLight: the light's edges are parallel or zero (no area)",
        ),
        (
            "attenuation 1 -1 0\n",
            "t.test:1: attenuation: coefficients must be non-negative and not all zero",
        ),
        (
            "attenuation 0 0 0\n",
            "t.test:1: attenuation: coefficients must be non-negative and not all zero",
        ),
        (
            "shininess -2\n",
            "t.test:1: shininess: shininess must not be negative, got -2",
        ),
        (
            "diffuse 1 1 -1\n",
            "t.test:1: diffuse: colour components must not be negative",
        ),
        (
            "gamma 0\n",
            "t.test:1: gamma: gamma must be positive, got 0",
        ),
        (
            "size 8 6\ncamera 0 0 5 0 0 0 0 1 0 180\nsphere 0 0 0 1\n",
            "t.test:2: camera: fovy must be between 0 and 180 degrees (exclusive)",
        ),
    ] {
        assert_eq!(err(text), want, "{text:?}");
    }
    // MTL: a negative colour or exponent is ignored with a warning; the rest of the file counts.
    let mut w = Vec::new();
    let m = obj::parse_mtl("t.mtl", "newmtl a\nKd -1 0 0\nKs 0.5\nNs -3\n", &mut w).unwrap();
    assert_eq!(
        (m[0].diffuse, m[0].specular, m[0].shininess),
        (None, Some(Vec3::splat(0.5)), None)
    );
    let w: Vec<String> = w.iter().map(|w| w.to_string()).collect();
    assert_eq!(
        w,
        [
            "t.mtl:2: warning: `Kd` with a negative component ignored",
            "t.mtl:4: warning: negative exponent `Ns -3` ignored"
        ]
    );
}

#[test]
fn empty_scenes_warn_and_render_the_background() {
    for text in [
        HEADER.to_string(),
        format!("{HEADER}point 0 0 3 1 1 1\nvertex 0 0 0\nvertex 1 1 1\nvertex 2 2 2\ntri 0 1 2\n"),
        // An empty mesh file placed: no triangles to hit.
        format!("{HEADER}directional 0 0 1 1 1 1\nmesh empty.obj\n"),
    ] {
        let dir = std::env::temp_dir().join(format!("penumbra-empty-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("empty.obj"), "# nothing\n").unwrap();
        let file = dir.join("s.test").display().to_string();
        let p = test_scene::parse(&file, &text, ParseOptions::default()).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        let w = warnings(&p);
        let last = w.last().expect("a warning");
        assert!(
            last.ends_with(
                "warning: the scene has no geometry (no sphere, tri, trinormal, quadLight, mesh \
                 with triangles or other primitive): the image will show only the background"
            ),
            "{last}"
        );
        let image = render(&p.builder.build().unwrap());
        assert_eq!(image.pixels.len(), 48);
        assert!(image.pixels.iter().all(|p| *p == Vec3::ZERO));
    }
    // A quad light is visible geometry: no warning.
    let p = parse_ok(&format!("{HEADER}quadLight -1 -1 0 2 0 0 0 2 0 1 1 1\n"));
    assert!(p.warnings.is_empty(), "{:?}", p.warnings);
}

#[test]
fn mesh_files_missing_or_unknown_are_named_at_the_scene_line() {
    let dir = std::env::temp_dir().join(format!("penumbra-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("s.test").display().to_string();
    let run = |text: &str| test_scene::parse(&file, text, ParseOptions::default()).map(|_| ());
    let e = run(&format!("{HEADER}mesh missing.obj\n"))
        .unwrap_err()
        .to_string();
    let missing = dir.join("missing.obj");
    assert!(
        e.starts_with(&format!(
            "{file}:3: mesh: cannot read mesh {}: ",
            missing.display()
        )),
        "{e}"
    );
    let e = run(&format!("{HEADER}\n\nmesh model.stl\n"))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with(&format!("{file}:5: mesh: "))
            && e.ends_with("unknown mesh format (expected a .obj or .ply file)"),
        "{e}"
    );
    std::fs::write(dir.join("bad.obj"), "v 0 0 0\nf 1 1 2\n").unwrap();
    let e = run(&format!("{HEADER}mesh bad.obj\n"))
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        format!(
            "{}: f: vertex index 2 in corner `2` is out of range: 1 vertices declared so far",
            dir.join("bad.obj:2").display()
        )
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
