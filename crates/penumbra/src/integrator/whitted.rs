use super::TraceContext;
use crate::material::{refract, Material};
use crate::math::{offset_ray_origin, Ray, Vec3};
use crate::scene::{Scene, SurfaceInteraction};
use crate::texture::RayCone;

/// Recursive ray tracing with the course's lighting model and Whitted's (1980) refraction:
///
/// `I = A + E + sum_i V_i L_i atten_i (D max(N.L_i, 0) + S max(N.H_i, 0)^s)
///      + S I_reflect + T I_transmit`
///
/// The refracted ray follows Snell's law with the material's `ior`: entering when the ray
/// meets the front side (spheres' outside, triangles' counter-clockwise side), leaving (index
/// inverted) otherwise; under total internal reflection its weight T goes to the reflected
/// ray. Shadow rays stay binary: transparent objects cast full shadows, as in Whitted's paper.
///
/// The ray tree is walked with a small explicit stack of (ray, weight, depth): depth counts
/// mirror and refraction bounces after the primary hit (`maxdepth`), and a branch whose weight
/// is at most the adaptive-depth threshold stops. Without refraction the tree is the mirror
/// chain of the course's ray tracer, traced in the same order with the same arithmetic.
#[derive(Clone, Copy, Debug)]
pub struct WhittedIntegrator {
    /// Mirror and refraction bounces after the primary hit.
    max_bounces: u32,
    /// Adaptive depth control: paths whose weight falls below this stop.
    min_weight: f32,
}

/// `maxdepth -1` means unlimited; a path whose weight is not yet zero after this many mirror
/// bounces is cut (two parallel perfect mirrors would otherwise never end).
const UNLIMITED_BOUNCES: u32 = 1024;

/// Pending branches of the ray tree at most: the walk is depth first, so it holds at most one
/// per level. Where a deeper tree (maxdepth above this) fills it, the lighter of the newest
/// pending branch and a new one is dropped.
const STACK: usize = 64;

/// Secondary rays of one camera ray's tree at most. A tree of partly reflective glass doubles
/// with every level; beyond this many rays (maxdepth 12 and up, without `adaptivedepth`) the
/// rest is not traced. Mirror chains are far shorter (1024 bounces at most).
const MAX_TREE_RAYS: u32 = 1 << 12;

/// A branch of the ray tree waiting to be traced.
#[derive(Clone, Copy)]
struct Branch {
    ray: Ray,
    weight: Vec3,
    depth: u32,
    /// The ray cone about the ray, at its origin (`texture/footprint.rs`).
    cone: RayCone,
}

impl WhittedIntegrator {
    /// `max_depth` as in the scene file (mirror and refraction bounces, -1 for unlimited) and
    /// the adaptive depth threshold (0: off).
    pub fn new(max_depth: i32, min_weight: f32) -> Self {
        let max_bounces = if max_depth < 0 {
            UNLIMITED_BOUNCES
        } else {
            max_depth as u32
        };
        WhittedIntegrator {
            max_bounces,
            min_weight,
        }
    }

    /// Radiance along `ray`; `ctx` counts primary, shadow and secondary rays.
    pub fn radiance(&self, scene: &Scene, ray: &Ray, ctx: &mut TraceContext) -> Vec3 {
        let mut total = Vec3::ZERO;
        let mut current = Some(Branch {
            ray: *ray,
            weight: Vec3::ONE,
            depth: 0,
            cone: scene.camera_cone(),
        });
        // Pending lighter siblings, made on the first fork (a mirror chain needs none).
        let mut pending: Option<[Branch; STACK]> = None;
        let mut len = 0;
        let mut spawned = 0u32;
        loop {
            let Branch {
                ray,
                weight,
                depth,
                cone,
            } = match current.take() {
                Some(b) => b,
                None if len > 0 => {
                    len -= 1;
                    pending.as_ref().expect("pending branches are stored")[len]
                }
                None => break,
            };
            ctx.rays += 1;
            let Some(hit) = scene.intersect(&ray) else {
                // The environment is background only: it lights nothing.
                total += weight * scene.environment_seen(&ray, depth == 0);
                continue;
            };
            let mut si = scene.surface(&ray, &hit);
            let cone = cone.advance(hit.t * ray.dir.length());
            let m = &*scene.shade(&ray, &hit, &mut si, cone.width);
            let wo = -ray.dir.normalize();
            let (ng, n) = facing(&si, wo);
            total += weight * self.local(scene, ctx, &si, &ray, m, wo, ng, n);
            if depth >= self.max_bounces || spawned >= MAX_TREE_RAYS {
                continue;
            }
            let mut reflect_weight = weight * m.specular;
            let mut refracted = None;
            if m.transmission != Vec3::ZERO {
                let transmit_weight = weight * m.transmission;
                match refracted_ray(&si, &ray, m, ng, n) {
                    Some(t) => refracted = Some((t, transmit_weight)),
                    // Total internal reflection: the transmitted part is reflected.
                    None => reflect_weight += transmit_weight,
                }
            }
            let depth = depth + 1;
            if reflect_weight.max_element() > self.min_weight {
                spawned += 1;
                current = Some(Branch {
                    ray: reflected_ray(&ray, si.p, ng, n),
                    weight: reflect_weight,
                    depth,
                    cone: if scene.has_textures() {
                        scene.cone_after_mirror(cone, &hit, n.dot(wo))
                    } else {
                        cone
                    },
                });
            }
            let Some((ray, weight)) = refracted else {
                continue;
            };
            if !(weight.max_element() > self.min_weight) || spawned >= MAX_TREE_RAYS {
                continue;
            }
            spawned += 1;
            let mut child = Branch {
                ray,
                weight,
                depth,
                cone: scene.cone_after_bounce(cone),
            };
            // The heavier child is traced next, the other left pending.
            if let Some(c) = current.as_mut() {
                if c.weight.max_element() < child.weight.max_element() {
                    std::mem::swap(c, &mut child);
                }
            } else {
                current = Some(child);
                continue;
            }
            let stack = match pending {
                Some(ref mut stack) => stack,
                None => pending.insert([child; STACK]),
            };
            if len < STACK {
                stack[len] = child;
                len += 1;
            } else if stack[len - 1].weight.max_element() < child.weight.max_element() {
                // Full (maxdepth beyond the stack): the lighter of the two is dropped.
                stack[len - 1] = child;
            }
        }
        total
    }

    /// The local term: ambient, emission, and each punctual light (point, spot, directional),
    /// shadowed. A point light falls off by the course's attenuation, a spot by the inverse
    /// square of the distance and its cone ([`crate::light::Light::incident`]).
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn local(
        &self,
        scene: &Scene,
        ctx: &mut TraceContext,
        si: &SurfaceInteraction,
        ray: &Ray,
        m: &Material,
        wo: Vec3,
        ng: Vec3,
        n: Vec3,
    ) -> Vec3 {
        let mut local = m.ambient + m.emission;
        for (index, light) in scene.lights.iter().enumerate() {
            // Area lights (`None`) belong to the Monte Carlo integrators.
            let Some(incident) = light.incident(si.p) else {
                continue;
            };
            // Stop just short of the light: a light on a surface is not blocked.
            let shadow = incident.shadow_ray(si.p, ng, 1.0 - 1e-5).at_time(ray.time);
            if ctx.shadowed(scene, &shadow, index) {
                continue;
            }
            let l = incident.wi;
            let h = (l + wo).normalize_or_zero();
            let diffuse = m.diffuse * n.dot(l).max(0.0);
            let specular = m.specular * n.dot(h).max(0.0).powf(m.shininess);
            local += incident.light * (diffuse + specular);
        }
        local
    }
}

/// The geometric and shading normals turned toward `wo`: the course shades both sides of
/// triangles alike.
#[inline]
fn facing(si: &SurfaceInteraction, wo: Vec3) -> (Vec3, Vec3) {
    if si.ng.dot(wo) < 0.0 {
        (-si.ng, -si.ns)
    } else {
        (si.ng, si.ns)
    }
}

/// The mirror ray at `p` of `ray`, with `ng`, `n` facing the viewer.
#[inline]
fn reflected_ray(ray: &Ray, p: Vec3, ng: Vec3, n: Vec3) -> Ray {
    let d = ray.dir.normalize();
    let r = d - n * (2.0 * d.dot(n));
    Ray::new(offset_ray_origin(p, ng, r), r).at_time(ray.time)
}

/// The refracted ray at `si` of `ray` through a material of index `m.ior` (entering at the
/// front side, leaving at the back), with `ng`, `n` facing the viewer; `None` under total
/// internal reflection.
#[inline]
fn refracted_ray(
    si: &SurfaceInteraction,
    ray: &Ray,
    m: &Material,
    ng: Vec3,
    n: Vec3,
) -> Option<Ray> {
    let wo = -ray.dir.normalize();
    let entering = !(si.ng.dot(wo) < 0.0);
    // `n` faces the viewer, so the relative index is the far side's over the near side's.
    let eta = if entering { m.ior } else { 1.0 / m.ior };
    // An interpolated normal may face away where the geometric one does not.
    let n = if n.dot(wo) < 0.0 { ng } else { n };
    let (t, _) = refract(wo, n, eta)?;
    Some(Ray::new(offset_ray_origin(si.p, ng, t), t).at_time(ray.time))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::format::test_scene::{load_str, ParseOptions};
    use crate::sampling::Pcg32;

    fn scene(text: &str) -> Scene {
        load_str("w.test", text, ParseOptions { strict: true })
            .unwrap()
            .scene
    }

    /// The refracted ray at the first hit of `ray`, as the integrator makes it.
    fn refract_at(scene: &Scene, ray: &Ray) -> (Vec3, Ray) {
        let hit = scene.intersect(ray).expect("the ray meets the slab");
        let si = scene.surface(ray, &hit);
        let (ng, n) = facing(&si, -ray.dir.normalize());
        let t = refracted_ray(&si, ray, scene.material(&si), ng, n).expect("no TIR in a slab");
        (si.p, t)
    }

    #[test]
    fn a_ray_through_a_slab_exits_parallel_and_shifted_by_the_closed_form() {
        // A slab 0.5 thick between z = 0 (front side up) and z = -0.5 (front side down), of
        // index 1.7: entering at the top, leaving at the bottom. The exit ray is parallel to
        // the entry ray, displaced sideways by d = t sin(th_i - th_t) / cos(th_t).
        let (thick, ior) = (0.5f32, 1.7f32);
        let text = format!(
            "size 4 4\ncamera 0 0 5 0 0 0 0 1 0 45\nambient 0 0 0\ntransmission 1 1 1\n\
             ior {ior}\nvertex -50 -50 0\nvertex 50 -50 0\nvertex 50 50 0\nvertex -50 50 0\n\
             vertex -50 -50 {z}\nvertex 50 -50 {z}\nvertex 50 50 {z}\nvertex -50 50 {z}\n\
             tri 0 1 2\ntri 0 2 3\ntri 4 6 5\ntri 4 7 6\n",
            z = -thick
        );
        let scene = scene(&text);
        let mut rng = Pcg32::new(1, 1);
        for deg in [0.0f32, 10.0, 30.0, 45.0, 60.0, 75.0, 85.0] {
            let th_i = deg.to_radians();
            let phi = std::f32::consts::TAU * rng.next_f32();
            let d0 = Vec3::new(th_i.sin() * phi.cos(), th_i.sin() * phi.sin(), -th_i.cos());
            let o0 = Vec3::new(0.3, -0.2, 0.0) - d0 * 2.0;
            let ray = Ray::new(o0, d0);
            let (_, inside) = refract_at(&scene, &ray);
            let th_t = (th_i.sin() / ior).asin();
            // Snell inside the slab.
            let cos_t = -inside.dir.normalize().z;
            assert!((cos_t - th_t.cos()).abs() < 1e-5, "{deg}: cos_t {cos_t}");
            let (p2, out) = refract_at(&scene, &inside);
            assert!(p2.z.abs() - thick < 1e-4, "exits at the bottom");
            let d2 = out.dir.normalize();
            assert!(
                (d2 - d0).length() < 1e-5,
                "{deg}: exits along {d2}, entered {d0}"
            );
            let shift = (p2 - o0).cross(d0).length();
            let closed = thick * (th_i - th_t).sin() / th_t.cos();
            assert!(
                (shift - closed).abs() < 1e-3 * thick,
                "{deg} degrees: shift {shift}, closed form {closed}"
            );
        }
    }

    #[test]
    fn total_internal_reflection_gives_the_transmitted_weight_to_the_reflection() {
        // A ray inside a glass sphere (index 1.5) meets its wall at cos 0.436, beyond the
        // critical angle (cos 0.745): everything reflects, onto a small sphere of ambient
        // red. The pixel is (S + T) red.
        let q = Vec3::new((1.0f32 - 0.81).sqrt(), 0.9, 0.0);
        let r = Vec3::X - q * (2.0 * q.x);
        let target = q + r * 0.3;
        let text = format!(
            "size 4 4\ncamera 0 0 5 0 0 0 0 1 0 45\nambient 0 0 0\nspecular 0.2 0.2 0.2\n\
             transmission 0.7 0.7 0.7\nior 1.5\nsphere 0 0 0 1\nambient 1 0 0\n\
             specular 0 0 0\ntransmission 0 0 0\nsphere {} {} {} 0.05\n",
            target.x, target.y, target.z
        );
        let scene = scene(&text);
        let w = WhittedIntegrator::new(5, 0.0);
        let mut ctx = TraceContext::new(&scene);
        let l = w.radiance(
            &scene,
            &Ray::new(Vec3::new(0.0, 0.9, 0.0), Vec3::X),
            &mut ctx,
        );
        assert!((l - Vec3::new(0.9, 0.0, 0.0)).length() < 1e-5, "{l}");
        // Without the reflection weight it is T alone.
        let text = text.replacen("specular 0.2 0.2 0.2", "specular 0 0 0", 1);
        let scene = self::scene(&text);
        let mut ctx = TraceContext::new(&scene);
        let l = w.radiance(
            &scene,
            &Ray::new(Vec3::new(0.0, 0.9, 0.0), Vec3::X),
            &mut ctx,
        );
        assert!((l - Vec3::new(0.7, 0.0, 0.0)).length() < 1e-5, "{l}");
    }

    #[test]
    fn refraction_trees_respect_maxdepth_and_the_weight_cutoff() {
        // Camera ray through a glass sphere onto an ambient-lit wall: the wall is reached
        // after two refractions, so maxdepth 1 shows nothing of it and maxdepth 2 shows it
        // with weight T^2; a weight cut-off above T^2 hides it again.
        let text = "size 4 4\ncamera 0 0 5 0 0 0 0 1 0 45\nambient 0 0 0\n\
                    transmission 0.8 0.8 0.8\nior 1.5\nsphere 0 0 0 1\ntransmission 0 0 0\n\
                    ambient 0 0 1\nvertex -9 -9 -3\nvertex 9 -9 -3\nvertex 9 9 -3\n\
                    vertex -9 9 -3\ntri 0 1 2\ntri 0 2 3\n";
        let scene = scene(text);
        let ray = Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z);
        let at = |depth: i32, cut: f32| {
            let mut ctx = TraceContext::new(&scene);
            let l = WhittedIntegrator::new(depth, cut).radiance(&scene, &ray, &mut ctx);
            (l, ctx.rays)
        };
        assert_eq!(at(1, 0.0).0, Vec3::ZERO);
        let (l, rays) = at(2, 0.0);
        assert!((l.z - 0.64).abs() < 1e-6 && l.x == 0.0, "{l}");
        assert_eq!(
            rays, 3,
            "primary and two refractions (no reflection weight)"
        );
        assert_eq!(at(2, 0.7).0, Vec3::ZERO);
        assert_eq!(at(2, 0.6).0, l);
    }
}
