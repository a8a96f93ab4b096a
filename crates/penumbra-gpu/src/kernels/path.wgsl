// The path tracer as one kernel (a megakernel): a thread per pixel takes the dispatch's
// samples one after another, each path from the camera to its end, and adds their sum to the
// pixel's f32 accumulator (no atomics: one thread owns a pixel). It follows the CPU's
// PathIntegrator vertex by vertex (crates/penumbra/src/integrator/path.rs): the same
// estimators, not the same random numbers.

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
    pad0: u32,
    pad1: u32,
    pad2: u32,
    filter_sigma: f32,
    filter_b: f32,
    filter_c: f32,
    filter_integral: f32,
    filter_cdf: array<vec4<f32>, 32>,
    origin_dx: vec3<f32>,
    pad_x: u32,
    origin_dy: vec3<f32>,
    pad_y: u32,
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

struct Emitter {
    p0: vec3<f32>,
    kind: u32,
    p1: vec3<f32>,
    area: f32,
    p2: vec3<f32>,
    pad0: u32,
    normal: vec3<f32>,
    pad1: u32,
    radiance: vec3<f32>,
    pad2: u32,
}

@group(0) @binding(2) var<uniform> params: Params;
@group(0) @binding(3) var<storage, read> materials: array<Material>;
@group(0) @binding(4) var<storage, read> emitters: array<Emitter>;
@group(0) @binding(5) var<storage, read> emitter_cdf: array<f32>;
@group(0) @binding(6) var<storage, read_write> accum: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read> vertex_normals: array<vec4<f32>>;
@group(0) @binding(8) var<storage, read> punctual: array<Punctual>;

const PI: f32 = 3.14159265358979;
const INV_PI: f32 = 0.318309886183791;
const MAT_PHONG: u32 = 0u;
const MAT_GGX: u32 = 1u;
const MAT_DIELECTRIC: u32 = 2u;
const NEE_OFF: u32 = 0u;
const NEE_ON: u32 = 1u;
const NEE_MIS: u32 = 2u;
const SAMPLE_HEMISPHERE: u32 = 0u;
const SAMPLE_COSINE: u32 = 1u;
const SURFACE_OFFSET: f32 = 1e-4;
const SHADOW_T_MAX: f32 = 0.9999;
const EMITTER_PARALLELOGRAM: u32 = 0u;
const PUNCTUAL_POINT: u32 = 0u;
const PUNCTUAL_SPOT_GLTF: u32 = 1u;
const PUNCTUAL_DIRECTIONAL: u32 = 3u;
// The largest f32 below 1: a number stretched over a kind's share stays below 1.
const ONE_MINUS_EPSILON: f32 = 0.99999994;

// ---- random numbers keyed by (pixel, sample, dimension) --------------------------------

// The PCG hash (Jarzynski and Olano, JCGT 2020).
fn pcg(v: u32) -> u32 {
    let s = v * 747796405u + 2891336453u;
    let w = ((s >> ((s >> 28u) + 4u)) ^ s) * 277803737u;
    return (w >> 22u) ^ w;
}

struct Rng {
    key: u32,
    dim: u32,
}

fn rng_start(pixel: u32, sample: u32) -> Rng {
    let seed = pcg(params.seed_lo ^ pcg(params.seed_hi));
    return Rng(pcg(pixel ^ pcg(sample ^ seed)), 0u);
}

// The next dimension's number in [0, 1).
fn next_f32(r: ptr<function, Rng>) -> f32 {
    let h = pcg((*r).key ^ pcg((*r).dim + 0x9e3779b9u));
    (*r).dim += 1u;
    return f32(h >> 8u) * (1.0 / 16777216.0);
}

fn next_2d(r: ptr<function, Rng>) -> vec2<f32> {
    let x = next_f32(r);
    return vec2<f32>(x, next_f32(r));
}

// ---- warps (sampling/warp.rs) -----------------------------------------------------------

fn circle(u: f32) -> vec2<f32> {
    let a = 2.0 * PI * u;
    return vec2<f32>(cos(a), sin(a));
}

// Duff et al. 2017, as math::orthonormal_basis.
fn to_world(n: vec3<f32>, l: vec3<f32>) -> vec3<f32> {
    let sign = select(-1.0, 1.0, n.z >= 0.0);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    let t = vec3<f32>(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
    let bt = vec3<f32>(b, sign + n.y * n.y * a, -n.y);
    return t * l.x + bt * l.y + n * l.z;
}

fn uniform_hemisphere(u: vec2<f32>) -> vec3<f32> {
    let z = u.x;
    let r = sqrt(max(1.0 - z * z, 0.0));
    let c = circle(u.y);
    return vec3<f32>(r * c.x, r * c.y, z);
}

fn cosine_hemisphere(u: vec2<f32>) -> vec3<f32> {
    let r = sqrt(u.x);
    let c = circle(u.y);
    return vec3<f32>(r * c.x, r * c.y, sqrt(max(1.0 - u.x, 0.0)));
}

fn phong_lobe(u: vec2<f32>, s: f32) -> vec3<f32> {
    let z = pow(u.x, 1.0 / (s + 1.0));
    let r = sqrt(max(1.0 - z * z, 0.0));
    let c = circle(u.y);
    return vec3<f32>(r * c.x, r * c.y, z);
}

fn ggx_normal(u: vec2<f32>, alpha: f32) -> vec3<f32> {
    let tan2 = alpha * alpha * u.x / max(1.0 - u.x, 1e-12);
    let c = 1.0 / sqrt(1.0 + tan2);
    let s = sqrt(max(1.0 - c * c, 0.0));
    let ph = circle(u.y);
    return vec3<f32>(s * ph.x, s * ph.y, c);
}

fn ggx_d(c: f32, alpha: f32) -> f32 {
    if c <= 0.0 {
        return 0.0;
    }
    let a2 = alpha * alpha;
    let c2 = c * c;
    let d = max(1.0 - c2, 0.0) + c2 * a2;
    return a2 / (PI * d * d);
}

fn concentric_disk(u: vec2<f32>) -> vec2<f32> {
    let o = u * 2.0 - vec2<f32>(1.0);
    if o.x == 0.0 && o.y == 0.0 {
        return vec2<f32>(0.0);
    }
    var r: f32;
    var turns: f32;
    if abs(o.x) > abs(o.y) {
        r = o.x;
        turns = 0.125 * (o.y / o.x);
    } else {
        r = o.y;
        turns = 0.25 - 0.125 * (o.x / o.y);
    }
    return circle(turns) * r;
}

// ---- materials (material/brdf.rs, material/dielectric) ---------------------------------

fn reflect_about(wo: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    return n * (2.0 * dot(n, wo)) - wo;
}

fn pow_pos(x: f32, s: f32) -> f32 {
    return select(0.0, pow(x, s), x > 0.0);
}

fn g1(n: vec3<f32>, v: vec3<f32>, alpha: f32) -> f32 {
    let c = dot(n, v);
    if c <= 0.0 {
        return 0.0;
    }
    let tan2 = max(1.0 - c * c, 0.0) / (c * c);
    return 2.0 / (1.0 + sqrt(1.0 + alpha * alpha * tan2));
}

fn brdf_eval(m: Material, n: vec3<f32>, wo: vec3<f32>, wi: vec3<f32>) -> vec3<f32> {
    let cos_i = dot(n, wi);
    let cos_o = dot(n, wo);
    if cos_i <= 0.0 || cos_o <= 0.0 {
        return vec3<f32>(0.0);
    }
    let diffuse = m.diffuse * INV_PI;
    if all(m.specular == vec3<f32>(0.0)) {
        return diffuse;
    }
    if m.kind == MAT_PHONG {
        let rw = max(dot(reflect_about(wo, n), wi), 0.0);
        let s = m.shininess;
        return diffuse + m.specular * ((s + 2.0) / (2.0 * PI) * pow_pos(rw, s));
    }
    let h = normalize(wi + wo);
    let d = ggx_d(dot(n, h), m.alpha);
    let g = g1(n, wi, m.alpha) * g1(n, wo, m.alpha);
    let f = m.specular + (vec3<f32>(1.0) - m.specular) * pow(max(1.0 - dot(wi, h), 0.0), 5.0);
    return diffuse + f * (g * d / (4.0 * cos_i * cos_o));
}

fn brdf_pdf(m: Material, n: vec3<f32>, wo: vec3<f32>, wi: vec3<f32>) -> f32 {
    let cos_i = dot(n, wi);
    if cos_i <= 0.0 {
        return 0.0;
    }
    let t = m.specular_probability;
    let diffuse = cos_i * INV_PI;
    if t == 0.0 {
        return diffuse;
    }
    var spec = 0.0;
    if m.kind == MAT_PHONG {
        let s = m.shininess;
        spec = (s + 1.0) / (2.0 * PI) * pow_pos(max(dot(reflect_about(wo, n), wi), 0.0), s);
    } else {
        let h = normalize(wi + wo);
        let hw = dot(h, wi);
        if hw > 0.0 {
            spec = ggx_d(dot(n, h), m.alpha) * dot(n, h) / (4.0 * hw);
        }
    }
    return (1.0 - t) * diffuse + t * spec;
}

fn brdf_sample(m: Material, n: vec3<f32>, wo: vec3<f32>, u: f32, v: vec2<f32>) -> vec3<f32> {
    if u >= m.specular_probability {
        return to_world(n, cosine_hemisphere(v));
    }
    if m.kind == MAT_PHONG {
        return to_world(reflect_about(wo, n), phong_lobe(v, m.shininess));
    }
    let h = to_world(n, ggx_normal(v, m.alpha));
    return reflect_about(wo, h);
}

fn fresnel_dielectric(cos_in: f32, eta_in: f32) -> f32 {
    var c = clamp(cos_in, -1.0, 1.0);
    var eta = eta_in;
    if c < 0.0 {
        eta = 1.0 / eta;
        c = -c;
    }
    let sin2_t = (1.0 - c * c) / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = sqrt(max(1.0 - sin2_t, 0.0));
    let rpa = (eta * c - cos_t) / (eta * c + cos_t);
    let rpe = (c - eta * cos_t) / (c + eta * cos_t);
    return (rpa * rpa + rpe * rpe) / 2.0;
}

// ---- the path tracer ----------------------------------------------------------------------

fn direction_pdf(m: Material, n: vec3<f32>, wo: vec3<f32>, wi: vec3<f32>) -> f32 {
    switch params.sampling {
        case SAMPLE_HEMISPHERE: {
            return select(0.0, 0.5 * INV_PI, dot(n, wi) > 0.0);
        }
        case SAMPLE_COSINE: {
            return max(dot(n, wi), 0.0) * INV_PI;
        }
        default: {
            return brdf_pdf(m, n, wo, wi);
        }
    }
}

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

fn choice_probability(i: u32) -> f32 {
    let lo = select(0.0, emitter_cdf[max(i, 1u) - 1u], i > 0u);
    return emitter_cdf[i] - lo;
}

// The first emitter whose cumulative power exceeds u (Scene::pick_emitter_by_power).
fn pick_emitter(u: f32) -> u32 {
    var lo = 0u;
    var hi = params.emitter_count;
    while lo < hi {
        let mid = (lo + hi) / 2u;
        if emitter_cdf[mid] <= u {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    return min(lo, params.emitter_count - 1u);
}

// Solid-angle density at p of choosing the point q (normal n) of emitter e by area.
fn area_pdf(e: Emitter, p: vec3<f32>, q: vec3<f32>, n: vec3<f32>) -> f32 {
    let to = q - p;
    let d2 = dot(to, to);
    let c = -dot(to, n);
    if c > 0.0 && d2 > 0.0 {
        return d2 * sqrt(d2) / (c * e.area);
    }
    return 0.0;
}

fn emitter_point(e: Emitter, u: vec2<f32>) -> vec3<f32> {
    if e.kind == EMITTER_PARALLELOGRAM {
        return e.p0 + e.p1 * u.x + e.p2 * u.y;
    }
    let s = sqrt(u.x);
    return e.p0 * (1.0 - s) + e.p1 * (s * (1.0 - u.y)) + e.p2 * (s * u.y);
}

// The shading normal at a hit on the surface's own side of `ng_own` (Scene::surface): a
// triangle's interpolated vertex normal, turned to the geometric side, else `ng_own`.
fn shading_normal(hit: Hit, ng_own: vec3<f32>) -> vec3<f32> {
    let p = prims[hit.prim];
    if p.kind != PRIM_TRIANGLE || p.normals == NONE {
        return ng_own;
    }
    let n = vertex_normals[p.normals].xyz * (1.0 - hit.u - hit.v)
        + vertex_normals[p.normals + 1u].xyz * hit.u + vertex_normals[p.normals + 2u].xyz * hit.v;
    let len = length(n);
    if !(len > 0.0) || len > 3.4e38 {
        return ng_own;
    }
    let ns = n / len;
    return select(ns, -ns, dot(ns, ng_own) < 0.0);
}

// A light sample of next event estimation: the direction, the radiance arriving (a delta
// light's irradiance), the density with the choice's probability (a delta light's
// probability alone; 0: no sample), and where its shadow ray ends.
struct LightSample {
    wi: vec3<f32>,
    radiance: vec3<f32>,
    pdf: f32,
    delta: bool,
    end_point: vec3<f32>,
    at_infinity: bool,
}

fn no_light() -> LightSample {
    return LightSample(vec3<f32>(0.0), vec3<f32>(0.0), 0.0, false, vec3<f32>(0.0), false);
}

// The probability that next event estimation samples an emitter (LightSplit::emitters).
fn emitter_share() -> f32 {
    return 1.0 - params.split_not_emitters;
}

// The punctual light whose cumulative probability first exceeds u (Scene::pick_punctual).
fn pick_punctual(u: f32) -> u32 {
    var lo = 0u;
    var hi = params.punctual_count;
    while lo < hi {
        let mid = (lo + hi) / 2u;
        if punctual[mid].cdf <= u {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    return min(lo, params.punctual_count - 1u);
}

// SpotFalloff::at: t^2 (glTF) or smoothstep (pbrt) between the cones; a hard edge where they
// coincide.
fn spot_falloff(kind: u32, cos_theta: f32, cos_inner: f32, cos_outer: f32) -> f32 {
    if !(cos_inner > cos_outer) {
        return select(0.0, 1.0, cos_theta >= cos_outer);
    }
    let t = clamp((cos_theta - cos_outer) / (cos_inner - cos_outer), 0.0, 1.0);
    if kind == PUNCTUAL_SPOT_GLTF {
        return t * t;
    }
    return t * t * (3.0 - 2.0 * t);
}

// The light punctual light k sends to x (Light::incident), of probability `p` to be chosen.
fn punctual_sample(k: u32, x: vec3<f32>, p: f32) -> LightSample {
    let l = punctual[k];
    if l.kind == PUNCTUAL_DIRECTIONAL {
        return LightSample(l.direction, l.color, p, true, vec3<f32>(0.0), true);
    }
    let to = l.position - x;
    let d = length(to);
    if !(d > 0.0) {
        return no_light();
    }
    let wi = to / d;
    var light: vec3<f32>;
    if l.kind == PUNCTUAL_POINT {
        let a = l.attenuation;
        light = l.color / (a.x + a.y * d + a.z * d * d);
    } else {
        let falloff = spot_falloff(l.kind, -dot(wi, l.direction), l.cos_inner, l.cos_outer);
        if !(falloff > 0.0) {
            return no_light();
        }
        light = l.color * (falloff / (d * d));
    }
    return LightSample(wi, light, p, true, l.position, false);
}

// One light for next event estimation at x (one_light_candidate): the kind by the scene's
// split, then a punctual light by power, or an emitter by power and a point on it by area.
fn sample_light(x: vec3<f32>, r: ptr<function, Rng>) -> LightSample {
    let u = next_f32(r);
    let env = params.split_environment;
    let before = params.split_not_emitters;
    var v = u;
    if before > 0.0 {
        if u < before {
            // Below `env` lies the environment, which the GPU does not have (refused).
            let share = before - env;
            let w = min((u - env) / share, ONE_MINUS_EPSILON);
            let k = pick_punctual(w);
            let lo = select(0.0, punctual[max(k, 1u) - 1u].cdf, k > 0u);
            return punctual_sample(k, x, (punctual[k].cdf - lo) * share);
        }
        v = min((u - before) / (1.0 - before), ONE_MINUS_EPSILON);
    }
    if params.emitter_count == 0u {
        return no_light();
    }
    let i = pick_emitter(v);
    let e = emitters[i];
    let q = emitter_point(e, next_2d(r));
    let pdf = area_pdf(e, x, q, e.normal) * choice_probability(i) * emitter_share();
    let to = q - x;
    let d2 = dot(to, to);
    if !(pdf > 0.0) || !(d2 > 0.0) {
        return no_light();
    }
    return LightSample(to * (1.0 / sqrt(d2)), e.radiance, pdf, false, q, false);
}

struct Path {
    l: vec3<f32>,
    beta: vec3<f32>,
    o: vec3<f32>,
    d: vec3<f32>,
    prev_pdf: f32,
    prev_delta: bool,
    eta_scale: f32,
    vertex: u32,
}

// Russian roulette on the bounce leaving the current vertex (PathIntegrator::survives_roulette).
fn survives_roulette(path: ptr<function, Path>, r: ptr<function, Rng>) -> bool {
    if params.roulette_from == NONE || (*path).vertex < params.roulette_from {
        return true;
    }
    let b = (*path).beta * (*path).eta_scale;
    let p = min(max(max(b.x, b.y), b.z), 1.0);
    if !(next_f32(r) < p) {
        return false;
    }
    (*path).beta *= 1.0 / p;
    return true;
}

fn goes_on(path: ptr<function, Path>, r: ptr<function, Rng>, delta: bool) -> bool {
    var limit = params.max_bounces;
    if params.nee == NEE_ON && !delta {
        limit = max(limit, 1u) - 1u;
    }
    return (*path).vertex <= limit && survives_roulette(path, r);
}

// Takes the ray toward `wi` after the throughput was updated; false when the path ends.
fn advance(path: ptr<function, Path>, p: vec3<f32>, ng: vec3<f32>, wi: vec3<f32>, pdf: f32,
    delta: bool) -> bool {
    let b = (*path).beta;
    if all(b == vec3<f32>(0.0)) || any(b != b) || any(abs(b) > vec3<f32>(3.4e38)) {
        return false;
    }
    (*path).prev_pdf = pdf;
    (*path).prev_delta = delta;
    (*path).o = offset_origin(p, ng, wi);
    (*path).d = wi;
    (*path).vertex += 1u;
    return true;
}

fn radiance(o: vec3<f32>, d: vec3<f32>, r: ptr<function, Rng>) -> vec3<f32> {
    var path = Path(vec3<f32>(0.0), vec3<f32>(1.0), o, d, 0.0, false, 1.0, 1u);
    loop {
        let ray_o = path.o;
        let ray_d = path.d;
        let hit = closest_hit(ray_o, ray_d, 0.0, 3.4e38);
        if hit.prim == NONE {
            break;
        }
        let prim = prims[hit.prim];
        let x = ray_o + hit.t * ray_d;
        let ng_own = geometric_normal(hit.prim, x);
        if prim.emitter != NONE {
            let e = emitters[prim.emitter];
            if dot(-ray_d, e.normal) > 0.0 {
                var weight = 1.0;
                if path.vertex > 1u && !path.prev_delta {
                    if params.nee == NEE_ON {
                        weight = 0.0;
                    } else if params.nee == NEE_MIS {
                        let light_pdf = area_pdf(e, ray_o, x, ng_own)
                            * choice_probability(prim.emitter) * emitter_share();
                        weight = power_heuristic(path.prev_pdf, light_pdf);
                    }
                }
                path.l += path.beta * e.radiance * weight;
            }
        }
        let m = materials[prim.material];
        let wo = -normalize(ray_d);
        let front = !(dot(ng_own, wo) < 0.0);
        let ng = select(-ng_own, ng_own, front);
        let ns_own = shading_normal(hit, ng_own);
        if m.kind == MAT_DIELECTRIC {
            // A smooth dielectric: a delta vertex, no light sampling.
            if !goes_on(&path, r, true) {
                break;
            }
            let u = next_2d(r);
            let uc = next_f32(r);
            // The outward shading normal: the dielectric's inside is behind it.
            let n_out = ns_own;
            let f = fresnel_dielectric(dot(n_out, wo), m.ior);
            var wi: vec3<f32>;
            var weight: vec3<f32>;
            var pdf: f32;
            var transmitted: bool;
            var eta = 1.0;
            if uc < f {
                wi = n_out * (2.0 * dot(n_out, wo)) - wo;
                weight = vec3<f32>(1.0);
                pdf = f;
                transmitted = false;
            } else {
                // Snell's law (dielectric::refract).
                var c = dot(n_out, wo);
                var et = m.ior;
                var nn = n_out;
                if c < 0.0 {
                    et = 1.0 / et;
                    c = -c;
                    nn = -nn;
                }
                let sin2_t = max(1.0 - c * c, 0.0) / (et * et);
                if sin2_t >= 1.0 {
                    break;
                }
                let cos_t = sqrt(1.0 - sin2_t);
                wi = -wo / et + nn * (c / et - cos_t);
                weight = m.transmission / (et * et);
                pdf = 1.0 - f;
                transmitted = true;
                eta = et;
            }
            if (dot(wi, ng) > 0.0) == transmitted || !(pdf > 0.0) {
                break;
            }
            path.beta *= weight;
            path.eta_scale *= eta * eta;
            if !advance(&path, x, ng, wi, pdf, true) {
                break;
            }
            continue;
        }
        if all(m.diffuse == vec3<f32>(0.0)) && all(m.specular == vec3<f32>(0.0)) {
            break;
        }
        let n = select(-ns_own, ns_own, front);
        if path.vertex <= params.max_bounces && params.nee != NEE_OFF {
            let s = sample_light(x, r);
            if s.pdf > 0.0 && !(dot(s.wi, ng) <= 0.0) {
                var w = 1.0;
                if params.nee == NEE_MIS && !s.delta {
                    w = power_heuristic(s.pdf, direction_pdf(m, n, wo, s.wi));
                }
                let contribution = path.beta * brdf_eval(m, n, wo, s.wi) * s.radiance
                    * (max(dot(n, s.wi), 0.0) / s.pdf * w);
                let so = offset_origin(x, ng, s.wi);
                var blocked: bool;
                if s.at_infinity {
                    blocked = occluded(so, s.wi, 0.0, 3.4e38);
                } else {
                    blocked = occluded(so, s.end_point - so, 0.0, SHADOW_T_MAX);
                }
                if !blocked {
                    path.l += contribution;
                }
            }
        }
        if !goes_on(&path, r, false) {
            break;
        }
        let u = next_2d(r);
        var wi: vec3<f32>;
        switch params.sampling {
            case SAMPLE_HEMISPHERE: {
                wi = to_world(n, uniform_hemisphere(u));
            }
            case SAMPLE_COSINE: {
                wi = to_world(n, cosine_hemisphere(u));
            }
            default: {
                wi = brdf_sample(m, n, wo, next_f32(r), u);
            }
        }
        let pdf = direction_pdf(m, n, wo, wi);
        let c = dot(n, wi);
        if !(pdf > 0.0) || c <= 0.0 || dot(wi, ng) <= 0.0 {
            break;
        }
        path.beta *= brdf_eval(m, n, wo, wi) * (c / pdf);
        if !advance(&path, x, ng, wi, pdf, false) {
            break;
        }
    }
    return path.l;
}

const FILTER_BOX: u32 = 0u;
const FILTER_TENT: u32 = 1u;
const FILTER_GAUSSIAN: u32 = 2u;
const FILTER_BINS: u32 = 128u;

// PixelFilter::eval_1d of the tabulated filters (Gaussian, Mitchell).
fn filter_eval(x_in: f32) -> f32 {
    let x = abs(x_in);
    let r = params.filter_radius;
    if params.filter_kind == FILTER_GAUSSIAN {
        let s2 = 2.0 * params.filter_sigma * params.filter_sigma;
        if x > r {
            return 0.0;
        }
        return max(exp(-x * x / s2) - exp(-r * r / s2), 0.0);
    }
    let b = params.filter_b;
    let c = params.filter_c;
    let t = 2.0 * x / r;
    if t < 1.0 {
        return ((12.0 - 9.0 * b - 6.0 * c) * t * t * t + (-18.0 + 12.0 * b + 6.0 * c) * t * t
            + (6.0 - 2.0 * b)) / 6.0;
    }
    if t < 2.0 {
        return ((-b - 6.0 * c) * t * t * t + (6.0 * b + 30.0 * c) * t * t
            + (-12.0 * b - 48.0 * c) * t + (8.0 * b + 24.0 * c)) / 6.0;
    }
    return 0.0;
}

fn filter_cdf_at(i: u32) -> f32 {
    return params.filter_cdf[i / 4u][i % 4u];
}

// One axis of a tabulated filter's sample (FilterSampler::sample_tabulated): the offset and
// the weight f / (pdf * integral), from the CPU's table.
fn filter_tabulated(u: f32) -> vec2<f32> {
    let r = params.filter_radius;
    var lo_i = 0u;
    var hi_i = FILTER_BINS;
    while lo_i < hi_i {
        let mid = (lo_i + hi_i) / 2u;
        if filter_cdf_at(mid) <= u {
            lo_i = mid + 1u;
        } else {
            hi_i = mid;
        }
    }
    let bin = min(lo_i, FILTER_BINS - 1u);
    let lo = select(0.0, filter_cdf_at(max(bin, 1u) - 1u), bin > 0u);
    let mass = filter_cdf_at(bin) - lo;
    let within = select(0.5, (u - lo) / mass, mass > 0.0);
    let width = 2.0 * r / f32(FILTER_BINS);
    let x = -r + (f32(bin) + clamp(within, 0.0, 1.0)) * width;
    let pdf = mass / width;
    if pdf <= 0.0 {
        return vec2<f32>(x, 0.0);
    }
    return vec2<f32>(x, filter_eval(x) / (pdf * params.filter_integral));
}

// Offset (xy) and weight (z) of the pixel filter for u in [0, 1)^2 (FilterSampler::sample).
fn filter_sample(u: vec2<f32>) -> vec3<f32> {
    let r = params.filter_radius;
    if params.filter_kind == FILTER_BOX {
        return vec3<f32>((2.0 * u - vec2<f32>(1.0)) * r, 1.0);
    }
    if params.filter_kind == FILTER_TENT {
        let lo = sqrt(2.0 * u) - vec2<f32>(1.0);
        let hi = vec2<f32>(1.0) - sqrt(vec2<f32>(2.0) - 2.0 * u);
        return vec3<f32>(select(hi, lo, u < vec2<f32>(0.5)) * r, 1.0);
    }
    let x = filter_tabulated(u.x);
    let y = filter_tabulated(u.y);
    return vec3<f32>(x.x, y.x, x.y * y.y);
}

fn camera_ray(x: f32, y: f32, lens: vec2<f32>) -> array<vec3<f32>, 2> {
    let centre = normalize(params.c0 + params.cx * x + params.cy * y);
    if params.has_lens == 0u {
        let origin = params.eye + params.origin_dx * x + params.origin_dy * y;
        return array<vec3<f32>, 2>(origin, centre);
    }
    let focus = params.eye + centre * (params.focus_distance / dot(centre, params.view));
    let dl = concentric_disk(lens) * params.lens_radius;
    let origin = params.eye + params.lens_u * dl.x + params.lens_v * dl.y;
    return array<vec3<f32>, 2>(origin, normalize(focus - origin));
}

@compute @workgroup_size(8, 8)
fn render(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= params.width || id.y >= params.height {
        return;
    }
    let pixel = id.y * params.width + id.x;
    var sum = vec3<f32>(0.0);
    for (var k = 0u; k < params.sample_count; k += 1u) {
        var r = rng_start(pixel, params.sample_start + k);
        let u = next_2d(&r);
        var offset = vec3<f32>(0.0, 0.0, 1.0);
        if params.spp > 1u {
            offset = filter_sample(u);
        }
        var lens = vec2<f32>(0.5);
        if params.has_lens != 0u {
            lens = next_2d(&r);
        }
        let ray = camera_ray(f32(id.x) + 0.5 + offset.x, f32(id.y) + 0.5 + offset.y, lens);
        sum += radiance(ray[0], ray[1], &r) * offset.z;
    }
    accum[pixel] += vec4<f32>(sum, 0.0);
}
