// Batch ray queries: the nearest hit of each ray at one time (conformance tests, `penumbra
// bench`).

struct Ray {
    origin: vec3<f32>,
    t_min: f32,
    dir: vec3<f32>,
    t_max: f32,
}

@group(0) @binding(2) var<storage, read> rays: array<Ray>;
@group(0) @binding(3) var<storage, read_write> hits: array<Hit>;
// The rays' time in x (for moving objects).
@group(0) @binding(4) var<uniform> query: vec4<f32>;

@compute @workgroup_size(64)
fn trace(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= arrayLength(&rays) {
        return;
    }
    let r = rays[i];
    set_ray_time(query.x);
    hits[i] = closest_hit(r.origin, r.dir, r.t_min, r.t_max);
}
