// Dielectric interfaces as material/dielectric does them (pbrt-v4's DielectricBxDF): smooth
// ones as two delta lobes, rough ones as GGX microfacets with height-correlated Smith
// shadowing, sampled with visible normals; radiance divided by eta'^2 on refraction.

// A direction drawn from a dielectric (BsdfSample); `ok` false where the draw is lost.
struct BsdfSample {
    wi: vec3<f32>,
    weight: vec3<f32>,
    pdf: f32,
    delta: bool,
    transmitted: bool,
    eta: f32,
    ok: bool,
}

fn lost() -> BsdfSample {
    return BsdfSample(vec3<f32>(0.0), vec3<f32>(0.0), 0.0, false, false, 1.0, false);
}

// The frame around n (math::orthonormal_basis, Duff et al. 2017): tangent, bitangent, n.
fn frame(n: vec3<f32>) -> mat3x3<f32> {
    let sign = select(-1.0, 1.0, n.z >= 0.0);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    let t = vec3<f32>(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
    let bt = vec3<f32>(b, sign + n.y * n.y * a, -n.y);
    return mat3x3<f32>(t, bt, n);
}

fn to_local(f: mat3x3<f32>, v: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(dot(v, f[0]), dot(v, f[1]), dot(v, f[2]));
}

// Snell's law (dielectric::refract): the refracted direction (xyz) and eta' (w), w = 0 under
// total internal reflection.
fn refract(w: vec3<f32>, n_in: vec3<f32>, eta_in: f32) -> vec4<f32> {
    if eta_in == 1.0 {
        return vec4<f32>(-w, 1.0);
    }
    var c = dot(n_in, w);
    var eta = eta_in;
    var n = n_in;
    if c < 0.0 {
        eta = 1.0 / eta;
        c = -c;
        n = -n;
    }
    let sin2_t = max(1.0 - c * c, 0.0) / (eta * eta);
    if sin2_t >= 1.0 {
        return vec4<f32>(0.0);
    }
    let cos_t = sqrt(1.0 - sin2_t);
    return vec4<f32>(-w / eta + n * (c / eta - cos_t), eta);
}

// Smith's Lambda for GGX at local direction w.
fn lambda_local(w: vec3<f32>, alpha: f32) -> f32 {
    let c2 = w.z * w.z;
    if c2 == 0.0 {
        return 3.4e38;
    }
    let tan2 = max(1.0 - c2, 0.0) / c2;
    return (sqrt(1.0 + alpha * alpha * tan2) - 1.0) / 2.0;
}

fn g1_local(w: vec3<f32>, alpha: f32) -> f32 {
    return 1.0 / (1.0 + lambda_local(w, alpha));
}

fn g_correlated(wo: vec3<f32>, wi: vec3<f32>, alpha: f32) -> f32 {
    return 1.0 / (1.0 + lambda_local(wo, alpha) + lambda_local(wi, alpha));
}

fn d_visible(w: vec3<f32>, m: vec3<f32>, alpha: f32) -> f32 {
    return g1_local(w, alpha) / abs(w.z) * ggx_d(m.z, alpha) * abs(dot(w, m));
}

// A GGX normal distributed as d_visible from w (either hemisphere), after pbrt-v4.
fn sample_visible_normal(w: vec3<f32>, alpha: f32, u: vec2<f32>) -> vec3<f32> {
    var wh = normalize(vec3<f32>(alpha * w.x, alpha * w.y, w.z));
    if wh.z < 0.0 {
        wh = -wh;
    }
    var t1 = vec3<f32>(1.0, 0.0, 0.0);
    if wh.z < 0.99999 {
        t1 = normalize(vec3<f32>(-wh.y, wh.x, 0.0));
    }
    let t2 = cross(wh, t1);
    let r = sqrt(u.x);
    let c = circle(u.y);
    let px = r * c.x;
    let h = sqrt(max(1.0 - px * px, 0.0));
    let s = (1.0 + wh.z) / 2.0;
    let py = (1.0 - s) * h + s * (r * c.y);
    let pz = sqrt(max(1.0 - px * px - py * py, 0.0));
    let nh = t1 * px + t2 * py + wh * pz;
    return normalize(vec3<f32>(alpha * nh.x, alpha * nh.y, max(nh.z, 1e-6)));
}

// The half vector of a reflection or refraction pair (local), in xyz, eta' in w (1 for a
// reflection); w = 0 for degenerate pairs and back-facing microfacets.
fn generalized_half(wo: vec3<f32>, wi: vec3<f32>, eta: f32) -> vec4<f32> {
    if wo.z == 0.0 || wi.z == 0.0 {
        return vec4<f32>(0.0);
    }
    let reflect = wo.z * wi.z > 0.0;
    var etap = 1.0;
    if !reflect {
        etap = select(1.0 / eta, eta, wo.z > 0.0);
    }
    let h = wi * etap + wo;
    if dot(h, h) == 0.0 {
        return vec4<f32>(0.0);
    }
    var m = normalize(h);
    if m.z < 0.0 {
        m = -m;
    }
    if dot(m, wi) * wi.z < 0.0 || dot(m, wo) * wo.z < 0.0 {
        return vec4<f32>(0.0);
    }
    return vec4<f32>(m, etap);
}

// A rough dielectric's scattering function for outward normal n (Material::dielectric_eval).
fn dielectric_eval(m: Material, n: vec3<f32>, wo_w: vec3<f32>, wi_w: vec3<f32>) -> vec3<f32> {
    let f = frame(n);
    let wo = to_local(f, wo_w);
    let wi = to_local(f, wi_w);
    let hm = generalized_half(wo, wi, m.ior);
    if hm.w == 0.0 {
        return vec3<f32>(0.0);
    }
    let h = hm.xyz;
    let etap = hm.w;
    let fr = fresnel_dielectric(dot(wo, h), m.ior);
    let dg = ggx_d(h.z, m.alpha) * g_correlated(wo, wi, m.alpha);
    if wo.z * wi.z > 0.0 {
        return vec3<f32>(dg * fr / abs(4.0 * wi.z * wo.z));
    }
    let s = dot(wi, h) + dot(wo, h) / etap;
    let denom = s * s * wi.z * wo.z;
    return m.transmission * (dg * (1.0 - fr) * abs(dot(wi, h) * dot(wo, h) / denom) / (etap * etap));
}

// The density of dielectric_sample for a rough dielectric (Material::dielectric_pdf).
fn dielectric_pdf(m: Material, n: vec3<f32>, wo_w: vec3<f32>, wi_w: vec3<f32>) -> f32 {
    let f = frame(n);
    let wo = to_local(f, wo_w);
    let wi = to_local(f, wi_w);
    let hm = generalized_half(wo, wi, m.ior);
    if hm.w == 0.0 {
        return 0.0;
    }
    let h = hm.xyz;
    let r = fresnel_dielectric(dot(wo, h), m.ior);
    let visible = d_visible(wo, h, m.alpha);
    if wo.z * wi.z > 0.0 {
        return visible / (4.0 * abs(dot(wo, h))) * r;
    }
    let s = dot(wi, h) + dot(wo, h) / hm.w;
    return visible * abs(dot(wi, h)) / (s * s) * (1.0 - r);
}

// The direction light arrives from (Material::dielectric_sample): uc chooses reflection or
// refraction by the Fresnel term, u a rough dielectric's microfacet normal.
fn dielectric_sample(m: Material, n: vec3<f32>, wo_w: vec3<f32>, uc: f32, u: vec2<f32>)
    -> BsdfSample {
    if m.kind == MAT_DIELECTRIC {
        let r = fresnel_dielectric(dot(n, wo_w), m.ior);
        if uc < r {
            return BsdfSample(n * (2.0 * dot(n, wo_w)) - wo_w, vec3<f32>(1.0), r, true, false,
                1.0, true);
        }
        let t = refract(wo_w, n, m.ior);
        if t.w == 0.0 {
            return lost();
        }
        return BsdfSample(t.xyz, m.transmission / (t.w * t.w), 1.0 - r, true, true, t.w, true);
    }
    let f = frame(n);
    let wo = to_local(f, wo_w);
    if wo.z == 0.0 {
        return lost();
    }
    let h = sample_visible_normal(wo, m.alpha, u);
    let r = fresnel_dielectric(dot(wo, h), m.ior);
    let visible = d_visible(wo, h, m.alpha);
    if uc < r {
        let wi = h * (2.0 * dot(wo, h)) - wo;
        if wi.z * wo.z <= 0.0 {
            return lost();
        }
        // f |cos_i| / pdf = G / G1(wo).
        let weight = g_correlated(wo, wi, m.alpha) / g1_local(wo, m.alpha);
        return BsdfSample(f * wi, vec3<f32>(weight), visible / (4.0 * abs(dot(wo, h))) * r,
            false, false, 1.0, true);
    }
    let t = refract(wo, h, m.ior);
    if t.w == 0.0 {
        return lost();
    }
    let wi = t.xyz;
    let etap = t.w;
    if wi.z * wo.z >= 0.0 {
        return lost();
    }
    let s = dot(wi, h) + dot(wo, h) / etap;
    let pdf = visible * abs(dot(wi, h)) / (s * s) * (1.0 - r);
    if !(pdf > 0.0) {
        return lost();
    }
    let weight = m.transmission
        * (g_correlated(wo, wi, m.alpha) / g1_local(wo, m.alpha) / (etap * etap));
    return BsdfSample(f * wi, weight, pdf, false, true, etap, true);
}
