//! Texture coordinates and their derivatives at hits, cones after mirrors and bounces.

use super::*;
use crate::format::test_scene::{load_str, ParseOptions};

#[test]
fn sphere_coordinates_follow_the_environment_map() {
    let near = |a: Vec2, b: Vec2| (a - b).abs().max_element() < 1e-6;
    assert!(
        near(sphere_uv(Vec3::Z), Vec2::new(0.5, 0.5)),
        "centre faces +Z"
    );
    assert!(near(sphere_uv(Vec3::X), Vec2::new(0.25, 0.5)), "then +X");
    assert!(near(sphere_uv(-Vec3::Z), Vec2::new(0.0, 0.5)));
    assert_eq!(sphere_uv(Vec3::Y).y, 1.0, "north pole at the image's top");
    assert_eq!(sphere_uv(-Vec3::Y).y, 0.0);
    // The derivatives and the area ratio against finite differences of the map.
    let r = 2.0;
    let at = |u: f32, v: f32| {
        let (phi, theta) = (2.0 * PI * u, PI * (1.0 - v));
        Vec3::new(
            theta.sin() * phi.sin(),
            theta.cos(),
            -theta.sin() * phi.cos(),
        ) * r
    };
    for &(u, v) in &[(0.1, 0.3), (0.6, 0.7), (0.9, 0.45)] {
        let tp = sphere_point((at(u, v) / r).normalize(), r);
        assert!(near(tp.uv, Vec2::new(u, v)), "{:?}", tp.uv);
        let h = 1e-3;
        let dpdu = (at(u + h, v) - at(u - h, v)) / (2.0 * h);
        let dpdv = (at(u, v + h) - at(u, v - h)) / (2.0 * h);
        assert!(
            (tp.dpdu - dpdu).length() < 1e-2 * dpdu.length(),
            "{:?} {dpdu:?}",
            tp.dpdu
        );
        assert!(
            (tp.dpdv - dpdv).length() < 1e-2 * dpdv.length(),
            "{:?} {dpdv:?}",
            tp.dpdv
        );
        let ratio = 1.0 / dpdu.cross(dpdv).length();
        assert!((tp.uv_per_area - ratio).abs() < 1e-2 * ratio);
    }
}

#[test]
fn obj_texture_coordinates_start_at_the_images_bottom_left() {
    // A unit quad facing +Z whose corners carry the image's corners; the 2 x 2 image is
    // red, green (top row) over blue, white: each quarter of the quad shows its texel.
    let dir = std::env::temp_dir().join(format!("penumbra-vt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let c = [[255u8, 0, 0], [0, 255, 0], [0, 0, 255], [255, 255, 255]];
    image::RgbImage::from_fn(2, 2, |x, y| image::Rgb(c[(y * 2 + x) as usize]))
        .save(dir.join("quad.png"))
        .unwrap();
    std::fs::write(
        dir.join("quad.mtl"),
        "newmtl q\nKd 1 1 1\nmap_Kd quad.png\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("quad.obj"),
        "mtllib quad.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n\
         vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl q\nf 1/1 2/2 3/3 4/4\n",
    )
    .unwrap();
    let text = format!(
        "size 4 4\ncamera 0.5 0.5 3 0.5 0.5 0 0 1 0 40\nmipmap off\nmesh {}\n",
        dir.join("quad.obj").display()
    );
    let scene = load_str("vt.test", &text, ParseOptions { strict: true })
        .unwrap()
        .scene;
    let want = [
        (0.25, 0.75, Vec3::X),
        (0.75, 0.75, Vec3::Y),
        (0.25, 0.25, Vec3::Z),
        (0.75, 0.25, Vec3::ONE),
    ];
    for (x, y, colour) in want {
        let ray = Ray::new(Vec3::new(x, y, 2.0), -Vec3::Z);
        let hit = scene.intersect(&ray).unwrap();
        let mut si = scene.surface(&ray, &hit);
        let m = scene.shade(&ray, &hit, &mut si, 0.0);
        assert!(
            (m.diffuse - colour).abs().max_element() < 1e-6,
            "({x}, {y}): {:?}",
            m.diffuse
        );
    }
}

#[test]
fn mirrors_widen_cones_by_their_curvature() {
    // A sphere of radius 0.5 (scaled by 2: 1), a flat quad, and a smooth triangle whose
    // vertex normals are a sphere's of radius 4 (centred at the origin).
    let n = |p: Vec3| p.normalize();
    let (a, b, c) = (
        Vec3::new(4.0, 0.0, 0.0),
        Vec3::new(0.0, 4.0, 0.0),
        Vec3::new(0.0, 0.0, 4.0),
    );
    let text = format!(
        "size 4 4\ncamera 0 0 9 0 0 0 0 1 0 40\ncheckerboard c 1 1 1 0 0 0\n\
         diffusemap c\npushTransform\nscale 2 2 2\nsphere 10 0 0 0.5\npopTransform\n\
         vertex -10 -1 0\nvertex -8 -1 0\nvertex -8 1 0\ntri 0 1 2\n\
         vertexnormal {} {} {} {} {} {}\nvertexnormal {} {} {} {} {} {}\n\
         vertexnormal {} {} {} {} {} {}\ntrinormal 0 1 2\n",
        a.x,
        a.y,
        a.z,
        n(a).x,
        n(a).y,
        n(a).z,
        b.x,
        b.y,
        b.z,
        n(b).x,
        n(b).y,
        n(b).z,
        c.x,
        c.y,
        c.z,
        n(c).x,
        n(c).y,
        n(c).z,
    );
    let scene = load_str("cones.test", &text, ParseOptions { strict: true })
        .unwrap()
        .scene;
    let cone = RayCone {
        width: 0.01,
        spread: 0.002,
    };
    let centroid = (a + b + c) / 3.0;
    for (origin, dir, curvature) in [
        (Vec3::new(20.0, 0.0, 9.0), Vec3::new(0.0, 0.0, -1.0), 1.0),
        (Vec3::new(-9.0, 0.0, 5.0), Vec3::new(0.0, 0.0, -1.0), 0.0),
        (centroid * 3.0, -centroid, 0.25),
    ] {
        let ray = Ray::new(origin, dir);
        let hit = scene.intersect(&ray).expect("the ray finds its object");
        let widened = scene.cone_after_mirror(cone, &hit, 0.5);
        let want = cone.spread + 2.0 * curvature * cone.width / 0.5;
        assert!(
            (widened.spread - want).abs() < 1e-3 * want,
            "{dir:?}: {} vs {want}",
            widened.spread
        );
        assert_eq!(widened.width, cone.width);
        // Any other bounce spreads at the pixel's angle again.
        let after = scene.cone_after_bounce(widened);
        assert_eq!(after.spread, scene.camera_cone().spread);
    }
}

#[test]
fn a_moving_spheres_texture_moves_with_it() {
    // Two unit spheres built at c, one sliding 3 along +X and turning 90 degrees about its
    // centre (+Y) over the shutter: at time 1 its point c + 3x + f shows what the still one
    // shows at c + R^-1 f, for points all over its front, and its dp/du is turned by R.
    let text = "size 4 4\nshutter 0 1\ncamera 0 0 9 0 0 0 0 1 0 40\nmipmap off\n\
        checkerboard c 1 1 1 0 0 0 16 8\ndiffusemap c\n\
        pushTransform\ntranslate 0 0 -20\nsphere 0 0 0 1\n\
        motionTranslate 3 0 0\nmotionRotate 0 1 0 90\nsphere 0 0 0 1\npopTransform\n";
    let scene = load_str("moving-texture.test", text, ParseOptions { strict: true })
        .unwrap()
        .scene;
    let turn = |v: Vec3| Vec3::new(v.z, v.y, -v.x);
    let c = Vec3::new(0.0, 0.0, -20.0);
    let (mut compared, mut differ) = (0, 0);
    for i in 0..15 {
        for j in 0..15 {
            let disk = Vec3::new(i as f32 / 8.0 - 0.875, j as f32 / 8.0 - 0.875, 0.0);
            if disk.length() >= 0.95 {
                continue;
            }
            let f = disk + Vec3::Z * (1.0 - disk.length_squared()).sqrt();
            let built = Vec3::new(-f.z, f.y, f.x);
            let still = Ray::new(c + built * 1.5, -built).at_time(1.0);
            let moving = Ray::new(c + Vec3::X * 3.0 + f + Vec3::Z * 0.5, -Vec3::Z).at_time(1.0);
            let (Some(a), Some(b)) = (scene.intersect(&still), scene.intersect(&moving)) else {
                panic!("a ray missed at ({i}, {j})");
            };
            assert_ne!(a.object, b.object, "({i}, {j})");
            let ta = scene.texture_point(&still, &a, 0, true).unwrap();
            let tb = scene.texture_point(&moving, &b, 0, true).unwrap();
            compared += 1;
            if (ta.uv - tb.uv).abs().max_element() > 1e-4 {
                differ += 1;
            }
            assert!(
                (turn(ta.dpdu) - tb.dpdu).length() <= 1e-3 * ta.dpdu.length().max(1e-3),
                "({i}, {j}): dp/du {:?} turned is not {:?}",
                ta.dpdu,
                tb.dpdu
            );
        }
    }
    assert!(compared > 100, "{compared}");
    assert_eq!(differ, 0, "{differ} of {compared} points show another uv");
}
