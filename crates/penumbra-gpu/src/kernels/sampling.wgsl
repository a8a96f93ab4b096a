// Random numbers keyed by (pixel, sample, dimension), the warps of sampling/warp.rs and
// the pixel filters' sampling (sampling/filter.rs), for the path kernel.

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

// ---- pixel filters (sampling/filter.rs) ---------------------------------------------------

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
