// Next event estimation's light sample (integrator/lighting.rs one_light_candidate): the
// kind by the scene's LightSplit, then an emitter (a point on it) or a punctual light by
// the CPU's power distributions; the environment's draw is in environment.wgsl.

fn choice_probability(i: u32) -> f32 {
    let lo = select(0.0, emitters[max(i, 1u) - 1u].cdf, i > 0u);
    return emitters[i].cdf - lo;
}

// The first emitter whose cumulative power exceeds u (Scene::pick_emitter_by_power).
fn pick_emitter(u: f32) -> u32 {
    var lo = 0u;
    var hi = params.emitter_count;
    while lo < hi {
        let mid = (lo + hi) / 2u;
        if emitters[mid].cdf <= u {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    return min(lo, params.emitter_count - 1u);
}

// Solid-angle density at p of choosing the point q (normal n) of emitter e by area; 0 where
// it faces away, unless it is two-sided.
fn area_pdf(e: Emitter, p: vec3<f32>, q: vec3<f32>, n: vec3<f32>) -> f32 {
    return solid_angle_pdf(e, p, q, n, 1.0 / e.area);
}

// The density per solid angle at p of a point q (normal n) of emitter e drawn with `density`
// per unit area; 0 where it faces away, unless it is two-sided.
fn solid_angle_pdf(e: Emitter, p: vec3<f32>, q: vec3<f32>, n: vec3<f32>, density: f32) -> f32 {
    let to = q - p;
    let d2 = dot(to, to);
    let facing = -dot(to, n);
    let c = select(facing, abs(facing), e.two_sided != 0u);
    if c > 0.0 && d2 > 0.0 {
        return d2 * sqrt(d2) * density / c;
    }
    return 0.0;
}

// A point chosen on emitter e to light x (Emitter::sample_from): planar emitters by area,
// spheres by direction within the cone they subtend (by area from inside); xyz the point,
// w its density per solid angle at x (0 where it faces away), with its normal.
struct EmitterPoint {
    point: vec3<f32>,
    normal: vec3<f32>,
    pdf: f32,
}

// For a sphere seen from x outside it: sin^2 and 1 - cos of the cone's half-angle; x 0 inside.
fn sphere_cone(e: Emitter, x: vec3<f32>) -> vec2<f32> {
    let to = e.p0 - x;
    let d2 = dot(to, to);
    let r2 = e.p1.x * e.p1.x;
    if d2 <= r2 * 1.0001 {
        return vec2<f32>(0.0);
    }
    let sin2 = r2 / d2;
    return vec2<f32>(sin2, sin2 / (1.0 + sqrt(1.0 - sin2)));
}

// Solid-angle density at p of choosing the point q (normal n) of shape emitter e by area.
fn shape_pdf(e: Emitter, p: vec3<f32>, q: vec3<f32>, n: vec3<f32>) -> f32 {
    return solid_angle_pdf(e, p, q, n, shape_area_density(prim_record(bitcast<u32>(e.p0.x)), n));
}

fn emitter_sample(e: Emitter, x: vec3<f32>, u: vec2<f32>) -> EmitterPoint {
    if e.kind == EMITTER_SHAPE {
        let s = shape_sample(prim_record(bitcast<u32>(e.p0.x)), u);
        return EmitterPoint(s[0], s[1], shape_pdf(e, x, s[0], s[1]));
    }
    if e.kind == EMITTER_PARALLELOGRAM {
        let q = e.p0 + e.p1 * u.x + e.p2 * u.y;
        return EmitterPoint(q, e.normal, area_pdf(e, x, q, e.normal));
    }
    if e.kind == EMITTER_TRIANGLE {
        let s = sqrt(u.x);
        let q = e.p0 * (1.0 - s) + e.p1 * (s * (1.0 - u.y)) + e.p2 * (s * u.y);
        return EmitterPoint(q, e.normal, area_pdf(e, x, q, e.normal));
    }
    let cone = sphere_cone(e, x);
    if cone.x == 0.0 {
        // From inside: a point uniform over the sphere.
        let z = 1.0 - 2.0 * u.x;
        let rr = sqrt(max(1.0 - z * z, 0.0));
        let c = circle(u.y);
        let n = vec3<f32>(rr * c.x, rr * c.y, z);
        let q = e.p0 + n * e.p1.x;
        return EmitterPoint(q, n, area_pdf(e, x, q, n));
    }
    // pbrt-v4's sphere sampling: a direction in the cone, then the point it meets, found by
    // geometry rather than by a ray (no misses at the rim).
    let sin2_max = cone.x;
    let one_minus_cos_max = cone.y;
    var cos_t = 1.0 - u.x * one_minus_cos_max;
    var sin2_t = 1.0 - cos_t * cos_t;
    if sin2_max < 0.000685 {
        sin2_t = sin2_max * u.x;
        cos_t = sqrt(1.0 - sin2_t);
    }
    let sin_max = sqrt(sin2_max);
    let cos_alpha = sin2_t / sin_max + cos_t * sqrt(max(1.0 - sin2_t / sin2_max, 0.0));
    let sin_alpha = sqrt(max(1.0 - cos_alpha * cos_alpha, 0.0));
    let phi = circle(u.y);
    let f = frame(normalize(e.p0 - x));
    let n = -(f[0] * (sin_alpha * phi.x) + f[1] * (sin_alpha * phi.y) + f[2] * cos_alpha);
    return EmitterPoint(e.p0 + n * e.p1.x, n, 1.0 / (TAU * one_minus_cos_max));
}

// The density of emitter_sample at x choosing the point q (normal n) (Emitter::pdf_from).
fn emitter_pdf(e: Emitter, x: vec3<f32>, q: vec3<f32>, n: vec3<f32>) -> f32 {
    if e.kind == EMITTER_SHAPE {
        return shape_pdf(e, x, q, n);
    }
    if e.kind == EMITTER_SPHERE {
        let cone = sphere_cone(e, x);
        if cone.x > 0.0 {
            return 1.0 / (TAU * cone.y);
        }
    }
    return area_pdf(e, x, q, n);
}

const PUNCTUAL_POINT: u32 = 0u;
const PUNCTUAL_SPOT_GLTF: u32 = 1u;
const PUNCTUAL_DIRECTIONAL: u32 = 3u;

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
        if u < env {
            var s = env_sample(next_2d(r));
            s.pdf *= env;
            return s;
        }
        if u < before {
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
    let p = emitter_sample(e, x, next_2d(r));
    let q = p.point;
    let pdf = p.pdf * choice_probability(i) * emitter_share();
    let to = q - x;
    let d2 = dot(to, to);
    if !(pdf > 0.0) || !(d2 > 0.0) {
        return no_light();
    }
    return LightSample(to * (1.0 / sqrt(d2)), emitter_radiance(e, q), pdf, false, q, false);
}
