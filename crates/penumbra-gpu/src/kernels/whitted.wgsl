// The course's recursive ray tracer (`integrator raytracer`): the CPU's WhittedIntegrator
// (crates/penumbra/src/integrator/whitted.rs) step for step, its ray tree walked with the same
// explicit stack in the same order and the same arithmetic, so that a camera ray gives the
// CPU's radiance to rounding:
//   I = A + E + sum_i V_i L_i atten_i (D max(N.L_i, 0) + S max(N.H_i, 0)^s)
//       + S I_reflect + T I_transmit

// Pending branches at most (whitted.rs's STACK) and secondary rays of one tree at most
// (MAX_TREE_RAYS): the CPU's limits, so that deep trees are cut where the CPU cuts them.
const WHITTED_STACK: u32 = 64u;
const MAX_TREE_RAYS: u32 = 4096u;
// Shadow rays stop this short of a point light, so that a light on a surface is not blocked.
const WHITTED_SHADOW_T_MAX: f32 = 0.99999;

// A branch of the ray tree waiting to be traced.
struct Branch {
    o: vec3<f32>,
    depth: u32,
    d: vec3<f32>,
    weight: vec3<f32>,
}

fn max_element(v: vec3<f32>) -> f32 {
    return max(v.x, max(v.y, v.z));
}

// f32::powf as the CPU takes it for the Blinn-Phong lobe (x >= 0): 1 for exponent 0 even at
// x = 0, which WGSL's pow leaves undefined.
fn course_pow(x: f32, s: f32) -> f32 {
    if s == 0.0 {
        return 1.0;
    }
    return select(0.0, pow(x, s), x > 0.0);
}

// The local term (WhittedIntegrator::local): ambient, emission, and each point, spot and
// directional light in the scene's order, shadowed by a binary shadow ray.
fn whitted_local(m: CourseMaterial, x: vec3<f32>, wo: vec3<f32>, ng: vec3<f32>, n: vec3<f32>)
    -> vec3<f32> {
    var local = m.ambient + m.emission;
    for (var k = 0u; k < params.punctual_count; k += 1u) {
        let s = punctual_sample(k, x, 1.0);
        if !(s.pdf > 0.0) || !unoccluded_within(x, ng, s, WHITTED_SHADOW_T_MAX) {
            continue;
        }
        let h = normalize_or_zero(s.wi + wo);
        let diffuse = m.diffuse * max(dot(n, s.wi), 0.0);
        let specular = m.specular * course_pow(max(dot(n, h), 0.0), m.shininess);
        local += s.radiance * (diffuse + specular);
    }
    return local;
}

fn radiance(o: vec3<f32>, d: vec3<f32>, r: ptr<function, Rng>) -> vec3<f32> {
    var total = vec3<f32>(0.0);
    var current = Branch(o, 0u, d, vec3<f32>(1.0));
    var has_current = true;
    var pending: array<Branch, WHITTED_STACK>;
    var len = 0u;
    var spawned = 0u;
    loop {
        var b: Branch;
        if has_current {
            b = current;
            has_current = false;
        } else if len > 0u {
            len -= 1u;
            b = pending[len];
        } else {
            break;
        }
        let hit = closest_hit(b.o, b.d, 0.0, 3.4e38);
        if hit.prim == NONE {
            // The environment is background only: it lights nothing.
            total += b.weight * env_seen(b.d, b.depth == 0u);
            continue;
        }
        let prim = prim_record(hit.prim);
        let x = b.o + hit.t * b.d;
        let ng_own = geometric_normal(hit, x);
        let ns_own = shading_normal(hit, ng_own);
        let m = course_materials[prim.material];
        let wo = -normalize(b.d);
        // Both sides of a surface are shaded alike: the normals turned toward the viewer.
        let front = !(dot(ng_own, wo) < 0.0);
        let ng = select(-ng_own, ng_own, front);
        let n = select(-ns_own, ns_own, front);
        total += b.weight * whitted_local(m, x, wo, ng, n);
        if b.depth >= params.max_bounces || spawned >= MAX_TREE_RAYS {
            continue;
        }
        var reflect_weight = b.weight * m.specular;
        var refracted = Branch(vec3<f32>(0.0), 0u, vec3<f32>(0.0), vec3<f32>(0.0));
        var refracts = false;
        let depth = b.depth + 1u;
        if any(m.transmission != vec3<f32>(0.0)) {
            let transmit_weight = b.weight * m.transmission;
            // Entering at the front side, leaving at the back; an interpolated normal that
            // faces away gives way to the geometric one.
            let eta = select(1.0 / m.ior, m.ior, front);
            let nr = select(n, ng, dot(n, wo) < 0.0);
            let t = refract(wo, nr, eta);
            if t.w == 0.0 {
                // Total internal reflection: the transmitted part is reflected.
                reflect_weight += transmit_weight;
            } else {
                refracted = Branch(offset_origin(x, ng, t.xyz), depth, t.xyz, transmit_weight);
                refracts = true;
            }
        }
        if max_element(reflect_weight) > params.min_weight {
            spawned += 1u;
            let dn = normalize(b.d);
            let rd = dn - n * (2.0 * dot(dn, n));
            current = Branch(offset_origin(x, ng, rd), depth, rd, reflect_weight);
            has_current = true;
        }
        if !refracts || !(max_element(refracted.weight) > params.min_weight)
            || spawned >= MAX_TREE_RAYS {
            continue;
        }
        spawned += 1u;
        var child = refracted;
        if !has_current {
            current = child;
            has_current = true;
            continue;
        }
        // The heavier child is traced next, the other left pending.
        if max_element(current.weight) < max_element(child.weight) {
            let s = current;
            current = child;
            child = s;
        }
        if len < WHITTED_STACK {
            pending[len] = child;
            len += 1u;
        } else if max_element(pending[len - 1u].weight) < max_element(child.weight) {
            // Full (maxdepth beyond the stack): the lighter of the two is dropped.
            pending[len - 1u] = child;
        }
    }
    return total;
}
