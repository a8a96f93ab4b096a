// Cylinders, cones, boxes, disks and ellipsoids as area lights (the CPU's
// Primitive::sample_area and inverse_area_density, and Emitter's for ellipsoids): a point
// uniform by area in the shape's canonical space (shapes.wgsl, the unit sphere), mapped to the
// world, and its density per unit world area from the map.

// The canonical area of analytic primitive p (the unit sphere's 4 pi, a cylinder's side 2 pi
// and caps pi each, a cone's side pi sqrt 2, a box's faces 1, the unit disk less its hole or
// beyond its cut).
fn shape_canonical_area(p: Prim) -> f32 {
    switch p.kind {
        case PRIM_ELLIPSOID: {
            return 2.0 * TAU;
        }
        case PRIM_CYLINDER: {
            return 2.0 * TAU;
        }
        case PRIM_TUBE: {
            return bitcast<f32>(p.normals);
        }
        case PRIM_CONE: {
            return PI * (1.0 + sqrt(2.0));
        }
        case PRIM_OPEN_CONE: {
            return PI * sqrt(2.0);
        }
        case PRIM_BOX: {
            return 6.0;
        }
        case PRIM_DISK: {
            let inner = bitcast<f32>(p.normals);
            return PI * (1.0 - inner * inner);
        }
        default: {
            return 0.5 * bitcast<f32>(p.normals);
        }
    }
}

// A point of the unit disk at height y0 about +y, uniform by area.
fn canonical_cap(u: vec2<f32>, y0: f32) -> vec3<f32> {
    let rho = sqrt(u.x);
    let phi = TAU * u.y;
    return vec3<f32>(rho * cos(phi), y0, -rho * sin(phi));
}

// A point uniform by canonical area on analytic primitive p, from u in [0, 1)^2, and its
// outward canonical normal: the part by u.x in proportion to its area, u.x then stretched
// back to [0, 1) (Geom::sample).
fn shape_canonical_sample(p: Prim, u: vec2<f32>) -> array<vec3<f32>, 2> {
    let k = p.kind;
    if k == PRIM_ELLIPSOID {
        // uniform_sphere: z = 1 - 2 u, the azimuth by v.
        let z = 1.0 - 2.0 * u.x;
        let r = sqrt(max(1.0 - z * z, 0.0));
        let n = vec3<f32>(r * cos(TAU * u.y), r * sin(TAU * u.y), z);
        return array<vec3<f32>, 2>(n, n);
    }
    if k == PRIM_BOX {
        let f = min(u32(u.x * 6.0), 5u);
        let a = min(u.x * 6.0 - f32(f), ONE_MINUS_EPSILON);
        let axis = f / 2u;
        var q = vec3<f32>(0.0);
        q[axis] = select(0.0, 1.0, f % 2u == 1u);
        q[(axis + 1u) % 3u] = a;
        q[(axis + 2u) % 3u] = u.y;
        var n = vec3<f32>(0.0);
        n[axis] = select(-1.0, 1.0, f % 2u == 1u);
        return array<vec3<f32>, 2>(q, n);
    }
    if k == PRIM_DISK || k == PRIM_DISK_SECTOR {
        var inner = 0.0;
        var phi_max = TAU;
        if k == PRIM_DISK {
            inner = bitcast<f32>(p.normals);
        } else {
            phi_max = bitcast<f32>(p.normals);
        }
        let rho = sqrt(inner * inner + u.x * (1.0 - inner * inner));
        let phi = phi_max * u.y;
        return array<vec3<f32>, 2>(vec3<f32>(rho * cos(phi), rho * sin(phi), 0.0),
            vec3<f32>(0.0, 0.0, 1.0));
    }
    let cone = k == PRIM_CONE || k == PRIM_OPEN_CONE;
    var side = TAU;
    if k == PRIM_TUBE {
        side = bitcast<f32>(p.normals);
    } else if cone {
        side = PI * sqrt(2.0);
    }
    let total = shape_canonical_area(p);
    let at = u.x * total;
    if at >= side {
        // A cap: the base first, then a cylinder's top, pi each.
        let rest = at - side;
        let top = k == PRIM_CYLINDER && rest >= PI;
        let a = min(select(rest, rest - PI, top) / PI, ONE_MINUS_EPSILON);
        let y0 = select(0.0, 1.0, top);
        return array<vec3<f32>, 2>(canonical_cap(vec2<f32>(a, u.y), y0),
            vec3<f32>(0.0, select(-1.0, 1.0, top), 0.0));
    }
    let a = min(at / side, ONE_MINUS_EPSILON);
    if cone {
        // The circumference shrinks linearly to the apex: 1 - v = sqrt(1 - u).
        let omv = sqrt(1.0 - u.y);
        let phi = TAU * a;
        let c = cos(phi);
        let s = sin(phi);
        return array<vec3<f32>, 2>(vec3<f32>(omv * c, 1.0 - omv, -omv * s),
            vec3<f32>(c, 1.0, -s) * (1.0 / sqrt(2.0)));
    }
    let phi = side * a;
    let c = cos(phi);
    let s = sin(phi);
    return array<vec3<f32>, 2>(vec3<f32>(c, u.y, -s), vec3<f32>(c, 0.0, -s));
}

// The density per unit world area of shape_canonical_sample mapped to the world, at a point
// of unit world normal n: |cof(W) n| / A for the map's linear part W (rows r0, r1, r2), since
// W stretches canonical area by |det W|^-1 |W^T n_c| = 1 / |cof(W) n|.
fn shape_area_density(p: Prim, n: vec3<f32>) -> f32 {
    let a = p.r0.xyz;
    let b = p.r1.xyz;
    let c = p.r2.xyz;
    let cof_n = vec3<f32>(dot(cross(b, c), n), dot(cross(c, a), n), dot(cross(a, b), n));
    return length(cof_n) / shape_canonical_area(p);
}

// shape_canonical_sample's point and unit normal in the world.
fn shape_sample(p: Prim, u: vec2<f32>) -> array<vec3<f32>, 2> {
    let s = shape_canonical_sample(p, u);
    let a = p.r0.xyz;
    let b = p.r1.xyz;
    let c = p.r2.xyz;
    // W^-1 = [b x c | c x a | a x b] / det W, applied to the point less the translation.
    let v = s[0] - vec3<f32>(p.r0.w, p.r1.w, p.r2.w);
    let x = (cross(b, c) * v.x + cross(c, a) * v.y + cross(a, b) * v.z) / dot(a, cross(b, c));
    let n = normalize(a * s[1].x + b * s[1].y + c * s[1].z);
    return array<vec3<f32>, 2>(x, n);
}
