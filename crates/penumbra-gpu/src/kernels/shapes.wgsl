// The analytic primitives besides spheres (geometry/cylinder.rs, cone.rs, cuboid.rs,
// disk.rs), each tested in a canonical space that its record's rows map the world to (the
// direction not renormalised, so t keeps its meaning; analytic.rs makes the maps): the unit
// cylinder and cone (base disk of radius 1 about the origin in y = 0, top or apex at y = 1),
// the unit cube [0, 1]^3 and the unit disk in z = 0. A hit's part (a cylinder's side, base or
// top; a box's face) rides in Hit.u. Normals come back to the world by the transpose of the
// map's linear part, as an implicit surface's gradient does.

const PRIM_CYLINDER: u32 = 3u;
// An open cylinder; `normals` holds the bits of its largest azimuth (pbrt's phimax).
const PRIM_TUBE: u32 = 4u;
const PRIM_CONE: u32 = 5u;
const PRIM_OPEN_CONE: u32 = 6u;
const PRIM_BOX: u32 = 7u;
// A disk; `normals` holds the bits of its hole's radius over its radius.
const PRIM_DISK: u32 = 8u;
// A disk cut in azimuth; `normals` holds the bits of its largest azimuth.
const PRIM_DISK_SECTOR: u32 = 9u;
// Parts of cylinders and cones (cylinder.rs: SIDE, BASE, TOP).
const PART_SIDE: u32 = 0u;
const PART_BASE: u32 = 1u;
const PART_TOP: u32 = 2u;
const TAU: f32 = 6.28318530717959;

// The azimuth atan2(-z, x) about +y in [0, 2 pi) (partial_sphere.rs's phi_of).
fn azimuth_y(x: f32, z: f32) -> f32 {
    let phi = atan2(-z, x);
    return select(phi, phi + TAU, phi < 0.0);
}

// The roots of a t^2 + 2 b t + c = 0, nearer first, and 1 in z where there are any (0 where
// the discriminant is negative). Without the textbook formula's cancellation, as the CPU's
// nearest_quadratic_root; a = 0 leaves the linear root.
fn quadratic_roots(a: f32, b: f32, c: f32) -> vec3<f32> {
    if a == 0.0 {
        if b == 0.0 {
            return vec3<f32>(0.0, 0.0, 0.0);
        }
        let t = -c / (2.0 * b);
        return vec3<f32>(t, t, 1.0);
    }
    let disc = b * b - a * c;
    if disc < 0.0 {
        return vec3<f32>(0.0, 0.0, 0.0);
    }
    let q = -(b + select(sqrt(disc), -sqrt(disc), b < 0.0));
    if q == 0.0 {
        return vec3<f32>(0.0, 0.0, 1.0);
    }
    let x = q / a;
    let y = c / q;
    return vec3<f32>(min(x, y), max(x, y), 1.0);
}

// Where the canonical ray (o, d) meets the plane y = y0 inside the unit disk, within
// (t_min, t_max); -1 for none (cylinder.rs's cap_hit).
fn cap_hit(o: vec3<f32>, d: vec3<f32>, y0: f32, t_min: f32, t_max: f32) -> f32 {
    if d.y == 0.0 {
        return -1.0;
    }
    let t = (y0 - o.y) / d.y;
    if !(t > t_min && t < t_max) {
        return -1.0;
    }
    let x = o.x + t * d.x;
    let z = o.z + t * d.z;
    return select(-1.0, t, x * x + z * z <= 1.0);
}

// The nearest side root of a cylinder (`cone` false) or cone within (t_min, t_max) whose
// point lies between the ends and, for a cut tube, within its azimuths; -1 for none.
fn side_hit(o: vec3<f32>, d: vec3<f32>, cone: bool, phi_max: f32, t_min: f32, t_max: f32)
    -> f32 {
    var a = d.x * d.x + d.z * d.z;
    var b = o.x * d.x + o.z * d.z;
    var c = o.x * o.x + o.z * o.z - 1.0;
    if cone {
        // x^2 + z^2 = w^2 with w = 1 - y.
        let w = 1.0 - o.y;
        a -= d.y * d.y;
        b += w * d.y;
        c = o.x * o.x + o.z * o.z - w * w;
    }
    let roots = quadratic_roots(a, b, c);
    if roots.z == 0.0 {
        return -1.0;
    }
    for (var i = 0u; i < 2u; i += 1u) {
        let t = roots[i];
        let y = o.y + t * d.y;
        if t > t_min && t < t_max && y >= 0.0 && y <= 1.0
            && (phi_max >= TAU || azimuth_y(o.x + t * d.x, o.z + t * d.z) <= phi_max) {
            return t;
        }
    }
    return -1.0;
}

// A cylinder or cone: (t, part) of the nearest hit, its side, then its caps in front of it.
fn hit_round(p: Prim, wo: vec3<f32>, wd: vec3<f32>, t_min: f32, t_max: f32) -> vec2<f32> {
    let r = to_canonical(p, wo, wd);
    let o = r[0];
    let d = r[1];
    let cone = p.kind == PRIM_CONE || p.kind == PRIM_OPEN_CONE;
    var phi_max = TAU;
    if p.kind == PRIM_TUBE {
        phi_max = bitcast<f32>(p.normals);
    }
    var best = vec2<f32>(side_hit(o, d, cone, phi_max, t_min, t_max), f32(PART_SIDE));
    if p.kind == PRIM_CYLINDER || p.kind == PRIM_CONE {
        var limit = t_max;
        if best.x >= 0.0 {
            limit = best.x;
        }
        let base = cap_hit(o, d, 0.0, t_min, limit);
        if base >= 0.0 {
            best = vec2<f32>(base, f32(PART_BASE));
            limit = base;
        }
        if p.kind == PRIM_CYLINDER {
            let top = cap_hit(o, d, 1.0, t_min, limit);
            if top >= 0.0 {
                best = vec2<f32>(top, f32(PART_TOP));
            }
        }
    }
    return best;
}

// The unit cube: (t, face) where the ray enters it, or from inside where it leaves
// (cuboid.rs: face 2 axis + 1 at the axis's maximum, 2 axis at its minimum).
fn hit_box(p: Prim, wo: vec3<f32>, wd: vec3<f32>, t_min: f32, t_max: f32) -> vec2<f32> {
    let r = to_canonical(p, wo, wd);
    let o = r[0];
    let d = r[1];
    var near = -3.4e38;
    var far = 3.4e38;
    var near_face = 0u;
    var far_face = 0u;
    for (var a = 0u; a < 3u; a += 1u) {
        if d[a] == 0.0 {
            if o[a] < 0.0 || o[a] > 1.0 {
                return vec2<f32>(-1.0, 0.0);
            }
            continue;
        }
        let inv = 1.0 / d[a];
        let t_lo = -o[a] * inv;
        let t_hi = (1.0 - o[a]) * inv;
        var t0 = t_hi;
        var f0 = 2u * a + 1u;
        var t1 = t_lo;
        var f1 = 2u * a;
        if t_lo <= t_hi {
            t0 = t_lo;
            f0 = 2u * a;
            t1 = t_hi;
            f1 = 2u * a + 1u;
        }
        if t0 > near {
            near = t0;
            near_face = f0;
        }
        if t1 < far {
            far = t1;
            far_face = f1;
        }
    }
    if near > far {
        return vec2<f32>(-1.0, 0.0);
    }
    if near > t_min && near < t_max {
        return vec2<f32>(near, f32(near_face));
    }
    if far > t_min && far < t_max {
        return vec2<f32>(far, f32(far_face));
    }
    return vec2<f32>(-1.0, 0.0);
}

// The unit disk in z = 0, less its hole, within its azimuths atan2(y, x) (disk.rs); -1 for
// none.
fn hit_disk(p: Prim, wo: vec3<f32>, wd: vec3<f32>, t_min: f32, t_max: f32) -> f32 {
    let r = to_canonical(p, wo, wd);
    let o = r[0];
    let d = r[1];
    if d.z == 0.0 {
        return -1.0;
    }
    let t = -o.z / d.z;
    if !(t > t_min && t < t_max) {
        return -1.0;
    }
    let x = o.x + t * d.x;
    let y = o.y + t * d.y;
    let r2 = x * x + y * y;
    var inner = 0.0;
    var phi_max = TAU;
    if p.kind == PRIM_DISK {
        inner = bitcast<f32>(p.normals);
    } else {
        phi_max = bitcast<f32>(p.normals);
    }
    if r2 > 1.0 || r2 < inner * inner {
        return -1.0;
    }
    if phi_max < TAU {
        var phi = atan2(y, x);
        phi = select(phi, phi + TAU, phi < 0.0);
        if phi > phi_max {
            return -1.0;
        }
    }
    return t;
}

// (t, part) of the ray's hit on an analytic primitive within (t_min, t_max); t < 0 for none.
fn hit_shape(p: Prim, o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32) -> vec2<f32> {
    if p.kind == PRIM_BOX {
        return hit_box(p, o, d, t_min, t_max);
    }
    if p.kind >= PRIM_DISK {
        return vec2<f32>(hit_disk(p, o, d, t_min, t_max), 0.0);
    }
    return hit_round(p, o, d, t_min, t_max);
}

// The outward normal, in canonical space, of part `part` of analytic primitive p at the
// canonical point q (a disk's own side).
fn shape_local_normal(p: Prim, q: vec3<f32>, part: u32) -> vec3<f32> {
    if p.kind == PRIM_BOX {
        var n = vec3<f32>(0.0);
        n[part / 2u] = select(-1.0, 1.0, part % 2u == 1u);
        return n;
    }
    if p.kind >= PRIM_DISK {
        return vec3<f32>(0.0, 0.0, 1.0);
    }
    if part == PART_BASE {
        return vec3<f32>(0.0, -1.0, 0.0);
    }
    if part == PART_TOP {
        return vec3<f32>(0.0, 1.0, 0.0);
    }
    let rho = sqrt(q.x * q.x + q.z * q.z);
    var c = 1.0;
    var s = 0.0;
    if rho > 0.0 {
        c = q.x / rho;
        s = q.z / rho;
    }
    if p.kind == PRIM_CONE || p.kind == PRIM_OPEN_CONE {
        // The gradient of x^2 + z^2 - (1 - y)^2 over its length, up to scale: (cos, 1, sin).
        return vec3<f32>(c, 1.0, s);
    }
    return vec3<f32>(c, 0.0, s);
}

// The unit world normal of analytic primitive p's part `part` at the world point x.
fn shape_normal(p: Prim, x: vec3<f32>, part: u32) -> vec3<f32> {
    let h = vec4<f32>(x, 1.0);
    let q = vec3<f32>(dot(p.r0, h), dot(p.r1, h), dot(p.r2, h));
    let n = shape_local_normal(p, q, part);
    return normalize(p.r0.xyz * n.x + p.r1.xyz * n.y + p.r2.xyz * n.z);
}
