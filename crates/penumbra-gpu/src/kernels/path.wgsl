// The path tracer as one kernel (a megakernel): camera.wgsl's entry point takes each path from
// the camera to its end with `radiance`. It follows the CPU's PathIntegrator vertex by vertex
// (crates/penumbra/src/integrator/path.rs): the same estimators, not the same random numbers.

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

// The environment seen by a ray that left the scene (PathState::escape): full weight for a
// camera ray (when visible) and after a delta bounce, else NEE's weight against the
// environment's own light samples.
fn env_escape(path: Path, d: vec3<f32>) -> vec3<f32> {
    let camera_ray = path.vertex == 1u;
    let seen = env_seen(d, camera_ray);
    if all(seen == vec3<f32>(0.0)) {
        return seen;
    }
    var weight = 1.0;
    if !camera_ray && !path.prev_delta {
        if params.nee == NEE_ON {
            weight = 0.0;
        } else if params.nee == NEE_MIS {
            weight = power_heuristic(path.prev_pdf, env_pdf(d) * params.split_environment);
        }
    }
    return path.beta * seen * weight;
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
        let prim = prim_record(hit.prim);
        let x = ray_o + hit.t * ray_d;
        let ng_own = geometric_normal(hit, x);
        path.cone = cone_advance(path.cone, hit.t * length(ray_d));
        if prim.emitter != NONE {
            let e = emitters[prim.emitter];
            if emits_toward(e, ng_own, -ray_d) {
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
