// Scene records (layout.rs holds their Rust twins), ray-primitive tests and the BVH walks
// shared by every kernel. Bindings 0 and 1 of group 0 are the tree and its primitives.

struct Node {
    bmin: vec3<f32>,
    index: u32,
    bmax: vec3<f32>,
    count: u32,
}

struct Prim {
    r0: vec4<f32>,
    r1: vec4<f32>,
    r2: vec4<f32>,
    kind: u32,
    material: u32,
    emitter: u32,
    normals: u32,
}

const NONE: u32 = 0xffffffffu;
const PRIM_TRIANGLE: u32 = 0u;
const PRIM_ELLIPSOID: u32 = 1u;
const PRIM_PARALLELOGRAM: u32 = 2u;
// scene.rs refuses deeper trees (MAX_DEPTH).
const STACK_SIZE: u32 = 64u;

@group(0) @binding(0) var<storage, read> nodes: array<Node>;
@group(0) @binding(1) var<storage, read> prims: array<Prim>;

struct Hit {
    t: f32,
    prim: u32,
    u: f32,
    v: f32,
}

// The ray's reciprocal direction; a zero component becomes a huge number of its sign, so that
// the slab products stay finite (0 * inf would be NaN).
fn safe_inverse(d: vec3<f32>) -> vec3<f32> {
    let big = vec3<f32>(1e30);
    let s = select(vec3<f32>(1.0), vec3<f32>(-1.0), d < vec3<f32>(0.0));
    return select(1.0 / d, s * big, abs(d) < vec3<f32>(1e-30));
}

// Whether the ray enters the node's box within [t_min, t_max]; the far distance is padded by
// a few ulps so that rounding does not lose boxes that the ray grazes.
fn enters(n: Node, o: vec3<f32>, inv: vec3<f32>, t_min: f32, t_max: f32) -> bool {
    let t0 = (n.bmin - o) * inv;
    let t1 = (n.bmax - o) * inv;
    let lo = min(t0, t1);
    let hi = max(t0, t1);
    let near = max(max(lo.x, lo.y), max(lo.z, t_min));
    let far = min(min(hi.x, hi.y), min(hi.z, t_max)) * 1.0000004;
    return near <= far;
}

// Moller-Trumbore: (t, u, v) of the hit, t < 0 when there is none within (t_min, t_max).
fn hit_triangle(p: Prim, o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32) -> vec3<f32> {
    let e1 = p.r1.xyz;
    let e2 = p.r2.xyz;
    let pv = cross(d, e2);
    let det = dot(e1, pv);
    if det == 0.0 {
        return vec3<f32>(-1.0, 0.0, 0.0);
    }
    let inv = 1.0 / det;
    let s = o - p.r0.xyz;
    let u = dot(s, pv) * inv;
    if u < 0.0 || u > 1.0 {
        return vec3<f32>(-1.0, 0.0, 0.0);
    }
    let q = cross(s, e1);
    let v = dot(d, q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return vec3<f32>(-1.0, 0.0, 0.0);
    }
    let t = dot(e2, q) * inv;
    if t > t_min && t < t_max {
        return vec3<f32>(t, u, v);
    }
    return vec3<f32>(-1.0, 0.0, 0.0);
}

// The ray in the canonical space of a record of rows (an ellipsoid's unit sphere, the shapes
// of shapes.wgsl; t keeps its meaning).
fn to_canonical(p: Prim, o: vec3<f32>, d: vec3<f32>) -> array<vec3<f32>, 2> {
    let oh = vec4<f32>(o, 1.0);
    let dh = vec4<f32>(d, 0.0);
    return array<vec3<f32>, 2>(
        vec3<f32>(dot(p.r0, oh), dot(p.r1, oh), dot(p.r2, oh)),
        vec3<f32>(dot(p.r0, dh), dot(p.r1, dh), dot(p.r2, dh)),
    );
}

// The nearer root of |o + t d|^2 = 1 within (t_min, t_max), computed without cancellation
// (Haines et al., Ray Tracing Gems ch. 7, as the CPU's sphere test); -1 for none.
fn hit_ellipsoid(p: Prim, wo: vec3<f32>, wd: vec3<f32>, t_min: f32, t_max: f32) -> f32 {
    let r = to_canonical(p, wo, wd);
    let o = r[0];
    let d = r[1];
    let a = dot(d, d);
    let b = dot(o, d);
    let f = o - (b / a) * d;
    let disc = a * (1.0 - dot(f, f));
    if disc < 0.0 {
        return -1.0;
    }
    let c = dot(o, o) - 1.0;
    let q = -b - select(1.0, -1.0, b < 0.0) * sqrt(disc);
    var t0 = c / q;
    var t1 = q / a;
    if t0 > t1 {
        let s = t0;
        t0 = t1;
        t1 = s;
    }
    if t0 > t_min && t0 < t_max {
        return t0;
    }
    if t1 > t_min && t1 < t_max {
        return t1;
    }
    return -1.0;
}

// A parallelogram light, hit on either side (as the CPU's Emitter::intersect); -1 for none.
fn hit_parallelogram(p: Prim, o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32) -> f32 {
    let corner = p.r0.xyz;
    let ab = p.r1.xyz;
    let ac = p.r2.xyz;
    let n = cross(ab, ac);
    let denom = dot(n, d);
    if denom == 0.0 {
        return -1.0;
    }
    let t = dot(n, corner - o) / denom;
    if !(t > t_min && t < t_max) {
        return -1.0;
    }
    let uv = plane_coords(o + t * d - corner, ab, ac);
    if uv.x >= 0.0 && uv.x <= 1.0 && uv.y >= 0.0 && uv.y <= 1.0 {
        return t;
    }
    return -1.0;
}

// The coordinates (u, v) of x along the edges e1 and e2 (x = u e1 + v e2 for x in their
// plane; the projection onto it otherwise), by the edges' Gram matrix; zero where the edges
// are parallel.
fn plane_coords(x: vec3<f32>, e1: vec3<f32>, e2: vec3<f32>) -> vec2<f32> {
    let a = dot(e1, e1);
    let b = dot(e1, e2);
    let c = dot(e2, e2);
    let d1 = dot(x, e1);
    let d2 = dot(x, e2);
    let det = a * c - b * b;
    if !(det > 0.0) {
        return vec2<f32>(0.0);
    }
    return vec2<f32>(c * d1 - b * d2, a * d2 - b * d1) / det;
}

// (t, u, v) of the ray's hit on primitive i within (t_min, t_max); t < 0 for none.
fn hit_prim(i: u32, o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32) -> vec3<f32> {
    let p = prim_record(i);
    switch p.kind {
        case PRIM_TRIANGLE: {
            return hit_triangle(p, o, d, t_min, t_max);
        }
        case PRIM_ELLIPSOID: {
            return vec3<f32>(hit_ellipsoid(p, o, d, t_min, t_max), 0.0, 0.0);
        }
        case PRIM_PARALLELOGRAM: {
            return vec3<f32>(hit_parallelogram(p, o, d, t_min, t_max), 0.0, 0.0);
        }
        default: {
            return vec3<f32>(hit_shape(p, o, d, t_min, t_max), 0.0);
        }
    }
}

// The walk shared by the nearest-hit and any-hit queries: the left child first, the right
// one on the stack (its depth is at most the tree's). With `any`, the first hit ends it.
fn walk(o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32, any: bool) -> Hit {
    var hit = Hit(t_max, NONE, 0.0, 0.0);
    let inv = safe_inverse(d);
    var stack: array<u32, STACK_SIZE>;
    var sp = 0u;
    var node = 0u;
    loop {
        let n = nodes[node];
        var next = NONE;
        if enters(n, o, inv, t_min, hit.t) {
            if n.count == 0u {
                stack[sp] = n.index;
                sp += 1u;
                next = node + 1u;
            } else {
                for (var i = n.index; i < n.index + n.count; i += 1u) {
                    let h = hit_prim(i, o, d, t_min, hit.t);
                    if h.x >= 0.0 {
                        hit = Hit(h.x, i, h.y, h.z);
                        if any {
                            return hit;
                        }
                    }
                }
            }
        }
        if next == NONE {
            if sp == 0u {
                break;
            }
            sp -= 1u;
            next = stack[sp];
        }
        node = next;
    }
    return hit;
}

// The nearest hit within (t_min, t_max); prim NONE for a miss.
fn closest_hit(o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32) -> Hit {
    return walk(o, d, t_min, t_max, false);
}

// Whether anything lies within (t_min, t_max).
fn occluded(o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32) -> bool {
    return walk(o, d, t_min, t_max, true).prim != NONE;
}

// The unit geometric normal at the point x of `hit` (a triangle's counter-clockwise side, a
// parallelogram light's (ac x ab) side, an ellipsoid's and shape's outside, a disk's own).
fn geometric_normal(hit: Hit, x: vec3<f32>) -> vec3<f32> {
    let p = prim_record(hit.prim);
    switch p.kind {
        case PRIM_TRIANGLE: {
            return normalize(cross(p.r1.xyz, p.r2.xyz));
        }
        case PRIM_ELLIPSOID: {
            // The normal matrix of the unit sphere's map to the world is the transpose of
            // the world-to-sphere map's linear part.
            let q = vec3<f32>(dot(p.r0, vec4<f32>(x, 1.0)), dot(p.r1, vec4<f32>(x, 1.0)),
                dot(p.r2, vec4<f32>(x, 1.0)));
            return normalize(p.r0.xyz * q.x + p.r1.xyz * q.y + p.r2.xyz * q.z);
        }
        case PRIM_PARALLELOGRAM: {
            return normalize(cross(p.r2.xyz, p.r1.xyz));
        }
        default: {
            return shape_normal(p, x, u32(hit.u));
        }
    }
}
