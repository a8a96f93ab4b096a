//! What one bounce of the wavefront leaves to do: the paths that go on with their next rays
//! (the next bounce's queries, so that no path's ray is gathered again), and the light
//! samples whose shadow rays are still to be traced. The lanes append their sixteen vertices
//! without a branch: each lane's entry is written to the next free slot, which only counts as
//! taken if the lane has one (a path goes on, a light sample was drawn), so that the
//! unpredictable answers of the vertices cost no mispredicted jumps.

use super::VertexStep;
use crate::math::{Ray, Vec3};

/// The paths that go on and the pending light samples of one bounce (see the module).
#[derive(Default)]
pub(super) struct Bounce {
    /// The paths that go on, `next[..continuing]`, and their next rays.
    next: Vec<usize>,
    rays: Vec<Ray>,
    continuing: usize,
    /// Light samples, `lights` of them: the path, the radiance it brings, its shadow ray.
    light_paths: Vec<usize>,
    radiance: Vec<Vec3>,
    shadows: Vec<Ray>,
    lights: usize,
}

impl Bounce {
    /// Empties it for a bounce of at most `vertices` vertices.
    pub(super) fn start(&mut self, vertices: usize) {
        // Each append writes a slot at an index below the number of appends so far.
        if self.next.len() < vertices {
            self.next.resize(vertices, 0);
            self.light_paths.resize(vertices, 0);
            self.radiance.resize(vertices, Vec3::ZERO);
            self.shadows
                .resize(vertices, Ray::new(Vec3::ZERO, Vec3::ZERO));
        }
        // `rays` changes places with the caller's queries (`take_rays`), so it is sized on
        // its own.
        if self.rays.len() < vertices {
            self.rays.resize(vertices, Ray::new(Vec3::ZERO, Vec3::ZERO));
        }
        self.continuing = 0;
        self.lights = 0;
    }

    /// Appends the step of `path`'s vertex, which goes on along `ray` if it continues.
    #[inline]
    pub(super) fn push(&mut self, path: usize, step: VertexStep, ray: Ray) {
        if let Some(light) = step.light {
            self.push_light(path, true, light.shadow, light.radiance);
        }
        self.push_path(path, step.continues, ray);
    }

    /// Appends `path` and its next ray `ray` to the paths that go on if `continues`,
    /// without a branch.
    #[inline(always)]
    pub(super) fn push_path(&mut self, path: usize, continues: bool, ray: Ray) {
        self.next[self.continuing] = path;
        self.rays[self.continuing] = ray;
        self.continuing += continues as usize;
    }

    /// Appends a light sample of `path` (`radiance` if `shadow` is unblocked) if `drawn`,
    /// without a branch.
    #[inline(always)]
    pub(super) fn push_light(&mut self, path: usize, drawn: bool, shadow: Ray, radiance: Vec3) {
        let k = self.lights;
        self.light_paths[k] = path;
        self.radiance[k] = radiance;
        self.shadows[k] = shadow;
        self.lights += drawn as usize;
    }

    /// The paths that go on.
    pub(super) fn next(&self) -> &[usize] {
        &self.next[..self.continuing]
    }

    /// Makes `queries` the next rays of the paths that go on, in the order of
    /// [`Bounce::next`], by exchanging buffers: the old queries' buffer is reused here.
    pub(super) fn take_rays(&mut self, queries: &mut Vec<Ray>) {
        std::mem::swap(&mut self.rays, queries);
        queries.truncate(self.continuing);
    }

    /// The shadow rays to trace.
    pub(super) fn shadows(&self) -> &[Ray] {
        &self.shadows[..self.lights]
    }

    /// Each light sample's path and radiance, in the order of [`Bounce::shadows`].
    pub(super) fn lights(&self) -> impl Iterator<Item = (usize, Vec3)> + '_ {
        self.light_paths[..self.lights]
            .iter()
            .copied()
            .zip(self.radiance[..self.lights].iter().copied())
    }
}
