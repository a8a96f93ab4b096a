//! The scene's area emitters: every `quadLight` (also made visible geometry) and every
//! triangle whose material emits (emission on a surface makes it a light).

use super::object::{Object, Shape, SharedMesh};
use crate::light::{Emitter, Light};
use crate::material::Material;
use std::collections::HashMap;

/// Emitters, and for emissive triangles the map (object, triangle) -> emitter index.
pub(super) fn collect(
    lights: &[Light],
    materials: &[Material],
    meshes: &[SharedMesh],
    objects: &mut Vec<Object>,
) -> (Vec<Emitter>, HashMap<(u32, u32), u32>) {
    let mut emitters = Vec::new();
    let mut emitter_of = HashMap::new();
    for (o, obj) in objects.iter().enumerate() {
        let Shape::Mesh { mesh, to_world } = obj.shape else {
            continue;
        };
        let m = &meshes[mesh as usize];
        for t in 0..m.mesh.len() as u32 {
            let mat = match m.triangle_material.get(t as usize) {
                Some(&k) if k != u32::MAX => k,
                _ => obj.material,
            };
            let e = materials[mat as usize].emission;
            if e.max_element() <= 0.0 {
                continue;
            }
            let mut p = m.mesh.triangle(t).p;
            if let Some(tw) = to_world {
                p = p.map(|v| tw.point(v));
            }
            let em = Emitter::triangle(p, e);
            if em.area > 0.0 {
                emitter_of.insert((o as u32, t), emitters.len() as u32);
                emitters.push(em);
            }
        }
    }
    for light in lights {
        if let Light::Quad {
            corner,
            edge_ab,
            edge_ac,
            radiance,
        } = *light
        {
            objects.push(Object {
                shape: Shape::Emitter(emitters.len() as u32),
                material: 0,
            });
            emitters.push(Emitter::parallelogram(corner, edge_ab, edge_ac, radiance));
        }
    }
    (emitters, emitter_of)
}
