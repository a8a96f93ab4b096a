// The camera and the entry point every integrator's kernel shares: a thread per pixel (of
// the dispatch's rows) takes the dispatch's samples one after another, each a camera ray
// through the pixel filter's offset given to the integrator's `radiance` (the one function
// each integrator's file defines), and adds their weighted values to the pixel's f32
// accumulator one by one, starting from what it holds (no atomics: one thread owns a pixel),
// so that the sums do not depend on how the samples were split into dispatches; and their
// squares to `squares` where the variance is asked for.

@group(0) @binding(13) var<storage, read_write> squares: array<vec4<f32>>;
// Adaptive sampling's state of each pixel (`adaptive.rs`), two vec4s: the sum of its squared
// pass sums, then the sum of the pass in progress with, in w, 1 while the pixel samples and 0
// once it has stopped. A stand-in without adaptive sampling.
@group(0) @binding(15) var<storage, read_write> adaptive_state: array<vec4<f32>>;

// The samples of a pass (the CPU's `PASS_SAMPLES`), whose sums adaptive sampling squares.
const PASS_SAMPLES: u32 = 16u;

// 1 where the driver has cut this thread's loops, else 0. Mesa's llvmpipe (lavapipe) ends
// every loop of a thread once its loops have run 65535 iterations in all; a loop of
// `params.loop_probe` (2) iterations, which the compiler cannot unroll, then stops after one.
fn loops_cut() -> f32 {
    if params.loop_probe == 0u {
        return 0.0;
    }
    var n = 0u;
    loop {
        n += 1u;
        if n >= params.loop_probe {
            break;
        }
    }
    return select(0.0, 1.0, n < params.loop_probe);
}

fn pixel_active(pixel: u32) -> bool {
    return params.adaptive == 0u || adaptive_state[2u * pixel + 1u].w != 0.0;
}

fn camera_ray(x: f32, y: f32, lens: vec2<f32>) -> array<vec3<f32>, 2> {
    let centre = normalize(params.c0 + params.cx * x + params.cy * y);
    if params.has_lens == 0u {
        let origin = params.eye + params.origin_dx * x + params.origin_dy * y;
        return array<vec3<f32>, 2>(origin, centre);
    }
    let focus = params.eye + centre * (params.focus_distance / dot(centre, params.view));
    let dl = concentric_disk(lens) * params.lens_radius;
    let origin = params.eye + params.lens_u * dl.x + params.lens_v * dl.y;
    return array<vec3<f32>, 2>(origin, normalize(focus - origin));
}

struct CameraSample {
    o: vec3<f32>,
    d: vec3<f32>,
    // The pixel filter's weight.
    weight: f32,
}

// The camera ray of pixel `id`'s sample drawn from `r` (its position in the pixel, its point
// on the lens, its time, which is set as the ray's), and its filter weight; `r` goes on to the
// rest of the sample.
fn camera_sample(id: vec2<u32>, r: ptr<function, Rng>) -> CameraSample {
    let u = next_2d(r);
    var offset = vec3<f32>(0.0, 0.0, 1.0);
    if params.spp > 1u {
        offset = filter_sample(u);
    }
    var lens = vec2<f32>(0.5);
    if params.has_lens != 0u {
        lens = next_2d(r);
    }
    var time = params.shutter.x;
    if params.shutter.y > params.shutter.x {
        time += (params.shutter.y - params.shutter.x) * next_f32(r);
    }
    set_ray_time(time);
    let ray = camera_ray(f32(id.x) + 0.5 + offset.x, f32(id.y) + 0.5 + offset.y, lens);
    return CameraSample(ray[0], ray[1], offset.z);
}

// The pixel of thread `id` of a dispatch over the rows from `params.row_start`.
fn dispatch_pixel(id: vec3<u32>) -> vec2<u32> {
    return vec2<u32>(id.x, id.y + params.row_start);
}

@compute @workgroup_size(8, 8)
fn render(@builtin(global_invocation_id) id: vec3<u32>) {
    let xy = dispatch_pixel(id);
    if xy.x >= params.width || xy.y >= params.height {
        return;
    }
    let pixel = xy.y * params.width + xy.x;
    if !pixel_active(pixel) {
        return;
    }
    let held = accum[pixel];
    var sum = held.xyz;
    var sum_squares = vec3<f32>(0.0);
    if params.aovs != 0u {
        sum_squares = squares[pixel].xyz;
    }
    var pass_squares = vec3<f32>(0.0);
    var pass_sum = vec3<f32>(0.0);
    if params.adaptive != 0u {
        pass_squares = adaptive_state[2u * pixel].xyz;
        pass_sum = adaptive_state[2u * pixel + 1u].xyz;
    }
    for (var k = 0u; k < params.sample_count; k += 1u) {
        let sample = params.sample_start + k;
        var r = rng_start(pixel, sample);
        let c = camera_sample(xy, &r);
        let l = radiance(c.o, c.d, &r) * c.weight;
        sum += l;
        sum_squares += l * l;
        if params.adaptive != 0u {
            pass_sum += l;
            if (sample + 1u) % PASS_SAMPLES == 0u {
                pass_squares += pass_sum * pass_sum;
                pass_sum = vec3<f32>(0.0);
            }
        }
    }
    // w: whether the driver ever cut a thread's loops here (the host refuses the image).
    accum[pixel] = vec4<f32>(sum, max(held.w, loops_cut()));
    if params.aovs != 0u {
        squares[pixel] = vec4<f32>(sum_squares, 0.0);
    }
    if params.adaptive != 0u {
        adaptive_state[2u * pixel] = vec4<f32>(pass_squares, 0.0);
        adaptive_state[2u * pixel + 1u] = vec4<f32>(pass_sum, 1.0);
    }
}
