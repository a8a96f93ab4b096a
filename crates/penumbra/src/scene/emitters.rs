//! The scene's area emitters: every `quadLight` (also made visible geometry), and every
//! triangle and sphere whose material emits (emission or an emission map on a surface makes
//! it a light).

use super::emission_maps::{mapped, overall_mean, EmissionMap, EmissionUv};
use super::object::{Object, Shape, SharedMesh};
use crate::light::{Emitter, Light};
use crate::material::Material;
use crate::texture::Texture;

/// The scene's emitters, and per object the emitter index of each primitive (`u32::MAX`:
/// not one; an empty list for objects that emit nothing, so most lookups cost one length
/// test), and the emission maps of the textured ones.
pub(super) struct Collected {
    pub(super) emitters: Vec<Emitter>,
    pub(super) object_emitters: Vec<Vec<u32>>,
    pub(super) maps: Vec<EmissionMap>,
}

/// A material emits where it has an emission or an emission map.
fn emits(m: &Material) -> bool {
    m.emission.max_element() > 0.0 || m.maps.emission.is_some()
}

/// [`Collected`] of the scene's objects and quad lights (these also made visible geometry).
pub(super) fn collect(
    lights: &[Light],
    materials: &[Material],
    textures: &[Texture],
    meshes: &[SharedMesh],
    polygons: &[crate::geometry::Polygon],
    objects: &mut Vec<Object>,
) -> Collected {
    let mut emitters = Vec::new();
    let mut maps = Vec::new();
    let mut object_emitters = vec![Vec::new(); objects.len()];
    for (o, obj) in objects.iter().enumerate() {
        let mat = &materials[obj.material as usize];
        // The emitter `e` of a surface of material `m`, its map read through `uv`, on the
        // material's sides.
        let mut with_map = |e: Emitter, m: &Material, uv: Option<EmissionUv>| {
            let e = e.with_sides(m.two_sided_emission);
            match (m.maps.emission, uv) {
                (Some(slot), Some(uv)) => mapped(e, slot, uv, textures, &mut maps),
                (Some(slot), None) => Emitter {
                    radiance: overall_mean(&textures[slot.texture as usize]),
                    ..e
                },
                (None, _) => e,
            }
        };
        match obj.shape {
            Shape::Sphere(s) if emits(mat) => {
                object_emitters[o] = vec![emitters.len() as u32];
                let uv = EmissionUv::Sphere { centre: s.center };
                emitters.push(with_map(Emitter::sphere(s, mat.emission), mat, Some(uv)));
            }
            Shape::Ellipsoid(e) if emits(mat) => {
                object_emitters[o] = vec![emitters.len() as u32];
                let centre = e.to_world.point(e.sphere.center);
                let uv = EmissionUv::Sphere { centre };
                emitters.push(with_map(Emitter::ellipsoid(e, mat.emission), mat, Some(uv)));
            }
            Shape::Primitive(p) if emits(mat) => {
                // Every part (the hit's primitive index) is the one emitter.
                object_emitters[o] = vec![emitters.len() as u32; crate::geometry::MAX_PARTS];
                emitters.push(with_map(Emitter::primitive(p, mat.emission), mat, None));
            }
            Shape::Polygon(i) if emits(mat) => {
                // One triangle emitter per triangle of the triangulation, in its order
                // (`Scene::polygon_surface` finds the one a hit is on).
                let poly = &polygons[i as usize];
                let first = emitters.len() as u32;
                object_emitters[o] = (first..first + poly.triangles.len() as u32).collect();
                for k in 0..poly.triangles.len() {
                    let p = poly.world_triangle(k);
                    let uv = EmissionUv::Corners(p.map(|q| poly.surface(q).uv));
                    emitters.push(with_map(Emitter::triangle(p, mat.emission), mat, Some(uv)));
                }
            }
            Shape::Mesh { mesh, to_world } => {
                let m = &meshes[mesh as usize];
                for t in 0..m.mesh.len() as u32 {
                    let tm = &materials[m.material_of(t, obj.material) as usize];
                    // A triangle without uvs shows its material's constant (`Scene::shade`).
                    let set = tm.maps.emission.map_or(0, |s| s.uv_set);
                    let uv = m.mesh.uv_set_corners(set, t).map(EmissionUv::Corners);
                    if !(tm.emission.max_element() > 0.0
                        || uv.is_some() && tm.maps.emission.is_some())
                    {
                        continue;
                    }
                    let mut p = m.mesh.triangle(t).p;
                    if let Some(tw) = to_world {
                        p = p.map(|v| tw.point(v));
                    }
                    let em = Emitter::triangle(p, tm.emission);
                    if em.area > 0.0 {
                        let em = match uv {
                            Some(_) => with_map(em, tm, uv),
                            None => em.with_sides(tm.two_sided_emission),
                        };
                        let list = &mut object_emitters[o];
                        if list.is_empty() {
                            list.resize(m.mesh.len(), u32::MAX);
                        }
                        list[t as usize] = emitters.len() as u32;
                        emitters.push(em);
                    }
                }
            }
            _ => {}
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
            objects.push(Object::new(Shape::Emitter(emitters.len() as u32), 0));
            object_emitters.push(Vec::new());
            emitters.push(Emitter::parallelogram(corner, edge_ab, edge_ac, radiance));
        }
    }
    Collected {
        emitters,
        object_emitters,
        maps,
    }
}

/// Cumulative emitted power (luminance x area) over the emitters, normalised to end at 1:
/// the path tracer picks the light it samples in proportion to its power.
pub(super) fn power_cdf(emitters: &[Emitter]) -> Vec<f32> {
    let power: Vec<f64> = emitters.iter().map(crate::light::emitter_power).collect();
    cdf_of_powers(&power)
}

/// The cumulative distribution of choosing item `i` in proportion to `power[i]` (evenly
/// where no item has power), ending at exactly 1.
pub(super) fn cdf_of_powers(power: &[f64]) -> Vec<f32> {
    let total: f64 = power.iter().sum();
    let mut acc = 0.0;
    let mut cdf: Vec<f32> = power
        .iter()
        .map(|p| {
            acc += if total > 0.0 {
                p / total
            } else {
                1.0 / power.len() as f64
            };
            acc as f32
        })
        .collect();
    if let Some(last) = cdf.last_mut() {
        *last = 1.0;
    }
    cdf
}

/// Probability that emitter `i` is chosen by the cumulative distribution `cdf`.
#[inline]
pub(super) fn choice_probability(cdf: &[f32], i: usize) -> f32 {
    let lo = if i == 0 { 0.0 } else { cdf[i - 1] };
    cdf[i] - lo
}

#[cfg(test)]
mod tests {
    use crate::format::test_scene::{load_str, ParseOptions};

    #[test]
    fn lights_are_chosen_in_proportion_to_their_power() {
        // Two quad lights (areas 1 and 4, luminance 1 and 0.5) and a sphere light (area
        // 4 pi 0.25^2, luminance 2): powers 1, 2 and pi / 2.
        let text = "size 4 4\ncamera 0 0 5 0 0 0 0 1 0 45\n\
                    quadLight 0 0 0 0 0 1 1 0 0 1 1 1\n\
                    quadLight 0 3 0 0 0 2 2 0 0 0.5 0.5 0.5\n\
                    emission 2 2 2\nsphere 5 0 0 0.25\n";
        let scene = load_str("p.test", text, ParseOptions::default())
            .unwrap()
            .scene;
        let power: Vec<f64> = scene
            .emitters
            .iter()
            .map(|e| e.radiance.x as f64 * e.area as f64)
            .collect();
        let total: f64 = power.iter().sum();
        assert_eq!(power.len(), 3);
        let mut counts = [0usize; 3];
        let n = 100_000;
        for k in 0..n {
            let (i, p) = scene
                .pick_emitter_by_power((k as f32 + 0.5) / n as f32)
                .unwrap();
            assert!((p as f64 - power[i] / total).abs() < 1e-5, "{i}: {p}");
            counts[i] += 1;
        }
        for i in 0..3 {
            let share = counts[i] as f64 / n as f64;
            assert!((share - power[i] / total).abs() < 1e-3, "{i}: {share}");
            assert!((scene.emitter_probability_by_power(i) as f64 - power[i] / total).abs() < 1e-5);
        }
    }
}
