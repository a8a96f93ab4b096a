// The AOVs' features (aov/features.rs): what each camera sample sees, from the same camera
// rays as the beauty's (camera_sample with the sample's own random stream). The first hit
// gives depth, position and, for a pixel's sample 0, its primitive (the host maps it to
// the CPU's object, material and primitive ids); the walk through perfect mirrors and smooth
// glass to the first surface that is not perfectly specular gives albedo and normal, the
// choice between delta lobes drawn by the material's own sampling. Each pixel's sums are
// four vec4s: albedo and the hit weight, normal, position and depth, and the first sample's
// primitive and part (as bits).

@group(0) @binding(14) var<storage, read_write> feature_sums: array<vec4<f32>>;

// aov/features.rs's MAX_SPECULAR_BOUNCES.
const MAX_SPECULAR_BOUNCES: u32 = 16u;

struct Features {
    albedo: vec3<f32>,
    normal: vec3<f32>,
    // Depth, or -1 for a camera ray that hits nothing.
    depth: f32,
    position: vec3<f32>,
    first_prim: u32,
    first_part: u32,
}

// aov/features.rs's reflectance: diffuse plus specular for Phong and GGX, the base colour for
// the metallic-roughness material, 1 for a dielectric.
fn feature_reflectance(m: Material) -> vec3<f32> {
    if m.kind == MAT_DIELECTRIC || m.kind == MAT_ROUGH_DIELECTRIC {
        return vec3<f32>(1.0);
    }
    if m.kind == MAT_PBR {
        return m.diffuse;
    }
    return m.diffuse + m.specular;
}

fn sample_features(o_in: vec3<f32>, d_in: vec3<f32>, r: ptr<function, Rng>) -> Features {
    var f = Features(vec3<f32>(0.0), vec3<f32>(0.0), -1.0, vec3<f32>(0.0), NONE, 0u);
    var o = o_in;
    var d = d_in;
    var tint = vec3<f32>(1.0);
    var cone = camera_cone();
    for (var bounce = 0u; bounce <= MAX_SPECULAR_BOUNCES; bounce += 1u) {
        let hit = closest_visible(o, d, 0.0, 3.4e38);
        if hit.prim == NONE {
            f.albedo = clamp(tint * env_seen(d, bounce == 0u), vec3<f32>(0.0), vec3<f32>(1.0));
            return f;
        }
        let prim = prim_record(hit.prim);
        let x = o + hit.t * d;
        if bounce == 0u {
            f.depth = hit.t * length(d);
            f.position = x;
            f.first_prim = hit.prim;
            f.first_part = u32(hit.u);
        }
        let ng_own = geometric_normal(hit, x);
        cone = cone_advance(cone, hit.t * length(d));
        let shaded = shade_surface(prim.material, hit, x, d, ng_own, cone.x);
        let m = shaded.m;
        let pbr_delta = m.kind == MAT_PBR && pbr_delta_only(m);
        if m.kind != MAT_DIELECTRIC && !pbr_delta {
            f.albedo = clamp(tint * feature_reflectance(m), vec3<f32>(0.0), vec3<f32>(1.0));
            f.normal = shaded.ns;
            return f;
        }
        let wo = -normalize(d);
        let front = !(dot(ng_own, wo) < 0.0);
        let ng = select(-ng_own, ng_own, front);
        let n = select(-shaded.ns, shaded.ns, front);
        let uc = next_f32(r);
        let u = next_2d(r);
        var b: BsdfSample;
        var weight: vec3<f32>;
        if pbr_delta {
            b = pbr_sample(m, n, wo, uc, u);
            weight = b.weight;
        } else {
            // The outward shading normal; the tint alone, the radiance scaling undone.
            b = dielectric_sample(m, shaded.ns, wo, uc, u);
            weight = b.weight * (b.eta * b.eta);
        }
        let reflected = dot(n, b.wi) > 0.0;
        // Reflections stay on the viewer's side of the geometry, refractions cross it.
        if !b.ok || (dot(b.wi, ng) > 0.0) != reflected {
            break;
        }
        tint *= weight;
        cone = cone_after(cone, hit.prim, reflected, dot(n, wo));
        o = offset_origin(x, ng, b.wi);
        d = b.wi;
    }
    f.albedo = vec3<f32>(0.0);
    f.normal = vec3<f32>(0.0);
    return f;
}

@compute @workgroup_size(8, 8)
fn features(@builtin(global_invocation_id) id: vec3<u32>) {
    let xy = dispatch_pixel(id);
    if xy.x >= params.width || xy.y >= params.height {
        return;
    }
    let pixel = xy.y * params.width + xy.x;
    if !pixel_active(pixel) {
        return;
    }
    // Summed on from what the pixel holds, as the render kernel's accumulator.
    var albedo = feature_sums[4u * pixel];
    var normal = feature_sums[4u * pixel + 1u];
    var position = feature_sums[4u * pixel + 2u];
    for (var k = 0u; k < params.sample_count; k += 1u) {
        let sample = params.sample_start + k;
        var r = rng_start(pixel, sample);
        let c = camera_sample(xy, &r);
        let f = sample_features(c.o, c.d, &r);
        albedo += vec4<f32>(f.albedo * c.weight, 0.0);
        normal += vec4<f32>(f.normal * c.weight, 0.0);
        if f.depth >= 0.0 {
            albedo.w += c.weight;
            position += vec4<f32>(f.position, f.depth) * c.weight;
        }
        if sample == 0u {
            feature_sums[4u * pixel + 3u] = vec4<f32>(bitcast<f32>(f.first_prim),
                bitcast<f32>(f.first_part), 0.0, 0.0);
        }
    }
    feature_sums[4u * pixel] = albedo;
    feature_sums[4u * pixel + 1u] = normal;
    feature_sums[4u * pixel + 2u] = position;
    // z: whether the driver cut this thread's loops, as the render kernel's accumulator's w.
    var ids = feature_sums[4u * pixel + 3u];
    ids.z = max(ids.z, loops_cut());
    feature_sums[4u * pixel + 3u] = ids;
}
