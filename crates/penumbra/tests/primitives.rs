//! Cylinders, cones, boxes, disks, partial spheres and polygons: every accelerator and query kind against
//! brute force, area sampling against uniform sampling of directions, normals and uvs on
//! transformed shapes, and the parser's errors.

use glam::{DMat4, DVec3};
use penumbra::accel::AccelKind;
use penumbra::format::test_scene::{load_str, ParseOptions};
use penumbra::geometry::{Cone, Cuboid, Cylinder, Disk, Geom, PartialSphere, Primitive};
use penumbra::light::Emitter;
use penumbra::math::{Ray, Transform, Vec2, Vec3};
use penumbra::scene::{SceneBuilder, Shape};
use penumbra::Scene;
use std::f32::consts::PI;

/// A small xorshift generator: the tests' numbers, the same every run.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.next()
    }
    fn vec(&mut self, lo: f32, hi: f32) -> Vec3 {
        Vec3::new(self.range(lo, hi), self.range(lo, hi), self.range(lo, hi))
    }
    fn dir(&mut self) -> Vec3 {
        let z = 1.0 - 2.0 * self.next();
        let r = (1.0 - z * z).max(0.0).sqrt();
        let phi = 2.0 * PI * self.next();
        Vec3::new(r * phi.cos(), r * phi.sin(), z)
    }
}

/// A random affine transform: rotation, non-uniform scale (sometimes uniform), translation.
fn random_transform(rng: &mut Rng, spread: f32) -> Transform {
    let axis = rng.dir().as_dvec3();
    let angle = rng.range(0.0, 360.0) as f64;
    let s = if rng.next() < 0.3 {
        DVec3::splat(rng.range(0.5, 1.5) as f64)
    } else {
        rng.vec(0.4, 1.6).as_dvec3()
    };
    let t = rng.vec(-spread, spread).as_dvec3();
    Transform::from_matrix(
        DMat4::from_translation(t)
            * DMat4::from_axis_angle(axis.normalize(), angle.to_radians())
            * DMat4::from_scale(s),
    )
    .unwrap()
}

fn random_geom(rng: &mut Rng, kind: usize) -> Geom {
    let base = rng.vec(-0.3, 0.3);
    let open = rng.next() < 0.4;
    match kind {
        0 => Geom::Cylinder(Cylinder {
            base,
            radius: rng.range(0.2, 0.8),
            height: rng.range(0.3, 1.5),
            open,
            // Open ones cut by azimuth half the time (pbrt's phimax).
            phi_max: match open && rng.next() < 0.5 {
                true => rng.range(0.5, 6.0),
                false => 2.0 * PI,
            },
        }),
        1 => Geom::Cone(Cone {
            base,
            radius: rng.range(0.2, 0.8),
            height: rng.range(0.3, 1.5),
            open,
        }),
        2 => {
            let a = rng.vec(-0.6, 0.0);
            Geom::Cuboid(Cuboid {
                min: a,
                max: a + rng.vec(0.2, 1.0),
            })
        }
        3 => Geom::Disk(Disk::new(base, rng.dir(), rng.range(0.2, 0.9))),
        _ => {
            // Cut by height, by azimuth or both: the inside shows through the opening.
            let r = rng.range(0.3, 0.9);
            let (a, b) = (rng.range(-1.0, 1.0) * r, rng.range(-1.0, 1.0) * r);
            let (lo, hi) = (a.min(b) - 0.2 * r, a.max(b) + 0.2 * r);
            Geom::PartialSphere(PartialSphere::new(base, r, lo, hi, rng.range(40.0, 400.0)))
        }
    }
}

/// A random simple polygon: a star-shaped one (non-convex) around a centre, placed by `t`.
fn random_polygon(rng: &mut Rng, t: &Transform) -> Vec<Vec3> {
    let n = 3 + (rng.next() * 8.0) as usize;
    (0..n)
        .map(|k| {
            let phi = 2.0 * PI * (k as f32 + rng.range(0.1, 0.9)) / n as f32;
            let r = rng.range(0.2, 0.9);
            t.point(Vec3::new(r * phi.cos(), r * phi.sin(), 0.0))
        })
        .collect()
}

/// A scene of `count` random primitives and polygons around a few triangles, built with
/// `kind` for its top level and meshes.
fn scene(seed: u64, count: usize, kind: AccelKind) -> Scene {
    let mut rng = Rng(seed);
    let mut b = SceneBuilder::new();
    b.size(8, 8);
    b.camera(Vec3::new(0.0, 0.0, 10.0), Vec3::ZERO, Vec3::Y, 45.0);
    b.settings.accel = kind;
    let m = b.material(Default::default());
    for k in 0..count {
        let t = random_transform(&mut rng, 4.0);
        match k % 6 {
            5 => b.polygon(&random_polygon(&mut rng, &t), m).unwrap(),
            kind => {
                let g = random_geom(&mut rng, kind);
                match g {
                    Geom::Cylinder(c) if c.phi_max < 2.0 * PI => {
                        let phi = c.phi_max.to_degrees();
                        b.partial_cylinder(c.base, c.radius, c.height, phi, &t, m)
                    }
                    Geom::Cylinder(c) => b.cylinder(c.base, c.radius, c.height, c.open, &t, m),
                    Geom::Cone(c) => b.cone(c.base, c.radius, c.height, c.open, &t, m),
                    Geom::Cuboid(c) => b.cuboid(c.min, c.max, &t, m),
                    Geom::Disk(d) => b.disk(d.center, d.normal, d.radius, &t, m),
                    Geom::PartialSphere(s) => b.partial_sphere(
                        s.center,
                        s.radius,
                        s.y_min,
                        s.y_max,
                        s.phi_max.to_degrees(),
                        &t,
                        m,
                    ),
                }
                .unwrap()
            }
        }
    }
    // A few triangles: the scene's own mesh, which batches walk as a batch.
    for k in 0..6 {
        let c = rng.vec(-4.0, 4.0);
        b.triangle(
            [c, c + rng.vec(-1.0, 1.0), c + rng.vec(-1.0, 1.0)],
            None,
            None,
            m,
        )
        .unwrap();
        let _ = k;
    }
    b.build().unwrap()
}

fn rays(rng: &mut Rng, s: &Scene, n: usize) -> Vec<Ray> {
    let centres: Vec<Vec3> = s
        .objects
        .iter()
        .map(|o| o.bounds(&s.meshes, &s.emitters, &s.polygons).center())
        .collect();
    (0..n)
        .map(|k| {
            let o = rng.vec(-7.0, 7.0);
            let dir = match k % 3 {
                // Aimed at an object (hits likely), at a random point, or anywhere.
                0 => centres[k % centres.len()] + rng.vec(-0.5, 0.5) - o,
                1 => rng.vec(-4.0, 4.0) - o,
                _ => rng.dir(),
            };
            let mut r = Ray::new(o, dir);
            if k % 7 == 3 {
                r.t_max = rng.range(0.1, 1.0);
            }
            if k % 11 == 5 {
                // From on or inside an object.
                r.origin = centres[k % centres.len()];
            }
            r
        })
        .collect()
}

/// Brute force: every object's own test, nearest first.
fn brute(s: &Scene, ray: &Ray) -> Option<(f32, u32)> {
    let mut best: Option<(f32, u32)> = None;
    for (i, o) in s.objects.iter().enumerate() {
        let t_max = best.map_or(ray.t_max, |b| b.0);
        if let Some(h) = o.intersect(&s.meshes, &s.emitters, &s.polygons, ray, t_max) {
            if h.t < t_max {
                best = Some((h.t, i as u32));
            }
        }
    }
    best
}

#[test]
fn every_accelerator_and_query_kind_matches_brute_force() {
    for seed in [1u64, 7, 12345] {
        let reference = scene(seed, 60, AccelKind::BruteForce);
        let mut rng = Rng(seed * 31 + 5);
        let rays = rays(&mut rng, &reference, 1500);
        let want: Vec<Option<(f32, u32)>> = rays.iter().map(|r| brute(&reference, r)).collect();
        let hits = want.iter().filter(|w| w.is_some()).count();
        assert!(hits > 300, "seed {seed}: only {hits} hits");
        for kind in AccelKind::ALL {
            let s = scene(seed, 60, kind);
            let mut batch = vec![None; rays.len()];
            s.intersect_batch(&rays, &mut batch);
            let mut blocked = vec![false; rays.len()];
            s.occluded_batch(&rays, &mut blocked);
            for (k, (ray, w)) in rays.iter().zip(&want).enumerate() {
                let got = s.intersect(ray).map(|h| (h.t, h.object));
                assert_eq!(got, *w, "seed {seed} {kind:?} ray {k}: nearest");
                assert_eq!(
                    batch[k].map(|h| (h.t, h.object)),
                    *w,
                    "{kind:?} ray {k}: batch"
                );
                assert_eq!(s.occluded(ray), w.is_some(), "{kind:?} ray {k}: any-hit");
                assert_eq!(blocked[k], w.is_some(), "{kind:?} ray {k}: batch any-hit");
                if let Some(h) = s.intersect(ray) {
                    // The shadow cache's retest of the primitive that blocked it.
                    assert!(
                        s.prim_occludes(ray, h.object, h.prim),
                        "{kind:?} ray {k}: cache"
                    );
                }
            }
        }
    }
}

#[test]
fn transformed_normals_are_perpendicular_to_the_surface_and_points_on_it() {
    let mut rng = Rng(99);
    let s = scene(3, 40, AccelKind::Bvh);
    let mut checked = [0usize; 2];
    for ray in rays(&mut rng, &s, 3000) {
        let Some(h) = s.intersect(&ray) else { continue };
        let obj = &s.objects[h.object as usize];
        let si = s.surface(&ray, &h);
        let (Shape::Primitive(p), true) = (obj.shape, h.t.is_finite()) else {
            continue;
        };
        let ps = p.surface(&ray, h.t, h.prim);
        assert!((ps.n.length() - 1.0).abs() < 1e-5);
        assert_eq!(si.ng, ps.n);
        // The normal is perpendicular to both world tangents (the inverse transpose).
        for d in [ps.dpdu, ps.dpdv] {
            assert!(
                ps.n.dot(d).abs() < 2e-4 * d.length(),
                "{:?} {}",
                p.geom,
                ps.n.dot(d)
            );
        }
        // The hit is on the ray, within rounding.
        assert!((ps.p - ray.at(h.t)).length() < 1e-3 * (1.0 + ray.at(h.t).length()));
        let closed_side = matches!(
            p.geom,
            Geom::Cylinder(Cylinder { open: false, .. }) | Geom::Cone(Cone { open: false, .. })
        ) || matches!(p.geom, Geom::Cuboid(_));
        if closed_side && s.objects.len() > 1 {
            checked[0] += 1;
        }
        checked[1] += 1;
    }
    assert!(checked[1] > 200, "{checked:?}");
}

/// The emitters' area sampling against uniform sampling of directions: the same integral of
/// a smooth function over the emitter's front-facing solid angle, and `pdf_from` equal to
/// the density `sample_from` reports.
#[test]
fn area_sampling_agrees_with_uniform_sampling_of_directions() {
    let mut rng = Rng(2024);
    let g = |w: Vec3| 1.0 + w.x * w.x + 0.5 * w.y;
    let mut unseen = 0;
    for case in 0..15 {
        let t = random_transform(&mut rng, 0.3);
        let geom = random_geom(&mut rng, case % 5);
        let p = Primitive { geom, to_world: t };
        let e = Emitter::primitive(p, Vec3::ONE);
        let b = p.bounds();
        // A point outside the bounds, off to one side.
        let x = b.center() + rng.dir() * (0.6 * b.diagonal().length() + 0.5);
        let n = 200_000;
        let (mut sa, mut sa2) = (0.0f64, 0.0f64);
        for _ in 0..n {
            let s = e.sample_from(x, Vec2::new(rng.next(), rng.next()));
            if s.pdf > 0.0 {
                let wi = (s.point - x).normalize();
                let pdf2 = e.pdf_from(x, s.point, s.normal);
                assert!(
                    (pdf2 / s.pdf - 1.0).abs() < 1e-3,
                    "case {case}: pdf {pdf2} vs {}",
                    s.pdf
                );
                let f = (g(wi) / s.pdf) as f64;
                sa += f;
                sa2 += f * f;
            }
        }
        let (mut sb, mut sb2) = (0.0f64, 0.0f64);
        for _ in 0..n {
            let w = rng.dir();
            let ray = Ray::new(x, w);
            if let Some((t_hit, part)) = p.intersect(&ray) {
                let surf = p.surface(&ray, t_hit, part);
                if surf.n.dot(-w) > 0.0 {
                    let f = (4.0 * PI * g(w)) as f64;
                    sb += f;
                    sb2 += f * f;
                }
            }
        }
        let nf = n as f64;
        let (ma, mb) = (sa / nf, sb / nf);
        let (va, vb) = (sa2 / nf - ma * ma, sb2 / nf - mb * mb);
        let se = ((va + vb) / nf).sqrt();
        if mb == 0.0 {
            // A disk seen from behind: neither finds anything.
            assert_eq!(ma, 0.0, "case {case}");
            unseen += 1;
            continue;
        }
        assert!(
            (ma - mb).abs() < 4.5 * se + 1e-4 * mb,
            "case {case} {:?}: area sampling {ma} vs uniform {mb} (se {se})",
            p.geom
        );
    }
    assert!(unseen <= 3, "{unseen} of 15 emitters unseen");
}

#[test]
fn box_area_under_an_affine_map_is_exact() {
    // The quadrature of the area scale is exact for a box (constant per face).
    let mut rng = Rng(5);
    for _ in 0..5 {
        let t = random_transform(&mut rng, 1.0);
        let c = Cuboid {
            min: Vec3::new(-0.5, -0.2, 0.0),
            max: Vec3::new(0.5, 0.7, 1.2),
        };
        let e = c.max - c.min;
        let m = t.matrix();
        let [ex, ey, ez] =
            [Vec3::X * e.x, Vec3::Y * e.y, Vec3::Z * e.z].map(|v| m.transform_vector3(v));
        let want = 2.0 * (ex.cross(ey).length() + ey.cross(ez).length() + ez.cross(ex).length());
        let got = Primitive {
            geom: Geom::Cuboid(c),
            to_world: t,
        }
        .area();
        assert!((got / want - 1.0).abs() < 1e-4, "{got} vs {want}");
    }
}

fn load_err(body: &str) -> String {
    let text = format!("size 4 4\ncamera 0 0 5 0 0 0 0 1 0 45\n{body}");
    load_str("p.test", &text, ParseOptions::default())
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default()
}

#[test]
fn bad_arguments_are_errors_naming_file_and_line() {
    let cases = [
        (
            "cylinder 0 0 0 -1 2",
            "p.test:3: cylinder",
            "radius must be positive",
        ),
        ("cylinder 0 0 0 1 2 closed", "p.test:3: cylinder", "closed"),
        ("cylinder 0 0 0 1", "p.test:3: cylinder", "5 or 6 arguments"),
        (
            "cone 0 0 0 1 0",
            "p.test:3: cone",
            "height must be positive",
        ),
        (
            "box 0 0 0 1 -1 1",
            "p.test:3: box",
            "ymin must be less than ymax",
        ),
        (
            "disk 0 0 0 0 0 0 1",
            "p.test:3: disk",
            "normal must not be zero",
        ),
        (
            "disk 0 0 0 0 1 0 -2",
            "p.test:3: disk",
            "radius must be positive",
        ),
        (
            "vertex 0 0 0\nvertex 1 0 0\npolygon 0 1",
            "p.test:5: polygon",
            "at least 3",
        ),
        (
            "vertex 0 0 0\nvertex 1 0 0\nvertex 2 0 0\npolygon 0 1 2",
            "p.test:6: polygon",
            "collinear",
        ),
        (
            "vertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0.5\nvertex 0 1 0\npolygon 0 1 2 3",
            "p.test:7: polygon",
            "not planar: vertex",
        ),
        (
            "vertex 0 0 0\nvertex 2 0 0\nvertex 0 1 0\nvertex 1 1 0\npolygon 0 1 2 3",
            "p.test:7: polygon",
            "not simple",
        ),
        (
            "vertex 0 0 0\npolygon 0 0 5",
            "p.test:4: polygon",
            "out of range",
        ),
        (
            "vertex 0 0 0\nvertex 1 0 0\nvertex 1 0 0\npolygon 0 1 2",
            "p.test:6: polygon",
            "coincide",
        ),
        (
            "sphere 0 0 0 1 0.5 -0.5",
            "p.test:3: sphere",
            "ymin must be less than ymax",
        ),
        (
            "sphere 0 0 0 1 -1 1 0",
            "p.test:3: sphere",
            "phimax must be above 0",
        ),
        ("sphere 0 0 0 1 -1 1 361", "p.test:3: sphere", "at most 360"),
        (
            "sphere 0 0 0 1 0",
            "p.test:3: sphere",
            "6 or 7 for a partial",
        ),
        (
            "sphere 0 0 0 1 3 4",
            "p.test:3: sphere",
            "the partial sphere keeps nothing",
        ),
    ];
    for (body, place, what) in cases {
        let e = load_err(body);
        assert!(e.contains(place) && e.contains(what), "{body:?}: {e}");
    }
}

#[test]
fn commands_place_primitives_under_the_transform_and_emit() {
    let text = "size 16 12\ncamera 0 2 8 0 0 0 0 1 0 45\nintegrator pathtracer\nspp 4\n\
                pushTransform\ntranslate 1 0 0\nscale 2 1 1\ncylinder 0 0 0 1 1 open\n\
                cone 0 0 0 1 1\nbox -1 -1 -1 1 1 1\npopTransform\nemission 1 1 1\n\
                disk -1.5 0 3 0 0 1 0.5\nvertex 0 0 2\nvertex 1 0 2\nvertex 1 1 2\nvertex 0.5 0.5 2\n\
                vertex 0 1 2\npolygon 0 1 2 3 4\n";
    let s = load_str("p.test", text, ParseOptions { strict: true })
        .unwrap()
        .scene;
    let c = s.counts();
    assert_eq!(
        (c.cylinders, c.cones, c.boxes, c.disks, c.polygons),
        (1, 1, 1, 1, 1)
    );
    // The disk is one emitter; the non-convex pentagon one per triangle of its
    // triangulation (two: its notch vertex lies on a diagonal).
    assert_eq!(s.emitters.len(), 1 + s.polygons[0].triangles.len());
    let area: f32 = s.emitters[1..].iter().map(|e| e.area).sum();
    assert!((area - 0.75).abs() < 1e-5, "{area}");
    assert!((s.emitters[0].area - PI * 0.25).abs() < 1e-5);
    // The box was stretched along x by 2 and moved by 1: it reaches x = 3.
    let r = Ray::new(Vec3::new(10.0, 0.5, 0.0), -Vec3::X);
    let h = s.intersect(&r).unwrap();
    assert!((h.t - 7.0).abs() < 1e-5, "{}", h.t);
    let img = penumbra::render(&s, &Default::default(), &|_, _| {}, None)
        .unwrap()
        .0;
    assert!(
        img.pixels.iter().any(|p| p.max_element() > 0.5),
        "the disk light is seen"
    );
}

#[test]
fn a_clipped_sphere_line_is_the_builders_partial_sphere() {
    let scene = |line: &str| {
        let text = format!(
            "size 8 8\ncamera 0 0 5 0 0 0 0 1 0 45\npushTransform\ntranslate 1 0 0\n{line}\n"
        );
        load_str("p.test", &text, ParseOptions { strict: true })
            .unwrap()
            .scene
    };
    let s = scene("sphere 0 0.5 0 2 -1 1.5 120");
    let Shape::Primitive(p) = s.objects[0].shape else {
        panic!("{:?}", s.objects[0].shape)
    };
    let want = PartialSphere::new(Vec3::new(0.0, 0.5, 0.0), 2.0, -1.0, 1.5, 120.0);
    assert_eq!(p.geom, Geom::PartialSphere(want));
    assert_eq!(p.to_world.point(Vec3::ZERO), Vec3::X);
    assert_eq!(s.counts().partial_spheres, 1);
    // Clips wider than the sphere keep all of it: a whole sphere, on its fast path.
    let whole = scene("sphere 0 0 0 1 -2 2 360");
    assert!(matches!(whole.objects[0].shape, Shape::Sphere(_)));
    assert_eq!(
        (whole.counts().spheres, whole.counts().partial_spheres),
        (1, 0)
    );
}
