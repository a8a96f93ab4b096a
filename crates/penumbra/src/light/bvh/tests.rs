//! The light BVH against brute force: at random points, over random and degenerate sets of
//! emitters, the probabilities of all emitters sum to one, the traversal chooses each
//! emitter as often as its probability says, and an emitter of probability zero sends
//! nothing to the point.

use super::*;
use crate::geometry::Sphere;
use crate::light::EmitterShape;
use crate::sampling::Pcg32;

fn random_vec(rng: &mut Pcg32, scale: f32) -> Vec3 {
    (Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0) * scale
}

fn random_unit(rng: &mut Pcg32) -> Vec3 {
    loop {
        let v = random_vec(rng, 1.0);
        if v.length_squared() > 1e-3 && v.length_squared() <= 1.0 {
            return v.normalize();
        }
    }
}

/// `n` emitters of every planar and spherical kind, spread over a box of side 8, some
/// of zero power; `coplanar` puts the planar ones in the plane z = 0, facing either way.
fn random_emitters(rng: &mut Pcg32, n: usize, coplanar: bool) -> Vec<Emitter> {
    (0..n)
        .map(|_| {
            let mut c = random_vec(rng, 4.0);
            if coplanar {
                c.z = 0.0;
            }
            let size = 0.02 + rng.next_f32() * 0.5;
            let colour = if rng.next_f32() < 0.1 {
                Vec3::ZERO
            } else {
                Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 5.0
            };
            let edge = |rng: &mut Pcg32| {
                let mut e = random_vec(rng, size);
                if coplanar {
                    e.z = 0.0;
                }
                e
            };
            match (rng.next_f32() * 3.0) as u32 {
                0 => Emitter::triangle([c, c + edge(rng), c + edge(rng)], colour),
                1 => Emitter::parallelogram(c, edge(rng), edge(rng), colour),
                _ if coplanar => Emitter::triangle([c, c + edge(rng), c + edge(rng)], colour),
                _ => Emitter::sphere(
                    Sphere {
                        center: c,
                        radius: size,
                    },
                    colour,
                ),
            }
        })
        .filter(|e| e.area > 0.0)
        .collect()
}

/// A point on emitter `e` (its centre for spheres' surfaces: a point on the sphere).
fn point_on(e: &Emitter, rng: &mut Pcg32) -> Vec3 {
    let s = e.sample_from(
        Vec3::splat(100.0),
        crate::math::Vec2::new(rng.next_f32(), rng.next_f32()),
    );
    s.point
}

/// Checks the tree over `emitters` at the points `(p, n)`: probabilities sum to one, each
/// pick's probability is the emitter's, a grid of `u` picks each emitter in its proportion,
/// and zero probability means that no sampled point of the emitter faces `p`.
fn check(emitters: &[Emitter], points: &[(Vec3, Vec3)]) {
    let bvh = LightBvh::new(emitters);
    assert!(bvh.depth() < 64);
    let any_power = emitters.iter().any(|e| emitter_power(e) > 0.0);
    let mut rng = Pcg32::new(11, 5);
    const GRID: usize = 4096;
    for &(p, n) in points {
        let pmf: Vec<f64> = (0..emitters.len())
            .map(|i| bvh.probability(i, p, n) as f64)
            .collect();
        let sum: f64 = pmf.iter().sum();
        assert!((sum - 1.0).abs() < 1e-5, "sum {sum} at {p} {n}");
        let mut counts = vec![0usize; emitters.len()];
        for k in 0..GRID {
            let (i, q) = bvh.pick((k as f32 + 0.5) / GRID as f32, p, n).unwrap();
            assert_eq!(
                q,
                bvh.probability(i, p, n),
                "pick's probability, emitter {i}"
            );
            assert!(q > 0.0);
            counts[i] += 1;
        }
        for (i, e) in emitters.iter().enumerate() {
            // Each emitter owns an interval of u of its probability's length.
            let share = counts[i] as f64 / GRID as f64;
            assert!(
                (share - pmf[i]).abs() <= 1.0 / GRID as f64 + 1e-5,
                "emitter {i}: share {share}, probability {}",
                pmf[i]
            );
            if any_power && emitter_power(e) == 0.0 {
                assert_eq!(pmf[i], 0.0, "a light of no power is never chosen");
            }
            if pmf[i] == 0.0 && emitter_power(e) > 0.0 {
                // The bound is conservative: no point of the emitter faces p.
                if let EmitterShape::Parallelogram { .. } | EmitterShape::Triangle { .. } = e.shape
                {
                    for _ in 0..64 {
                        let q = point_on(e, &mut rng);
                        assert!(
                            e.normal.dot(p - q) <= 1e-4 * (p - q).length(),
                            "emitter {i} faces {p} but has probability 0"
                        );
                    }
                } else {
                    panic!("a sphere of power has probability 0 at {p}");
                }
            }
        }
    }
}

fn random_points(rng: &mut Pcg32, emitters: &[Emitter], n: usize) -> Vec<(Vec3, Vec3)> {
    (0..n)
        .map(|k| {
            // Some points on the emitters themselves (a shading point on a light).
            let p = if k % 4 == 0 && !emitters.is_empty() {
                point_on(&emitters[k % emitters.len()], rng)
            } else {
                random_vec(rng, 6.0)
            };
            (p, random_unit(rng))
        })
        .collect()
}

#[test]
fn probabilities_match_the_traversal_on_random_emitter_sets() {
    let mut rng = Pcg32::new(1, 2);
    for (set, &(n, coplanar)) in [
        (300, false),
        (64, true),
        (17, false),
        (2, false),
        (1, false),
    ]
    .iter()
    .enumerate()
    {
        let emitters = random_emitters(&mut rng, n, coplanar);
        assert!(!emitters.is_empty(), "set {set}");
        let points = random_points(&mut rng, &emitters, 40);
        check(&emitters, &points);
    }
}

#[test]
fn degenerate_emitter_sets_keep_a_full_distribution() {
    let mut rng = Pcg32::new(4, 4);
    let tri = |c: Vec3, r: Vec3| Emitter::triangle([c, c + Vec3::X, c + Vec3::Y], r);
    // One light; lights all of no power (chosen alike); copies of one light at one place;
    // a row of lights facing away from each other.
    let sets: Vec<Vec<Emitter>> = vec![
        vec![tri(Vec3::ZERO, Vec3::ONE)],
        (0..5)
            .map(|k| tri(Vec3::X * k as f32, Vec3::ZERO))
            .collect(),
        (0..9).map(|_| tri(Vec3::ZERO, Vec3::ONE)).collect(),
        (0..40)
            .map(|k| {
                let c = Vec3::X * k as f32;
                if k % 2 == 0 {
                    tri(c, Vec3::ONE)
                } else {
                    Emitter::triangle([c, c + Vec3::Y, c + Vec3::X], Vec3::splat(2.0))
                }
            })
            .collect(),
    ];
    for emitters in &sets {
        let mut points = random_points(&mut rng, emitters, 30);
        // In the lights' plane, and at the centre of their box.
        points.push((Vec3::new(0.5, 0.5, 0.0), Vec3::Z));
        points.push((Vec3::new(2.0, 0.3, 0.0), Vec3::X));
        check(emitters, &points);
    }
    // All of no power: every one may be chosen (weighed alike, then by importance).
    let bvh = LightBvh::new(&sets[1]);
    for i in 0..5 {
        let q = bvh.probability(i, Vec3::new(0.0, 0.0, 1.0), Vec3::Z);
        assert!(q > 0.0, "{i}: {q}");
    }
}

#[test]
fn the_nearer_of_two_equal_lights_is_chosen_more_often() {
    // Importance follows distance: a point near one of two equal lights far apart picks it
    // with the larger probability (the point of the tree over power alone).
    let tri = |c: Vec3| Emitter::triangle([c, c + Vec3::X * 0.1, c + Vec3::Y * 0.1], Vec3::ONE);
    let bvh = LightBvh::new(&[tri(Vec3::ZERO), tri(Vec3::X * 10.0)]);
    let (p, n) = (Vec3::new(0.05, 0.05, 0.5), -Vec3::Z);
    let near = bvh.probability(0, p, n);
    assert!(near > 0.95, "{near}");
    assert!((near + bvh.probability(1, p, n) - 1.0).abs() < 1e-6);
}

#[test]
fn a_long_row_of_lights_stays_within_the_trail_bits() {
    // Thousands of lights in a row, of powers growing geometrically (unbalanced splits):
    // the depth stays below 64, and the probabilities still sum to one.
    let emitters: Vec<Emitter> = (0..3000)
        .map(|k| {
            let c = Vec3::X * k as f32;
            let r = Vec3::splat(1.01f32.powi(k));
            Emitter::triangle([c, c + Vec3::X * 0.5, c + Vec3::Y * 0.5], r)
        })
        .collect();
    let bvh = LightBvh::new(&emitters);
    assert!(bvh.depth() < 64, "{}", bvh.depth());
    let (p, n) = (Vec3::new(100.0, 0.0, 1.0), -Vec3::Z);
    let sum: f64 = (0..emitters.len())
        .map(|i| bvh.probability(i, p, n) as f64)
        .sum();
    assert!((sum - 1.0).abs() < 1e-5, "{sum}");
}
