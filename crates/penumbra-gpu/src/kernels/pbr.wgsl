// glTF 2.0's metallic-roughness material with thin-walled transmission (material/pbr.rs, which
// gives the formulas): Schlick Fresnel, GGX with the height-correlated Smith term, the
// dielectric/metal mix linear in f0, the transmission lobe mirrored through the surface, lobes
// chosen by their energy at wo. The record's fields: diffuse = base colour, shininess =
// metallic, alpha = perceptual roughness, transmission.x = the transmission factor, ior.

const PBR_MIN_SPECULAR_WEIGHT: f32 = 1e-3;
// The dielectric's is_smooth limit on alpha (dielectric::SMOOTH_ALPHA).
const PBR_SMOOTH_ALPHA: f32 = 1e-3;

struct PbrLobes {
    alpha: f32,
    is_smooth: bool,
    f0_dielectric: f32,
    f0: vec3<f32>,
    diffuse: vec3<f32>,
    transmit: vec3<f32>,
}

// The probabilities of the specular (x), transmission (y) and diffuse (z) lobes.
fn pbr_lobes(m: Material) -> PbrLobes {
    let metallic = clamp(m.shininess, 0.0, 1.0);
    let transmission = clamp(m.transmission.x, 0.0, 1.0);
    let roughness = clamp(m.alpha, 0.0, 1.0);
    let base = max(m.diffuse, vec3<f32>(0.0));
    let alpha = roughness * roughness;
    let r = (m.ior - 1.0) / (m.ior + 1.0);
    let f0d = r * r;
    let dielectric = 1.0 - metallic;
    return PbrLobes(alpha, !(alpha >= PBR_SMOOTH_ALPHA), f0d,
        vec3<f32>(f0d * dielectric) + base * metallic, base * (dielectric * (1.0 - transmission)),
        base * (dielectric * transmission));
}

fn schlick_weight(c: f32) -> f32 {
    let m = clamp(1.0 - c, 0.0, 1.0);
    let m2 = m * m;
    return m2 * m2 * m;
}

fn pbr_fresnel(l: PbrLobes, c: f32) -> vec3<f32> {
    return l.f0 + (vec3<f32>(1.0) - l.f0) * schlick_weight(c);
}

fn pbr_fresnel_dielectric(l: PbrLobes, c: f32) -> f32 {
    return l.f0_dielectric + (1.0 - l.f0_dielectric) * schlick_weight(c);
}

fn pbr_choice(l: PbrLobes, cos_o: f32) -> vec3<f32> {
    let fd = 1.0 - pbr_fresnel_dielectric(l, cos_o);
    let f = pbr_fresnel(l, cos_o);
    let specular = max((f.x + f.y + f.z) / 3.0, PBR_MIN_SPECULAR_WEIGHT);
    let transmit = (l.transmit.x + l.transmit.y + l.transmit.z) / 3.0 * fd;
    let diffuse = (l.diffuse.x + l.diffuse.y + l.diffuse.z) / 3.0 * fd;
    let total = specular + transmit + diffuse;
    return vec3<f32>(specular / total, transmit / total, diffuse / total);
}

fn mirror_local(v: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(v.x, v.y, -v.z);
}

// The BSDF in the local frame (wo.z > 0), delta lobes left out.
fn pbr_eval_local(l: PbrLobes, wo: vec3<f32>, wi: vec3<f32>) -> vec3<f32> {
    if wi.z > 0.0 {
        let h = normalize(wo + wi);
        let cos_oh = dot(wo, h);
        let diffuse = l.diffuse * ((1.0 - pbr_fresnel_dielectric(l, cos_oh)) * INV_PI);
        if l.is_smooth {
            return diffuse;
        }
        let dv = ggx_d(h.z, l.alpha) * g_correlated(wo, wi, l.alpha) / (4.0 * wo.z * wi.z);
        return diffuse + pbr_fresnel(l, cos_oh) * dv;
    }
    if wi.z < 0.0 && !l.is_smooth && any(l.transmit != vec3<f32>(0.0)) {
        let wm = mirror_local(wi);
        let h = normalize(wo + wm);
        let dv = ggx_d(h.z, l.alpha) * g1_local(wo, l.alpha) * g1_local(wm, l.alpha)
            / (4.0 * wo.z * wm.z);
        return l.transmit * ((1.0 - pbr_fresnel_dielectric(l, dot(wo, h))) * dv);
    }
    return vec3<f32>(0.0);
}

fn visible_reflection_pdf(l: PbrLobes, wo: vec3<f32>, wi: vec3<f32>) -> f32 {
    let h = normalize(wo + wi);
    return g1_local(wo, l.alpha) * ggx_d(h.z, l.alpha) / (4.0 * wo.z);
}

fn pbr_pdf_local(l: PbrLobes, wo: vec3<f32>, wi: vec3<f32>, p: vec3<f32>) -> f32 {
    if wi.z > 0.0 {
        let diffuse = p.z * wi.z * INV_PI;
        if l.is_smooth {
            return diffuse;
        }
        return diffuse + p.x * visible_reflection_pdf(l, wo, wi);
    }
    if wi.z < 0.0 && !l.is_smooth && p.y > 0.0 {
        return p.y * visible_reflection_pdf(l, wo, mirror_local(wi));
    }
    return 0.0;
}

// PbrSurface::eval for n the shading normal on wo's side.
fn pbr_eval(m: Material, n: vec3<f32>, wo_w: vec3<f32>, wi_w: vec3<f32>) -> vec3<f32> {
    let f = frame(n);
    let wo = to_local(f, wo_w);
    if !(wo.z > 0.0) {
        return vec3<f32>(0.0);
    }
    return pbr_eval_local(pbr_lobes(m), wo, to_local(f, wi_w));
}

// PbrSurface::pdf.
fn pbr_pdf(m: Material, n: vec3<f32>, wo_w: vec3<f32>, wi_w: vec3<f32>) -> f32 {
    let f = frame(n);
    let wo = to_local(f, wo_w);
    if !(wo.z > 0.0) {
        return 0.0;
    }
    let l = pbr_lobes(m);
    return pbr_pdf_local(l, wo, to_local(f, wi_w), pbr_choice(l, wo.z));
}

// PbrSurface::sample: the lobe by u, the direction by v; `ok` false where lost.
fn pbr_sample(m: Material, n: vec3<f32>, wo_w: vec3<f32>, u: f32, v: vec2<f32>) -> BsdfSample {
    let f = frame(n);
    let wo = to_local(f, wo_w);
    if !(wo.z > 0.0) {
        return lost();
    }
    let l = pbr_lobes(m);
    let p = pbr_choice(l, wo.z);
    var wi: vec3<f32>;
    if u < p.x {
        if l.is_smooth {
            return BsdfSample(n * (2.0 * dot(wo_w, n)) - wo_w, pbr_fresnel(l, wo.z) / p.x, p.x,
                true, false, 1.0, true);
        }
        let h = sample_visible_normal(wo, l.alpha, v);
        wi = h * (2.0 * dot(wo, h)) - wo;
        if wi.z <= 0.0 {
            return lost();
        }
    } else if u < p.x + p.y {
        if l.is_smooth {
            let w = l.transmit * ((1.0 - pbr_fresnel_dielectric(l, wo.z)) / p.y);
            return BsdfSample(-wo_w, w, p.y, true, true, 1.0, true);
        }
        let h = sample_visible_normal(wo, l.alpha, v);
        let wr = h * (2.0 * dot(wo, h)) - wo;
        if wr.z <= 0.0 {
            return lost();
        }
        wi = mirror_local(wr);
    } else {
        wi = cosine_hemisphere(v);
    }
    let pdf = pbr_pdf_local(l, wo, wi, p);
    if !(pdf > 0.0) {
        return lost();
    }
    let weight = pbr_eval_local(l, wo, wi) * (abs(wi.z) / pdf);
    return BsdfSample(f * wi, weight, pdf, false, wi.z < 0.0, 1.0, true);
}

// PbrSurface::is_delta_only: is_smooth, and no diffuse lobe.
fn pbr_delta_only(m: Material) -> bool {
    let l = pbr_lobes(m);
    return l.is_smooth && all(l.diffuse == vec3<f32>(0.0));
}
