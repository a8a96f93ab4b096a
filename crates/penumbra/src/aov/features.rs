//! What one camera sample sees, for the AOVs: its first hit (depth, position, ids) and the
//! first surface that is not perfectly specular (albedo, normal), found by following the
//! camera ray through perfect mirrors and smooth glass, as Open Image Denoise asks of its
//! albedo and normal features ("follow perfect specular (delta) paths and store features for
//! the first diffuse or glossy surface hit").
//!
//! At a surface with two delta lobes (smooth glass: reflection and refraction) the walk takes
//! one, chosen by the material's own sampling with numbers from the sample's sampler (a copy:
//! the beauty's numbers are not consumed), so the mean over a pixel's samples is OIDN's
//! "Fresnel blend of the reflected and transmitted albedos". The albedo found is multiplied by
//! the tint of the delta lobes passed (a mirror's colour, glass's `transmission`), not by the
//! Fresnel factor (the choice accounts for it) nor by the 1/eta^2 radiance scaling of a
//! refraction, and clamped to [0, 1].

use crate::integrator::ShadingPoint;
use crate::material::{BrdfKind, Material};
use crate::math::{Ray, Vec3};
use crate::sampling::Sampler;
use crate::scene::Scene;

/// Delta bounces followed before giving up (the albedo and normal are then 0).
pub const MAX_SPECULAR_BOUNCES: u32 = 16;

/// The camera ray's first hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FirstHit {
    /// Distance from the ray's origin to the hit.
    pub depth: f32,
    /// The hit point, in world space.
    pub position: Vec3,
    /// Object, material and primitive index.
    pub ids: [u32; 3],
}

/// What one camera sample sees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Features {
    /// Reflectance of the first surface that is not perfectly specular, through the delta
    /// lobes before it (see the module's notes); for a ray that escapes, the environment it
    /// sees, clamped to [0, 1].
    pub albedo: Vec3,
    /// That surface's shading normal (0 if the ray escapes or the walk gives up).
    pub normal: Vec3,
    /// The first hit, `None` for a camera ray that hits nothing.
    pub first: Option<FirstHit>,
}

/// The features of the sample whose camera ray is `camera_ray`, drawing any choice between
/// delta lobes from `sampler`.
pub fn sample_features(scene: &Scene, camera_ray: &Ray, sampler: &mut Sampler) -> Features {
    let mut ray = *camera_ray;
    let mut tint = Vec3::ONE;
    let mut first = None;
    let mut cone = scene.camera_cone();
    let ends = |albedo: Vec3, normal: Vec3, first| Features {
        albedo: albedo.clamp(Vec3::ZERO, Vec3::ONE),
        normal,
        first,
    };
    for bounce in 0..=MAX_SPECULAR_BOUNCES {
        let Some(hit) = scene.intersect(&ray) else {
            let seen = scene.environment_seen(&ray, bounce == 0);
            return ends(tint * seen, Vec3::ZERO, first);
        };
        let mut si = scene.surface(&ray, &hit);
        let distance = hit.t * ray.dir.length();
        if bounce == 0 {
            first = Some(FirstHit {
                depth: distance,
                position: si.p,
                ids: [hit.object, si.material, hit.prim],
            });
        }
        if scene.has_textures() {
            cone = cone.advance(distance);
        }
        let m = &*scene.shade(&ray, &hit, &mut si, cone.width);
        let sp = ShadingPoint::new(&si, &ray);
        match delta_step(m, &sp, sampler) {
            DeltaStep::Surface => return ends(tint * reflectance(m), si.ns, first),
            DeltaStep::Lost => break,
            DeltaStep::Through {
                wi,
                weight,
                reflected,
            } => {
                tint *= weight;
                if scene.has_textures() {
                    cone = match reflected {
                        true => scene.cone_after_mirror(cone, &hit, sp.n.dot(sp.wo)),
                        false => scene.cone_after_bounce(cone),
                    };
                }
                ray = sp.spawn(wi);
            }
        }
    }
    ends(Vec3::ZERO, Vec3::ZERO, first)
}

/// The albedo of a surface that is not perfectly specular: diffuse plus specular colour for
/// the course's Phong and GGX materials, the base colour for `brdf pbr`, 1 for a rough
/// dielectric (OIDN's advice for glass it cannot see through).
pub fn reflectance(m: &Material) -> Vec3 {
    if m.is_dielectric() {
        Vec3::ONE
    } else if m.brdf == BrdfKind::Pbr {
        m.diffuse
    } else {
        m.diffuse + m.specular
    }
}

/// What the walk does at a surface.
enum DeltaStep {
    /// Not perfectly specular: the features are this surface's.
    Surface,
    /// A delta lobe to `wi`, tinted by `weight`.
    Through {
        wi: Vec3,
        weight: Vec3,
        reflected: bool,
    },
    /// The lobe drawn was lost (a reflection into the surface, say).
    Lost,
}

/// The delta lobe the walk takes at a surface whose every lobe is a delta (a smooth
/// dielectric, a smooth `brdf pbr` metal or thin transmitter without diffuse part).
fn delta_step(m: &Material, sp: &ShadingPoint, sampler: &mut Sampler) -> DeltaStep {
    let pbr = m.brdf == BrdfKind::Pbr && m.pbr_surface().is_delta_only();
    if !m.is_delta_dielectric() && !pbr {
        return DeltaStep::Surface;
    }
    let (uc, u) = (sampler.next_f32(), sampler.next_2d());
    let (wi, weight) = if pbr {
        match m.pbr_surface().sample(sp.n, sp.wo, uc, u) {
            Some(s) => (s.wi, s.weight),
            None => return DeltaStep::Lost,
        }
    } else {
        // The outward shading normal: the dielectric's inside is behind it.
        let n = if sp.front { sp.n } else { -sp.n };
        match m.dielectric_sample(n, sp.wo, uc, u) {
            // The tint alone: the radiance scaling of a refraction undone.
            Some(s) => (s.wi, s.weight * (s.eta * s.eta)),
            None => return DeltaStep::Lost,
        }
    };
    let reflected = sp.n.dot(wi) > 0.0;
    // Reflections stay on the viewer's side of the geometry, refractions cross it.
    if (wi.dot(sp.ng) > 0.0) != reflected {
        return DeltaStep::Lost;
    }
    DeltaStep::Through {
        wi,
        weight,
        reflected,
    }
}
