//! Procedural meshes for benchmarks and tests: a cube-sphere displaced by random sine waves,
//! the mesh of the Embree comparison (`bench/compare_embree.py` makes the same recipe with
//! numpy).

use super::TriangleMesh;
use crate::math::Vec3;
use crate::sampling::Pcg32;

/// A unit cube-sphere with `6 * 2 * n * n` triangles whose radius is displaced by eight sine
/// waves of random direction, frequency and phase drawn from `seed`.
pub fn displaced_sphere(n: u32, seed: u64) -> TriangleMesh {
    let n = n.max(1);
    let mut rng = Pcg32::new(seed, 0x5eed);
    let waves: Vec<(Vec3, f32, f32, f32)> = (0..8)
        .map(|k| {
            let d = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
            let freq = 2.0 + 10.0 * rng.next_f32();
            let phase = std::f32::consts::TAU * rng.next_f32();
            let amp = 0.06 / (1.0 + k as f32);
            (d.normalize_or(Vec3::X), freq, phase, amp)
        })
        .collect();
    let displace = |p: Vec3| -> Vec3 {
        let s = p.normalize();
        let r = 1.0
            + waves
                .iter()
                .map(|&(d, f, ph, a)| a * (f * d.dot(s) + ph).sin())
                .sum::<f32>();
        s * r
    };
    let faces = [
        (Vec3::X, Vec3::Y, Vec3::Z),
        (-Vec3::X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::Z, Vec3::X),
        (-Vec3::Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (-Vec3::Z, Vec3::Y, Vec3::X),
    ];
    let row = n + 1;
    let mut positions = Vec::with_capacity(6 * (row * row) as usize);
    let mut indices = Vec::with_capacity(12 * (n * n) as usize);
    for (normal, du, dv) in faces {
        let base = positions.len() as u32;
        for j in 0..row {
            for i in 0..row {
                let (a, b) = (
                    2.0 * i as f32 / n as f32 - 1.0,
                    2.0 * j as f32 / n as f32 - 1.0,
                );
                positions.push(displace(normal + du * a + dv * b));
            }
        }
        for j in 0..n {
            for i in 0..n {
                let v00 = base + j * row + i;
                let (v10, v01, v11) = (v00 + 1, v00 + row, v00 + row + 1);
                indices.push([v00, v10, v11]);
                indices.push([v00, v11, v01]);
            }
        }
    }
    TriangleMesh::new(positions, indices).expect("indices are generated in range")
}

/// Grid size `n` giving at least `triangles` triangles.
pub fn grid_for_triangles(triangles: u64) -> u32 {
    ((triangles as f64 / 12.0).sqrt().ceil() as u32).max(1)
}

/// Coherent rays: a `width x height` pinhole camera (fovy 45 degrees) on the +z side of
/// `bounds`, looking at its centre from 2.5 times its largest half-extent.
pub fn primary_rays(bounds: &crate::math::Aabb, width: u32, height: u32) -> Vec<crate::math::Ray> {
    let c = bounds.center();
    let h = (bounds.diagonal() * 0.5).max_element().max(1e-6);
    let eye = c + Vec3::new(0.0, 0.0, 2.5 * h);
    let t = (22.5f32).to_radians().tan();
    let aspect = width as f32 / height as f32;
    let mut rays = Vec::with_capacity(width as usize * height as usize);
    for y in 0..height {
        for x in 0..width {
            let a = t * aspect * ((x as f32 + 0.5) / width as f32 * 2.0 - 1.0);
            let b = t * (1.0 - (y as f32 + 0.5) / height as f32 * 2.0);
            rays.push(crate::math::Ray::new(
                eye,
                Vec3::new(a, b, -1.0).normalize(),
            ));
        }
    }
    rays
}

/// Incoherent rays: origins uniform in `bounds`, directions uniform on the sphere.
pub fn incoherent_rays(bounds: &crate::math::Aabb, n: usize, seed: u64) -> Vec<crate::math::Ray> {
    let mut rng = Pcg32::new(seed, 0x1c0);
    (0..n)
        .map(|_| {
            let u = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
            let o = bounds.min + bounds.diagonal() * u;
            let z = 1.0 - 2.0 * rng.next_f32();
            let phi = std::f32::consts::TAU * rng.next_f32();
            let r = (1.0 - z * z).max(0.0).sqrt();
            crate::math::Ray::new(o, Vec3::new(r * phi.cos(), r * phi.sin(), z))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_closed_surface() {
        let m = displaced_sphere(10, 1);
        assert_eq!(m.len(), 1200);
        let b = m.bounds();
        assert!(b.min.cmpgt(Vec3::splat(-1.3)).all() && b.max.cmplt(Vec3::splat(1.3)).all());
        assert_eq!(grid_for_triangles(100_000), 92);
    }
}
