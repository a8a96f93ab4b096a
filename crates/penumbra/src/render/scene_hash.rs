//! The identity of a render's scene: a stable hash of everything in a built scene that can
//! change its image, which a checkpoint carries so that it resumes only its own render.

use crate::scene::Scene;

/// FNV-1a, 64 bits: small, stable across versions and platforms.
#[derive(Clone, Copy, Debug)]
pub struct Fnv64(u64);

impl Default for Fnv64 {
    fn default() -> Self {
        Fnv64(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv64 {
    /// Adds bytes.
    pub fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 ^= x as u64;
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }

    /// The hash so far.
    pub fn finish(&self) -> u64 {
        self.0
    }
}

impl std::fmt::Write for Fnv64 {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        self.bytes(s.as_bytes());
        Ok(())
    }
}

/// A hash of everything in a built scene that can change its image: settings (less the output
/// name and when mesh structures are built), camera, lights, materials, motions, objects and the exact
/// bits of every mesh.
pub fn scene_hash(scene: &Scene) -> u64 {
    use std::fmt::Write;
    let mut h = Fnv64::default();
    let mut settings = scene.settings.clone();
    settings.output = String::new();
    settings.lazy_build = true;
    // Formatting into the hasher cannot fail.
    let _ = write!(
        h,
        "{settings:?}|{:?}|{:?}|{:?}|{:?}|",
        scene.camera, scene.lights, scene.materials, scene.motions
    );
    for o in &scene.objects {
        let _ = write!(h, "{o:?};");
    }
    for m in &scene.meshes {
        let mesh = &m.mesh;
        h.bytes(&(mesh.positions.len() as u64).to_le_bytes());
        for p in &mesh.positions {
            for c in p.to_array() {
                h.bytes(&c.to_bits().to_le_bytes());
            }
        }
        h.bytes(&(mesh.indices.len() as u64).to_le_bytes());
        for t in (mesh.indices.iter())
            .chain(&mesh.normal_indices)
            .chain(&mesh.uv_indices)
            .chain(&mesh.color_indices)
            .chain(&mesh.tangent_indices)
            .chain(&mesh.uv1_indices)
        {
            for i in t {
                h.bytes(&i.to_le_bytes());
            }
        }
        h.bytes(&(mesh.normals.len() as u64).to_le_bytes());
        for n in &mesh.normals {
            for c in n.to_array() {
                h.bytes(&c.to_bits().to_le_bytes());
            }
        }
        h.bytes(&(mesh.uvs.len() as u64).to_le_bytes());
        for uv in &mesh.uvs {
            for c in uv.to_array() {
                h.bytes(&c.to_bits().to_le_bytes());
            }
        }
        // Hashed only where present, so that scenes without them keep their hashes.
        for (tag, values) in [(b'c', &mesh.colors), (b't', &mesh.tangents)] {
            if values.is_empty() {
                continue;
            }
            h.bytes(&[tag]);
            h.bytes(&(values.len() as u64).to_le_bytes());
            for v in values {
                for c in v.to_array() {
                    h.bytes(&c.to_bits().to_le_bytes());
                }
            }
        }
        if !mesh.uvs1.is_empty() {
            h.bytes(b"u");
            h.bytes(&(mesh.uvs1.len() as u64).to_le_bytes());
            for uv in &mesh.uvs1 {
                for c in uv.to_array() {
                    h.bytes(&c.to_bits().to_le_bytes());
                }
            }
        }
        h.bytes(&(m.triangle_material.len() as u64).to_le_bytes());
        for i in &m.triangle_material {
            h.bytes(&i.to_le_bytes());
        }
    }
    h.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scene_hash_sees_geometry_and_settings_but_not_the_output_name() {
        use crate::format::test_scene::{load_str, ParseOptions};
        let base = "size 8 6\ncamera 0 0 4 0 0 0 0 1 0 45\npoint 1 1 3 1 1 1\n";
        let h = |extra: &str| {
            scene_hash(
                &load_str("s", &format!("{base}{extra}"), ParseOptions::default())
                    .unwrap()
                    .scene,
            )
        };
        let a = h("sphere 0 0 0 1\n");
        assert_eq!(a, h("sphere 0 0 0 1\n"));
        assert_eq!(a, h("output other.png\nsphere 0 0 0 1\n"));
        assert_ne!(a, h("sphere 0 0 0 1.0001\n"));
        assert_ne!(a, h("maxdepth 2\nsphere 0 0 0 1\n"));
        assert_ne!(
            h("vertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\ntri 0 1 2\n"),
            h("vertex 0 0 0\nvertex 1 0 0\nvertex 0 1.5 0\ntri 0 1 2\n")
        );
    }
}
