use super::*;
use crate::geometry::triangle4::{Triangle4, TRIANGLE4_LANES};
use crate::geometry::{stream_counts, Triangle, TriangleRay};
use crate::math::Vec3;
use crate::sampling::Pcg32;
use crate::simd::Level;
use crate::test_support::simd_level_runs;
use std::arch::x86_64::*;

/// The streams' answers against the single-ray test over the same triangles in the mesh's
/// order: the first nearest hit, bit for bit, for every ray of a class large enough to
/// stream (the others are left to the caller, and counted).
fn check(tris: &[[Vec3; 3]], rays: &[Ray], any: bool) -> usize {
    let mut left = None;
    for isa in isas() {
        let l = check_at(isa, tris, rays, any);
        assert!(left.is_none_or(|k| k == l), "{isa:?} leaves other rays");
        left = Some(l);
    }
    left.unwrap_or(0)
}

/// The instruction sets of the streams.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Isa {
    Avx512,
    Avx2,
}

/// Those that run here (each test covers each; a recorded skip for each that does not).
fn isas() -> Vec<Isa> {
    let mut isas = Vec::new();
    if simd_level_runs(Level::Avx512) {
        isas.push(Isa::Avx512);
    }
    if simd_level_runs(Level::Avx2) {
        isas.push(Isa::Avx2);
    }
    isas
}

/// [`RayStreams`] at `isa`'s width.
fn trace(
    isa: Isa,
    rays: &[Ray],
    mesh: &SmallMesh,
    any: bool,
    out: &mut impl FnMut(usize, Option<Hit>),
    left: &mut Vec<usize>,
) -> StreamCounts {
    let mut streams = RayStreams::new();
    let mut at = || match isa {
        // SAFETY (both arms): each ISA runs at the level whose proof runs it.
        Isa::Avx512 => crate::simd::Avx512::new()
            .expect("`isas` lists the levels in use")
            .run(|| unsafe { streams.trace_at::<Avx512>(rays, mesh, any, out, left) }),
        Isa::Avx2 => crate::simd::Avx2::new()
            .expect("`isas` lists the levels in use")
            .run(|| unsafe { streams.trace_at::<Avx2>(rays, mesh, any, out, left) }),
    };
    at()
}

/// [`check`] at one width; the number of rays left to the caller.
fn check_at(isa: Isa, tris: &[[Vec3; 3]], rays: &[Ray], any: bool) -> usize {
    let tagged: Vec<([Vec3; 3], u32)> = tris.iter().zip(0..).map(|(t, i)| (*t, i)).collect();
    let packets: Vec<Triangle4> = tagged
        .chunks(TRIANGLE4_LANES)
        .map(Triangle4::pack)
        .collect();
    let mesh = SmallMesh::new(&packets).unwrap();
    let order: Vec<u32> = mesh.tris.iter().map(|&(_, id)| id).collect();
    let mut got = vec![None; rays.len()];
    // Per ray: answered (outer), streamed rather than left over (middle), its hit.
    let mut left_over = Vec::new();
    let mut answer = |i: usize, h| assert!(got[i].replace(Some(h)).is_none(), "ray {i} twice");
    trace(isa, rays, &mesh, any, &mut answer, &mut left_over);
    for &i in &left_over {
        assert!(
            got[i].replace(None).is_none(),
            "ray {i} answered and left over"
        );
    }
    let mut left = 0;
    for (r, ray) in rays.iter().enumerate() {
        let got = got[r].expect("every ray answered or left over");
        let Some(got) = got else {
            left += 1;
            continue;
        };
        let tr = TriangleRay::new(ray);
        let mut want: Option<Hit> = None;
        for &id in &order {
            let t_max = want.map_or(ray.t_max, |h| h.t);
            let tri = Triangle {
                p: tagged[id as usize].0,
            };
            if let Some((t, u, v)) = tri.intersect(&tr, ray.t_min, t_max) {
                want = Some(Hit { t, prim: id, u, v });
            }
        }
        if any {
            assert_eq!(got.is_some(), want.is_some(), "{isa:?} ray {r}");
        } else {
            assert_eq!(got, want, "{isa:?} ray {r}");
        }
    }
    left
}

#[test]
fn each_lane_is_the_single_ray_test_bit_for_bit() {
    // Streams need AVX2 at least; below it there is nothing to check (the skip is logged).
    if isas().is_empty() {
        return;
    }
    let mut rng = Pcg32::new(7, 11);
    let mut p3 = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
    let tris: Vec<[Vec3; 3]> = (0..38).map(|_| [p3(), p3(), p3()]).collect();
    // Bundles from one origin with nearby directions (one shear class), some limited
    // in range, some starting late.
    let mut rays = Vec::new();
    for b in 0..300 {
        let (o, d) = (p3() * 3.0, p3());
        for k in 0..16 {
            let mut r = Ray::new(o, d + Vec3::splat(k as f32 * 1e-3));
            if b % 3 == 1 {
                r.t_max = 2.0;
            }
            if b % 5 == 2 {
                r.t_min = 1.0;
            }
            rays.push(r);
        }
    }
    // Nearly axis-aligned rays (direction components at the smallest size streamed) among
    // them, and axis-aligned ones (zero components), which are left to the caller.
    for k in 0..64 {
        let axis = [Vec3::X, Vec3::Y, Vec3::Z][k % 3] * if k % 2 == 0 { 1.0 } else { -1.0 };
        rays.push(Ray::new(p3() * 0.5, axis + Vec3::splat(1e-20)));
    }
    assert_eq!(check(&tris, &rays, false), 0);
    assert_eq!(check(&tris, &rays, true), 0);
    for k in 0..64 {
        let axis = [Vec3::X, Vec3::Y, Vec3::Z][k % 3] * if k % 2 == 0 { 1.0 } else { -1.0 };
        rays.push(Ray::new(p3() * 0.5, axis));
    }
    assert_eq!(check(&tris, &rays, false), 64);
    assert_eq!(check(&tris, &rays, true), 64);
    // Partial packets, and a class too small to stream (one bundle is one class): under a
    // quarter of a packet, 4 of 16 or 2 of 8 rays.
    for isa in isas() {
        let (streamed, left) = if isa == Isa::Avx512 { (4, 3) } else { (2, 1) };
        assert_eq!(check_at(isa, &tris, &rays[..streamed], false), 0);
        assert_eq!(check_at(isa, &tris, &rays[..5], false), 0);
        assert_eq!(check_at(isa, &tris, &rays[..left], false), left);
    }
}

#[test]
fn triangles_sharing_vertices_get_the_single_ray_answers() {
    // A closed cube (twelve triangles over eight corners, side 0.5) seen from inside, some
    // rays aimed exactly at its corners and edges, where triangles meet.
    let c = |i: u32| Vec3::new((i & 1) as f32, (i >> 1 & 1) as f32, (i >> 2 & 1) as f32) * 0.5;
    let tris: Vec<[Vec3; 3]> = crate::accel::conformance::cube_lattice(1)
        .iter()
        .map(|t| t.p)
        .collect();
    let mut rng = Pcg32::new(3, 5);
    let mut rays = Vec::new();
    for k in 0..400 {
        let o = Vec3::splat(0.25)
            + (Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - 0.5) * 0.1;
        let target = if k % 2 == 0 {
            c(k % 8)
        } else {
            (c(k % 8) + c((k + 1) % 8)) * 0.5
        };
        rays.push(Ray::new(o, target - o));
    }
    assert_eq!(check(&tris, &rays, false), 0);
    assert_eq!(check(&tris, &rays, true), 0);
    // No triangles: no hits.
    let mesh = SmallMesh::new(&[Triangle4::pack(&[])]).unwrap();
    assert_eq!(mesh.vertex_count(), 0);
    for isa in isas() {
        let (mut hits, mut left) = (0, Vec::new());
        let mut count = |_, h: Option<Hit>| hits += h.is_some() as usize;
        trace(isa, &rays, &mesh, false, &mut count, &mut left);
        assert_eq!(hits, 0);
    }
}

#[test]
fn zero_edges_are_redone_exactly() {
    // Edge functions that round to zero: only the exact f64 redo tells which of the two
    // triangles the rays along -z hit.
    let pair = super::super::triangle4::zero_edge_pair();
    // Along -z but for components of 1e-20 (zero ones would be left to the caller), too
    // small to change the sheared vertices.
    let down: Vec<Ray> = super::super::triangle4::zero_edge_rays(16)
        .into_iter()
        .map(|r| Ray::new(r.origin, r.dir + Vec3::new(1e-20, 1e-20, 0.0)))
        .collect();
    // In both orders: of two triangles hit at the same t the first is kept, so one order
    // alone could hide a missing redo.
    assert_eq!(check(&pair[..1], &down, false), 0);
    assert_eq!(check(&pair, &down, false), 0);
    assert_eq!(check(&[pair[1], pair[0]], &down, false), 0);
}

#[test]
fn classes_of_a_register_at_once_are_the_scalar_classes() {
    let mut rng = Pcg32::new(9, 1);
    let mut dirs: Vec<Vec3> = (0..4000)
        .map(|_| Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0)
        .collect();
    // Ties between components, zeros of both signs, and NaN.
    for (a, b) in [
        (1.0, 1.0),
        (-1.0, 1.0),
        (0.0, -0.0),
        (-0.0, 0.0),
        (f32::NAN, 1.0),
    ] {
        dirs.extend([
            Vec3::new(a, b, 0.5),
            Vec3::new(0.5, a, b),
            Vec3::new(b, 0.5, a),
        ]);
        dirs.extend([Vec3::new(a, b, b), Vec3::new(a, a, b), Vec3::new(a, a, a)]);
    }
    for isa in isas() {
        for chunk in dirs.chunks(16) {
            let mut d = [[0.0f32; 16]; 3];
            for (k, v) in chunk.iter().enumerate() {
                (d[0][k], d[1][k], d[2][k]) = (v.x, v.y, v.z);
            }
            let mut got = [0i32; 16];
            // SAFETY: `isas` lists only what the CPU has.
            unsafe {
                match isa {
                    Isa::Avx512 => classes_avx512(&d, &mut got),
                    Isa::Avx2 => classes_avx2(&d, &mut got),
                }
            }
            for (d, &g) in chunk.iter().zip(&got) {
                assert_eq!(
                    g,
                    shear_class(&Ray::new(Vec3::ZERO, *d)) as i32,
                    "{isa:?} {d}"
                );
            }
        }
    }
}

crate::simd::avx512_fn! {
    /// [`classes`] of sixteen directions (by component) at AVX-512's width.
    unsafe fn classes_avx512(d: &[[f32; 16]; 3], out: &mut [i32; 16]) {
        let c = classes::<Avx512>(
            _mm512_loadu_ps(d[0].as_ptr()),
            _mm512_loadu_ps(d[1].as_ptr()),
            _mm512_loadu_ps(d[2].as_ptr()),
        );
        _mm512_storeu_si512(out.as_mut_ptr() as *mut _, c);
    }
}

crate::simd::avx2_fn! {
    /// [`classes`] of sixteen directions at AVX2's width, eight at a time.
    unsafe fn classes_avx2(d: &[[f32; 16]; 3], out: &mut [i32; 16]) {
        for half in [0, 8] {
            let c = classes::<Avx2>(
                _mm256_loadu_ps(d[0].as_ptr().add(half)),
                _mm256_loadu_ps(d[1].as_ptr().add(half)),
                _mm256_loadu_ps(d[2].as_ptr().add(half)),
            );
            _mm256_storeu_si256(out.as_mut_ptr().add(half) as *mut _, c);
        }
    }
}

#[test]
fn batches_of_mixed_classes_answer_each_ray_once() {
    // Streams need AVX2 at least; below it there is nothing to check (the skip is logged).
    if isas().is_empty() {
        return;
    }
    // Two classes with many rays (each of both signs of its axis) and one with a single
    // ray: that one is left to the caller.
    let tris = [[
        Vec3::new(-5.0, -5.0, 3.0),
        Vec3::new(5.0, -5.0, 3.0),
        Vec3::new(0.0, 5.0, 3.0),
    ]];
    let off = Vec3::splat(0.01);
    let dirs = [Vec3::Z + off, off - Vec3::Z, Vec3::X + off, off - Vec3::X];
    let mut rays: Vec<Ray> = (0..400)
        .map(|k| Ray::new(Vec3::ZERO, dirs[k % 4]))
        .collect();
    rays.push(Ray::new(Vec3::ZERO, off - Vec3::Y));
    let packets = [Triangle4::pack(&[(tris[0], 0)])];
    let mesh = SmallMesh::new(&packets).unwrap();
    for isa in isas() {
        let mut answers = vec![0; rays.len()];
        let (mut hits, mut left) = (0, Vec::new());
        let mut count = |i: usize, h: Option<Hit>| {
            answers[i] += 1;
            hits += h.is_some() as usize;
        };
        trace(isa, &rays, &mesh, false, &mut count, &mut left);
        for &i in &left {
            answers[i] += 1;
        }
        assert!(answers.iter().all(|&a| a == 1));
        assert_eq!((hits, left.len()), (100, 1));
    }
    assert_eq!(check(&tris, &rays, false), 1);
}

#[test]
fn rays_in_the_planes_of_faces_get_the_single_ray_answers() {
    // Three cubes (36 triangles, in several groups) and rays lying in the planes of their
    // faces, which the groups' boxes share: a slab test that took 0 for 0 times infinity
    // would let such a ray pass by the face it runs along.
    use crate::accel::conformance::{cube_lattice, face_plane_rays};
    let tris: Vec<[Vec3; 3]> = cube_lattice(3).iter().map(|t| t.p).collect();
    let rays = face_plane_rays();
    check(&tris, &rays, false);
    check(&tris, &rays, true);
}

#[test]
fn the_streams_count_their_work() {
    let mut rng = Pcg32::new(5, 2);
    let mut p3 = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
    // Triangles around z = -4, rays from near the origin: some toward them, some away
    // (which enter no group's box), some along an axis (left to the caller).
    let tris: Vec<[Vec3; 3]> = (0..20)
        .map(|_| {
            let c = p3() + Vec3::new(0.0, 0.0, -4.0);
            [c, c + p3() * 0.3, c + p3() * 0.3]
        })
        .collect();
    let tagged: Vec<([Vec3; 3], u32)> = tris.iter().zip(0..).map(|(t, i)| (*t, i)).collect();
    let packets: Vec<Triangle4> = tagged
        .chunks(TRIANGLE4_LANES)
        .map(Triangle4::pack)
        .collect();
    let mesh = SmallMesh::new(&packets).unwrap();
    let groups = mesh.groups.len() as u64;
    let toward: Vec<Ray> = (0..200)
        .map(|_| Ray::new(p3() * 0.1, Vec3::new(0.0, 0.0, -4.0) + p3()))
        .collect();
    let away: Vec<Ray> = (0..100)
        .map(|_| Ray::new(p3() * 0.1, Vec3::new(0.0, 0.0, 4.0) + p3() * 0.5))
        .collect();
    let axial: Vec<Ray> = (0..3).map(|_| Ray::new(p3() * 0.1, -Vec3::Z)).collect();
    for isa in isas() {
        for any in [false, true] {
            let rays: Vec<Ray> = [&toward[..], &away, &axial].concat();
            let (mut hits, mut left) = (0u64, Vec::new());
            let mut answer = |_: usize, h: Option<Hit>| hits += h.is_some() as u64;
            let n = trace(isa, &rays, &mesh, any, &mut answer, &mut left);
            let what = format!("{isa:?}, any {any}: {n:?}");
            assert_eq!(n.rays, rays.len() as u64, "{what}");
            assert_eq!(n.left, left.len() as u64, "{what}");
            assert_eq!(n.left, 3, "{what}");
            // Every streamed ray is slab-tested against every group's box.
            assert_eq!(n.slab_tests, (n.rays - n.left) * groups, "{what}");
            // A hit needs an entry; a packet holds one to sixteen (or eight) rays.
            assert!(
                hits > 0 && n.entries >= hits && n.entries <= n.slab_tests,
                "{what}"
            );
            assert!(
                n.packets * 16 >= n.entries && n.packets <= n.entries,
                "{what}"
            );
            // The rays away from the mesh enter nothing.
            let n_away = trace(isa, &away, &mesh, any, &mut |_, _| {}, &mut Vec::new());
            assert_eq!((n_away.entries, n_away.packets), (0, 0), "{what}");
            assert_eq!(n_away.slab_tests, away.len() as u64 * groups, "{what}");
            let totals = stream_counts()[any as usize];
            assert!(
                totals.rays >= n.rays + n_away.rays,
                "process-wide counts include these"
            );
        }
    }
}
