use super::*;
use crate::geometry::{Sphere, Triangle};
use crate::scene::{BuildError, ImportanceSampling, NextEventEstimation, Shape};

fn tris(s: &Scene) -> Vec<Triangle> {
    let m = &s.meshes[0].mesh;
    (0..m.len() as u32).map(|i| m.triangle(i)).collect()
}

fn spheres(s: &Scene) -> Vec<Sphere> {
    s.objects
        .iter()
        .filter_map(|o| match o.shape {
            Shape::Sphere(sp) => Some(sp),
            _ => None,
        })
        .collect()
}

/// Materials of the analytic objects, in declaration order.
fn object_materials(s: &Scene) -> Vec<u32> {
    s.objects
        .iter()
        .filter(|o| !matches!(o.shape, Shape::Mesh { .. }))
        .map(|o| o.material)
        .collect()
}

fn parse_ok(text: &str) -> Parsed {
    parse("t.test", text, ParseOptions::default()).unwrap()
}

fn err(text: &str) -> String {
    match parse("t.test", text, ParseOptions::default()) {
        Ok(_) => panic!("expected an error for {text:?}"),
        Err(e) => e.to_string(),
    }
}

const HEADER: &str = "size 10 10\ncamera 0 0 5 0 0 0 0 1 0 45\n";

#[test]
fn lexer_handles_tabs_trailing_space_comments_and_crlf() {
    let p = parse_ok("# comment\n\n  size\t640 480  \r\n   # indented comment\ncamera 0 0 5 0 0 0 0 1 0 45 # trailing\n\rsphere 0 0 0 1\r");
    assert!(p.warnings.is_empty());
    let s = p.builder.build().unwrap();
    assert_eq!((s.settings.width, s.settings.height), (640, 480));
}

#[test]
fn every_course_command_is_accepted() {
    let text = format!(
        "{HEADER}maxdepth 3\noutput out.png\nmaxverts 3\nmaxvertnorms 3\nvertex 0 0 0\nvertex 1 0 0\n\
         vertex 0 1 0\nvertexnormal 0 0 0 0 0 1\nvertexnormal 1 0 0 0 0 1\nvertexnormal 0 1 0 0 0 1\n\
         ambient .1 .2 .3\ndiffuse 1 0 0\nspecular 0 1 0\nshininess 20\nemission 0 0 1\n\
         attenuation 1 0.5 0.25\npoint 1 2 3 1 1 1\ndirectional 0 0 1 .5 .5 .5\n\
         pushTransform\ntranslate 1 0 0\nrotate 0 0 1 90\nscale 2 2 2\ntri 0 1 2\ntrinormal 0 1 2\n\
         sphere 0 0 0 1\npopTransform\n\
         integrator raytracer\nquadLight 0 1 0 1 0 0 0 0 1 1 1 1\nlightsamples 4\nlightstratify on\n\
         spp 2\nnexteventestimation mis\nrussianroulette on\nimportancesampling brdf\nbrdf ggx\n\
         roughness 0.3\ngamma 2.2\n"
    );
    let p = parse_ok(&text);
    assert!(p.warnings.is_empty(), "{:?}", p.warnings);
    let s = p.builder.build().unwrap();
    assert_eq!(s.settings.max_depth, 3);
    assert_eq!(s.settings.output, "out.png");
    assert_eq!(s.settings.spp, 2);
    assert_eq!(s.settings.light_samples, 4);
    assert!(s.settings.light_stratify && s.settings.russian_roulette);
    assert_eq!(s.settings.nee, NextEventEstimation::Mis);
    assert_eq!(s.settings.importance_sampling, ImportanceSampling::Brdf);
    assert_eq!(s.settings.gamma, 2.2);
    let c = s.counts();
    assert_eq!(
        (c.triangles, c.smooth_triangles, c.spheres, c.ellipsoids),
        (2, 1, 1, 0)
    );
    assert_eq!(s.lights.len(), 3);
    match s.lights[0] {
        Light::Point { attenuation, .. } => assert_eq!(attenuation, Vec3::new(1.0, 0.5, 0.25)),
        _ => panic!("first light is the point light"),
    }
    // The triangle was transformed: T * R * S applied to (1,0,0) -> S: (2,0,0), R: (0,2,0),
    // T: (1,2,0).
    assert!((tris(&s)[0].p[1] - Vec3::new(1.0, 2.0, 0.0)).length() < 1e-5);
    // The sphere: centre (1,0,0) and radius 2 under a similarity.
    assert!((spheres(&s)[0].center - Vec3::new(1.0, 0.0, 0.0)).length() < 1e-6);
    assert!((spheres(&s)[0].radius - 2.0).abs() < 1e-6);
    let m = &s.materials[s.meshes[0].triangle_material[0] as usize];
    assert_eq!(m.ambient, Vec3::new(0.1, 0.2, 0.3));
    assert_eq!(m.shininess, 20.0);
    let last = &s.materials[*object_materials(&s).last().unwrap() as usize];
    assert_eq!(
        last.brdf,
        crate::material::BrdfKind::Phong,
        "brdf came after the objects"
    );
}

#[test]
fn material_is_captured_at_declaration() {
    let p = parse_ok(&format!(
        "{HEADER}diffuse 1 0 0\nsphere 0 0 0 1\ndiffuse 0 1 0\nsphere 3 0 0 1\nsphere 6 0 0 1\n"
    ));
    let s = p.builder.build().unwrap();
    let d: Vec<Vec3> = object_materials(&s)
        .iter()
        .map(|&m| s.materials[m as usize].diffuse)
        .collect();
    assert_eq!(d, [Vec3::X, Vec3::Y, Vec3::Y]);
    assert_eq!(s.materials.len(), 2, "unchanged state shares one material");
    assert_eq!(s.materials[0].ambient, Vec3::splat(0.2), "default ambient");
}

#[test]
fn push_pop_restores_and_nonuniform_scale_makes_ellipsoids() {
    let p = parse_ok(&format!(
        "{HEADER}pushTransform\nscale 1 2 1\nsphere 0 0 0 1\npopTransform\nsphere 0 0 0 1\n"
    ));
    let s = p.builder.build().unwrap();
    assert_eq!((s.counts().ellipsoids, s.counts().spheres), (1, 1));
    assert_eq!(spheres(&s)[0].radius, 1.0);
}

#[test]
fn analyticdirect_warns_of_ellipsoid_lights_it_cannot_integrate() {
    let scene = |integrator: &str, scale: &str| {
        format!("{HEADER}integrator {integrator}\nemission 1 1 1\nscale {scale}\nsphere 0 0 0 1\n")
    };
    let warned = |text: &str| {
        parse_ok(text)
            .warnings
            .iter()
            .any(|w| w.message.contains("no closed form"))
    };
    assert!(warned(&scene("analyticdirect", "1 2 1")));
    assert!(!warned(&scene("analyticdirect", "2 2 2")), "a sphere light");
    assert!(!warned(&scene("pathtracer", "1 2 1")));
}

#[test]
fn punctual_lights_without_light_sampling_in_the_path_tracer_are_warned_of() {
    let warned = |nee: &str, light: &str| {
        parse_ok(&format!(
            "{HEADER}integrator pathtracer\nnexteventestimation {nee}\n{light}\nsphere 0 0 0 1\n"
        ))
        .warnings
        .iter()
        .any(|w| {
            w.message
                .contains("light nothing, as no scattered ray can hit one")
        })
    };
    assert!(warned("off", "point 0 0 3 1 1 1"));
    assert!(warned("off", "spot 0 0 3 0 0 -1 1 1 1 10 20"));
    assert!(!warned("mis", "directional 0 0 1 1 1 1"));
    assert!(!warned("off", "quadLight 0 2 0 1 0 0 0 0 1 1 1 1"));
}

#[test]
fn attenuation_applies_to_later_point_lights_only() {
    let s = parse_ok(&format!(
        "{HEADER}point 0 0 0 1 1 1\nattenuation 0 0 1\npoint 0 0 0 1 1 1\n"
    ))
    .builder
    .build()
    .unwrap();
    let att: Vec<Vec3> = s
        .lights
        .iter()
        .map(|l| match l {
            Light::Point { attenuation, .. } => *attenuation,
            _ => unreachable!(),
        })
        .collect();
    assert_eq!(att, [Vec3::X, Vec3::Z]);
}

#[test]
fn spot_lights_keep_a_unit_direction_and_the_cosines_of_their_cones() {
    let s = parse_ok(&format!("{HEADER}spot 1 2 3 0 0 -2 4 5 6 30 60\n"))
        .builder
        .build()
        .unwrap();
    let Light::Spot {
        position,
        direction,
        color,
        cos_inner,
        cos_outer,
        falloff,
    } = s.lights[0]
    else {
        panic!("a spot light");
    };
    assert_eq!((position, direction), (Vec3::new(1.0, 2.0, 3.0), -Vec3::Z));
    assert_eq!(color, Vec3::new(4.0, 5.0, 6.0));
    assert!((cos_inner - 0.75f32.sqrt()).abs() < 1e-6 && (cos_outer - 0.5).abs() < 1e-6);
    assert_eq!(
        falloff,
        crate::light::SpotFalloff::Gltf,
        "the format's spots are glTF's"
    );
    assert!(s.has_punctual_lights());
}

#[test]
fn vertices_are_reused_under_several_transforms() {
    let s = parse_ok(&format!(
        "{HEADER}vertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\ntri 0 1 2\ntranslate 0 0 -1\ntri 0 1 2\n"
    ))
    .builder
    .build()
    .unwrap();
    assert_eq!(tris(&s)[1].p[0], Vec3::new(0.0, 0.0, -1.0));
    assert_eq!(tris(&s)[0].p[0], Vec3::ZERO);
}

#[test]
fn trinormal_normals_use_inverse_transpose() {
    let s = parse_ok(&format!(
        "{HEADER}vertexnormal 0 0 0 1 1 0\nvertexnormal 0 0 1 1 1 0\nvertexnormal 1 -1 0 1 1 0\n\
         scale 1 0.5 1\ntrinormal 0 1 2\n"
    ))
    .builder
    .build()
    .unwrap();
    let n = s.meshes[0].mesh.normals[0];
    assert!(
        (n - Vec3::new(1.0, 2.0, 0.0).normalize()).length() < 1e-6,
        "{n}"
    );
}

#[test]
fn unknown_commands_warn_with_line_or_fail_in_strict_mode() {
    let text = format!("{HEADER}frobnicate 1 2\nsphere 0 0 0 1\n");
    let p = parse_ok(&text);
    assert_eq!(p.warnings.len(), 1);
    assert_eq!(p.warnings[0].line, 3);
    assert!(p.warnings[0].to_string().starts_with("t.test:3: warning:"));
    let e = parse("t.test", &text, ParseOptions { strict: true })
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("t.test:3: frobnicate:"), "{e}");
}

#[test]
fn error_cases_name_file_line_command_and_expectation() {
    let cases: &[(&str, &str)] = &[
        ("size 640\n", "t.test:1: size: expected 2 arguments (width height), got 1"),
        ("size 640 abc\n", "t.test:1: size: argument 2 `abc` is not an integer"),
        ("shininess abc\n", "t.test:1: shininess: argument 1 `abc` is not a number"),
        ("size 0 10\n", "t.test:1: size: argument 1 must be at least 1, got 0"),
        ("size 10.5 10\n", "t.test:1: size: argument 1 `10.5` is not an integer"),
        ("\nsphere 0 0 0\n", "t.test:2: sphere: expected 4 arguments (x y z radius), got 3"),
        ("sphere 0 0 0 -1\n", "t.test:1: sphere: radius must be positive, got -1"),
        ("sphere 0 0 nan 1\n", "t.test:1: sphere: argument 3 `nan` is not a finite number"),
        ("sphere 0 0 inf 1\n", "t.test:1: sphere: argument 3 `inf` is not a finite number"),
        ("sphere 0 0 1e39 1\n", "t.test:1: sphere: argument 3 `1e39` is not a finite number"),
        ("vertex 0 0 0\ntri 0 0 1\n", "t.test:2: tri: vertex index 1 out of range (1 vertexs declared so far)"),
        ("vertex 0 0 0\ntri 0 0 -1\n", "t.test:2: tri: vertex index -1 out of range"),
        ("trinormal 0 0 0\n", "t.test:1: trinormal: vertexnormal index 0 out of range"),
        ("popTransform\n", "t.test:1: popTransform: transform stack is empty"),
        ("pushTransform\npopTransform\npopTransform\n", "t.test:3: popTransform: transform stack is empty"),
        ("pushTransform 1\n", "t.test:1: pushTransform: expected 0 arguments (no arguments), got 1"),
        ("scale 1 0 1\n", "t.test:1: scale: scale factors must be non-zero"),
        ("rotate 0 0 0 45\n", "t.test:1: rotate: rotation axis must not be zero"),
        ("directional 0 0 0 1 1 1\n", "t.test:1: directional: light direction must not be zero"),
        ("point 0 0 0 -1 1 1\n", "t.test:1: point: colour components must not be negative"),
        ("attenuation 0 0 0\n", "t.test:1: attenuation: coefficients must be non-negative and not all zero"),
        ("spot 0 0 0 0 0 -1 1 1 1 30\n", "t.test:1: spot: expected 11 arguments (x y z dx dy dz r g b inner_degrees outer_degrees), got 10"),
        ("spot 0 0 0 0 0 0 1 1 1 10 30\n", "t.test:1: spot: spot light direction must be a non-zero finite vector"),
        ("\nspot 0 0 0 0 0 -1 1 1 1 40 30\n", "t.test:2: spot: spot light cone angles must satisfy 0 <= inner <= outer <= 90 degrees, got inner 40 and outer 30"),
        ("spot 0 0 0 0 0 -1 1 1 1 0 95\n", "t.test:1: spot: spot light cone angles must satisfy 0 <= inner <= outer <= 90 degrees"),
        ("spot 0 0 0 0 0 -1 1 1 1 -5 30\n", "t.test:1: spot: spot light cone angles must satisfy"),
        ("spot 0 0 0 0 0 -1 1 -1 1 0 30\n", "t.test:1: spot: colour components must not be negative"),
        ("maxdepth -2\n", "t.test:1: maxdepth: argument 1 must be at least -1, got -2"),
        ("integrator magic\n", "t.test:1: integrator: argument 1 `magic` must be one of raytracer, analyticdirect, direct, pathtracer"),
        ("lightstratify maybe\n", "t.test:1: lightstratify: argument 1 `maybe` must be one of off, on"),
        ("shininess -1\n", "t.test:1: shininess: shininess must not be negative, got -1"),
        ("gamma 0\n", "t.test:1: gamma: gamma must be positive, got 0"),
        ("output\n", "t.test:1: output: expected 1 argument (filename), got 0"),
        ("quadLight 0 0 0 1 0 0 2 0 0 1 1 1\n", "t.test:1: quadLight: the light's edges are parallel"),
        ("vertexnormal 0 0 0 0 0 0\nvertexnormal 1 0 0 0 0 1\nvertexnormal 0 1 0 0 0 1\ntrinormal 0 1 2\n", "t.test:4: trinormal: vertex normals must not be zero"),
    ];
    for (text, want) in cases {
        let got = err(text);
        assert!(
            got.starts_with(want),
            "for {text:?}\n got: {got}\nwant: {want}"
        );
    }
}

#[test]
fn degenerate_triangles_are_skipped_with_a_warning() {
    let p = parse_ok(&format!(
        "{HEADER}vertex 0 0 0\nvertex 1 0 0\nvertex 2 0 0\ntri 0 1 2\n"
    ));
    let w: Vec<String> = p.warnings.iter().map(|w| w.to_string()).collect();
    assert_eq!(
        w,
        [
            "t.test:6: warning: degenerate triangle (zero area) skipped",
            "t.test:6: warning: the scene has no geometry (no sphere, tri, trinormal, quadLight, mesh \
             with triangles or other primitive): the image will show only the background"
        ]
    );
    assert_eq!(p.builder.degenerate_triangles(), 1);
}

#[test]
fn missing_camera_or_size_is_a_build_error() {
    let e = load_str("t.test", "size 10 10\n", ParseOptions::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "t.test: the scene has no camera (add a `camera` command)"
    );
    let e = load_str(
        "t.test",
        "camera 0 0 5 0 0 0 0 1 0 45\n",
        ParseOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("no image size"));
}

#[test]
fn bad_cameras_are_errors_at_their_line() {
    assert_errors_name_their_lines(&[
        (
            "size 1 1\n# eye on target\ncamera 1 2 3 1 2 3 0 1 0 45\n",
            3,
            "camera: look-from and look-at are the same point",
        ),
        (
            "camera 0 5 0 0 0 0 0 1 0 45\nsize 1 1\n",
            1,
            "camera: up vector is zero or parallel to the view direction",
        ),
        (
            "\n\ncamera 0 0 5 0 0 0 0 0 0 45\n",
            3,
            "camera: up vector is zero or parallel",
        ),
        (
            "size 4 4\ncamera 0 0 5 0 0 0 0 1 0 180\n",
            2,
            "camera: fovy must be between 0 and 180 degrees (exclusive)",
        ),
        ("camera 0 0 5 0 0 0 0 1 0 0\n", 1, "camera: fovy must be"),
        ("camera 0 0 5 0 0 0 0 1 0 -30\n", 1, "camera: fovy must be"),
        (
            "size 1 1\ncamera 3e38 0 0 -3e38 0 0 0 1 0 45\n",
            2,
            "camera: camera view direction is not a finite number",
        ),
    ]);
}

#[test]
fn the_builder_still_refuses_bad_cameras() {
    // Scenes made without a file (the Python builder) are checked when they are built.
    let mut b = SceneBuilder::new();
    b.size(4, 4);
    b.camera(Vec3::ONE, Vec3::ONE, Vec3::Y, 45.0);
    assert_eq!(
        b.build().unwrap_err(),
        BuildError::Camera(crate::camera::CameraError::NoViewDirection)
    );
    let mut b = SceneBuilder::new();
    b.size(4, 4);
    b.camera(Vec3::Z, Vec3::ZERO, Vec3::Y, 200.0);
    assert_eq!(
        b.build().unwrap_err(),
        BuildError::Camera(crate::camera::CameraError::BadFov)
    );
}

#[test]
fn the_size_line_is_kept_for_later_messages() {
    let text = format!("# a scene\n{HEADER}size 20 10\n");
    assert_eq!(parse_ok(&text).size_line, Some(4), "the last `size` counts");
    let loaded = load_str("t.test", &text, ParseOptions::default()).unwrap();
    assert_eq!(loaded.size_line, Some(4));
    assert_eq!(parse_ok("# nothing\n").size_line, None);
}

fn decode_err(bytes: &[u8]) -> String {
    lexer::decode("t.test", bytes).unwrap_err().to_string()
}

#[test]
fn invalid_utf8_in_a_command_names_its_line_and_column() {
    assert_eq!(
        decode_err(b"size 1 1\nsphere 0 0 \xe9 1\n"),
        "t.test:2: (file): byte 0xe9 at column 12 is not valid UTF-8 (scene files are UTF-8 \
         text; other bytes may appear only in comments)"
    );
    assert!(decode_err(b"size 1 1\n\xff\n").starts_with("t.test:2: (file): byte 0xff at column 1 "));
    // Columns count characters; lone `\r` and `\r\n` end lines.
    assert!(
        decode_err(&["caf\u{e9}\r\n\rdiffuse \u{e9}\u{e9} ".as_bytes(), b"\xff"].concat())
            .starts_with("t.test:3: (file): byte 0xff at column 12 ")
    );
    // A byte before the comment is still in the command.
    assert!(decode_err(b"size\xe9 1 1 # caf\xe9\n")
        .starts_with("t.test:1: (file): byte 0xe9 at column 5 "));
    // `#` inside a token does not start a comment.
    assert!(
        decode_err(b"size 1 1 a#\xe9\n").starts_with("t.test:1: (file): byte 0xe9 at column 12 ")
    );
    // A comment on one line does not excuse the next.
    assert!(decode_err(b"# caf\xe9\nsize \xff 1\n")
        .starts_with("t.test:2: (file): byte 0xff at column 6 "));
}

#[test]
fn latin1_comments_are_accepted() {
    let header = HEADER.as_bytes();
    let full_line = [b"# caf\xe9 au lait\n", header, b"\t#\xa9 1999\n"].concat();
    let trailing = [header, b"sphere 0 0 0 1 # r\xe9sum\xe9\n".as_slice()].concat();
    let glued = [header, b"sphere 0 0 0 1 #\xe9\n".as_slice()].concat();
    for bytes in [full_line, trailing, glued] {
        let text = lexer::decode("t.test", &bytes).unwrap();
        assert!(text.contains('\u{fffd}'), "{text:?}");
        let p = parse_bytes("t.test", &bytes, ParseOptions { strict: true }).unwrap();
        assert!(p.warnings.iter().all(|w| !w.message.contains("unknown")));
        assert_eq!(
            (p.builder.settings.width, p.builder.settings.height),
            (10, 10)
        );
    }
    let trailing = [header, b"sphere 0 0 0 2 # r\xe9sum\xe9\n".as_slice()].concat();
    let s = parse_bytes("t.test", &trailing, ParseOptions::default())
        .unwrap()
        .builder
        .build()
        .unwrap();
    assert_eq!(
        spheres(&s)[0].radius,
        2.0,
        "the command before the comment counts"
    );
}

#[test]
fn utf8_is_borrowed_and_bom_is_accepted() {
    assert!(matches!(
        lexer::decode("t.test", b"size 1 1 # caf\xc3\xa9").unwrap(),
        std::borrow::Cow::Borrowed("size 1 1 # caf\u{e9}")
    ));
    assert_eq!(
        lexer::decode("t.test", b"\xEF\xBB\xBFsize 1 1").unwrap(),
        "size 1 1"
    );
}

#[test]
fn signed_and_dotted_numbers_parse() {
    let s = parse_ok(&format!(
        "{HEADER}vertex +1 -.5 .25\nvertex 1. 0 0\nvertex 0 1e0 0\ntri 0 1 2\n"
    ))
    .builder
    .build()
    .unwrap();
    assert_eq!(tris(&s)[0].p[0], Vec3::new(1.0, -0.5, 0.25));
}

/// Asserts that each `(text, line, needle)` fails to parse (strictly) with an error at that line
/// whose message names the command and contains `needle`.
pub(super) fn assert_errors_name_their_lines(cases: &[(&str, usize, &str)]) {
    for &(text, line, needle) in cases {
        let (at, message) = match parse("e.test", text, ParseOptions { strict: true }) {
            Err(crate::error::Error::Parse {
                line,
                command,
                message,
                ..
            }) => (line, format!("{command}: {message}")),
            other => panic!("{text:?}: expected a parse error, got {other:?}"),
        };
        assert_eq!(at, line, "{text:?}: {message}");
        assert!(message.contains(needle), "{text:?}: {message}");
        let command = text.lines().nth(line - 1).unwrap();
        let command = command.split_whitespace().next().unwrap();
        assert!(message.starts_with(command), "{message}");
    }
}
