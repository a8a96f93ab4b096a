// Textures on surfaces (scene/texturing.rs): a hit's texture coordinates and footprint, the
// material its textures give, and the ray cone along the path (texture/footprint.rs), for the
// path kernel; the lookups are textures.wgsl's.

// A material's maps (MAP_WORDS) and their slots (map_slot).
const MAP_WORDS: u32 = 16u;
const MAP_DIFFUSE: u32 = 0u;
const MAP_SPECULAR: u32 = 1u;
const MAP_ROUGHNESS: u32 = 2u;
const MAP_METALLIC: u32 = 3u;
const MAP_SHININESS: u32 = 4u;
const MAP_TRANSMISSION: u32 = 5u;
const MAP_FLAGS: u32 = 6u;
const MAP_FLAG_TEXTURED: u32 = 1u;
const MAP_FLAG_NORMAL_MAP: u32 = 4u;
const MAP_FLAG_BUMP_MAP: u32 = 8u;
const MAP_NORMAL: u32 = 12u;
const MAP_BUMP_SCALE: u32 = 13u;
const MAP_TEXEL: u32 = 14u;
// The GGX alpha's clamp (material/brdf.rs, GGX_ALPHA_RANGE).
const GGX_ALPHA_MIN: f32 = 1e-4;
const GGX_ALPHA_MAX: f32 = 1e4;

// Where primitive `prim`'s surface data start (textures.rs, prim_data), or NONE.
fn prim_data(prim: u32) -> u32 {
    if !scene_textured() {
        return NONE;
    }
    return texturing[texturing[TXH_PRIM_DATA] + prim];
}

struct SurfaceUv {
    ok: bool,
    uv: vec2<f32>,
    // uv area per world area.
    ratio: f32,
}

// Scene::texture_point at a hit at x: a triangle's interpolated uv, a sphere's natural
// parameterisation (sphere_uv, about the centre's direction to x).
fn surface_uv(hit: Hit, x: vec3<f32>) -> SurfaceUv {
    let at = prim_data(hit.prim);
    let p = prim_record(hit.prim);
    if at == NONE || p.kind == PRIM_PARALLELOGRAM {
        return SurfaceUv(false, vec2<f32>(0.0), 0.0);
    }
    if p.kind == PRIM_TRIANGLE {
        let uv0 = tx_vec2(at);
        let uv1 = tx_vec2(at + 2u);
        let uv2 = tx_vec2(at + 4u);
        let uv = uv0 * (1.0 - hit.u - hit.v) + uv1 * hit.u + uv2 * hit.v;
        let d1 = uv1 - uv0;
        let d2 = uv2 - uv0;
        let det = d1.x * d2.y - d1.y * d2.x;
        let world = length(cross(p.r1.xyz, p.r2.xyz));
        return SurfaceUv(true, uv, select(0.0, abs(det) / world, world > 0.0));
    }
    let radius = tx_f32(at + 3u);
    var d = built_point(hit.prim, x) - tx_vec3(at);
    let len = length(d);
    d = select(vec3<f32>(0.0), d / len, len > 0.0);
    let sin_theta = sqrt(max(1.0 - d.y * d.y, 0.0));
    let area = 2.0 * PI * PI * radius * radius * sin_theta;
    return SurfaceUv(true, sphere_uv(d), select(0.0, 1.0 / area, area > 0.0));
}

// texturing.rs's sphere_uv of the unit direction d from the centre: u = atan2(x, -z) / 2 pi
// in [0, 1), v = 1 - theta / pi from +Y.
fn sphere_uv(d: vec3<f32>) -> vec2<f32> {
    var u = atan2(d.x, -d.z) * (0.5 * INV_PI);
    u = u - floor(u);
    return vec2<f32>(u, 1.0 - acos(clamp(d.y, -1.0, 1.0)) * INV_PI);
}

// Material::specular_probability of a Phong or GGX material.
fn specular_probability(m: Material) -> f32 {
    if all(m.specular == vec3<f32>(0.0)) && m.kind == MAT_PHONG {
        return 0.0;
    }
    let d = (m.diffuse.x + m.diffuse.y + m.diffuse.z) / 3.0;
    let s = (m.specular.x + m.specular.y + m.specular.z) / 3.0;
    if d + s <= 0.0 {
        return 0.0;
    }
    let t = s / (d + s);
    return select(t, max(t, 0.25), m.kind == MAT_GGX);
}

struct Shaded {
    m: Material,
    // The shading normal on the surface's own side, bent by a normal or bump map.
    ns: vec3<f32>,
}

// Scene::shade: material `mi` at a hit at x on a ray along `ray_d` (geometric normal
// `ng_own`), its textures looked up over the footprint of a cone `cone_width` wide there,
// and the shading normal (shading_normal's) bent by its normal or bump map. The lookups run
// in one loop, one lookup site (see texel_rgba): the six parameters' maps, then the normal
// map, or the bump map at uv and a texel along u and along v.
fn shade_surface(mi: u32, hit: Hit, x: vec3<f32>, ray_d: vec3<f32>, ng_own: vec3<f32>,
    cone_width: f32) -> Shaded {
    var out = Shaded(materials[mi], shading_normal(hit, ng_own));
    if !scene_textured() {
        return out;
    }
    let maps = texturing[TXH_MAPS] + mi * MAP_WORDS;
    let flags = texturing[maps + MAP_FLAGS];
    if (flags & (MAP_FLAG_TEXTURED | MAP_FLAG_NORMAL_MAP | MAP_FLAG_BUMP_MAP)) == 0u {
        return out;
    }
    let s = surface_uv(hit, x);
    if !s.ok {
        return out;
    }
    let fp = footprint(cone_width, dot(normalize(ray_d), ng_own), s.ratio);
    let bump = (flags & MAP_FLAG_BUMP_MAP) != 0u;
    let lookups = select(select(6u, 7u, (flags & MAP_FLAG_NORMAL_MAP) != 0u), 9u, bump);
    let texel = tx_vec2(maps + MAP_TEXEL);
    // Each lookup's value: a colour (diffuse, specular, normal) or its binding's channel in x.
    var v: array<vec4<f32>, 9>;
    for (var i = 0u; i < lookups; i += 1u) {
        let w = texturing[maps + select(i, MAP_NORMAL, i >= 6u)];
        var uv = s.uv;
        if i == 7u {
            uv.x += texel.x;
        } else if i == 8u {
            uv.y += texel.y;
        }
        if w != NONE {
            let t = texture_eval(w & 0xffffffu, uv, fp);
            let colour = i <= MAP_SPECULAR || (i == 6u && !bump);
            v[i] = select(vec4<f32>(t[min(w >> 24u, 3u)]), t, colour);
        }
    }
    var m = out.m;
    let bound = maps_bound(maps);
    if bound[MAP_DIFFUSE] {
        m.diffuse = v[MAP_DIFFUSE].xyz;
    }
    if m.kind == MAT_PBR {
        // The record's fields: shininess the metalness, alpha the perceptual roughness,
        // transmission.x the transmission.
        if bound[MAP_ROUGHNESS] {
            m.alpha = v[MAP_ROUGHNESS].x;
        }
        if bound[MAP_METALLIC] {
            m.shininess = v[MAP_METALLIC].x;
        }
        if bound[MAP_TRANSMISSION] {
            m.transmission.x = v[MAP_TRANSMISSION].x;
        }
    } else {
        if bound[MAP_SPECULAR] {
            m.specular = v[MAP_SPECULAR].xyz;
        }
        if bound[MAP_ROUGHNESS] {
            m.alpha = clamp(v[MAP_ROUGHNESS].x, GGX_ALPHA_MIN, GGX_ALPHA_MAX);
        }
        if bound[MAP_SHININESS] {
            m.shininess *= v[MAP_SHININESS].x;
        }
        m.specular_probability = specular_probability(m);
    }
    out.m = m;
    if lookups > 6u {
        let frame = normal_map_frame(hit, x, out.ns);
        let scale = tx_f32(maps + MAP_BUMP_SCALE);
        if bump {
            out.ns = bump_normal(out.ns, ng_own, frame, v[6].x, v[7].x, v[8].x, scale);
        } else {
            let t = v[6].xyz * 2.0 - vec3<f32>(1.0);
            out.ns = bend_normal(out.ns, ng_own, frame, vec3<f32>(t.xy * scale, t.z));
        }
    }
    return out;
}

// Which of the maps at `maps` are bound.
fn maps_bound(maps: u32) -> array<bool, 6> {
    var b: array<bool, 6>;
    for (var i = 0u; i < 6u; i += 1u) {
        b[i] = texturing[maps + i] != NONE;
    }
    return b;
}

// ---- ray cones ----------------------------------------------------------------------------

// The camera ray's cone at the eye: (width, spread), a view's parameter.
fn camera_cone() -> vec2<f32> {
    if !scene_textured() {
        return vec2<f32>(0.0);
    }
    return params.camera_cone;
}

// RayCone::advance over a ray segment `t` long (world units).
fn cone_advance(cone: vec2<f32>, t: f32) -> vec2<f32> {
    return vec2<f32>(cone.x + cone.y * t, cone.y);
}

// Scene::curvature at primitive `prim`: 1 / radius on spheres (the mean scale's on
// ellipsoids, precomputed), the vertex normals' turn per length on smooth triangles
// (triangle_curvature), 0 on flat ones and lights.
fn prim_curvature(prim: u32) -> f32 {
    let p = prim_record(prim);
    if p.kind == PRIM_ELLIPSOID {
        let at = prim_data(prim);
        return select(tx_f32(at + 4u), 0.0, at == NONE);
    }
    if p.kind != PRIM_TRIANGLE || p.normals == NONE {
        return 0.0;
    }
    let v = array<vec3<f32>, 3>(p.r0.xyz, p.r0.xyz + p.r1.xyz, p.r0.xyz + p.r2.xyz);
    var n: array<vec3<f32>, 3>;
    for (var i = 0u; i < 3u; i += 1u) {
        let c = moved_normal(prim, vertex_normals[p.normals + i].xyz);
        let len = length(c);
        n[i] = select(vec3<f32>(0.0), c / len, len > 0.0);
    }
    var sum = 0.0;
    var edges = 0.0;
    for (var i = 0u; i < 3u; i += 1u) {
        let j = (i + 1u) % 3u;
        let dp = v[j] - v[i];
        let length2 = dot(dp, dp);
        if length2 > 0.0 {
            sum += dot(n[j] - n[i], dp) / length2;
            edges += 1.0;
        }
    }
    return select(sum / edges, 0.0, edges == 0.0);
}

// The cone leaving a vertex on `prim` (Scene::cone_after_mirror, cone_after_bounce): after a
// mirror reflection (`mirror`, at cosine `cos` to the normal) widened by the curvature, after
// any other bounce spreading at the camera pixel's angle again.
fn cone_after(cone: vec2<f32>, prim: u32, mirror: bool, cos: f32) -> vec2<f32> {
    if !mirror {
        return vec2<f32>(cone.x, camera_cone().y);
    }
    let c = max(abs(cos), 1e-4);
    return vec2<f32>(cone.x, cone.y + 2.0 * abs(prim_curvature(prim)) * abs(cone.x) / c);
}

// ---- emission maps ------------------------------------------------------------------------

// Scene::emitter_radiance: the radiance emitter e sends from its point q: constant, or its
// emission map's full-resolution lookup at q's uv (a triangle's corners interpolated at q's
// barycentrics, a sphere's natural uv about its centre), the same for hits and samples.
fn emitter_radiance(e: Emitter, q: vec3<f32>) -> vec3<f32> {
    if e.emission_map == NONE {
        return e.radiance;
    }
    let at = e.emission_map;
    var uv: vec2<f32>;
    if texturing[at + 1u] == 0u {
        if e.kind != EMITTER_TRIANGLE {
            return e.radiance;
        }
        // emission_maps.rs's barycentrics, projected onto the triangle's plane.
        let b = plane_coords(q - e.p0, e.p1 - e.p0, e.p2 - e.p0);
        uv = tx_vec2(at + 2u) * (1.0 - b.x - b.y) + tx_vec2(at + 4u) * b.x + tx_vec2(at + 6u) * b.y;
    } else {
        let d = q - tx_vec3(at + 2u);
        let len = length(d);
        uv = sphere_uv(select(vec3<f32>(0.0), d / len, len > 0.0));
    }
    let slot = texturing[at];
    return max(texture_eval(slot & 0xffffffu, uv, FOOTPRINT_POINT).xyz, vec3<f32>(0.0));
}
