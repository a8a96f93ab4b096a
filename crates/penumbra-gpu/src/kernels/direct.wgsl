// `integrator direct`: the CPU's DirectIntegrator (crates/penumbra/src/integrator/direct.rs),
// the same estimator with other random numbers. Every area light gets `lightsamples` points
// (on a jittered square grid under `lightstratify on`), every punctual light one; smooth
// dielectrics are looked through (a Fresnel-chosen reflection or refraction, up to
// `maxdepth` times), rough ones lit from both sides; the environment by light and
// scattering samples combined by MIS.

// Whether a light toward wi lights the point (geometric normal ng toward the viewer): in front,
// or behind too (not grazing) with `both_sides` (on_lit_side).
fn on_lit_side(ng: vec3<f32>, wi: vec3<f32>, both_sides: bool) -> bool {
    return !(dot(wi, ng) <= 0.0 && !(both_sides && dot(wi, ng) < 0.0));
}

// Sample k's point of the unit square from the uniform numbers j (grid_point): in cell k of
// the side x side grid when stratified and `lightsamples` is a square, else j.
fn grid_point(k: u32, j: vec2<f32>) -> vec2<f32> {
    let n = params.light_samples;
    var side = u32(sqrt(f32(n)));
    // The integer square root, whatever f32 rounding gave.
    if side * side > n {
        side -= 1u;
    }
    if (side + 1u) * (side + 1u) <= n {
        side += 1u;
    }
    if params.light_stratify == 0u || side * side != n {
        return j;
    }
    let s = f32(side);
    return vec2<f32>((f32(k % side) + j.x) / s, (f32(k / side) + j.y) / s);
}

// What a light sample brings toward the viewer if unblocked (`value` in DirectIntegrator::lit),
// f cos / pdf; x < 0 where shading and geometric normals disagree on its side (none).
fn direct_value(m: Material, n: vec3<f32>, n_out: vec3<f32>, ng_own: vec3<f32>,
    wo: vec3<f32>, s: LightSample) -> vec4<f32> {
    if m.kind != MAT_ROUGH_DIELECTRIC {
        var f: vec3<f32>;
        if m.kind == MAT_PBR {
            f = pbr_eval(m, n, wo, s.wi);
        } else {
            f = brdf_eval(m, n, wo, s.wi);
        }
        return vec4<f32>(f * s.radiance * (max(dot(n, s.wi), 0.0) / s.pdf), 0.0);
    }
    if (dot(n_out, s.wi) > 0.0) != (dot(ng_own, s.wi) > 0.0) {
        return vec4<f32>(-1.0);
    }
    let f = dielectric_eval(m, n_out, wo, s.wi);
    return vec4<f32>(f * s.radiance * (abs(dot(n_out, s.wi)) / s.pdf), 0.0);
}

// Emitted and directly reflected (for rough dielectrics, also transmitted) light at the hit x
// (DirectIntegrator::lit), times beta; `ng`, `n` facing the viewer, `n_out` the outward
// shading normal.
fn direct_lit(m: Material, x: vec3<f32>, ng: vec3<f32>, ng_own: vec3<f32>, n: vec3<f32>,
    n_out: vec3<f32>, wo: vec3<f32>, beta: vec3<f32>, r: ptr<function, Rng>) -> vec3<f32> {
    let both_sides = m.kind == MAT_ROUGH_DIELECTRIC;
    var l = vec3<f32>(0.0);
    for (var i = 0u; i < params.emitter_count; i += 1u) {
        let e = emitters[i];
        var sum = vec3<f32>(0.0);
        for (var k = 0u; k < params.light_samples; k += 1u) {
            let p = emitter_sample(e, x, grid_point(k, next_2d(r)));
            let to = p.point - x;
            let d2 = dot(to, to);
            if !(p.pdf > 0.0) || d2 <= 0.0 {
                continue;
            }
            let wi = to * (1.0 / sqrt(d2));
            if !on_lit_side(ng, wi, both_sides) {
                continue;
            }
            let s = LightSample(wi, emitter_radiance(e, p.point), p.pdf, false, p.point, false);
            let v = direct_value(m, n, n_out, ng_own, wo, s);
            if v.w == 0.0 && unoccluded(x, ng, s) {
                sum += v.xyz;
            }
        }
        l += beta * (sum / f32(params.light_samples));
    }
    // One sample of each punctual light, which draws no number: its direction is exact.
    var sum = vec3<f32>(0.0);
    for (var k = 0u; k < params.punctual_count; k += 1u) {
        let s = punctual_sample(k, x, 1.0);
        if !(s.pdf > 0.0) || !on_lit_side(ng, s.wi, both_sides) {
            continue;
        }
        let v = direct_value(m, n, n_out, ng_own, wo, s);
        if v.w == 0.0 && unoccluded(x, ng, s) {
            sum += v.xyz;
        }
    }
    l += beta * sum;
    if params.env_kind != ENV_NONE {
        l += beta * direct_environment(m, x, ng, n, n_out, wo, r);
    }
    return l;
}

// `f |cos|` toward wi and the density with which `scatter_sample` draws it (Scattering::eval
// of direct/environment.rs): reflection by the material's BRDF, the metallic-roughness
// material's reflection, or a rough dielectric's both sides (zero where its outward shading
// normal and outward geometric normal disagree on wi's side; `ng` faces the viewer).
fn scatter_eval(m: Material, n: vec3<f32>, n_out: vec3<f32>, ng: vec3<f32>, wo: vec3<f32>,
    wi: vec3<f32>) -> vec4<f32> {
    if m.kind == MAT_ROUGH_DIELECTRIC {
        let ng_out = select(-ng, ng, dot(n_out, n) > 0.0);
        if (dot(n_out, wi) > 0.0) != (dot(ng_out, wi) > 0.0) {
            return vec4<f32>(0.0);
        }
        let f = dielectric_eval(m, n_out, wo, wi) * abs(dot(n_out, wi));
        return vec4<f32>(f, dielectric_pdf(m, n_out, wo, wi));
    }
    let cos = max(dot(n, wi), 0.0);
    if m.kind == MAT_PBR {
        return vec4<f32>(pbr_eval(m, n, wo, wi) * cos, pbr_pdf(m, n, wo, wi));
    }
    return vec4<f32>(brdf_eval(m, n, wo, wi) * cos, brdf_pdf(m, n, wo, wi));
}

// A direction drawn from the surface's scattering (Scattering::sample), `ok` false where the
// draw is lost or leaves on the wrong side of the geometry.
fn scatter_sample(m: Material, n: vec3<f32>, n_out: vec3<f32>, ng: vec3<f32>, wo: vec3<f32>,
    uc: f32, u: vec2<f32>) -> BsdfSample {
    if m.kind == MAT_ROUGH_DIELECTRIC {
        let d = dielectric_sample(m, n_out, wo, uc, u);
        if !d.ok || (dot(d.wi, ng) > 0.0) == d.transmitted || !(d.pdf > 0.0) {
            return lost();
        }
        return d;
    }
    if m.kind == MAT_PBR {
        // Transmission is left out, as the light samples leave it out.
        let d = pbr_sample(m, n, wo, uc, u);
        if !d.ok || dot(n, d.wi) <= 0.0 || dot(d.wi, ng) <= 0.0 || !(d.pdf > 0.0) {
            return lost();
        }
        return d;
    }
    let wi = brdf_sample(m, n, wo, uc, u);
    let pdf = brdf_pdf(m, n, wo, wi);
    let cos = dot(n, wi);
    if !(pdf > 0.0) || cos <= 0.0 || dot(wi, ng) <= 0.0 {
        return lost();
    }
    return BsdfSample(wi, brdf_eval(m, n, wo, wi) * (cos / pdf), pdf, false, false, 1.0, true);
}

// Light from the environment reflected (or transmitted) at x toward the viewer
// (DirectIntegrator::environment_lit): the mean of `lightsamples` light samples and as many
// scattering samples, each weighed by the power heuristic against the other's density.
fn direct_environment(m: Material, x: vec3<f32>, ng: vec3<f32>, n: vec3<f32>, n_out: vec3<f32>,
    wo: vec3<f32>, r: ptr<function, Rng>) -> vec3<f32> {
    let both_sides = m.kind == MAT_ROUGH_DIELECTRIC;
    var sum = vec3<f32>(0.0);
    for (var k = 0u; k < params.light_samples; k += 1u) {
        let s = env_sample(grid_point(k, next_2d(r)));
        if s.pdf > 0.0 && on_lit_side(ng, s.wi, both_sides) {
            let f = scatter_eval(m, n, n_out, ng, wo, s.wi);
            if any(f.xyz != vec3<f32>(0.0)) && unoccluded(x, ng, s) {
                sum += f.xyz * s.radiance * (power_heuristic(s.pdf, f.w) / s.pdf);
            }
        }
        let uc = next_f32(r);
        let d = scatter_sample(m, n, n_out, ng, wo, uc, grid_point(k, next_2d(r)));
        if d.ok {
            var w = 1.0;
            if !d.delta {
                w = power_heuristic(d.pdf, env_pdf(d.wi));
            }
            if !blocked(offset_origin(x, ng, d.wi), d.wi, 0.0, 3.4e38) {
                sum += d.weight * env_radiance(d.wi) * w;
            }
        }
    }
    return sum / f32(params.light_samples);
}

fn radiance(o: vec3<f32>, d: vec3<f32>, r: ptr<function, Rng>) -> vec3<f32> {
    var beta = vec3<f32>(1.0);
    var ray_o = o;
    var ray_d = d;
    var bounces = 0u;
    var cone = camera_cone();
    loop {
        let hit = closest_visible(ray_o, ray_d, 0.0, 3.4e38);
        if hit.prim == NONE {
            return beta * env_seen(ray_d, bounces == 0u);
        }
        let prim = prim_record(hit.prim);
        let x = ray_o + hit.t * ray_d;
        let ng_own = geometric_normal(hit, x);
        cone = cone_advance(cone, hit.t * length(ray_d));
        let shaded = shade_surface(prim.material, hit, x, ray_d, ng_own, cone.x);
        let m = shaded.m;
        let ns_own = shaded.ns;
        let wo = -normalize(ray_d);
        let front = !(dot(ng_own, wo) < 0.0);
        let ng = select(-ng_own, ng_own, front);
        let n = select(-ns_own, ns_own, front);
        if prim.emitter != NONE {
            return beta * emitted(prim, ng_own, x, ray_d);
        }
        if m.kind != MAT_DIELECTRIC {
            return direct_lit(m, x, ng, ng_own, n, ns_own, wo, beta, r);
        }
        if bounces >= params.max_bounces {
            return vec3<f32>(0.0);
        }
        // Looked through: the outward shading normal is the surface's own.
        let u = next_2d(r);
        let b = dielectric_sample(m, ns_own, wo, next_f32(r), u);
        if !b.ok || (dot(b.wi, ng) > 0.0) == b.transmitted {
            return vec3<f32>(0.0);
        }
        beta *= b.weight;
        cone = cone_after(cone, hit.prim, !b.transmitted, dot(ns_own, wo));
        ray_o = offset_origin(x, ng, b.wi);
        ray_d = b.wi;
        bounces += 1u;
    }
    return vec3<f32>(0.0);
}
