//! The path tracer's vertex on the metallic-roughness material (`brdf pbr`).

use super::{PathIntegrator, PathState, PendingLight, VertexStep};
use crate::integrator::lighting::{light_weight, one_light_candidate, ShadingPoint};
use crate::material::Material;
use crate::sampling::Sampler;
use crate::scene::{NextEventEstimation, Scene, SceneHit, SurfaceInteraction};

impl PathIntegrator {
    /// A vertex on a `brdf pbr` surface: next event estimation (unless every lobe is a
    /// delta; toward lights on both sides where it transmits), then a direction from the
    /// material's own sampling (whatever `importancesampling` says, as for dielectrics). Its
    /// thin transmission does not bend rays, so both sides are the same surface.
    pub(super) fn pbr_vertex(
        &self,
        scene: &Scene,
        sampler: &mut Sampler,
        (m, si, hit): (&Material, &SurfaceInteraction, &SceneHit),
        path: &mut PathState,
    ) -> VertexStep {
        let sp = ShadingPoint::new(si, &path.ray);
        let surface = m.pbr_surface();
        let transmits = surface.transmission > 0.0;
        let mut light = None;
        if !surface.is_delta_only()
            && path.vertex <= self.max_bounces
            && self.nee != NextEventEstimation::Off
        {
            // Shading and geometric normals must agree on the side (no leaks).
            if let Some((s, shadow)) =
                one_light_candidate(scene, sampler, &sp, transmits, path.env_ahead.as_ref())
                    .filter(|(s, _)| (sp.n.dot(s.wi) > 0.0) == (sp.ng.dot(s.wi) > 0.0))
            {
                let w = light_weight(&s, self.nee, || surface.pdf(sp.n, sp.wo, s.wi));
                let f = surface.eval(sp.n, sp.wo, s.wi);
                light = Some(PendingLight {
                    shadow,
                    radiance: path.beta * f * s.radiance * (sp.n.dot(s.wi).abs() / s.pdf * w),
                });
            }
        }
        let end = VertexStep {
            light,
            continues: false,
        };
        // Whether the lobe drawn is a delta decides the depth limit (`spawn_limit`), so the
        // direction is drawn before the limit and roulette are looked at.
        if path.vertex > self.spawn_limit(true) {
            return end;
        }
        let u = sampler.next_2d();
        let Some(s) = surface.sample(sp.n, sp.wo, sampler.next_f32(), u) else {
            return end;
        };
        if path.vertex > self.spawn_limit(s.delta)
            || !self.survives_roulette(sampler, path.vertex, &mut path.beta, path.eta_scale)
        {
            return end;
        }
        // Reflections stay on the viewer's side of the geometry, transmissions cross it.
        let transmitted = sp.n.dot(s.wi) < 0.0;
        if (s.wi.dot(sp.ng) > 0.0) == transmitted {
            return end;
        }
        path.beta *= s.weight;
        (path.prev_p, path.prev_n) = (sp.p, sp.n);
        let mirror = (s.delta && !transmitted).then(|| sp.n.dot(sp.wo));
        path.bounce_cone(scene, hit, mirror);
        path.advance(sp.spawn(s.wi), s.pdf, s.delta, light)
    }
}
