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
    pad_env0: u32,
    pad_env1: u32,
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
// The largest f32 below 1: a number stretched over a kind's share stays below 1.
const ONE_MINUS_EPSILON: f32 = 0.99999994;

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

// Whether nothing blocks light sample s from x (geometric normal ng): the shadow ray runs to
// the light's point, or to infinity for directional and environment light.
fn unoccluded(x: vec3<f32>, ng: vec3<f32>, s: LightSample) -> bool {
    let so = offset_origin(x, ng, s.wi);
    // One query (a driver may inline each): to the point, or to infinity.
    var d = s.end_point - so;
    var t_max = SHADOW_T_MAX;
    if s.at_infinity {
        d = s.wi;
        t_max = 3.4e38;
    }
    return !blocked(so, d, 0.0, t_max);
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
    // The ray cone about the path at its last vertex (width, spread; textures.wgsl).
    cone: vec2<f32>,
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

// The last vertex that may spawn a ray (PathIntegrator::spawn_limit; `delta`: along a delta
// lobe): under NEE on, light found by the ray leaving vertex k counts k + 1.
fn spawn_limit(delta: bool) -> u32 {
    if params.nee == NEE_ON && !delta {
        return max(params.max_bounces, 1u) - 1u;
    }
    return params.max_bounces;
}

fn goes_on(path: ptr<function, Path>, r: ptr<function, Rng>, delta: bool) -> bool {
    return (*path).vertex <= spawn_limit(delta) && survives_roulette(path, r);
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
    var path = Path(vec3<f32>(0.0), vec3<f32>(1.0), o, d, 0.0, false, 1.0, 1u, camera_cone());
    loop {
        let ray_o = path.o;
        let ray_d = path.d;
        let hit = closest_visible(ray_o, ray_d, 0.0, 3.4e38);
        if hit.prim == NONE {
            path.l += env_escape(path, ray_d);
            break;
        }
        let prim = prims[hit.prim];
        let x = ray_o + hit.t * ray_d;
        let ng_own = geometric_normal(hit.prim, x);
        path.cone = cone_advance(path.cone, hit.t * length(ray_d));
        if prim.emitter != NONE {
            let e = emitters[prim.emitter];
            if dot(-ray_d, ng_own) > 0.0 || e.two_sided != 0u {
                var weight = 1.0;
                if path.vertex > 1u && !path.prev_delta {
                    if params.nee == NEE_ON {
                        weight = 0.0;
                    } else if params.nee == NEE_MIS {
                        let light_pdf = emitter_pdf(e, ray_o, x, ng_own)
                            * choice_probability(prim.emitter) * emitter_share();
                        weight = power_heuristic(path.prev_pdf, light_pdf);
                    }
                }
                path.l += path.beta * emitter_radiance(e, x) * weight;
            }
        }
        let shaded = shade_surface(prim.material, hit, x, ray_d, ng_own, path.cone.x);
        let m = shaded.m;
        let wo = -normalize(ray_d);
        let front = !(dot(ng_own, wo) < 0.0);
        let ng = select(-ng_own, ng_own, front);
        let ns_own = shaded.ns;
        if m.kind == MAT_DIELECTRIC || m.kind == MAT_ROUGH_DIELECTRIC {
            // The outward shading normal: the dielectric's inside is behind it.
            let n_out = ns_own;
            let delta = m.kind == MAT_DIELECTRIC;
            if !delta && path.vertex <= params.max_bounces && params.nee != NEE_OFF {
                // Toward lights on both sides, where the shading and geometric normals agree
                // on the side (no leaks).
                let s = sample_light(x, r);
                if s.pdf > 0.0 && !(dot(s.wi, ng) == 0.0)
                    && (dot(n_out, s.wi) > 0.0) == (dot(ng_own, s.wi) > 0.0) {
                    var w = 1.0;
                    if params.nee == NEE_MIS && !s.delta {
                        w = power_heuristic(s.pdf, dielectric_pdf(m, n_out, wo, s.wi));
                    }
                    let contribution = path.beta * dielectric_eval(m, n_out, wo, s.wi)
                        * s.radiance * (abs(dot(n_out, s.wi)) / s.pdf * w);
                    if unoccluded(x, ng, s) {
                        path.l += contribution;
                    }
                }
            }
            if !goes_on(&path, r, delta) {
                break;
            }
            let u = next_2d(r);
            let b = dielectric_sample(m, n_out, wo, next_f32(r), u);
            // Reflections stay on the viewer's side of the geometry, refractions cross it.
            if !b.ok || (dot(b.wi, ng) > 0.0) == b.transmitted || !(b.pdf > 0.0) {
                break;
            }
            path.beta *= b.weight;
            path.eta_scale *= b.eta * b.eta;
            path.cone = cone_after(path.cone, hit.prim, b.delta && !b.transmitted, dot(n_out, wo));
            if !advance(&path, x, ng, b.wi, b.pdf, b.delta) {
                break;
            }
            continue;
        }
        if m.kind == MAT_PBR {
            // PathIntegrator::pbr_vertex, with the shading normal on the viewer's side.
            let n = select(-ns_own, ns_own, front);
            let transmits = m.transmission.x > 0.0;
            if !pbr_delta_only(m) && path.vertex <= params.max_bounces && params.nee != NEE_OFF {
                let s = sample_light(x, r);
                // Lights behind count where the surface transmits; normals agree on the side.
                let lit = select(!(dot(s.wi, ng) <= 0.0), !(dot(s.wi, ng) == 0.0), transmits);
                if s.pdf > 0.0 && lit && (dot(n, s.wi) > 0.0) == (dot(ng, s.wi) > 0.0) {
                    var w = 1.0;
                    if params.nee == NEE_MIS && !s.delta {
                        w = power_heuristic(s.pdf, pbr_pdf(m, n, wo, s.wi));
                    }
                    let contribution = path.beta * pbr_eval(m, n, wo, s.wi) * s.radiance
                        * (abs(dot(n, s.wi)) / s.pdf * w);
                    if unoccluded(x, ng, s) {
                        path.l += contribution;
                    }
                }
            }
            // Whether the lobe drawn is a delta decides the depth limit: draw it first.
            if path.vertex > spawn_limit(true) {
                break;
            }
            let u = next_2d(r);
            let b = pbr_sample(m, n, wo, next_f32(r), u);
            if !b.ok || path.vertex > spawn_limit(b.delta) || !survives_roulette(&path, r) {
                break;
            }
            // Reflections stay on the viewer's side of the geometry, transmissions cross it.
            if (dot(b.wi, ng) > 0.0) == (dot(n, b.wi) < 0.0) {
                break;
            }
            path.beta *= b.weight;
            path.cone = cone_after(path.cone, hit.prim, b.delta && !(dot(n, b.wi) < 0.0), dot(n, wo));
            if !advance(&path, x, ng, b.wi, b.pdf, b.delta) {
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
                if unoccluded(x, ng, s) {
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
        path.cone = cone_after(path.cone, hit.prim, false, 0.0);
        if !advance(&path, x, ng, wi, pdf, false) {
            break;
        }
    }
    return path.l;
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
