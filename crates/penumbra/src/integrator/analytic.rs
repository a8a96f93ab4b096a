use super::lighting::{emitted, ShadingPoint};
use crate::light::{polygon_irradiance, sphere_irradiance, EmitterShape};
use crate::math::{Ray, Vec3};
use crate::scene::Scene;
use std::f32::consts::FRAC_1_PI;

/// `integrator analyticdirect`: diffuse direct lighting from polygonal lights (Arvo 1995) and
/// sphere lights (Snyder 1996) in closed form, without visibility, as the course defines it: `L = kd/pi * sum_l E_l L_l`.
/// Punctual lights (point, spot, directional) add `kd/pi * E cos`, exact as it stands.
///
/// The environment (`envmap`, `envcolor`) is background only here: a camera ray that misses
/// sees it (under `envvisible on`), but it lights nothing: the closed forms are those of
/// polygons and spheres.
#[derive(Clone, Copy, Debug, Default)]
pub struct AnalyticDirectIntegrator;

impl AnalyticDirectIntegrator {
    /// Radiance along `ray`.
    pub fn radiance(&self, scene: &Scene, ray: &Ray, rays: &mut u64) -> Vec3 {
        *rays += 1;
        let Some(hit) = scene.intersect(ray) else {
            return scene.environment_seen(ray, true);
        };
        let mut si = scene.surface(ray, &hit);
        let le = emitted(scene, &si, ray);
        let width = scene.camera_cone().width_at(hit.t * ray.dir.length());
        let m = &*scene.shade(ray, &hit, &mut si, width);
        let sp = ShadingPoint::new(&si, ray);
        let mut l = le;
        for e in &scene.emitters {
            if let EmitterShape::Sphere(s) = e.shape {
                l += m.diffuse * FRAC_1_PI * e.radiance * sphere_irradiance(&s, sp.p, sp.n);
                continue;
            }
            let (v, k) = e.vertices();
            // One-sided lights illuminate only what lies in front of them.
            if !e.two_sided && (sp.p - v[0]).dot(e.normal) <= 0.0 {
                continue;
            }
            l += m.diffuse * FRAC_1_PI * e.radiance * polygon_irradiance(&v[..k], sp.p, sp.n);
        }
        for light in scene.punctual_lights() {
            if let Some(inc) = light.incident(sp.p) {
                l += m.diffuse * FRAC_1_PI * inc.light * sp.n.dot(inc.wi).max(0.0);
            }
        }
        l
    }
}
