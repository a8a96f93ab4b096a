// Normal and bump maps (scene/texturing.rs): the tangent frame at a hit (the mesh's own
// tangents where it has them, else from dp/du and dp/dv) and the shading normal they bend.

// glam's Vec3::any_orthonormal_pair of a unit n (Duff et al. 2017).
fn orthonormal_pair(n: vec3<f32>) -> array<vec3<f32>, 2> {
    let sign = select(-1.0, 1.0, n.z >= 0.0);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    return array<vec3<f32>, 2>(vec3<f32>(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        vec3<f32>(b, sign + n.y * n.y * a, -n.y));
}

// dp/du and dp/dv at a hit at x (texturing.rs's triangle_derivatives and sphere_point).
fn surface_derivatives(hit: Hit, x: vec3<f32>) -> array<vec3<f32>, 2> {
    let at = prim_data(hit.prim);
    let p = prim_record(hit.prim);
    if p.kind == PRIM_TRIANGLE {
        let duv1 = tx_vec2(at + 2u) - tx_vec2(at);
        let duv2 = tx_vec2(at + 4u) - tx_vec2(at);
        let dp1 = p.r1.xyz;
        let dp2 = p.r2.xyz;
        let det = duv1.x * duv2.y - duv1.y * duv2.x;
        if abs(det) > 1e-20 {
            let inv = 1.0 / det;
            return array<vec3<f32>, 2>((dp1 * duv2.y - dp2 * duv1.y) * inv,
                (dp2 * duv1.x - dp1 * duv2.x) * inv);
        }
        // Degenerate texture coordinates: any frame in the plane.
        let c = cross(dp1, dp2);
        let len = length(c);
        return orthonormal_pair(select(vec3<f32>(0.0), c / len, len > 0.0));
    }
    let radius = tx_f32(at + 3u);
    var d = built_point(hit.prim, x) - tx_vec3(at);
    let len = length(d);
    d = select(vec3<f32>(0.0), d / len, len > 0.0);
    let sin_theta = sqrt(max(1.0 - d.y * d.y, 0.0));
    let phi = atan2(d.x, -d.z);
    let dpdu = vec3<f32>(cos(phi), 0.0, sin(phi)) * (2.0 * PI * radius * sin_theta);
    let dpdv = vec3<f32>(-d.y * sin(phi), sin_theta, d.y * cos(phi)) * (PI * radius);
    return array<vec3<f32>, 2>(moved_vector(hit.prim, dpdu), moved_vector(hit.prim, dpdv));
}

// The tangent frame (tangent, bitangent, normal) about the shading normal n: the mesh's own
// interpolated tangent made orthogonal to n, the bitangent its sign times n x t
// (mesh_tangent_frame); else tangent_frame's: dp/du made orthogonal to n, n x t turned
// toward dp/dv.
fn normal_map_frame(hit: Hit, x: vec3<f32>, n: vec3<f32>) -> array<vec3<f32>, 3> {
    let at = prim_data(hit.prim);
    if prim_record(hit.prim).kind == PRIM_TRIANGLE && texturing[at + 6u] != 0u {
        let c0 = vec4<f32>(tx_vec3(at + 7u), tx_f32(at + 10u));
        let c1 = vec4<f32>(tx_vec3(at + 11u), tx_f32(at + 14u));
        let c2 = vec4<f32>(tx_vec3(at + 15u), tx_f32(at + 18u));
        let interpolated = c0 * (1.0 - hit.u - hit.v) + c1 * hit.u + c2 * hit.v;
        let t = vec4<f32>(moved_vector(hit.prim, interpolated.xyz), interpolated.w);
        let along = t.xyz - n * dot(n, t.xyz);
        let len = length(along);
        if len > 0.0 && len < 3e38 {
            let tangent = along / len;
            return array<vec3<f32>, 3>(tangent, cross(n, tangent) * select(1.0, -1.0, t.w < 0.0), n);
        }
    }
    let d = surface_derivatives(hit, x);
    var t = d[0] - n * dot(n, d[0]);
    let len = length(t);
    if len > 0.0 && len < 3e38 {
        t = t / len;
    } else {
        t = orthonormal_pair(n)[1];
    }
    let b = cross(n, t);
    return array<vec3<f32>, 3>(t, select(b, -b, dot(b, d[1]) < 0.0), n);
}

// bend_normal: the tangent-space normal t in `frame`, kept on the geometric side of `ng`
// (mirrored through the surface where it points below); `ns` where it has no length.
fn bend_normal(ns: vec3<f32>, ng: vec3<f32>, frame: array<vec3<f32>, 3>, t: vec3<f32>)
    -> vec3<f32> {
    let n = frame[0] * t.x + frame[1] * t.y + frame[2] * t.z;
    let len = length(n);
    if !(len > 0.0) || len > 3e38 {
        return ns;
    }
    let u = n / len;
    if dot(u, ng) < 0.0 {
        return normalize(u - ng * (2.0 * dot(u, ng)));
    }
    return u;
}

// bump: the normal tilted by the height change over a texel along u (h_u) and v (h_v) from
// h0, times `scale`; `ns` where the tilted normal has no length or leaves the surface's side.
fn bump_normal(ns: vec3<f32>, ng: vec3<f32>, frame: array<vec3<f32>, 3>, h0: f32, h_u: f32,
    h_v: f32, scale: f32) -> vec3<f32> {
    let n = frame[2] - (frame[0] * (h_u - h0) + frame[1] * (h_v - h0)) * scale;
    let len = length(n);
    if !(len > 0.0) || len > 3e38 {
        return ns;
    }
    let bent = n / len;
    return select(ns, bent, dot(bent, ng) > 0.0);
}
