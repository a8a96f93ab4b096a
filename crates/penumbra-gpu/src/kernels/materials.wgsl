// The path kernel's materials: modified Phong, GGX with Smith shadowing and Schlick's
// Fresnel (material/brdf.rs), and the dielectric Fresnel term (material/dielectric).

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
