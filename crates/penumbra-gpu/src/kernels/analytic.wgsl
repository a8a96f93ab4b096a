// `integrator analyticdirect`: the CPU's AnalyticDirectIntegrator
// (crates/penumbra/src/integrator/analytic.rs), diffuse direct light in closed form without
// visibility, L = Le + kd/pi sum_l E_l L_l: polygons by Arvo (1995), spheres by Snyder
// (1996), punctual lights by E cos. No random number is drawn.

// Irradiance at p (normal n) from emitter e, a polygon of unit radiance (polygon_irradiance):
// 1/2 sum_k theta_k (Gamma_k . n) over its edges.
fn polygon_irradiance(e: Emitter, p: vec3<f32>, n: vec3<f32>) -> f32 {
    var v = array<vec3<f32>, 4>(e.p0, e.p1, e.p2, e.p2);
    var count = 3u;
    if e.kind == EMITTER_PARALLELOGRAM {
        v = array<vec3<f32>, 4>(e.p0, e.p0 + e.p1, e.p0 + e.p1 + e.p2, e.p0 + e.p2);
        count = 4u;
    }
    var sum = 0.0;
    for (var k = 0u; k < count; k += 1u) {
        let a = normalize(v[k] - p);
        let b = normalize(v[(k + 1u) % count] - p);
        let theta = acos(clamp(dot(a, b), -1.0, 1.0));
        sum += theta * dot(normalize_or_zero(cross(a, b)), n);
    }
    return abs(0.5 * sum);
}

// Irradiance at p (normal n) from a sphere of unit radiance, centre c and radius rad, clipped
// by the horizon (sphere_irradiance: Snyder 1996 as Lagarde and de Rousiers 2014 write it).
fn sphere_irradiance(c: vec3<f32>, rad: f32, p: vec3<f32>, n: vec3<f32>) -> f32 {
    let to = c - p;
    let d2 = dot(to, to);
    if d2 <= rad * rad {
        return PI;
    }
    let sin2_sigma = rad * rad / d2;
    let cos_t = clamp(dot(n, to) / sqrt(d2), -1.0, 1.0);
    if cos_t * cos_t > sin2_sigma {
        return PI * sin2_sigma * max(cos_t, 0.0);
    }
    let sin_t = sqrt(1.0 - cos_t * cos_t);
    let x = sqrt(1.0 / sin2_sigma - 1.0);
    let y = -x * cos_t / sin_t;
    let sin_t_sqrt_y = sin_t * sqrt(max(1.0 - y * y, 0.0));
    return max((cos_t * acos(clamp(y, -1.0, 1.0)) - x * sin_t_sqrt_y) * sin2_sigma
        + atan(sin_t_sqrt_y / x), 0.0);
}

fn radiance(o: vec3<f32>, d: vec3<f32>, r: ptr<function, Rng>) -> vec3<f32> {
    let hit = closest_hit(o, d, 0.0, 3.4e38);
    if hit.prim == NONE {
        return env_seen(d, true);
    }
    let prim = prim_record(hit.prim);
    let x = o + hit.t * d;
    let ng_own = geometric_normal(hit, x);
    let ns_own = shading_normal(hit, ng_own);
    let n = select(-ns_own, ns_own, !(dot(ng_own, -normalize(d)) < 0.0));
    var l = emitted(prim, ng_own, x, d);
    let kd = course_materials[prim.material].diffuse * INV_PI;
    for (var i = 0u; i < params.emitter_count; i += 1u) {
        let e = emitters[i];
        if e.kind == EMITTER_SPHERE {
            l += kd * e.radiance * sphere_irradiance(e.p0, e.p1.x, x, n);
            continue;
        }
        // The CPU's closed forms leave other curved lights out (Emitter::vertices has none).
        if e.kind == EMITTER_SHAPE {
            continue;
        }
        // One-sided lights illuminate only what lies in front of them.
        if e.two_sided == 0u && dot(x - e.p0, e.normal) <= 0.0 {
            continue;
        }
        l += kd * e.radiance * polygon_irradiance(e, x, n);
    }
    for (var k = 0u; k < params.punctual_count; k += 1u) {
        let s = punctual_sample(k, x, 1.0);
        if s.pdf > 0.0 {
            l += kd * s.radiance * max(dot(n, s.wi), 0.0);
        }
    }
    return l;
}
