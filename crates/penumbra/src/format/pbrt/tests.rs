//! Parser tests on files written from pbrt-v4's format documentation.

use super::*;
use crate::math::{Ray, Vec3};
use crate::scene::Scene;

/// A camera and film ahead of `world` (statements after `WorldBegin`).
fn scene_text(world: &str) -> String {
    format!(
        "LookAt 0 0 -5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" [ 45 ]\n\
         Film \"rgb\" \"integer xresolution\" [ 32 ] \"integer yresolution\" 24\n\
         WorldBegin\n{world}"
    )
}

fn parse(text: &str) -> Result<Parsed> {
    parse_str("t.pbrt", text, Path::new("."))
}

fn build(text: &str) -> (Scene, Vec<Warning>) {
    let parsed = parse(text).unwrap_or_else(|e| panic!("{e}"));
    let warnings = parsed.warnings.clone();
    (parsed.builder.build().unwrap(), warnings)
}

fn error(text: &str) -> String {
    match parse(text) {
        Ok(p) => match p.builder.build() {
            Ok(_) => panic!("accepted: {text}"),
            Err(e) => e.to_string(),
        },
        Err(e) => e.to_string(),
    }
}

/// Whether the camera ray through the centre of pixel column `x` of the middle row hits.
fn hits_at(scene: &Scene, x: u32) -> bool {
    let y = scene.settings.height as f32 * 0.5;
    let ray: Ray = scene
        .camera
        .ray(x as f32 + 0.5, y, crate::math::Vec2::splat(0.5));
    scene.intersect(&ray).is_some()
}

#[test]
fn a_sphere_at_plus_x_is_on_the_right_as_pbrt_v4_draws_it() {
    // pbrt-v4's LookAt (src/pbrt/util/transform.cpp) makes camera x = Normalize(Cross(up,
    // dir)): up (0 1 0) x dir (0 0 1) = (1 0 0), so world +x is camera +x; the perspective
    // camera's raster x runs with screen x (cameras.h: NDCFromScreen subtracts pMin.x, and
    // rasterFromNDC scales x by +resolution.x), so camera +x is the image's right.
    let text = "LookAt 0 0 0  0 0 1  0 1 0\nCamera \"perspective\" \"float fov\" 60\n\
                Film \"rgb\" \"integer xresolution\" 40 \"integer yresolution\" 20\n\
                WorldBegin\nAttributeBegin\nTranslate 1.5 0 5\nShape \"sphere\" \"float radius\" 1\n\
                AttributeEnd\n";
    let (scene, _) = build(text);
    let w = scene.settings.width;
    let right = (w / 2..w).filter(|&x| hits_at(&scene, x)).count();
    let left = (0..w / 2).filter(|&x| hits_at(&scene, x)).count();
    assert!(right > 5 && left == 0, "left {left}, right {right}");
    // A camera mirrored by `Scale -1 1 1` (exporters' right-handed convention) sees it on the
    // left.
    let (scene, _) = build(&format!("Scale -1 1 1\n{text}"));
    let right = (w / 2..w).filter(|&x| hits_at(&scene, x)).count();
    let left = (0..w / 2).filter(|&x| hits_at(&scene, x)).count();
    assert!(left > 5 && right == 0, "left {left}, right {right}");
}

#[test]
fn the_field_of_view_spans_the_shorter_side() {
    for (w, h) in [(40, 20), (20, 40)] {
        let text = format!(
            "LookAt 0 0 0  0 0 1  0 1 0\nCamera \"perspective\" \"float fov\" 90\n\
             Film \"rgb\" \"integer xresolution\" {w} \"integer yresolution\" {h}\nWorldBegin\n"
        );
        let (scene, _) = build(&text);
        // The edge of the shorter side is 45 degrees off the axis.
        let (x, y) = if w < h {
            (0.0, h as f32 * 0.5)
        } else {
            (w as f32 * 0.5, 0.0)
        };
        let d = scene.camera.ray(x, y, crate::math::Vec2::splat(0.5)).dir;
        let off = d.z.acos().to_degrees();
        assert!((off - 45.0).abs() < 0.01, "{w}x{h}: {off}");
    }
}

/// Whether the camera ray through raster point (x, y) hits anything.
fn hits_raster(scene: &Scene, x: f32, y: f32) -> bool {
    let ray = scene.camera.ray(x, y, crate::math::Vec2::splat(0.5));
    scene.intersect(&ray).is_some()
}

#[test]
fn a_screen_window_puts_a_point_where_pbrt_v4_projects_it() {
    // pbrt-v4's cameras (cameras.h, cameras.cpp): screen = (x / z, y / z) / tan(fov / 2) for
    // the perspective camera, screen = (x, y) for the orthographic one; raster x =
    // (sx - xmin) / (xmax - xmin) W and raster y = (ymax - sy) / (ymax - ymin) H. A small
    // sphere at camera-space (px, py, pz) lies at raster (rx, ry) for each window: the ray
    // through there hits it, rays two pixels off do not.
    let t = 30f64.to_radians().tan();
    let (w, h) = (40.0, 20.0);
    for (kind, unit) in [
        ("\"perspective\" \"float fov\" 60", t),
        ("\"orthographic\"", 0.0),
    ] {
        for (window, frame) in [
            (Some([0.0, 2.0, -0.5, 0.5]), None),
            (Some([-2.0, 2.0, -1.0, 1.0]), None),
            (Some([-1.5, 0.5, -0.8, 0.3]), None),
            (None, Some(1.0)),
            (None, Some(0.5)),
        ] {
            let [x0, x1, y0, y1] = window.unwrap_or_else(|| match frame {
                Some(f) if f > 1.0 => [-f, f, -1.0, 1.0],
                Some(f) => [-1.0, 1.0, -1.0 / f, 1.0 / f],
                None => unreachable!("a window or a frame"),
            });
            let (sx, sy) = (x0 + 0.6 * (x1 - x0), y0 + 0.3 * (y1 - y0));
            let pz = 5.0;
            let (px, py) = if unit > 0.0 {
                (sx * unit * pz, sy * unit * pz)
            } else {
                (sx, sy)
            };
            let (rx, ry) = ((sx - x0) / (x1 - x0) * w, (y1 - sy) / (y1 - y0) * h);
            let mut camera = format!("Camera {kind}");
            if let Some([a, b, c, d]) = window {
                camera += &format!(" \"float screenwindow\" [{a} {b} {c} {d}]");
            }
            if let Some(f) = frame {
                camera += &format!(" \"float frameaspectratio\" {f}");
            }
            let text = format!(
                "LookAt 0 0 0  0 0 1  0 1 0\n{camera}\n\
                 Film \"rgb\" \"integer xresolution\" {w} \"integer yresolution\" {h}\n\
                 WorldBegin\nAttributeBegin\nTranslate {px} {py} {pz}\n\
                 Shape \"sphere\" \"float radius\" 0.03\nAttributeEnd\n"
            );
            let (scene, warnings) = build(&text);
            assert!(warnings.is_empty(), "{warnings:?}");
            let (rx, ry) = (rx as f32, ry as f32);
            let what = format!("{kind} {window:?} {frame:?} at ({rx}, {ry})");
            assert!(hits_raster(&scene, rx, ry), "{what}");
            for (dx, dy) in [(2.0, 0.0), (-2.0, 0.0), (0.0, 2.0), (0.0, -2.0)] {
                assert!(
                    !hits_raster(&scene, rx + dx, ry + dy),
                    "{what} off by ({dx}, {dy})"
                );
            }
        }
    }
    let camera = "Camera \"perspective\" \"float fov\" [ 45 ]";
    for bad in [
        "\"float screenwindow\" [1 0 -1 1]",
        "\"float screenwindow\" [-1 1 -1]",
        "\"float screenwindow\" [-1 1 1 1]",
        "\"float screenwindow\" [-1 1e39 -1 1]",
    ] {
        let e = error(&scene_text("").replace(camera, &format!("{camera} {bad}")));
        assert!(
            e.contains("t.pbrt:2") && e.contains("screenwindow"),
            "{bad}: {e}"
        );
    }
    let e = error(&scene_text("").replace(
        camera,
        "Camera \"orthographic\" \"float frameaspectratio\" 0",
    ));
    assert!(
        e.contains("t.pbrt:2") && e.contains("frameaspectratio"),
        "{e}"
    );
}

#[test]
fn every_statement_is_read() {
    let dir = std::env::temp_dir().join(format!("penumbra-pbrt-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    std::fs::write(
        dir.join("sub/part.pbrt"),
        "# included: shapes relative to this file\nShape \"sphere\" \"float radius\" 0.5\n",
    )
    .unwrap();
    // A PLY quad beside the scene file, named from the included file as pbrt-v4 resolves it
    // (against the scene file's directory).
    std::fs::write(
        dir.join("quad.ply"),
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
         property float z\nproperty float u\nproperty float v\nelement face 1\n\
         property list uchar int vertex_indices\nend_header\n0 0 0 0 0\n1 0 0 1 0\n1 1 0 1 1\n\
         0 1 0 0 1\n4 0 1 2 3\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("sub/ply.pbrt"),
        "Shape \"plymesh\" \"string filename\" \"quad.ply\"\n",
    )
    .unwrap();
    let text = r#"
# every statement of the format's documentation that penumbra reads
Scale -1 1 1
LookAt 0 1 -6  0 0 0  0 1 0
Camera "perspective" "float fov" 40 "float lensradius" 0.01 "float focaldistance" 6
Sampler "zsobol" "integer pixelsamples" 8
Integrator "volpath" "integer maxdepth" 7
PixelFilter "box"
Film "rgb" "integer xresolution" 64 "integer yresolution" 48 "string filename" "out.exr"
ColorSpace "srgb"
Option "bool disablepixeljitter" true
WorldBegin
CoordinateSystem "origin"
LightSource "infinite" "rgb L" [0.1 0.1 0.1]
LightSource "point" "point3 from" [0 4 0] "blackbody I" 3000 "float scale" 2
LightSource "spot" "point3 from" [0 4 0] "point3 to" [0 0 0] "float coneangle" 20
LightSource "distant" "point3 from" [0 1 0] "point3 to" [0 0 0] "rgb L" [1 1 1]
Texture "checks" "spectrum" "checkerboard" "float uscale" 8 "float vscale" 8
    "rgb tex1" [0.8 0.8 0.8] "rgb tex2" [0.2 0.2 0.2]
Texture "dim" "spectrum" "scale" "texture tex" "checks" "float scale" 0.5
Texture "r" "float" "constant" "float value" 0.25
MakeNamedMaterial "floor" "string type" "diffuse" "texture reflectance" "dim"
MakeNamedMaterial "gold" "string type" "conductor" "spectrum eta" "metal-Au-eta"
    "spectrum k" "metal-Au-k" "texture roughness" "r"
Material "dielectric" "float eta" 1.33
AttributeBegin
  NamedMaterial "floor"
  Shape "bilinearmesh" "point3 P" [-5 0 -5  5 0 -5  -5 0 5  5 0 5]
      "point2 uv" [0 0 1 0 0 1 1 1]
AttributeEnd
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [4 4 4] "bool twosided" false
  Translate 0 3 0
  ReverseOrientation
  Shape "trianglemesh" "point3 P" [-1 0 -1  1 0 -1  1 0 1  -1 0 1]
      "integer indices" [0 1 2 0 2 3]
AttributeEnd
TransformBegin
  Rotate 90 1 0 0
  Transform [1 0 0 0  0 1 0 0  0 0 1 0  0 0.5 0 1]
  ConcatTransform [1 0 0 0  0 1 0 0  0 0 1 0  0 0 0 1]
  Shape "disk" "float radius" 0.3
TransformEnd
ObjectBegin "post"
  NamedMaterial "gold"
  Shape "cylinder" "float radius" 0.1 "float zmin" 0 "float zmax" 1
  Shape "trianglemesh" "point3 P" [0 0 0 1 0 0 0 1 0]
ObjectEnd
AttributeBegin
  Translate 2 0 0
  ObjectInstance "post"
AttributeEnd
AttributeBegin
  Translate -2 0 0
  ObjectInstance "post"
AttributeEnd
CoordSysTransform "origin"
Identity
Include "sub/part.pbrt"
Import "sub/part.pbrt"
Include "sub/ply.pbrt"
Material "coateddiffuse" "rgb reflectance" [0.5 0.1 0.1] "float roughness" 0.1
Shape "sphere" "float radius" 0.25
Material "diffusetransmission"
Shape "sphere" "float radius" 0.2
Material "interface"
Shape "sphere" "float radius" 0.1
"#;
    let path = dir.join("scene.pbrt");
    std::fs::write(&path, text).unwrap();
    let parsed = parse_file(&path).unwrap_or_else(|e| panic!("{e}"));
    let warnings: Vec<String> = parsed.warnings.iter().map(|w| w.to_string()).collect();
    let scene = parsed.builder.build().unwrap();
    let s = &scene.settings;
    assert_eq!((s.width, s.height, s.spp, s.max_depth), (64, 48, 8, 7));
    assert_eq!(s.integrator, crate::scene::IntegratorKind::PathTracer);
    assert_eq!(s.output, "out.exr");
    assert_eq!(s.filter, crate::sampling::PixelFilter::Box { radius: 0.5 });
    assert_eq!(s.lens.map(|l| l.focus_distance), Some(6.0));
    assert_eq!(scene.lights.len(), 3, "point, spot, distant");
    assert!(scene.environment.is_some());
    let c = scene.counts();
    // The two includes' spheres and three more; the instances' cylinders, added per instance.
    assert_eq!((c.spheres, c.cylinders, c.disks), (5, 2, 1), "{c:?}");
    // Floor (two), light (two), the PLY quad (two), the instanced triangle stored once.
    assert_eq!(c.triangles, 7, "{c:?}");
    assert_eq!(scene.emitters.len(), 2);
    assert_eq!(scene.textures.len(), 1);
    // Checks of 0.4 and 0.1: the scale texture folded into the checkerboard.
    match &scene.textures[0] {
        crate::texture::Texture::Checkerboard(ch) => {
            assert!(
                (ch.even - Vec3::splat(0.4)).length() < 1e-6,
                "{:?}",
                ch.even
            );
            assert_eq!(ch.scale, crate::math::Vec2::splat(8.0));
        }
        other => panic!("{other:?}"),
    }
    // Gold: metallic, perceptual roughness sqrt(sqrt(0.25)) (remaproughness on).
    let gold = scene
        .materials
        .iter()
        .find(|m| m.metallic == 1.0)
        .expect("the gold material");
    assert!((gold.roughness - 0.5f32.sqrt()).abs() < 1e-6);
    assert!(gold.diffuse.x > gold.diffuse.z);
    let water = scene
        .materials
        .iter()
        .find(|m| m.ior == 1.33)
        .expect("water");
    assert!(water.is_dielectric());
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("coateddiffuse: approximated")),
        "{warnings:#?}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn area_lights_face_where_pbrt_faces_them() {
    // A quad at y = 3 wound counter-clockwise seen from above: pbrt's normal is +y (up);
    // ReverseOrientation turns it down.
    let quad = "Shape \"trianglemesh\" \"point3 P\" [-1 3 -1  -1 3 1  1 3 1  1 3 -1] \
                \"integer indices\" [0 1 2 0 2 3]\n";
    for (reverse, down) in [("", false), ("ReverseOrientation\n", true)] {
        let (scene, _) = build(&scene_text(&format!(
            "AreaLightSource \"diffuse\"\n{reverse}{quad}"
        )));
        let n = scene.emitters[0].normal;
        assert!((n.y < 0.0) == down && n.y.abs() > 0.99, "{reverse:?}: {n}");
    }
    // A transform that swaps handedness carries pbrt's normal as a normal (pbrt flips the
    // winding's normal back): mirrored in z it stays up, mirrored in y it turns down...
    for (mirror, down) in [("Scale 1 1 -1", false), ("Scale 1 -1 1", true)] {
        let (scene, _) = build(&scene_text(&format!(
            "AreaLightSource \"diffuse\"\n{mirror}\n{quad}"
        )));
        let n = scene.emitters[0].normal;
        assert!((n.y < 0.0) == down && n.y.abs() > 0.99, "{mirror}: {n}");
    }
    // ... and a mesh with normals faces its normals.
    let (scene, _) = build(&scene_text(
        "AreaLightSource \"diffuse\"\nShape \"trianglemesh\" \"point3 P\" [0 3 0  0 3 1  1 3 0] \
         \"normal N\" [0 -1 0  0 -1 0  0 -1 0]\n",
    ));
    assert!(scene.emitters[0].normal.y < -0.99);
}

#[test]
fn light_spectra_are_normalised_and_scaled() {
    let (scene, _) = build(&scene_text(
        "LightSource \"point\" \"blackbody I\" 6500 \"float scale\" 3\n\
         LightSource \"point\" \"rgb I\" [1 2 3] \"float power\" 12.566370614359172\n",
    ));
    let colour = |i: usize| match scene.lights[i] {
        crate::light::Light::Point { color, .. } => color,
        ref other => panic!("{other:?}"),
    };
    let bb = colour(0);
    let y = 0.2126 * bb.x + 0.7152 * bb.y + 0.0722 * bb.z;
    assert!((y - 3.0).abs() < 0.06, "{bb}: luminance {y}");
    // power / (4 pi) = 1 multiplies the rgb.
    assert!((colour(1) - Vec3::new(1.0, 2.0, 3.0)).length() < 1e-5);
}

#[test]
fn errors_name_the_file_and_line() {
    let cases = [
        ("WorldBegin\nShape \"sphere\n", "t.pbrt:2:", "unterminated"),
        ("WorldBegin\nAttributeEnd\n", "t.pbrt:2:", "without AttributeBegin"),
        ("WorldBegin\n\nAttributeBegin\n", "t.pbrt:3:", "never closed"),
        ("WorldBegin\nTransformBegin\nAttributeEnd\n", "t.pbrt:3:", "closes the TransformBegin"),
        ("WorldBegin\nShape \"sphere\" \"real radius\" 1\n", "t.pbrt:2:", "unknown parameter type"),
        ("WorldBegin\nShape \"sphere\" \"float radius\" \"one\"\n", "t.pbrt:2:", "number"),
        ("WorldBegin\nShape \"sphere\" \"float radius\" [1 2]\n", "t.pbrt:2:", "single value"),
        ("WorldBegin\nShape \"sphere\" \"string radius\" \"x\"\n", "t.pbrt:2:", "takes float"),
        ("Translate 1 2\nWorldBegin\n", "t.pbrt:2:", "takes 3 numbers"),
        ("WorldBegin\nFrobnicate\n", "t.pbrt:2:", "unknown statement"),
        (
            "WorldBegin\n\nShape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 0 1 0] \"integer indices\" [0 1 3]\n",
            "t.pbrt:3:",
            "out of range",
        ),
        ("Film \"rgb\" \"integer xresolution\" 1000000000\n", "t.pbrt:1:", "xresolution"),
        ("WorldBegin\nNamedMaterial \"nope\"\n", "t.pbrt:2:", "no material"),
        ("WorldBegin\nObjectInstance \"nope\"\n", "t.pbrt:2:", "no object"),
        ("WorldBegin\nCamera \"perspective\"\n", "t.pbrt:2:", "before WorldBegin"),
        ("WorldBegin\nShape \"sphere\" \"float radius\" [1\n", "t.pbrt:2:", "never closed"),
        ("WorldBegin\nInclude \"missing.pbrt\"\n", "t.pbrt:2:", "missing.pbrt"),
    ];
    for (text, at, what) in cases {
        let e = error(text);
        assert!(e.contains(at) && e.contains(what), "{text:?}: {e}");
    }
}

#[test]
fn include_loops_are_refused() {
    let dir = std::env::temp_dir().join(format!("penumbra-pbrt-loop-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("a.pbrt"), "WorldBegin\nInclude \"b.pbrt\"\n").unwrap();
    std::fs::write(dir.join("b.pbrt"), "\n\nInclude \"a.pbrt\"\n").unwrap();
    let e = parse_file(&dir.join("a.pbrt")).unwrap_err().to_string();
    assert!(e.contains("b.pbrt:3:") && e.contains("include loop"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn what_is_not_rendered_warns_once_with_its_line() {
    let (_, warnings) = build(&scene_text(
        "Shape \"curve\" \"point3 P\" [0 0 0 1 1 1 2 2 2 3 3 3]\n\
         Shape \"curve\" \"point3 P\" [0 0 0 1 1 1 2 2 2 3 3 3]\n\
         MakeNamedMedium \"fog\" \"string type\" \"homogeneous\"\n",
    ));
    let curves: Vec<&Warning> = warnings
        .iter()
        .filter(|w| w.message.contains("curve"))
        .collect();
    assert_eq!(curves.len(), 1, "{warnings:?}");
    assert_eq!((curves[0].file.as_str(), curves[0].line), ("t.pbrt", 5));
    assert!(warnings
        .iter()
        .any(|w| w.message.contains("media") && w.line == 7));
}

#[test]
fn an_octahedral_infinite_light_shows_each_direction_where_pbrt_does() {
    // An image whose texel at each direction d of pbrt's light space holds max(d, 0): red
    // toward +x, green +y, blue +z (built through the mapping's forward direction, which
    // pbrt-v4 evaluates: util/math.cpp, EqualAreaSquareToSphere).
    let side = 64u32;
    let mut image = crate::film::Image::new(side, side);
    for row in 0..side {
        for col in 0..side {
            let p = crate::math::Vec2::new(
                (col as f32 + 0.5) / side as f32,
                (row as f32 + 0.5) / side as f32,
            );
            image.pixels[(row * side + col) as usize] =
                octahedral::square_to_sphere(p).max(Vec3::ZERO);
        }
    }
    let dir = std::env::temp_dir().join(format!("penumbra-pbrt-env-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bytes = image.to_exr().unwrap();
    std::fs::write(dir.join("sky.exr"), bytes).unwrap();
    let text = "LookAt 0 0 0  0 0 1  0 1 0\nCamera \"perspective\"\nWorldBegin\n\
                LightSource \"infinite\" \"string filename\" \"sky.exr\" \"float scale\" 2\n";
    let parsed = parse_str("t.pbrt", text, &dir).unwrap();
    let scene = parsed.builder.build().unwrap();
    let env = scene.environment.as_ref().expect("an environment");
    // pbrt's +x is penumbra's -x (the world is mirrored); y and z stay.
    for (penumbra_dir, expected) in [
        (-Vec3::X, Vec3::new(2.0, 0.0, 0.0)),
        (Vec3::Y, Vec3::new(0.0, 2.0, 0.0)),
        (Vec3::Z, Vec3::new(0.0, 0.0, 2.0)),
        (-Vec3::Z, Vec3::ZERO),
    ] {
        let got = env.radiance(penumbra_dir);
        assert!(
            (got - expected).abs().max_element() < 0.1,
            "{penumbra_dir}: {got}"
        );
    }
    // Under a light transform (a quarter turn about z), pbrt's light-space +x lies along +y.
    let turned = text.replace("LightSource", "Rotate 90 0 0 1\nLightSource");
    let scene = parse_str("t.pbrt", &turned, &dir)
        .unwrap()
        .builder
        .build()
        .unwrap();
    let got = scene.environment.as_ref().unwrap().radiance(Vec3::Y);
    assert!(
        (got - Vec3::new(2.0, 0.0, 0.0)).abs().max_element() < 0.1,
        "{got}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
