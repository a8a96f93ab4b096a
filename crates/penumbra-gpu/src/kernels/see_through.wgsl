// Rays through cut-outs, partly opaque surfaces and the backs of one-sided surfaces
// (scene/transparency.rs): the nearest hit is traced again from each hit that its material
// lets through (t_min moved to it, so the same primitive is not found again), up to
// MAX_SEE_THROUGH surfaces; a shadow ray is blocked by the first hit that does not let it
// through. Scenes without such materials take the plain queries.

const TXH_SEE_THROUGH: u32 = 4u;
const MAP_ALPHA: u32 = 7u;
const MAP_OPACITY: u32 = 8u;
const MAP_CUTOFF: u32 = 9u;
const MAP_BLEND: u32 = 10u;
const MAP_DOUBLE_SIDED: u32 = 11u;
const MAP_FLAG_SEE_THROUGH: u32 = 2u;
// transparency.rs's MAX_SEE_THROUGH.
const MAX_SEE_THROUGH: u32 = 256u;

fn scene_see_through() -> bool {
    return scene_textured() && texturing[TXH_SEE_THROUGH] != 0u;
}

fn mix_hash(h: u32, w: u32) -> u32 {
    var x = (h ^ w) * 0x9e3779b1u;
    x ^= x >> 15u;
    x *= 0x85ebca77u;
    return x ^ (x >> 13u);
}

// A number in [0, 1) from the bits of the ray and the primitive (the CPU's ray_hash_unit in
// 32 bits: another number, the same distribution, so the same image in expectation).
fn ray_hash_unit(o: vec3<f32>, d: vec3<f32>, prim: u32) -> f32 {
    var h = 0x7f4a7c15u;
    h = mix_hash(h, bitcast<u32>(o.x));
    h = mix_hash(h, bitcast<u32>(o.y));
    h = mix_hash(h, bitcast<u32>(o.z));
    h = mix_hash(h, bitcast<u32>(d.x));
    h = mix_hash(h, bitcast<u32>(d.y));
    h = mix_hash(h, bitcast<u32>(d.z));
    h = mix_hash(h, prim);
    h ^= h >> 16u;
    h *= 0x7feb352du;
    h ^= h >> 15u;
    return f32(h >> 8u) * (1.0 / 16777216.0);
}

// Scene::lets_through: whether the surface at `hit` lets the ray (o, d) pass.
fn lets_through(o: vec3<f32>, d: vec3<f32>, hit: Hit) -> bool {
    let maps = texturing[TXH_MAPS] + prim_record(hit.prim).material * MAP_WORDS;
    if (texturing[maps + MAP_FLAGS] & MAP_FLAG_SEE_THROUGH) == 0u {
        return false;
    }
    let x = o + hit.t * d;
    if texturing[maps + MAP_DOUBLE_SIDED] == 0u && dot(d, geometric_normal(hit, x)) > 0.0 {
        return true;
    }
    var alpha = tx_f32(maps + MAP_OPACITY);
    let slot = texturing[maps + MAP_ALPHA];
    if slot != NONE {
        // Cut-out tests read the full-resolution level, as the CPU's.
        let s = surface_uv(hit, x);
        if s.ok {
            alpha *= texture_eval(slot & 0xffffffu, s.uv, FOOTPRINT_POINT)[min(slot >> 24u, 3u)];
        }
    }
    if alpha >= 1.0 {
        return false;
    }
    if texturing[maps + MAP_BLEND] == 0u {
        return alpha < tx_f32(maps + MAP_CUTOFF);
    }
    return ray_hash_unit(o, d, hit.prim) >= alpha;
}

// The nearest hit within (t_min, t_max) that does not let the ray through; with `shadow`,
// any such hit (in a scene without see-through surfaces, the any-hit walk). One walk in a
// loop: a driver that inlines every call compiles one copy of it.
fn visible_hit(o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32, shadow: bool) -> Hit {
    let see = scene_see_through();
    var start = t_min;
    var hit: Hit;
    for (var i = 0u; i <= MAX_SEE_THROUGH; i += 1u) {
        hit = walk(o, d, start, t_max, shadow && !see);
        if hit.prim == NONE || !see || i == MAX_SEE_THROUGH || !lets_through(o, d, hit) {
            break;
        }
        start = hit.t;
    }
    return hit;
}

fn closest_visible(o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32) -> Hit {
    return visible_hit(o, d, t_min, t_max, false);
}

// Whether a surface that does not let the ray through lies within (t_min, t_max).
fn blocked(o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32) -> bool {
    return visible_hit(o, d, t_min, t_max, true).prim != NONE;
}
