// Moving objects (math/motion.rs): a moving primitive's record holds it where it was built
// (at shutter open) and the bits of its kind above KIND_BITS name its motion plus one. At the
// ray's time the record is displaced by D = M(time) open^-1, M interpolating translation and
// stretch linearly and rotation by slerp (Shoemake and Duff), as the CPU's Motion does.

struct Motion {
    // Translation at open; w the angle between the two rotations.
    t0: vec4<f32>,
    q0: vec4<f32>,
    t1: vec4<f32>,
    // On q0's side of the sphere of rotations (the shorter arc).
    q1: vec4<f32>,
    // Stretch at open and at close, by columns.
    s0: array<vec4<f32>, 3>,
    s1: array<vec4<f32>, 3>,
    // Rows of the open transform's inverse, the translation in w.
    open_inverse: array<vec4<f32>, 3>,
    shutter: vec4<f32>,
}

@group(0) @binding(12) var<storage, read> motions: array<Motion>;

// Whether the scene has moving objects: a pipeline constant, so that a static scene's kernel
// compiles none of the code below into its walks.
override MOTION: bool = false;

const KIND_BITS: u32 = 8u;
const KIND_MASK: u32 = 0xffu;

// The time of the ray being traced: the camera sample's, kept by its whole path.
var<private> ray_time: f32 = 0.0;
// The displacement of motion `moved_motion` at ray_time and its inverse, as the rows of
// affine maps (the linear part's row in xyz, the translation in w): computed once a path for
// the last motion met.
var<private> moved_motion: u32 = NONE;
var<private> moved_to: array<vec4<f32>, 3>;
var<private> moved_from: array<vec4<f32>, 3>;

fn set_ray_time(time: f32) {
    ray_time = time;
    moved_motion = NONE;
}

// glam's Mat3::from_quat of the unit quaternion q = (x, y, z, w).
fn quat_matrix(q: vec4<f32>) -> mat3x3<f32> {
    let x2 = q.x + q.x;
    let y2 = q.y + q.y;
    let z2 = q.z + q.z;
    let xx = q.x * x2;
    let xy = q.x * y2;
    let xz = q.x * z2;
    let yy = q.y * y2;
    let yz = q.y * z2;
    let zz = q.z * z2;
    let wx = q.w * x2;
    let wy = q.w * y2;
    let wz = q.w * z2;
    return mat3x3<f32>(vec3<f32>(1.0 - (yy + zz), xy + wz, xz - wy),
        vec3<f32>(xy - wz, 1.0 - (xx + zz), yz + wx), vec3<f32>(xz + wy, yz - wx, 1.0 - (xx + yy)));
}

// Makes moved_to and moved_from motion m's displacement at ray_time and its inverse.
fn displace(m: u32) {
    if m == moved_motion {
        return;
    }
    moved_motion = m;
    let r = motions[m];
    let span = r.shutter.y - r.shutter.x;
    var f = 0.0;
    if span > 0.0 {
        f = clamp((ray_time - r.shutter.x) / span, 0.0, 1.0);
    }
    let theta = r.t0.w;
    var q = normalize(mix(r.q0, r.q1, f));
    if theta > 1e-3 {
        q = (r.q0 * sin(theta * (1.0 - f)) + r.q1 * sin(theta * f)) / sin(theta);
    }
    let s = mat3x3<f32>(mix(r.s0[0], r.s1[0], f).xyz, mix(r.s0[1], r.s1[1], f).xyz,
        mix(r.s0[2], r.s1[2], f).xyz);
    let lin = quat_matrix(q) * s;
    let oi = transpose(mat3x3<f32>(r.open_inverse[0].xyz, r.open_inverse[1].xyz,
        r.open_inverse[2].xyz));
    let oi_t = vec3<f32>(r.open_inverse[0].w, r.open_inverse[1].w, r.open_inverse[2].w);
    let d = lin * oi;
    let d_t = lin * oi_t + mix(r.t0.xyz, r.t1.xyz, f);
    let rows = transpose(d);
    moved_to = array<vec4<f32>, 3>(vec4<f32>(rows[0], d_t.x), vec4<f32>(rows[1], d_t.y),
        vec4<f32>(rows[2], d_t.z));
    // The inverse's rows from the columns a, b, c: (b x c, c x a, a x b) / det.
    let inv_det = 1.0 / dot(d[0], cross(d[1], d[2]));
    let i0 = cross(d[1], d[2]) * inv_det;
    let i1 = cross(d[2], d[0]) * inv_det;
    let i2 = cross(d[0], d[1]) * inv_det;
    moved_from = array<vec4<f32>, 3>(vec4<f32>(i0, -dot(i0, d_t)), vec4<f32>(i1, -dot(i1, d_t)),
        vec4<f32>(i2, -dot(i2, d_t)));
}

fn apply_rows(rows: array<vec4<f32>, 3>, x: vec4<f32>) -> vec3<f32> {
    return vec3<f32>(dot(rows[0], x), dot(rows[1], x), dot(rows[2], x));
}

// A row of a map from the world (as built) composed with moved_from: the same map of the
// world at the ray's time.
fn after_moved_from(row: vec4<f32>) -> vec4<f32> {
    return row.x * moved_from[0] + row.y * moved_from[1] + row.z * moved_from[2]
        + vec4<f32>(0.0, 0.0, 0.0, row.w);
}

// Whether primitive i moves; if so, moved_to and moved_from hold its displacement.
fn moving(i: u32) -> bool {
    if !MOTION {
        return false;
    }
    let m = prims[i].kind >> KIND_BITS;
    if m == 0u {
        return false;
    }
    displace(m - 1u);
    return true;
}

// Primitive i's record as it lies at the ray's time, its kind without the motion. Every
// kernel reads records through here.
fn prim_record(i: u32) -> Prim {
    var p = prims[i];
    let m = p.kind >> KIND_BITS;
    if !MOTION || m == 0u {
        return p;
    }
    displace(m - 1u);
    p.kind = p.kind & KIND_MASK;
    if p.kind == PRIM_TRIANGLE {
        p.r0 = vec4<f32>(apply_rows(moved_to, vec4<f32>(p.r0.xyz, 1.0)), 0.0);
        p.r1 = vec4<f32>(apply_rows(moved_to, vec4<f32>(p.r1.xyz, 0.0)), 0.0);
        p.r2 = vec4<f32>(apply_rows(moved_to, vec4<f32>(p.r2.xyz, 0.0)), 0.0);
    } else {
        // The other moving kinds' rows map the world to a canonical space.
        p.r0 = after_moved_from(p.r0);
        p.r1 = after_moved_from(p.r1);
        p.r2 = after_moved_from(p.r2);
    }
    return p;
}

// Where the point x on primitive i at the ray's time was built.
fn built_point(i: u32, x: vec3<f32>) -> vec3<f32> {
    if !moving(i) {
        return x;
    }
    return apply_rows(moved_from, vec4<f32>(x, 1.0));
}

// The vector v of primitive i as built, moved to the ray's time.
fn moved_vector(i: u32, v: vec3<f32>) -> vec3<f32> {
    if !moving(i) {
        return v;
    }
    return apply_rows(moved_to, vec4<f32>(v, 0.0));
}

// The normal n of primitive i as built, moved to the ray's time (by the inverse transpose;
// not normalised).
fn moved_normal(i: u32, n: vec3<f32>) -> vec3<f32> {
    if !moving(i) {
        return n;
    }
    return moved_from[0].xyz * n.x + moved_from[1].xyz * n.y + moved_from[2].xyz * n.z;
}
