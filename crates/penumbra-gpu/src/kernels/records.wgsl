// What every integrator's kernel shares after common.wgsl: the parameters, the scene's other
// records and their bindings, and the geometry of a hit (offset origins, shading normals,
// shadow rays).

struct Params {
    eye: vec3<f32>,
    lens_radius: f32,
    c0: vec3<f32>,
    focus_distance: f32,
    cx: vec3<f32>,
    filter_radius: f32,
    cy: vec3<f32>,
    filter_kind: u32,
    lens_u: vec3<f32>,
    width: u32,
    lens_v: vec3<f32>,
    height: u32,
    view: vec3<f32>,
    seed_lo: u32,
    sample_start: u32,
    sample_count: u32,
    spp: u32,
    max_bounces: u32,
    nee: u32,
    roulette_from: u32,
    sampling: u32,
    emitter_count: u32,
    seed_hi: u32,
    has_lens: u32,
    split_environment: f32,
    split_not_emitters: f32,
    punctual_count: u32,
    light_samples: u32,
    light_stratify: u32,
    min_weight: f32,
    filter_sigma: f32,
    filter_b: f32,
    filter_c: f32,
    filter_integral: f32,
    filter_cdf: array<vec4<f32>, 32>,
    origin_dx: vec3<f32>,
    aovs: u32,
    origin_dy: vec3<f32>,
    row_start: u32,
    env_constant: vec3<f32>,
    env_kind: u32,
    env_rotation: vec2<f32>,
    env_width: u32,
    env_height: u32,
    env_func_at: u32,
    env_cdf_at: u32,
    env_marginal_func_at: u32,
    env_marginal_cdf_at: u32,
    env_integral: f32,
    env_visible: u32,
    shutter: vec2<f32>,
    camera_cone: vec2<f32>,
    adaptive: u32,
    loop_probe: u32,
}

struct Punctual {
    position: vec3<f32>,
    kind: u32,
    color: vec3<f32>,
    cdf: f32,
    attenuation: vec3<f32>,
    cos_inner: f32,
    direction: vec3<f32>,
    cos_outer: f32,
}

struct Material {
    diffuse: vec3<f32>,
    kind: u32,
    specular: vec3<f32>,
    shininess: f32,
    transmission: vec3<f32>,
    alpha: f32,
    ior: f32,
    specular_probability: f32,
    pad0: u32,
    pad1: u32,
}

// A material's terms as the course's ray tracer and analyticdirect read them (the CPU
// Material's own fields, whatever its brdf).
struct CourseMaterial {
    ambient: vec3<f32>,
    shininess: f32,
    emission: vec3<f32>,
    ior: f32,
    diffuse: vec3<f32>,
    pad0: u32,
    specular: vec3<f32>,
    pad1: u32,
    transmission: vec3<f32>,
    pad2: u32,
}

struct Emitter {
    p0: vec3<f32>,
    kind: u32,
    p1: vec3<f32>,
    area: f32,
    p2: vec3<f32>,
    cdf: f32,
    normal: vec3<f32>,
    two_sided: u32,
    radiance: vec3<f32>,
    emission_map: u32,
}

@group(0) @binding(2) var<uniform> params: Params;
@group(0) @binding(3) var<storage, read> materials: array<Material>;
@group(0) @binding(4) var<storage, read> emitters: array<Emitter>;
@group(0) @binding(5) var<storage, read> environment: array<f32>;
@group(0) @binding(6) var<storage, read_write> accum: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read> vertex_normals: array<vec4<f32>>;
@group(0) @binding(8) var<storage, read> punctual: array<Punctual>;
@group(0) @binding(9) var<storage, read> course_materials: array<CourseMaterial>;

const PI: f32 = 3.14159265358979;
const INV_PI: f32 = 0.318309886183791;
const MAT_PHONG: u32 = 0u;
const MAT_GGX: u32 = 1u;
const MAT_DIELECTRIC: u32 = 2u;
const MAT_ROUGH_DIELECTRIC: u32 = 3u;
const MAT_PBR: u32 = 4u;
const NEE_OFF: u32 = 0u;
const NEE_ON: u32 = 1u;
const NEE_MIS: u32 = 2u;
const SAMPLE_HEMISPHERE: u32 = 0u;
const SAMPLE_COSINE: u32 = 1u;
const SURFACE_OFFSET: f32 = 1e-4;
const SHADOW_T_MAX: f32 = 0.9999;
const EMITTER_PARALLELOGRAM: u32 = 0u;
const EMITTER_TRIANGLE: u32 = 1u;
const EMITTER_SPHERE: u32 = 2u;
// A cylinder, cone, box or disk: the bits of p0.x are the index of its record in prims.
const EMITTER_SHAPE: u32 = 3u;
// The largest f32 below 1: a number stretched over a kind's share stays below 1.
const ONE_MINUS_EPSILON: f32 = 0.99999994;

fn power_heuristic(a: f32, b: f32) -> f32 {
    let a2 = a * a;
    let b2 = b * b;
    if a2 + b2 == 0.0 {
        return 0.0;
    }
    return a2 / (a2 + b2);
}

fn offset_origin(p: vec3<f32>, ng: vec3<f32>, dir: vec3<f32>) -> vec3<f32> {
    let a = abs(p);
    let off = ng * (SURFACE_OFFSET * max(max(max(a.x, a.y), a.z), 1.0));
    return select(p - off, p + off, dot(ng, dir) >= 0.0);
}

// The shading normal at a hit on the surface's own side of `ng_own` (Scene::surface): a
// triangle's interpolated vertex normal, turned to the geometric side, else `ng_own`.
fn shading_normal(hit: Hit, ng_own: vec3<f32>) -> vec3<f32> {
    let p = prim_record(hit.prim);
    if p.kind != PRIM_TRIANGLE || p.normals == NONE {
        return ng_own;
    }
    let n = moved_normal(hit.prim, vertex_normals[p.normals].xyz * (1.0 - hit.u - hit.v)
        + vertex_normals[p.normals + 1u].xyz * hit.u + vertex_normals[p.normals + 2u].xyz * hit.v);
    let len = length(n);
    if !(len > 0.0) || len > 3.4e38 {
        return ng_own;
    }
    let ns = n / len;
    return select(ns, -ns, dot(ns, ng_own) < 0.0);
}

// Whether nothing blocks light sample s from x (geometric normal ng): the shadow ray runs to
// the light's point, or to infinity for directional and environment light.
fn unoccluded(x: vec3<f32>, ng: vec3<f32>, s: LightSample) -> bool {
    return unoccluded_within(x, ng, s, SHADOW_T_MAX);
}

// `unoccluded`, the segment to a light's point cut at `t_max` of its length.
fn unoccluded_within(x: vec3<f32>, ng: vec3<f32>, s: LightSample, t_max: f32) -> bool {
    let so = offset_origin(x, ng, s.wi);
    // One query (a driver may inline each): to the point, or to infinity.
    var d = s.end_point - so;
    var t = t_max;
    if s.at_infinity {
        d = s.wi;
        t = 3.4e38;
    }
    return !blocked(so, d, 0.0, t);
}


// glam's normalize_or_zero: `v` over its length, or zero where that is not finite.
fn normalize_or_zero(v: vec3<f32>) -> vec3<f32> {
    let inv = 1.0 / length(v);
    return select(vec3<f32>(0.0), v * inv, inv > 0.0 && inv < 3.4e38);
}

// Whether emitter e, its own normal `ng_own` at the hit, sends light toward `w` (pointing
// away from it; Emitter::emits_toward): on its front side, or either side if two-sided.
fn emits_toward(e: Emitter, ng_own: vec3<f32>, w: vec3<f32>) -> bool {
    return dot(w, ng_own) > 0.0 || e.two_sided != 0u;
}

// The radiance that the hit at x on `prim` sends back along the ray of direction `d` (the
// `emitted` of integrator/lighting.rs): its emitter's (its emission map's there), on the
// emitting side.
fn emitted(prim: Prim, ng_own: vec3<f32>, x: vec3<f32>, d: vec3<f32>) -> vec3<f32> {
    if prim.emitter == NONE || !emits_toward(emitters[prim.emitter], ng_own, -d) {
        return vec3<f32>(0.0);
    }
    return emitter_radiance(emitters[prim.emitter], x);
}
