// Texture lookups one by one (texture_probe.rs): the tests compare them with the CPU's.

struct Probe {
    uv: vec2<f32>,
    log2_width: f32,
    texture: u32,
}

@group(0) @binding(2) var<storage, read> probes: array<Probe>;
@group(0) @binding(3) var<storage, read_write> probed: array<vec4<f32>>;

@compute @workgroup_size(64)
fn probe(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= arrayLength(&probes) {
        return;
    }
    let p = probes[i];
    probed[i] = texture_eval(p.texture, p.uv, p.log2_width);
}
