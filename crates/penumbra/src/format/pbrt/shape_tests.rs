//! pbrt-v4's partial spheres (and cylinders' `phimax`) read into penumbra: `zmin`, `zmax` and `phimax` clip where pbrt
//! clips (its object z axis, its azimuth from +x toward +y), uv as pbrt's, pbrt's clamps, and
//! a rendered hemisphere pixel by pixel against its closed-form silhouette.

use super::*;
use crate::geometry::Geom;
use crate::math::{Ray, Vec2, Vec3};
use crate::scene::{Scene, Shape};
use glam::DVec3;

/// A camera at pbrt's (0 0 -5) looking along +z, a `size`-pixel square film, then `world`.
fn scene_with(size: u32, world: &str) -> (Scene, Vec<Warning>) {
    let text = format!(
        "LookAt 0 0 -5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 40\n\
         Film \"rgb\" \"integer xresolution\" {size} \"integer yresolution\" {size}\n\
         PixelFilter \"box\"\nSampler \"halton\" \"integer pixelsamples\" 16\n\
         WorldBegin\n{world}"
    );
    let parsed = parse_str("t.pbrt", &text, Path::new(".")).unwrap_or_else(|e| panic!("{e}"));
    let warnings = parsed.warnings.clone();
    (parsed.builder.build().unwrap(), warnings)
}

/// pbrt's point `(x, y, z)` in penumbra's world, which the reader mirrors (x -> -x).
fn world(x: f32, y: f32, z: f32) -> Vec3 {
    Vec3::new(-x, y, z)
}

/// The nearest hit of a ray from pbrt's `from` toward pbrt's `to`, with its uv.
fn hit(scene: &Scene, from: Vec3, to: Vec3) -> Option<(f32, Vec2)> {
    let (o, d) = (world(from.x, from.y, from.z), world(to.x, to.y, to.z));
    let ray = Ray::new(o, d - o);
    let h = scene.intersect(&ray)?;
    let Shape::Primitive(p) = scene.objects[h.object as usize].shape else {
        panic!(
            "not a primitive: {:?}",
            scene.objects[h.object as usize].shape
        );
    };
    Some((h.t * (d - o).length(), p.surface(&ray, h.t, h.prim).uv))
}

#[test]
fn zmin_zmax_and_phimax_clip_where_pbrt_clips() {
    // zmin 0 keeps the far half from the camera: the centre ray passes the opening and
    // meets the inside at z = 1 (distance 6, not the whole sphere's 4).
    let (s, warnings) = scene_with(8, "Shape \"sphere\" \"float radius\" 1 \"float zmin\" 0\n");
    assert!(warnings.iter().all(|w| w.line != 7), "{warnings:?}");
    let c = s.counts();
    assert_eq!((c.spheres, c.partial_spheres), (0, 1), "{c:?}");
    let (d, uv) = hit(&s, Vec3::new(0.0, 0.0, -5.0), Vec3::ZERO).unwrap();
    assert!((d - 6.0).abs() < 1e-4, "{d}");
    // The pole: v = 1 (theta 0 = thetaZMax); u, the azimuth, is undefined there.
    assert!((uv.y - 1.0).abs() < 1e-5, "{uv:?}");
    // zmax 0 keeps the near half: met from outside at distance 4.
    let (s, _) = scene_with(8, "Shape \"sphere\" \"float radius\" 1 \"float zmax\" 0\n");
    let (d, _) = hit(&s, Vec3::new(0.0, 0.0, -5.0), Vec3::ZERO).unwrap();
    assert!((d - 4.0).abs() < 1e-4, "{d}");
    // phimax 90 keeps pbrt's quadrant x >= 0, y >= 0 only.
    let (s, _) = scene_with(
        8,
        "Shape \"sphere\" \"float radius\" 1 \"float phimax\" 90\n",
    );
    for (x, y, kept) in [(0.4, 0.5, true), (-0.4, 0.5, false), (0.4, -0.5, false)] {
        let h = hit(&s, Vec3::new(x, y, -5.0), Vec3::new(x, y, 0.0));
        assert_eq!(h.is_some(), kept, "({x}, {y}): {h:?}");
    }
    // pbrt's uv at a known point: phi 45 of 90 degrees, theta pi/2 between pi and 0.
    let r = std::f32::consts::FRAC_1_SQRT_2;
    let (_, uv) = hit(&s, Vec3::new(5.0 * r, 5.0 * r, 0.0), Vec3::ZERO).unwrap();
    assert!((uv - Vec2::new(0.5, 0.5)).length() < 1e-5, "{uv:?}");
    // Under a transform: pbrt's object z is the clip axis wherever it is turned.
    let (s, _) = scene_with(
        8,
        "Translate 0 0 2\nRotate 90 0 1 0\nShape \"sphere\" \"float radius\" 1 \"float zmin\" 0.5\n",
    );
    // Rotate 90 about y takes object +z to world +x: the cap is at world x >= 0.5.
    assert!(hit(&s, Vec3::new(0.7, 0.0, -5.0), Vec3::new(0.7, 0.0, 2.0)).is_some());
    assert!(hit(&s, Vec3::new(-0.7, 0.0, -5.0), Vec3::new(-0.7, 0.0, 2.0)).is_none());
}

#[test]
fn out_of_range_clips_are_clamped_as_pbrt_clamps_them() {
    let (whole, w) = scene_with(
        8,
        "Shape \"sphere\" \"float zmin\" -7 \"float zmax\" 9 \"float phimax\" 400\n",
    );
    assert!(w.iter().all(|w| w.line != 7), "{w:?}");
    // Nothing clipped: the whole sphere, with its own fast path.
    assert!(matches!(whole.objects[0].shape, Shape::Sphere(_)));
    // zmin above zmax: swapped.
    let (s, _) = scene_with(8, "Shape \"sphere\" \"float zmin\" 1 \"float zmax\" 0\n");
    let Shape::Primitive(p) = s.objects[0].shape else {
        panic!()
    };
    let Geom::PartialSphere(ps) = p.geom else {
        panic!()
    };
    assert_eq!((ps.y_min, ps.y_max), (0.0, 1.0));
    // phimax <= 0 and zmin = zmax keep nothing: left out with a warning, no panic, no error.
    for clip in [
        "\"float phimax\" 0",
        "\"float phimax\" -30",
        "\"float zmin\" 0.5 \"float zmax\" 0.5",
    ] {
        let (s, w) = scene_with(
            8,
            &format!("Shape \"sphere\" {clip}\nShape \"sphere\" \"float radius\" 0.1\n"),
        );
        assert_eq!(s.objects.len(), 1, "{clip}");
        let empty: Vec<&Warning> = w.iter().filter(|w| w.line >= 7).collect();
        assert!(
            empty.len() == 1 && empty[0].message.contains("draws nothing") && empty[0].line == 7,
            "{clip}: {w:?}"
        );
    }
}

/// Whether the camera ray through raster point `(x, y)` sees the outside of the one-sided
/// hemisphere `z >= 0` of the unit sphere first, solved in f64 from the camera's ray.
fn sees_outside(scene: &Scene, x: f32, y: f32) -> bool {
    let ray = scene.camera.ray(x, y, Vec2::splat(0.5));
    let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3().normalize());
    // In pbrt's frame (x mirrored back).
    let (o, d) = (DVec3::new(-o.x, o.y, o.z), DVec3::new(-d.x, d.y, d.z));
    let b = o.dot(d);
    let disc = b * b - (o.dot(o) - 1.0);
    if disc < 0.0 {
        return false;
    }
    // The near root is the outside; if it is cut away the far one, seen from inside, is
    // what the camera meets.
    let near = o + d * (-b - disc.sqrt());
    near.z >= 0.0
}

#[test]
fn a_rendered_emissive_hemisphere_lights_its_outside_pixels_only() {
    // The hemisphere z >= 0 seen from the side and in front: its outside emits (one-sided),
    // its inside, seen through the opening, is black, as is the background.
    let n = 32;
    let text = format!(
        "LookAt 4 1.5 -2  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 25\n\
         Film \"rgb\" \"integer xresolution\" {n} \"integer yresolution\" {n}\n\
         PixelFilter \"box\"\nSampler \"halton\" \"integer pixelsamples\" 16\n\
         WorldBegin\nMaterial \"diffuse\" \"rgb reflectance\" [0 0 0]\n\
         AreaLightSource \"diffuse\" \"rgb L\" [2 2 2]\n\
         Shape \"sphere\" \"float radius\" 1 \"float zmin\" 0\n"
    );
    let parsed = parse_str("t.pbrt", &text, Path::new(".")).unwrap_or_else(|e| panic!("{e}"));
    let scene = parsed.builder.build().unwrap();
    let radiance = scene.emitters[0].radiance;
    assert!(radiance.min_element() > 0.0);
    let (image, _) = crate::render::render(&scene, &Default::default(), &|_, _| {}, None).unwrap();
    let (mut lit, mut dark, mut inside) = (0, 0, 0);
    for py in 0..n {
        for px in 0..n {
            // The pixel's coverage on a 7 x 7 grid reaching a tenth of a pixel beyond it:
            // only pixels wholly one or the other are checked.
            let grid: Vec<bool> = (0..49)
                .map(|k| {
                    let (fx, fy) = ((k % 7) as f32 * 0.2 - 0.1, (k / 7) as f32 * 0.2 - 0.1);
                    sees_outside(&scene, px as f32 + fx, py as f32 + fy)
                })
                .collect();
            let v = image.get(px, py);
            if grid.iter().all(|&g| g) {
                let off = ((v - radiance) / radiance).abs().max_element();
                assert!(off < 1e-4, "({px}, {py}) {v} vs {radiance}");
                lit += 1;
            } else if grid.iter().all(|&g| !g) {
                assert_eq!(v, Vec3::ZERO, "({px}, {py})");
                dark += 1;
                // Pixels that see the inside through the opening: the centre ray hits the
                // whole sphere.
                let ray = scene
                    .camera
                    .ray(px as f32 + 0.5, py as f32 + 0.5, Vec2::splat(0.5));
                inside += scene.intersect(&ray).is_some() as usize;
            }
        }
    }
    assert!(
        lit > 40 && dark > 40 && inside > 20,
        "{lit} lit, {dark} dark, {inside} inside"
    );
}

#[test]
fn a_cylinder_s_phimax_cuts_where_pbrt_cuts() {
    // phimax 180 keeps pbrt's y >= 0 of the tube about z.
    let (s, w) = scene_with(
        8,
        "Shape \"cylinder\" \"float radius\" 1 \"float zmin\" -1 \"float zmax\" 1 \"float phimax\" 180\n",
    );
    assert!(w.iter().all(|w| w.line != 7), "{w:?}");
    let h = 0.75f32.sqrt();
    // From +y: the kept wall's outside. From -y: the near wall is cut, the far one's inside.
    let (d, uv) = hit(&s, Vec3::new(0.5, 5.0, 0.0), Vec3::new(0.5, 0.0, 0.0)).unwrap();
    assert!((d - (5.0 - h)).abs() < 1e-4, "{d}");
    // pbrt's uv: u = phi / phimax = 60 / 180, v = (z - zmin) / (zmax - zmin).
    assert!((uv - Vec2::new(1.0 / 3.0, 0.5)).length() < 1e-5, "{uv:?}");
    let (d, _) = hit(&s, Vec3::new(0.5, -5.0, 0.0), Vec3::new(0.5, 0.0, 0.0)).unwrap();
    assert!((d - (5.0 + h)).abs() < 1e-4, "{d}");
    assert!(hit(&s, Vec3::new(-5.0, -0.5, 0.0), Vec3::new(0.0, -0.5, 0.0)).is_none());
    // phimax 0 keeps nothing: left out with a warning.
    let (s, w) = scene_with(
        8,
        "Shape \"cylinder\" \"float phimax\" 0\nShape \"sphere\"\n",
    );
    assert_eq!(s.objects.len(), 1);
    assert!(
        w.iter()
            .any(|w| w.line == 7 && w.message.contains("draws nothing")),
        "{w:?}"
    );
}

#[test]
fn a_disk_s_innerradius_makes_a_hole_where_pbrt_makes_it() {
    // A disk of radius 1 at height 1 (pbrt's z, facing the camera at z = -5 from behind),
    // with a hole of radius 0.5: rays at radius 0.3 pass through, at 0.7 meet it at z = 1.
    let (s, warnings) = scene_with(
        8,
        "Shape \"disk\" \"float radius\" 1 \"float innerradius\" 0.5 \"float height\" 1\n",
    );
    // The disk's own line (7) warns nothing.
    assert!(warnings.iter().all(|w| w.line != 7), "{warnings:?}");
    for (r, meets) in [
        (0.0, false),
        (0.3, false),
        (0.7, true),
        (0.95, true),
        (1.1, false),
    ] {
        let (from, to) = (Vec3::new(r, 0.2, -5.0), Vec3::new(r, 0.2, 0.0));
        let radius = (r * r + 0.04f32).sqrt();
        let got = hit(&s, from, to).map(|(d, _)| d);
        assert_eq!(got.is_some(), meets, "radius {radius}: {got:?}");
        if let Some(d) = got {
            assert!((d - 6.0).abs() < 1e-4, "{d}");
        }
    }
    let Shape::Primitive(p) = s.objects[0].shape else {
        panic!("not a primitive");
    };
    let Geom::Disk(d) = p.geom else {
        panic!("not a disk");
    };
    assert_eq!((d.radius, d.inner_radius), (1.0, 0.5));
    // A hole as large as the disk leaves nothing: an error naming the line.
    let text = "LookAt 0 0 -5  0 0 0  0 1 0\nCamera \"perspective\"\nWorldBegin\n\
                Shape \"disk\" \"float radius\" 1 \"float innerradius\" 1\n";
    let Err(e) = parse_str("t.pbrt", text, Path::new(".")) else {
        panic!("a hole as large as the disk was accepted");
    };
    let e = e.to_string();
    assert!(e.contains("t.pbrt:4") && e.contains("inner radius"), "{e}");
}

#[test]
fn a_disk_s_phimax_keeps_pbrt_s_sector_whichever_way_it_faces() {
    // phimax 90 keeps pbrt's quadrant x >= 0, y >= 0, facing the camera or (reversed) not.
    for reverse in ["", "ReverseOrientation\n"] {
        let (s, warnings) = scene_with(
            8,
            &format!("{reverse}Shape \"disk\" \"float radius\" 1 \"float phimax\" 90\n"),
        );
        assert!(
            warnings.iter().all(|w| !w.message.contains("phimax")),
            "{warnings:?}"
        );
        for (x, y, meets) in [
            (0.5, 0.3, true),
            (0.2, 0.7, true),
            (-0.5, 0.3, false),
            (0.5, -0.3, false),
        ] {
            let got = hit(&s, Vec3::new(x, y, -5.0), Vec3::new(x, y, 0.0));
            assert_eq!(got.is_some(), meets, "{reverse:?} ({x}, {y}): {got:?}");
            if let Some((d, uv)) = got {
                assert!((d - 5.0).abs() < 1e-4, "{d}");
                // pbrt's u = phi / phimax.
                let want = y.atan2(x) / std::f32::consts::FRAC_PI_2;
                assert!((uv.x - want).abs() < 1e-4, "{uv:?} vs {want}");
            }
        }
    }
    // phimax 0 keeps nothing: left out, with a note.
    let (s, warnings) = scene_with(8, "Shape \"disk\" \"float radius\" 1 \"float phimax\" 0\n");
    assert_eq!(s.counts().disks, 0);
    assert!(
        warnings.iter().any(|w| w.message.contains("left out")),
        "{warnings:?}"
    );
}
