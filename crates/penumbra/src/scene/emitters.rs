//! The scene's area emitters: every `quadLight` (also made visible geometry), and every
//! triangle and sphere whose material emits (emission on a surface makes it a light).

use super::object::{Object, Shape, SharedMesh};
use crate::light::{Emitter, Light};
use crate::material::Material;

/// Emitters, and per object the emitter index of each primitive (`u32::MAX`: not one; an
/// empty list for objects that emit nothing, so most lookups cost one length test).
pub(super) fn collect(
    lights: &[Light],
    materials: &[Material],
    meshes: &[SharedMesh],
    polygons: &[crate::geometry::Polygon],
    objects: &mut Vec<Object>,
) -> (Vec<Emitter>, Vec<Vec<u32>>) {
    let mut emitters = Vec::new();
    let mut object_emitters = vec![Vec::new(); objects.len()];
    for (o, obj) in objects.iter().enumerate() {
        let emission = |mat: u32| materials[mat as usize].emission;
        match obj.shape {
            Shape::Sphere(s) if emission(obj.material).max_element() > 0.0 => {
                object_emitters[o] = vec![emitters.len() as u32];
                emitters.push(Emitter::sphere(s, emission(obj.material)));
            }
            Shape::Ellipsoid(e) if emission(obj.material).max_element() > 0.0 => {
                object_emitters[o] = vec![emitters.len() as u32];
                emitters.push(Emitter::ellipsoid(e, emission(obj.material)));
            }
            Shape::Primitive(p) if emission(obj.material).max_element() > 0.0 => {
                // Every part (the hit's primitive index) is the one emitter.
                object_emitters[o] = vec![emitters.len() as u32; crate::geometry::MAX_PARTS];
                emitters.push(Emitter::primitive(p, emission(obj.material)));
            }
            Shape::Polygon(i) if emission(obj.material).max_element() > 0.0 => {
                // One triangle emitter per triangle of the triangulation, in its order
                // (`Scene::polygon_surface` finds the one a hit is on).
                let poly = &polygons[i as usize];
                let first = emitters.len() as u32;
                object_emitters[o] = (first..first + poly.triangles.len() as u32).collect();
                for k in 0..poly.triangles.len() {
                    emitters.push(Emitter::triangle(
                        poly.world_triangle(k),
                        emission(obj.material),
                    ));
                }
            }
            Shape::Mesh { mesh, to_world } => {
                let m = &meshes[mesh as usize];
                for t in 0..m.mesh.len() as u32 {
                    let e = emission(m.material_of(t, obj.material));
                    if e.max_element() <= 0.0 {
                        continue;
                    }
                    let mut p = m.mesh.triangle(t).p;
                    if let Some(tw) = to_world {
                        p = p.map(|v| tw.point(v));
                    }
                    let em = Emitter::triangle(p, e);
                    if em.area > 0.0 {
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
    (emitters, object_emitters)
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
