// Temporary development benchmark (removed once `penumbra bench` exists).
use penumbra::geometry::procedural::displaced_sphere;
use penumbra::geometry::MeshBvh;
use penumbra::math::{Ray, Vec3};
use penumbra::sampling::Pcg32;
use std::io::Write;
use std::time::Instant;

fn main() {
    if let Ok(path) = std::env::var("PRESPLIT") {
        let d = penumbra::format::mesh::load(std::path::Path::new(&path)).unwrap();
        let m = penumbra::geometry::TriangleMesh::new(d.positions, d.triangles).unwrap();
        let refs = penumbra::accel::wide::presplit(m.len() as u32, |i| m.triangle(i).p);
        println!("{} tris -> {} refs", m.len(), refs.len());
        return;
    }
    let n: u32 = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(92);
    let mesh = displaced_sphere(n, 7);
    let t0 = Instant::now();
    let bvh = MeshBvh::build(&mesh);
    let build = t0.elapsed().as_secs_f64();
    if std::env::var("BUILD_ONLY").is_ok() {
        println!("build {:.3}s", build);
        return;
    }
    println!(
        "{} tris, build {:.3}s, {:.1} B/tri",
        mesh.len(),
        build,
        bvh.memory_bytes() as f64 / mesh.len() as f64
    );
    // primary
    let (w, h) = (1000, 1000);
    let eye = Vec3::new(0.0, 0.0, 3.0);
    let th = (22.5f32).to_radians().tan();
    let mut primary = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let a = th * ((x as f32 + 0.5) / w as f32 * 2.0 - 1.0);
            let b = th * (1.0 - (y as f32 + 0.5) / h as f32 * 2.0);
            primary.push(Ray::new(eye, Vec3::new(a, b, -1.0).normalize()));
        }
    }
    let mut rng = Pcg32::new(3, 4);
    let bb = bvh.bounds();
    let mut incoherent = Vec::with_capacity(w * h);
    for _ in 0..w * h {
        let o =
            bb.min + (bb.max - bb.min) * Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
        let z = 1.0 - 2.0 * rng.next_f32();
        let phi = 6.2831853 * rng.next_f32();
        let r = (1.0 - z * z).max(0.0).sqrt();
        incoherent.push(Ray::new(o, Vec3::new(r * phi.cos(), r * phi.sin(), z)));
    }
    for (name, rays) in [("primary", &primary), ("incoherent", &incoherent)] {
        let t0 = Instant::now();
        let mut hits = 0usize;
        let mut sum = 0.0f64;
        for r in rays.iter() {
            if let Some(hh) = bvh.intersect(r) {
                hits += 1;
                sum += hh.t as f64;
            }
        }
        let dt = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let occ = rays.iter().filter(|r| bvh.occluded(r)).count();
        let dt2 = t1.elapsed().as_secs_f64();
        println!(
            "{name}: closest {:.2} Mrays/s ({hits} hits, sum {sum:.3}), any {:.2} Mrays/s ({occ})",
            rays.len() as f64 / dt * 1e-6,
            rays.len() as f64 / dt2 * 1e-6
        );
    }
    if std::env::args().nth(2).is_some() {
        let mut f = std::fs::File::create(format!("/tmp/qb_{n}.bin")).unwrap();
        let nv = mesh.positions.len() as u32;
        let nt = mesh.indices.len() as u32;
        f.write_all(&nv.to_le_bytes()).unwrap();
        f.write_all(&nt.to_le_bytes()).unwrap();
        for p in &mesh.positions {
            for c in p.to_array() {
                f.write_all(&c.to_le_bytes()).unwrap();
            }
        }
        for t in &mesh.indices {
            for c in t {
                f.write_all(&c.to_le_bytes()).unwrap();
            }
        }
        for rays in [&primary, &incoherent] {
            for r in rays.iter() {
                for c in [
                    r.origin.x, r.origin.y, r.origin.z, r.dir.x, r.dir.y, r.dir.z,
                ] {
                    f.write_all(&c.to_le_bytes()).unwrap();
                }
            }
        }
    }
}
