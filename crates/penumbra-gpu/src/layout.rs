//! The scene as the kernels read it: plain `#[repr(C)]` records whose sizes and field order
//! match the WGSL structs in `kernels/common.wgsl` and `kernels/records.wgsl` (checked at compile time here, and by the
//! shader's own validation of the buffer strides at run time).

use bytemuck::{Pod, Zeroable};

/// A node of the flattened binary BVH, in depth-first order: an inner node's left child is
/// the next node and `index` is its right child; a leaf (`count > 0`) holds primitives
/// `index..index + count`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuNode {
    /// Lower corner of the bounds.
    pub min: [f32; 3],
    /// Right child (inner node) or first primitive (leaf).
    pub index: u32,
    /// Upper corner of the bounds.
    pub max: [f32; 3],
    /// Primitive count; 0 for an inner node.
    pub count: u32,
}
const _: () = assert!(std::mem::size_of::<GpuNode>() == 32);

/// The kinds of [`GpuPrim`].
pub mod prim_kind {
    /// `rows` are the first vertex and the two edges from it.
    pub const TRIANGLE: u32 = 0;
    /// `rows` are the three rows of the affine map from world space to the unit sphere at the
    /// origin (a sphere or an ellipsoid).
    pub const ELLIPSOID: u32 = 1;
    /// `rows` are the corner and the two edges of a parallelogram light (hit on both sides).
    pub const PARALLELOGRAM: u32 = 2;
    /// The kinds below: `rows` map the world to the shape's canonical space
    /// (`kernels/shapes.wgsl`, `shapes.rs`). A capped cylinder.
    pub const CYLINDER: u32 = 3;
    /// An open cylinder; `normals` holds the bits of its largest azimuth (pbrt's `phimax`).
    pub const TUBE: u32 = 4;
    /// A cone closed by its base.
    pub const CONE: u32 = 5;
    /// An open cone.
    pub const OPEN_CONE: u32 = 6;
    /// A box.
    pub const BOX: u32 = 7;
    /// A disk; `normals` holds the bits of its hole's radius over its radius.
    pub const DISK: u32 = 8;
    /// A disk cut in azimuth; `normals` holds the bits of its largest azimuth.
    pub const DISK_SECTOR: u32 = 9;
    /// The bits of `kind` above these hold a moving primitive's motion plus one (0: static;
    /// `kernels/motion.wgsl`).
    pub const BITS: u32 = 8;
}

/// A primitive, in the BVH's leaf order.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuPrim {
    /// Three rows whose meaning depends on `kind` ([`prim_kind`]); `w` used by ellipsoids
    /// only (the translation column).
    pub rows: [[f32; 4]; 3],
    /// One of [`prim_kind`].
    pub kind: u32,
    /// Index into the materials.
    pub material: u32,
    /// Index into the emitters, or [`NONE`].
    pub emitter: u32,
    /// A triangle with vertex normals: the first of its three corners' world-space normals in
    /// the scene's normals (unnormalised, as the mesh has them); a shape's parameter (see
    /// [`prim_kind`]); [`NONE`] otherwise.
    pub normals: u32,
}
const _: () = assert!(std::mem::size_of::<GpuPrim>() == 64);

impl GpuPrim {
    /// The primitive's kind ([`prim_kind`]) without its motion.
    pub fn shape_kind(&self) -> u32 {
        self.kind & ((1 << prim_kind::BITS) - 1)
    }
}

/// How a moving object moves (`penumbra::math::Motion`): its transforms at shutter open and
/// close split into translation, rotation and stretch, for the kernels to interpolate at a
/// ray's time (`kernels/motion.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuMotion {
    /// Translation at open; `w` the angle between the two rotations.
    pub t0: [f32; 4],
    /// Rotation at open (x, y, z, w).
    pub q0: [f32; 4],
    /// Translation at close; `w` unused.
    pub t1: [f32; 4],
    /// Rotation at close, on the open rotation's side (the shorter arc).
    pub q1: [f32; 4],
    /// Stretch at open, by columns (`w` unused).
    pub s0: [[f32; 4]; 3],
    /// Stretch at close, by columns.
    pub s1: [[f32; 4]; 3],
    /// Rows of the inverse of the open transform (`w` the translation).
    pub open_inverse: [[f32; 4]; 3],
    /// Shutter open and close times; `z`, `w` unused.
    pub shutter: [f32; 4],
}
const _: () = assert!(std::mem::size_of::<GpuMotion>() == 224);

/// "No index" in every index field.
pub const NONE: u32 = u32::MAX;

/// The kinds of [`GpuMaterial`].
pub mod material_kind {
    /// Modified Phong: diffuse plus a Phong lobe.
    pub const PHONG: u32 = 0;
    /// Diffuse plus GGX with Smith shadowing and Schlick Fresnel.
    pub const GGX: u32 = 1;
    /// A smooth dielectric (Fresnel-weighted mirror and refraction).
    pub const SMOOTH_DIELECTRIC: u32 = 2;
    /// A rough dielectric (GGX microfacets, `alpha` its roughness).
    pub const ROUGH_DIELECTRIC: u32 = 3;
    /// glTF's metallic-roughness material: `diffuse` the base colour, `shininess` metallic,
    /// `alpha` the perceptual roughness, `transmission[0]` the transmission factor, `ior`.
    pub const PBR: u32 = 4;
}

/// A material of the path tracer.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuMaterial {
    /// Diffuse reflectance.
    pub diffuse: [f32; 3],
    /// One of [`material_kind`].
    pub kind: u32,
    /// Specular reflectance.
    pub specular: [f32; 3],
    /// Phong exponent.
    pub shininess: f32,
    /// Transmittance of a dielectric.
    pub transmission: [f32; 3],
    /// GGX alpha (clamped as on the CPU).
    pub alpha: f32,
    /// Index of refraction (inside over outside).
    pub ior: f32,
    /// Probability of sampling the specular lobe (as `Material::specular_probability`).
    pub specular_probability: f32,
    /// Padding.
    pub pad: [u32; 2],
}
const _: () = assert!(std::mem::size_of::<GpuMaterial>() == 64);

/// A material as the course's ray tracer (`integrator raytracer`) and `analyticdirect` read
/// it: the CPU material's own fields, whatever its `brdf`, at the CPU's index.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuCourseMaterial {
    /// Ambient term.
    pub ambient: [f32; 3],
    /// Blinn-Phong exponent.
    pub shininess: f32,
    /// Emission (the local term's, not an emitter's).
    pub emission: [f32; 3],
    /// Index of refraction (inside over outside).
    pub ior: f32,
    /// Diffuse reflectance.
    pub diffuse: [f32; 3],
    /// Padding.
    pub pad0: u32,
    /// Specular (mirror) reflectance.
    pub specular: [f32; 3],
    /// Padding.
    pub pad1: u32,
    /// Transmittance (Whitted refraction).
    pub transmission: [f32; 3],
    /// Padding.
    pub pad2: u32,
}
const _: () = assert!(std::mem::size_of::<GpuCourseMaterial>() == 80);

/// The kinds of [`GpuEmitter`].
pub mod emitter_kind {
    /// `p0` the corner, `p1` and `p2` the edges a -> b and a -> c.
    pub const PARALLELOGRAM: u32 = 0;
    /// `p0`, `p1`, `p2` the vertices.
    pub const TRIANGLE: u32 = 1;
    /// A sphere emitting outward: `p0` the centre, `p1.x` the radius; `area` its area.
    pub const SPHERE: u32 = 2;
    /// A cylinder, cone, box, disk or ellipsoid emitting outward (a disk toward its normal): the bits
    /// of `p0.x` are the index of its record among the primitives (`kernels/shape_lights.wgsl`
    /// samples it from there); `area` its world area.
    pub const SHAPE: u32 = 3;
}

/// An area emitter for light sampling (planar, or a sphere).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuEmitter {
    /// First point (corner or vertex).
    pub p0: [f32; 3],
    /// One of [`emitter_kind`].
    pub kind: u32,
    /// Edge or second vertex.
    pub p1: [f32; 3],
    /// Area.
    pub area: f32,
    /// Edge or third vertex.
    pub p2: [f32; 3],
    /// The cumulative probability of choosing this emitter or one before it (the CPU's
    /// power distribution, `Scene::emitter_cdf`).
    pub cdf: f32,
    /// Unit normal of the emitting side (the front of a two-sided emitter).
    pub normal: [f32; 3],
    /// 1 when it emits from both sides alike (`twosided`).
    pub two_sided: u32,
    /// Emitted radiance (an emission map's mean over it, where it has one).
    pub radiance: [f32; 3],
    /// Where its emission map's data start in the textures' words, or [`NONE`]
    /// (`textures.rs`).
    pub emission_map: u32,
}
const _: () = assert!(std::mem::size_of::<GpuEmitter>() == 80);

/// The kinds of [`GpuPunctual`].
pub mod punctual_kind {
    /// A point light with OpenGL attenuation.
    pub const POINT: u32 = 0;
    /// A spot light fading as KHR_lights_punctual's t^2 between its cones.
    pub const SPOT_GLTF: u32 = 1;
    /// A spot light fading as pbrt-v4's smoothstep.
    pub const SPOT_SMOOTHSTEP: u32 = 2;
    /// A directional light.
    pub const DIRECTIONAL: u32 = 3;
}

/// A point, spot or directional light, with its place in the cumulative distribution by
/// power that next event estimation chooses from.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuPunctual {
    /// Position (point and spot lights).
    pub position: [f32; 3],
    /// One of [`punctual_kind`].
    pub kind: u32,
    /// Radiant intensity (point, spot) or irradiance (directional).
    pub color: [f32; 3],
    /// The cumulative probability of choosing this light or one before it.
    pub cdf: f32,
    /// A point light's attenuation (c0, c1, c2).
    pub attenuation: [f32; 3],
    /// A spot's inner cone cosine.
    pub cos_inner: f32,
    /// A spot's axis (the direction it shines along), or the direction toward a directional
    /// light; unit length.
    pub direction: [f32; 3],
    /// A spot's outer cone cosine.
    pub cos_outer: f32,
}
const _: () = assert!(std::mem::size_of::<GpuPunctual>() == 64);

/// A render's per-dispatch parameters (a uniform buffer), for every integrator's kernel.
///
/// A pinhole ray through raster point (x, y) has the direction `c0 + x cx + y cy`,
/// normalised, and the origin `eye + x origin_dx + y origin_dy` (the camera's affine
/// raster-to-ray maps, recovered from the CPU camera: the origin is constant but for the
/// orthographic camera, the direction constant for it).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuParams {
    /// The pinhole (lens centre); for the orthographic camera, the origin of the ray at
    /// raster (0, 0).
    pub eye: [f32; 3],
    /// Radius of the thin lens (0: pinhole).
    pub lens_radius: f32,
    /// Direction at raster (0, 0), scaled so that its component along the view is 1.
    pub c0: [f32; 3],
    /// Distance of the plane of focus along the view.
    pub focus_distance: f32,
    /// Change of the direction per raster unit in x.
    pub cx: [f32; 3],
    /// Half-width of the pixel filter.
    pub filter_radius: f32,
    /// Change of the direction per raster unit in y.
    pub cy: [f32; 3],
    /// 0 box, 1 tent, 2 Gaussian, 3 Mitchell.
    pub filter_kind: u32,
    /// The camera's unit right vector (lens disk axis).
    pub lens_u: [f32; 3],
    /// Image width.
    pub width: u32,
    /// The camera's unit up vector (lens disk axis).
    pub lens_v: [f32; 3],
    /// Image height.
    pub height: u32,
    /// The unit view direction (toward the scene).
    pub view: [f32; 3],
    /// Low 32 bits of the seed.
    pub seed_lo: u32,
    /// First sample index of this dispatch.
    pub sample_start: u32,
    /// Samples this dispatch takes per pixel.
    pub sample_count: u32,
    /// Samples per pixel of the whole render.
    pub spp: u32,
    /// Largest vertex index that may scatter (`maxdepth`; 1024 for unbounded).
    pub max_bounces: u32,
    /// Next event estimation: 0 off, 1 on, 2 MIS.
    pub nee: u32,
    /// First bounce at which Russian roulette may end a path ([`NONE`]: no roulette).
    pub roulette_from: u32,
    /// Direction sampling: 0 hemisphere, 1 cosine, 2 BRDF.
    pub sampling: u32,
    /// Number of emitters.
    pub emitter_count: u32,
    /// High 32 bits of the seed.
    pub seed_hi: u32,
    /// 1 with a thin lens.
    pub has_lens: u32,
    /// Next event estimation's first cut point (`LightSplit`): numbers below it choose the
    /// environment (0 while the GPU has none).
    pub split_environment: f32,
    /// The second cut point: numbers below it (and not below the first) choose a punctual
    /// light, the rest an emitter; 0 without punctual lights.
    pub split_not_emitters: f32,
    /// Number of punctual lights.
    pub punctual_count: u32,
    /// `integrator direct`: samples per area light (`lightsamples`, at least 1).
    pub light_samples: u32,
    /// `integrator direct`: 1 to stratify them on a square grid (`lightstratify on`).
    pub light_stratify: u32,
    /// `integrator raytracer`: branches of the ray tree whose weight is at most this stop
    /// (`adaptivedepth`; 0 off).
    pub min_weight: f32,
    /// The Gaussian filter's standard deviation (pixels).
    pub filter_sigma: f32,
    /// Mitchell's B.
    pub filter_b: f32,
    /// Mitchell's C.
    pub filter_c: f32,
    /// The integral of a tabulated filter (Gaussian, Mitchell) over its support.
    pub filter_integral: f32,
    /// A tabulated filter's cumulative distribution of |f| over [`FILTER_BINS`] equal bins,
    /// four to an element (uniform arrays have a 16-byte stride).
    pub filter_cdf: [[f32; 4]; FILTER_BINS / 4],
    /// Change of the ray's origin per raster unit in x (the orthographic camera; 0 for the
    /// others, whose rays start at `eye`, or on the lens about it).
    pub origin_dx: [f32; 3],
    /// 1 when AOVs are asked for: the kernel sums the squares of its samples too.
    pub aovs: u32,
    /// Change of the ray's origin per raster unit in y.
    pub origin_dy: [f32; 3],
    /// The first row of the dispatch (its threads' rows follow it).
    pub row_start: u32,
    /// A constant environment's radiance.
    pub env_constant: [f32; 3],
    /// 0 no environment, 1 a constant one, 2 an equirectangular image.
    pub env_kind: u32,
    /// (cos a, sin a) of the environment's rotation about +Y, map to world.
    pub env_rotation: [f32; 2],
    /// The image's columns (after padding).
    pub env_width: u32,
    /// The image's rows (after padding; the distribution has one row fewer).
    pub env_height: u32,
    /// Where in the environment buffer the distribution's cell values start (after the
    /// texels, three values each).
    pub env_func_at: u32,
    /// Where its rows' cumulative distributions start (`width + 1` entries a row).
    pub env_cdf_at: u32,
    /// Where the marginal distribution's values (the rows' integrals) start.
    pub env_marginal_func_at: u32,
    /// Where the marginal cumulative distribution starts.
    pub env_marginal_cdf_at: u32,
    /// The distribution's integral (the marginal's).
    pub env_integral: f32,
    /// 1 when camera rays see the environment (`envvisible on`).
    pub env_visible: u32,
    /// The shutter's open and close times (`shutter`): camera rays are cast at times spread
    /// over them, as on the CPU.
    pub shutter: [f32; 2],
    /// The camera ray's cone at the eye (`Scene::camera_cone`): its width and its spread,
    /// which every non-specular bounce starts again (read in textured scenes only).
    pub camera_cone: [f32; 2],
    /// 1 under adaptive sampling: the kernels sample the active pixels only and keep their
    /// squared pass sums (`adaptive.rs`).
    pub adaptive: u32,
    /// The iterations of the loop that tells whether a CPU adapter cut a thread's loops
    /// (2 on a CPU adapter; 0, no probe, elsewhere): `camera.wgsl`'s `loops_cut`.
    pub loop_probe: u32,
}
const _: () = assert!(std::mem::size_of::<GpuParams>() == 816);

/// The bins of [`GpuParams::filter_cdf`]: the CPU's own table.
pub const FILTER_BINS: usize = 128;
const _: () = assert!(FILTER_BINS == penumbra::sampling::FilterSampler::TABLE_BINS);

/// A ray of a batch query: origin and `t_min`, direction and `t_max`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuRay {
    /// Origin.
    pub origin: [f32; 3],
    /// Start of the ray's range.
    pub t_min: f32,
    /// Direction (not necessarily unit).
    pub dir: [f32; 3],
    /// End of the ray's range.
    pub t_max: f32,
}
const _: () = assert!(std::mem::size_of::<GpuRay>() == 32);

impl From<&penumbra::math::Ray> for GpuRay {
    fn from(r: &penumbra::math::Ray) -> GpuRay {
        GpuRay {
            origin: r.origin.to_array(),
            t_min: r.t_min,
            dir: r.dir.to_array(),
            t_max: r.t_max,
        }
    }
}

/// The answer to a [`GpuRay`]: the nearest hit's parameter, primitive (in traversal order;
/// [`NONE`] for a miss) and barycentrics.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuHit {
    /// Ray parameter.
    pub t: f32,
    /// Primitive index, or [`NONE`].
    pub prim: u32,
    /// Barycentric of the second vertex (triangles).
    pub u: f32,
    /// Barycentric of the third vertex.
    pub v: f32,
}
const _: () = assert!(std::mem::size_of::<GpuHit>() == 16);
