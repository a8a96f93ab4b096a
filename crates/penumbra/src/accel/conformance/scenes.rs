//! The scenes and rays of the conformance suite: random soups, a closed bumpy sphere,
//! degenerate layouts, and rays aimed at their triangles, vertices and edges.

use crate::geometry::Triangle;
use crate::math::{Aabb, Ray, Vec3};
use crate::sampling::Pcg32;

pub(crate) fn rand3(rng: &mut Pcg32) -> Vec3 {
    Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32())
}

pub(crate) fn bounds_of(tris: &[Triangle]) -> Vec<Aabb> {
    tris.iter().map(Triangle::bounds).collect()
}

/// Bounds of a whole scene, thickened so that flat scenes still give a region for origins.
pub(crate) fn scene_box(tris: &[Triangle]) -> Aabb {
    let b = tris.iter().fold(Aabb::EMPTY, |a, t| a.union(&t.bounds()));
    let pad = Vec3::splat(0.05 * b.diagonal().max_element());
    Aabb::from_points(b.min - pad, b.max + pad)
}

/// `n` triangles with vertices within `size` of centres uniform in `[0, extent]^3`.
pub(crate) fn soup(rng: &mut Pcg32, n: usize, size: f32, extent: f32) -> Vec<Triangle> {
    (0..n)
        .map(|_| {
            let c = rand3(rng) * extent;
            Triangle {
                p: [0; 3].map(|_| c + (rand3(rng) * 2.0 - 1.0) * size),
            }
        })
        .collect()
}

/// A closed mesh: an octahedron with each face cut into `n * n` triangles, pushed onto the
/// unit sphere and displaced radially by a product of sines. Vertices are computed from their
/// integer lattice position, so neighbouring faces share them exactly.
pub(crate) fn bumpy_sphere(n: u32) -> Vec<Triangle> {
    let vertex = |p: Vec3| {
        let s = p.normalize();
        s * (1.0 + 0.15 * (5.0 * s.x).sin() * (4.0 * s.y).sin() * (3.0 * s.z + 1.0).sin())
    };
    let mut tris = Vec::new();
    for sx in [-1.0f32, 1.0] {
        for sy in [-1.0f32, 1.0] {
            for sz in [-1.0f32, 1.0] {
                // Lattice point (i, j) of the face with corners sx X, sy Y, sz Z.
                let at = |i: u32, j: u32| {
                    let k = n - i - j;
                    vertex(Vec3::new(sx * i as f32, sy * j as f32, sz * k as f32))
                };
                for i in 0..n {
                    for j in 0..n - i {
                        tris.push(Triangle {
                            p: [at(i, j), at(i + 1, j), at(i, j + 1)],
                        });
                        if i + j + 1 < n {
                            tris.push(Triangle {
                                p: [at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)],
                            });
                        }
                    }
                }
            }
        }
    }
    tris
}

/// Degenerate layouts, each with its name: everything in one plane; coincident copies; one
/// huge triangle through many small ones; axis-aligned squares on the planes where grid cells
/// and octree children meet; and long slivers.
/// Each comes with the region that rays start from.
pub(crate) fn degenerate_scenes(rng: &mut Pcg32) -> Vec<(&'static str, Vec<Triangle>, Aabb)> {
    let flat = |t: Vec<Triangle>, z: f32| -> Vec<Triangle> {
        t.into_iter()
            .map(|t| Triangle {
                p: t.p.map(|p| Vec3::new(p.x, p.y, z)),
            })
            .collect()
    };
    let one_plane = flat(soup(rng, 600, 0.15, 1.0), 0.375);
    let base = Triangle {
        p: [
            Vec3::ZERO,
            Vec3::new(1.0, 0.2, 0.3),
            Vec3::new(0.1, 1.0, 0.6),
        ],
    };
    let mut coincident = vec![base; 300];
    coincident.extend(soup(rng, 40, 0.3, 1.0));
    coincident.extend(vec![
        Triangle {
            p: [
                Vec3::new(0.5, 0.0, 0.0),
                Vec3::new(0.5, 1.0, 0.0),
                Vec3::new(0.5, 0.0, 1.0)
            ],
        };
        100
    ]);
    let mut huge = soup(rng, 800, 0.05, 1.0);
    huge.insert(
        400,
        Triangle {
            p: [
                Vec3::new(-1e3, -1e3, 0.5),
                Vec3::new(1e3, -1e3, 0.52),
                Vec3::new(0.0, 1e3, 0.48),
            ],
        },
    );
    let mut squares = Vec::new();
    for k in 0..=4 {
        let z = k as f32 / 4.0;
        for i in 0..8 {
            for j in 0..8 {
                let (x, y) = (i as f32 / 8.0, j as f32 / 8.0);
                let q = [(0.0, 0.0), (0.125, 0.0), (0.125, 0.125), (0.0, 0.125)]
                    .map(|(dx, dy)| Vec3::new(x + dx, y + dy, z));
                squares.push(Triangle {
                    p: [q[0], q[1], q[2]],
                });
                squares.push(Triangle {
                    p: [q[0], q[2], q[3]],
                });
            }
        }
    }
    let slivers = (0..300)
        .map(|_| {
            let a = rand3(rng);
            let d = (rand3(rng) - 0.5) * 2.0;
            Triangle {
                p: [a, a + d, a + d * 0.5 + (rand3(rng) - 0.5) * 1e-3],
            }
        })
        .collect();
    let unit = Aabb::from_points(Vec3::splat(-0.5), Vec3::splat(1.5));
    vec![
        ("one plane", one_plane, unit),
        ("coincident", coincident, unit),
        ("huge over small", huge, unit),
        ("grid-aligned squares", squares, unit),
        ("slivers", slivers, unit),
        // Last and from its own generator, so that the other layouts and their rays keep the
        // random numbers they had before it.
        (
            "room around small triangles",
            room(&mut Pcg32::new(0x500d, 4)),
            unit,
        ),
    ]
}

/// The twelve wall triangles of [`room`] (the last twelve of its triangles).
pub(crate) const ROOM_WALLS: usize = 12;

/// A Cornell-like room: six walls of two triangles each, some corners one ulp off the
/// wall's plane as in converted scenes (Mitsuba's box), around 1500 small triangles.
/// Pre-split builds cut the walls, whose boxes are far larger than the mean, into pieces one
/// ulp thin.
pub(crate) fn room(rng: &mut Pcg32) -> Vec<Triangle> {
    let mut tris = soup(rng, 1500, 0.02, 1.0);
    let (lo, hi) = (-1.0f32, 1.0f32);
    for axis in 0..3 {
        for side in [lo, hi] {
            let corner = |a: f32, b: f32, k: f32| {
                let mut p = Vec3::ZERO;
                // One ulp toward the inside at every other corner.
                p[axis] = if k > 0.0 {
                    side
                } else {
                    side - side.signum() * f32::EPSILON * 0.5
                };
                p[(axis + 1) % 3] = a;
                p[(axis + 2) % 3] = b;
                p
            };
            let q = [
                corner(lo, lo, 1.0),
                corner(hi, lo, -1.0),
                corner(hi, hi, 1.0),
                corner(lo, hi, -1.0),
            ];
            tris.push(Triangle {
                p: [q[0], q[1], q[2]],
            });
            tris.push(Triangle {
                p: [q[0], q[2], q[3]],
            });
        }
    }
    tris
}

/// Rays for `tris`: aimed at random points, vertices and edges of random triangles from inside and around the
/// scene, random directions from inside, axis-parallel rays, directions with one or two zero
/// components, and all of these with some finite `t_max`, some short of the target. Origins
/// lie in `region` scaled about its centre by 0.9 or 2.
pub(crate) fn rays(rng: &mut Pcg32, tris: &[Triangle], region: Aabb, count: usize) -> Vec<Ray> {
    let c = region.center();
    let half = region.diagonal() * 0.5;
    let point_in = |rng: &mut Pcg32, scale: f32| c + (rand3(rng) * 2.0 - 1.0) * half * scale;
    let on_triangle = |rng: &mut Pcg32| {
        let t = tris[(rng.next_u32() as usize) % tris.len()];
        // A vertex or an edge's midpoint now and then: where neighbours meet, and where
        // grid-aligned layouts put cell boundaries and splitting planes.
        match rng.next_u32() % 8 {
            0 => return t.p[(rng.next_u32() % 3) as usize],
            1 => return (t.p[0] + t.p[1]) * 0.5,
            _ => {}
        }
        let (mut u, mut v) = (rng.next_f32(), rng.next_f32());
        if u + v > 1.0 {
            (u, v) = (1.0 - u, 1.0 - v);
        }
        t.p[0] + (t.p[1] - t.p[0]) * u + (t.p[2] - t.p[0]) * v
    };
    (0..count)
        .map(|i| {
            let kind = i % 8;
            let o = point_in(rng, if kind < 3 { 2.0 } else { 0.9 });
            let target = on_triangle(rng);
            let mut dir = match kind {
                0..=3 => target - o,
                4 => rand3(rng) * 2.0 - 1.0,
                5 => [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z]
                    [(rng.next_u32() % 6) as usize],
                _ => {
                    // Zero one or two components of the aimed direction.
                    let mut d = target - o;
                    let a = (rng.next_u32() % 3) as usize;
                    d[a] = 0.0;
                    if kind == 7 {
                        d[(a + 1) % 3] = 0.0;
                    }
                    d
                }
            };
            if dir == Vec3::ZERO {
                dir = Vec3::Z;
            }
            // Unnormalised directions: the structures must not assume unit length.
            dir *= 0.5 + 2.0 * rng.next_f32();
            let mut ray = Ray::new(o, dir);
            if rng.next_u32().is_multiple_of(4) {
                // Around the aimed distance: often just short of the target, often beyond.
                let t_aim = (target - o).length() / dir.length();
                ray.t_max = t_aim * (0.3 + 1.4 * rng.next_f32());
            }
            ray
        })
        .collect()
}

/// `n` (at most 27) axis-aligned cubes of side 0.5 at the points of a 3x3x3 lattice of
/// spacing 1 from the origin, twelve triangles each.
pub(crate) fn cube_lattice(n: usize) -> Vec<Triangle> {
    let corner = |c: Vec3, k: u32| {
        c + Vec3::new((k & 1) as f32, (k >> 1 & 1) as f32, (k >> 2 & 1) as f32) * 0.5
    };
    let faces = [
        [0, 1, 3, 2],
        [4, 6, 7, 5],
        [0, 4, 5, 1],
        [2, 3, 7, 6],
        [0, 2, 6, 4],
        [1, 5, 7, 3],
    ];
    let mut tris = Vec::new();
    for i in 0..n.min(27) {
        let c = Vec3::new((i % 3) as f32, (i / 3 % 3) as f32, (i / 9) as f32);
        for f in faces {
            let [a, b, c2, d] = f.map(|k| corner(c, k));
            tris.push(Triangle { p: [a, b, c2] });
            tris.push(Triangle { p: [a, c2, d] });
        }
    }
    tris
}

/// Rays from points on the face planes of [`cube_lattice`]'s cubes (and their boxes), along
/// the axes and along diagonals within those planes: each has a zero direction component
/// with its origin on a face plane (0 times infinity in a slab test).
pub(crate) fn face_plane_rays() -> Vec<Ray> {
    let steps = [-0.5, 0.0, 0.25, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0];
    let dirs = [
        Vec3::X,
        -Vec3::X,
        Vec3::Y,
        -Vec3::Y,
        Vec3::Z,
        -Vec3::Z,
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(0.0, -1.0, 1.0),
        Vec3::new(-1.0, 0.0, -1.0),
    ];
    let mut rays = Vec::new();
    for (k, &x) in steps.iter().enumerate() {
        for (m, &y) in steps.iter().enumerate() {
            let z = steps[(k * 5 + m * 3) % steps.len()];
            for d in dirs {
                rays.push(Ray::new(Vec3::new(x, y, z), d));
            }
        }
    }
    rays
}
