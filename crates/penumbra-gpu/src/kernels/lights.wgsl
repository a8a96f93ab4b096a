// Next event estimation's light sample (integrator/lighting.rs one_light_candidate): the
// kind by the scene's LightSplit, then an emitter (a point by area) or a punctual light by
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
    let to = q - p;
    let d2 = dot(to, to);
    let facing = -dot(to, n);
    let c = select(facing, abs(facing), e.two_sided != 0u);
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
    let q = emitter_point(e, next_2d(r));
    let pdf = area_pdf(e, x, q, e.normal) * choice_probability(i) * emitter_share();
    let to = q - x;
    let d2 = dot(to, to);
    if !(pdf > 0.0) || !(d2 > 0.0) {
        return no_light();
    }
    return LightSample(to * (1.0 / sqrt(d2)), e.radiance, pdf, false, q, false);
}
