//! Work of a bounce's scalar vertices done ahead of them, across the batch: the
//! environment's draws for their light samples, and the loads that rays leaving the scene
//! make. One vertex at a time, each of these waits for memory in turn (a row of a large
//! sampling table, then a part of it, then texels of the map); across the batch the waits
//! overlap ([`EnvironmentLight::sample_each`], prefetches). Nothing here changes a number:
//! a vertex uses a draw made ahead only where it draws the same numbers itself.

use super::{PathIntegrator, PathState};
use crate::integrator::lighting::{environment_numbers_ahead, EnvironmentDraw};
use crate::light::EnvSample;
use crate::math::{Ray, Vec2};
use crate::sampling::Sampler;
use crate::scene::{NextEventEstimation, Scene, SceneHit};

/// The buffers of [`PathIntegrator::work_ahead`], kept from one bounce to the next.
#[derive(Default)]
pub(super) struct Ahead {
    /// The paths whose next numbers choose the environment, and those numbers.
    owners: Vec<usize>,
    numbers: Vec<Vec2>,
    samples: Vec<Option<EnvSample>>,
}

impl PathIntegrator {
    /// For the vertices at positions `scalar` of the bounce (`active` paths and their `hits`
    /// in its order): draws from an image environment the light samples whose numbers
    /// choose it, if their vertex's first draws are a light sample's (as at every vertex
    /// that samples lights).
    pub(super) fn work_ahead(
        &self,
        scene: &Scene,
        (paths, samplers): (&mut [PathState], &[Sampler]),
        (active, hits): (&[usize], &[Option<SceneHit>]),
        scalar: &[usize],
        ahead: &mut Ahead,
    ) {
        let Some(env) = scene.environment.as_ref().filter(|e| e.image().is_some()) else {
            return;
        };
        let light_sampling = self.nee != NextEventEstimation::Off;
        ahead.owners.clear();
        ahead.numbers.clear();
        for &k in scalar {
            let i = active[k];
            if hits[k].is_none() {
                continue;
            }
            paths[i].env_ahead = None;
            if !light_sampling || paths[i].vertex > self.max_bounces {
                continue;
            }
            if let Some(u) = environment_numbers_ahead(scene, &samplers[i]) {
                ahead.owners.push(i);
                ahead.numbers.push(u);
            }
        }
        ahead.samples.resize(ahead.numbers.len(), None);
        env.sample_each(&ahead.numbers, &mut ahead.samples);
        for ((&i, &u), &sample) in ahead.owners.iter().zip(&ahead.numbers).zip(&ahead.samples) {
            paths[i].env_ahead = Some(EnvironmentDraw { u, sample });
        }
    }

    /// Prefetches, for the `n`-th of the bounce's scalar vertices, what the vertex
    /// [`ESCAPE_AHEAD`] places later reads if its ray hit nothing: far enough ahead for the
    /// loads to arrive, near enough for them to stay in the cache.
    #[inline]
    pub(super) fn prefetch_escape(
        scene: &Scene,
        (hits, queries): (&[Option<SceneHit>], &[Ray]),
        scalar: &[usize],
        n: usize,
    ) {
        if let (Some(env), Some(&k)) = (&scene.environment, scalar.get(n + ESCAPE_AHEAD)) {
            if hits[k].is_none() {
                env.prefetch(queries[k].dir);
            }
        }
    }
}

/// How many vertices ahead [`PathIntegrator::prefetch_escape`] looks.
const ESCAPE_AHEAD: usize = 8;
