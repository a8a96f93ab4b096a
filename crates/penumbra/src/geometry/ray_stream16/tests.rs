use super::*;
use crate::geometry::triangle4::{Triangle4, LANES};
use crate::geometry::Triangle;
use crate::math::Vec3;
use crate::sampling::Pcg32;

/// The streams' answers against the single-ray test over the same triangles in the mesh's
/// order: the first nearest hit, bit for bit, for every ray of a class large enough to
/// stream (the others are left to the caller, and counted).
fn check(tris: &[[Vec3; 3]], rays: &[Ray], any: bool) -> usize {
    let tagged: Vec<([Vec3; 3], u32)> = tris.iter().zip(0..).map(|(t, i)| (*t, i)).collect();
    let packets: Vec<Triangle4> = tagged.chunks(LANES).map(Triangle4::pack).collect();
    let mesh = SmallMesh::new(&packets).unwrap();
    let order: Vec<u32> = mesh.tris.iter().map(|&(_, id)| id).collect();
    let mut got = vec![None; rays.len()];
    // SAFETY: the tests below are skipped without AVX-512F.
    // Per ray: answered (outer), streamed rather than left over (middle), its hit.
    let mut left_over = Vec::new();
    let mut answer = |i: usize, h| assert!(got[i].replace(Some(h)).is_none(), "ray {i} twice");
    unsafe { RayStreams::new().trace(rays, &mesh, any, &mut answer, &mut left_over) };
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
            assert_eq!(got.is_some(), want.is_some(), "ray {r}");
        } else {
            assert_eq!(got, want, "ray {r}");
        }
    }
    left
}

fn avx512() -> bool {
    let has = std::is_x86_feature_detected!("avx512f") && std::is_x86_feature_detected!("popcnt");
    if !has {
        eprintln!("skipped: no AVX-512F and POPCNT on this CPU");
    }
    has
}

#[test]
fn each_lane_is_the_single_ray_test_bit_for_bit() {
    if !avx512() {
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
        for k in 0..RAYS16 {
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
    // Axis-aligned rays (zero direction components) among them.
    for k in 0..64 {
        let axis = [Vec3::X, Vec3::Y, Vec3::Z][k % 3] * if k % 2 == 0 { 1.0 } else { -1.0 };
        rays.push(Ray::new(p3() * 0.5, axis));
    }
    assert_eq!(check(&tris, &rays, false), 0);
    assert_eq!(check(&tris, &rays, true), 0);
    // Partial packets, and a class too small to stream (one bundle is one class).
    assert_eq!(check(&tris, &rays[..5], false), 0);
    assert_eq!(check(&tris, &rays[..3], false), 3);
}

#[test]
fn triangles_sharing_vertices_get_the_single_ray_answers() {
    if !avx512() {
        return;
    }
    // A closed cube (twelve triangles over eight corners) seen from inside, some rays
    // aimed exactly at its corners and edges, where triangles meet.
    let c = |i: u32| Vec3::new((i & 1) as f32, (i >> 1 & 1) as f32, (i >> 2 & 1) as f32);
    let faces = [
        [0, 1, 3, 2],
        [4, 6, 7, 5],
        [0, 4, 5, 1],
        [2, 3, 7, 6],
        [0, 2, 6, 4],
        [1, 5, 7, 3],
    ];
    let tris: Vec<[Vec3; 3]> = faces
        .iter()
        .flat_map(|f| [[c(f[0]), c(f[1]), c(f[2])], [c(f[0]), c(f[2]), c(f[3])]])
        .collect();
    let mut rng = Pcg32::new(3, 5);
    let mut rays = Vec::new();
    for k in 0..400 {
        let o = Vec3::splat(0.5)
            + (Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - 0.5) * 0.2;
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
    let (mut hits, mut left) = (0, Vec::new());
    let mut count = |_, h: Option<Hit>| hits += h.is_some() as usize;
    unsafe { RayStreams::new().trace(&rays, &mesh, false, &mut count, &mut left) };
    assert_eq!(hits, 0);
}

#[test]
fn zero_edges_are_redone_exactly() {
    if !avx512() {
        return;
    }
    // Edge functions that round to zero: only the exact f64 redo tells which of the two
    // triangles the rays along -z hit.
    let pair = super::super::triangle4::zero_edge_pair();
    let down = super::super::triangle4::zero_edge_rays(RAYS16);
    assert_eq!(check(&pair, &down, false), 0);
}

#[test]
fn sixteen_classes_at_once_are_the_scalar_classes() {
    if !avx512() {
        return;
    }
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
    for chunk in dirs.chunks(RAYS16) {
        let lane = |f: fn(&Vec3) -> f32| {
            let mut a = [0.0f32; RAYS16];
            for (x, d) in a.iter_mut().zip(chunk) {
                *x = f(d);
            }
            unsafe { _mm512_loadu_ps(a.as_ptr()) }
        };
        let mut got = [0i32; RAYS16];
        unsafe {
            let c = classes16(lane(|d| d.x), lane(|d| d.y), lane(|d| d.z));
            _mm512_storeu_si512(got.as_mut_ptr() as *mut _, c);
        }
        for (d, &g) in chunk.iter().zip(&got) {
            assert_eq!(g, shear_class(&Ray::new(Vec3::ZERO, *d)) as i32, "{d}");
        }
    }
}

#[test]
fn batches_of_mixed_classes_answer_each_ray_once() {
    if !avx512() {
        return;
    }
    // Four classes with many rays and two with two: those two are left to the caller.
    let tris = [[
        Vec3::new(-5.0, -5.0, 3.0),
        Vec3::new(5.0, -5.0, 3.0),
        Vec3::new(0.0, 5.0, 3.0),
    ]];
    let dirs = [Vec3::Z, -Vec3::Z, Vec3::X, -Vec3::X];
    let mut rays: Vec<Ray> = (0..400)
        .map(|k| Ray::new(Vec3::ZERO, dirs[k % 4]))
        .collect();
    rays.extend([Vec3::Y, -Vec3::Y, Vec3::Y, -Vec3::Y].map(|d| Ray::new(Vec3::ZERO, d)));
    let packets = [Triangle4::pack(&[(tris[0], 0)])];
    let mesh = SmallMesh::new(&packets).unwrap();
    let mut answers = vec![0; rays.len()];
    let (mut hits, mut left) = (0, Vec::new());
    let mut count = |i: usize, h: Option<Hit>| {
        answers[i] += 1;
        hits += h.is_some() as usize;
    };
    unsafe { RayStreams::new().trace(&rays, &mesh, false, &mut count, &mut left) };
    for &i in &left {
        answers[i] += 1;
    }
    assert!(answers.iter().all(|&a| a == 1));
    assert_eq!((hits, left.len()), (100, 4));
    assert_eq!(check(&tris, &rays, false), 4);
}
