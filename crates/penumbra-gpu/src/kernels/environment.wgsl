// The environment light (light/envmap.rs): a constant colour or an equirectangular image,
// Mitsuba 3's orientation, bilinear lookup and pbrt-v3's piecewise-constant sampling from the
// CPU's own tables (binding 5, laid out as GpuParams's env_*_at say).

const ENV_NONE: u32 = 0u;
const ENV_CONSTANT: u32 = 1u;
const MIN_SIN_THETA: f32 = 1e-6;

fn env_texel(row: u32, col: u32) -> vec3<f32> {
    let k = 3u * (row * params.env_width + col);
    return vec3<f32>(environment[k], environment[k + 1u], environment[k + 2u]);
}

// LatLong::lookup: bilinear, periodic in u, clamped in v.
fn env_lookup(uv: vec2<f32>) -> vec3<f32> {
    let w = params.env_width;
    let h = params.env_height;
    let c = max(uv.x * f32(w) + 0.5, 0.0);
    let i = min(u32(c), w);
    let s = c - f32(i);
    let c0 = (i + w - 1u) % w;
    let c1 = i % w;
    let r = clamp(uv.y, 0.0, 1.0) * f32(h - 1u);
    let j = min(u32(r), h - 2u);
    let t = r - f32(j);
    let top = env_texel(j, c0) * (1.0 - s) + env_texel(j, c1) * s;
    let bottom = env_texel(j + 1u, c0) * (1.0 - s) + env_texel(j + 1u, c1) * s;
    return top * (1.0 - t) + bottom * t;
}

// World direction in the map's frame (the inverse rotation about +Y), and back.
fn env_to_map(d: vec3<f32>) -> vec3<f32> {
    let c = params.env_rotation.x;
    let s = params.env_rotation.y;
    return vec3<f32>(c * d.x - s * d.z, d.y, s * d.x + c * d.z);
}

fn env_to_world(d: vec3<f32>) -> vec3<f32> {
    let c = params.env_rotation.x;
    let s = params.env_rotation.y;
    return vec3<f32>(c * d.x + s * d.z, d.y, c * d.z - s * d.x);
}

// direction_to_uv: (u, v) of map direction d, and sin(theta).
fn env_direction_to_uv(d: vec3<f32>) -> vec3<f32> {
    let rho = sqrt(d.x * d.x + d.z * d.z);
    let len = sqrt(rho * rho + d.y * d.y);
    var u = atan2(d.x, -d.z) / TAU;
    if u < 0.0 {
        u += 1.0;
    }
    let v = atan2(rho, d.y) / PI;
    let sin_theta = select(0.0, rho / len, len > 0.0);
    return vec3<f32>(min(u, ONE_MINUS_EPSILON), min(v, 1.0), sin_theta);
}

// uv_to_direction: the unit map direction of image point uv (xyz) and its sin(theta) (w).
fn env_uv_to_direction(uv: vec2<f32>) -> vec4<f32> {
    let sin_theta = max(sin(PI * uv.y), 0.0);
    let a = TAU * uv.x;
    return vec4<f32>(sin(a) * sin_theta, cos(PI * uv.y), -cos(a) * sin_theta, sin_theta);
}

// Radiance arriving from world direction `dir`.
fn env_radiance(dir: vec3<f32>) -> vec3<f32> {
    if params.env_kind == ENV_CONSTANT {
        return params.env_constant;
    }
    return env_lookup(env_direction_to_uv(env_to_map(dir)).xy);
}

// A draw from `n` segments (values at `func_at`, n + 1 cumulative entries at `cdf_at`, of
// integral `integral`): the point (x), its density (y) and the segment (z), as
// distribution.rs's sample_segments.
fn env_segments(func_at: u32, cdf_at: u32, n: u32, integral: f32, u_in: f32) -> vec3<f32> {
    let u = select(0.0, min(u_in, ONE_MINUS_EPSILON), u_in > 0.0);
    // The number of cdf entries at or below u (at least one: the first is 0).
    var lo = 0u;
    var hi = n + 1u;
    while lo < hi {
        let mid = (lo + hi) / 2u;
        if environment[cdf_at + mid] <= u {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    let i = min(max(lo, 1u) - 1u, n - 1u);
    let c0 = environment[cdf_at + i];
    let width = environment[cdf_at + i + 1u] - c0;
    let within = select(0.0, min((u - c0) / width, ONE_MINUS_EPSILON), width > 0.0);
    let x = min((f32(i) + within) / f32(n), ONE_MINUS_EPSILON);
    let pdf = select(1.0, environment[func_at + i] / integral, integral > 0.0);
    return vec3<f32>(x, pdf, f32(i));
}

// The density of segment `segment_of(x)` of `n` (distribution.rs's segment_pdf).
fn env_segment_pdf(func_at: u32, n: u32, integral: f32, x: f32) -> f32 {
    let i = min(u32(max(x * f32(n), 0.0)), n - 1u);
    return select(1.0, environment[func_at + i] / integral, integral > 0.0);
}

// A direction toward the environment drawn with u (EnvironmentLight::sample): uniform over
// the sphere for a constant light, else by the image's tables; pdf 0 where it fell on a pole.
fn env_sample(u: vec2<f32>) -> LightSample {
    if params.env_kind == ENV_CONSTANT {
        let z = 1.0 - 2.0 * u.x;
        let r = sqrt(max(1.0 - z * z, 0.0));
        let c = circle(u.y);
        let wi = vec3<f32>(r * c.x, r * c.y, z);
        return LightSample(wi, params.env_constant, 0.25 * INV_PI, false, vec3<f32>(0.0), true);
    }
    let w = params.env_width;
    let rows = params.env_height - 1u;
    let mv = env_segments(params.env_marginal_func_at, params.env_marginal_cdf_at, rows,
        params.env_integral, u.y);
    let j = u32(mv.z);
    let row_integral = environment[params.env_marginal_func_at + j];
    let mu = env_segments(params.env_func_at + j * w, params.env_cdf_at + j * (w + 1u), w,
        row_integral, u.x);
    let pdf_uv = mu.y * mv.y;
    let x = mu.x + 0.5 / f32(w);
    let uv = vec2<f32>(select(x, x - 1.0, x >= 1.0), mv.x);
    let d = env_uv_to_direction(uv);
    if d.w < MIN_SIN_THETA || pdf_uv == 0.0 {
        return no_light();
    }
    return LightSample(env_to_world(d.xyz), env_lookup(uv), pdf_uv / (2.0 * PI * PI * d.w),
        false, vec3<f32>(0.0), true);
}

// The density of env_sample for world direction `dir`, per unit solid angle.
fn env_pdf(dir: vec3<f32>) -> f32 {
    if params.env_kind == ENV_CONSTANT {
        return 0.25 * INV_PI;
    }
    let m = env_direction_to_uv(env_to_map(dir));
    if m.z < MIN_SIN_THETA {
        return 0.0;
    }
    let w = params.env_width;
    let rows = params.env_height - 1u;
    let x = m.x - 0.5 / f32(w);
    let cell = vec2<f32>(select(x, x + 1.0, x < 0.0), m.y);
    let j = min(u32(max(cell.y * f32(rows), 0.0)), rows - 1u);
    let row_integral = environment[params.env_marginal_func_at + j];
    let p_u = env_segment_pdf(params.env_func_at + j * w, w, row_integral, cell.x);
    let p_v = env_segment_pdf(params.env_marginal_func_at, rows, params.env_integral, cell.y);
    return p_u * p_v / (2.0 * PI * PI * m.z);
}

// The environment along `d` of a ray that hit nothing (Scene::environment_seen): a camera ray
// sees it only under `envvisible on`.
fn env_seen(d: vec3<f32>, camera_ray: bool) -> vec3<f32> {
    if params.env_kind == ENV_NONE || (camera_ray && params.env_visible == 0u) {
        return vec3<f32>(0.0);
    }
    return env_radiance(d);
}
