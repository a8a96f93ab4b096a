//! Render settings carried by a scene file (`size`, `maxdepth`, `spp`, `integrator`, ...).

/// The light transport algorithm (`integrator` command).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum IntegratorKind {
    /// Whitted-style recursive ray tracing with the course's lighting model.
    #[default]
    Raytracer,
    /// Closed-form irradiance from polygonal lights (Arvo).
    AnalyticDirect,
    /// Monte Carlo direct lighting from area lights.
    Direct,
    /// Monte Carlo path tracing.
    PathTracer,
}

impl IntegratorKind {
    /// Every kind, in the order of the format's list.
    pub const ALL: [IntegratorKind; 4] = [
        IntegratorKind::Raytracer,
        IntegratorKind::AnalyticDirect,
        IntegratorKind::Direct,
        IntegratorKind::PathTracer,
    ];

    /// The name used in scene files.
    pub fn name(self) -> &'static str {
        match self {
            IntegratorKind::Raytracer => "raytracer",
            IntegratorKind::AnalyticDirect => "analyticdirect",
            IntegratorKind::Direct => "direct",
            IntegratorKind::PathTracer => "pathtracer",
        }
    }
}

/// Next event estimation mode of the path tracer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum NextEventEstimation {
    /// Lights are found only by hitting them.
    #[default]
    Off,
    /// Lights are sampled explicitly at every vertex.
    On,
    /// Light and BRDF samples combined by multiple importance sampling.
    Mis,
}

impl NextEventEstimation {
    /// Every mode, in the order of the format's list.
    pub const ALL: [NextEventEstimation; 3] = [
        NextEventEstimation::Off,
        NextEventEstimation::On,
        NextEventEstimation::Mis,
    ];

    /// The name used in scene files.
    pub fn name(self) -> &'static str {
        match self {
            NextEventEstimation::Off => "off",
            NextEventEstimation::On => "on",
            NextEventEstimation::Mis => "mis",
        }
    }
}

/// Direction sampling of the path tracer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ImportanceSampling {
    /// Uniform over the hemisphere.
    #[default]
    Hemisphere,
    /// Cosine-weighted.
    Cosine,
    /// Proportional to the BRDF.
    Brdf,
}

impl ImportanceSampling {
    /// Every mode, in the order of the format's list.
    pub const ALL: [ImportanceSampling; 3] = [
        ImportanceSampling::Hemisphere,
        ImportanceSampling::Cosine,
        ImportanceSampling::Brdf,
    ];

    /// The name used in scene files.
    pub fn name(self) -> &'static str {
        match self {
            ImportanceSampling::Hemisphere => "hemisphere",
            ImportanceSampling::Cosine => "cosine",
            ImportanceSampling::Brdf => "brdf",
        }
    }
}

/// How the path tracer chooses the one light it samples at a vertex (`lightselection`).
/// The default is [`LightSelection::Power`], whatever the number of lights: choosing
/// otherwise by a count would change a scene's image when a light is added or removed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LightSelection {
    /// In proportion to power, the same choice at every point (the course's rule).
    #[default]
    Power,
    /// By a light BVH, in proportion to each light's estimated contribution at the point
    /// ([`crate::light::bvh::LightBvh`]): for scenes of many lights.
    Bvh,
}

impl LightSelection {
    /// Every mode, in the order of the format's list.
    pub const ALL: [LightSelection; 2] = [LightSelection::Power, LightSelection::Bvh];

    /// The name used in scene files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            LightSelection::Power => "power",
            LightSelection::Bvh => "bvh",
        }
    }

    /// The mode called `name`.
    pub fn parse(name: &str) -> Option<LightSelection> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// Everything a scene file says about how to render it.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Maximum recursion depth; -1 means unlimited (bounded by Russian roulette or a weight
    /// cut-off).
    pub max_depth: i32,
    /// Output file name from the `output` command.
    pub output: String,
    /// Samples per pixel.
    pub spp: u32,
    /// Light transport algorithm.
    pub integrator: IntegratorKind,
    /// Samples per area light for `direct`.
    pub light_samples: u32,
    /// Stratify light samples on a grid.
    pub light_stratify: bool,
    /// Path tracer next event estimation.
    pub nee: NextEventEstimation,
    /// Path tracer Russian roulette.
    pub russian_roulette: bool,
    /// The first bounce that Russian roulette may end (`rrdepth`): 1, the course's rule,
    /// plays it from the first bounce on; Mitsuba's `rr_depth` 5 is 5.
    pub rr_depth: u32,
    /// Path tracer direction sampling.
    pub importance_sampling: ImportanceSampling,
    /// Path tracer light choice (`lightselection`).
    pub light_selection: LightSelection,
    /// Output encoding exponent: stored value = c^(1/gamma).
    pub gamma: f32,
    /// Acceleration structure for the scene and its meshes (`accel`).
    pub accel: crate::accel::AccelKind,
    /// Build mesh structures on first use instead of before rendering (`lazybuild`).
    pub lazy_build: bool,
    /// Test each light's last occluder first (`shadowcache`).
    pub shadow_cache: bool,
    /// Adaptive depth control: stop recursion when a ray's weight falls below this
    /// (`adaptivedepth`); 0 disables it.
    pub min_weight: f32,
    /// Sample pattern (`sampler`).
    pub sampler: crate::sampling::SamplerKind,
    /// Pixel reconstruction filter (`filter`).
    pub filter: crate::sampling::PixelFilter,
    /// Thin lens for depth of field (`lens`); `None` is the course's pinhole.
    pub lens: Option<crate::camera::ThinLens>,
    /// Shutter open and close times (`shutter`): camera rays are cast at times spread over
    /// `[open, close]`; equal times (the default, 0 0) freeze the scene at that time.
    pub shutter: [f32; 2],
    /// Trilinear MIP mapping over ray-cone footprints (`mipmap on`, the default); off, every
    /// lookup is bilinear at full resolution (as Mitsuba's `bitmap`).
    pub mipmap: bool,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            width: 0,
            height: 0,
            max_depth: 5,
            output: "raytrace.png".to_string(),
            spp: 1,
            integrator: IntegratorKind::Raytracer,
            light_samples: 1,
            light_stratify: false,
            nee: NextEventEstimation::Off,
            russian_roulette: false,
            rr_depth: 1,
            importance_sampling: ImportanceSampling::Hemisphere,
            light_selection: LightSelection::Power,
            gamma: 1.0,
            accel: crate::accel::AccelKind::Bvh,
            lazy_build: false,
            shadow_cache: true,
            min_weight: 0.0,
            sampler: crate::sampling::SamplerKind::Stratified,
            filter: crate::sampling::PixelFilter::Box { radius: 0.5 },
            lens: None,
            shutter: [0.0, 0.0],
            mipmap: true,
        }
    }
}
