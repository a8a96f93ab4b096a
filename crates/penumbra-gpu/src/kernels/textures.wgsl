// Texture lookups (textures.rs lays out what these read): the CPU's image lookups
// (texture/mip.rs, wrap.rs: wrap modes, bilinear taps between texel centres, trilinear between
// MIP levels, the stored codes decoded through the CPU's own tables), its checkerboard
// (texture/checker.rs) and the ray cone's footprint (texture/footprint.rs). Bindings 10 and 11:
// everything but the texels, and the texels. surface_textures.wgsl puts them on surfaces.

@group(0) @binding(10) var<storage, read> texturing: array<u32>;
@group(0) @binding(11) var<storage, read> texels: array<u32>;

// TexturingHeader's words.
const TXH_MAPS: u32 = 0u;
const TXH_TEXTURES: u32 = 1u;
const TXH_PRIM_DATA: u32 = 2u;
// GpuTexture's words.
const TEXTURE_WORDS: u32 = 48u;
const TX_KIND: u32 = 0u;
const TX_WRAP: u32 = 1u;
const TX_CHANNELS: u32 = 3u;
const TX_BITS: u32 = 4u;
const TX_LEVELS: u32 = 5u;
const TX_SIZE: u32 = 6u;
const TX_LOG2_SIZE: u32 = 8u;
const TX_LOG2_SCALE: u32 = 9u;
const TX_TABLES: u32 = 10u;
const TX_ROW_U: u32 = 12u;
const TX_ROW_V: u32 = 14u;
const TX_OFFSET: u32 = 16u;
const TX_BASE: u32 = 18u;
const TX_FACTOR: u32 = 20u;
const TX_LEVEL_START: u32 = 24u;
const TX_EVEN: u32 = 40u;
const TX_ODD: u32 = 43u;
const TX_SCALE: u32 = 46u;
const TEXTURE_CHECKERBOARD: u32 = 1u;
const WRAP_REPEAT: u32 = 0u;
const WRAP_MIRROR: u32 = 1u;
// A footprint narrower than any texel (Footprint::POINT) and one wider than any image, kept
// finite: WGSL implementations may assume there are no infinities.
const FOOTPRINT_POINT: f32 = -1e30;
const FOOTPRINT_WIDEST: f32 = 1e30;

fn tx_f32(i: u32) -> f32 {
    return bitcast<f32>(texturing[i]);
}

fn tx_vec2(i: u32) -> vec2<f32> {
    return vec2<f32>(tx_f32(i), tx_f32(i + 1u));
}

fn tx_vec3(i: u32) -> vec3<f32> {
    return vec3<f32>(tx_f32(i), tx_f32(i + 1u), tx_f32(i + 2u));
}

// Whether the scene has textures: a real header starts the maps after itself.
fn scene_textured() -> bool {
    return texturing[TXH_MAPS] != 0u;
}

fn texture_record(t: u32) -> u32 {
    return texturing[TXH_TEXTURES] + t * TEXTURE_WORDS;
}

// Stored code k (counted from the texture's first code) of record r.
fn texture_code(r: u32, k: u32) -> u32 {
    let base = texturing[r + TX_BASE];
    if texturing[r + TX_BITS] == 8u {
        return (texels[base + k / 4u] >> (8u * (k % 4u))) & 0xffu;
    }
    return (texels[base + k / 2u] >> (16u * (k % 2u))) & 0xffffu;
}

// Texel (x, y) of a level whose codes start at `start` and whose rows are `width` texels,
// as linear RGBA (Decode::rgba: grey (g, g, g, 1), grey and alpha, RGB with alpha 1). One
// lookup site in a loop: the kernels' code stays small where a driver inlines every call.
fn texel_rgba(r: u32, start: u32, width: u32, x: u32, y: u32) -> vec4<f32> {
    let channels = texturing[r + TX_CHANNELS];
    let k = start + (y * width + x) * channels;
    let colour = texturing[r + TX_TABLES];
    let alpha = texturing[r + TX_TABLES + 1u];
    var v = vec4<f32>(0.0, 0.0, 0.0, 1.0);
    for (var c = 0u; c < channels; c += 1u) {
        let is_alpha = (channels == 2u && c == 1u) || c == 3u;
        let value = tx_f32(select(colour, alpha, is_alpha) + texture_code(r, k + c));
        v[select(c, 3u, is_alpha)] = value;
    }
    if channels <= 2u {
        v = vec4<f32>(v.x, v.x, v.x, v.w);
    }
    return v;
}

struct Taps {
    i0: u32,
    i1: u32,
    weight: f32,
}

// Wrap::linear_taps: the two texels that linear filtering at `coord` blends along an axis of
// n texels, and the second one's weight.
fn linear_taps(wrap: u32, coord: f32, n: u32) -> Taps {
    let last = i32(n) - 1;
    var folded: f32;
    if wrap == WRAP_REPEAT {
        folded = coord - floor(coord);
    } else if wrap == WRAP_MIRROR {
        let m = coord - 2.0 * floor(coord * 0.5);
        folded = select(m, 2.0 - m, m > 1.0);
    } else {
        folded = clamp(coord, -1.0, 2.0);
    }
    let s = folded * f32(n) - 0.5;
    let below = floor(s);
    let weight = s - below;
    // In range whatever the coordinate (NaN included), as the CPU's taps.
    let i = clamp(i32(below), -1, last);
    if wrap == WRAP_REPEAT {
        return Taps(u32(select(min(i, last), last, i < 0)),
            u32(select(max(i + 1, 0), 0, i >= last)), weight);
    }
    return Taps(u32(clamp(i, 0, last)), u32(clamp(i + 1, 0, last)), weight);
}

// MipImage::bilinear in level `level` (at most the last): the four taps' texels blended as
// the CPU blends them (along x, then the two rows).
fn image_bilinear(r: u32, level: u32, uv: vec2<f32>) -> vec4<f32> {
    let w = max(texturing[r + TX_SIZE] >> level, 1u);
    let h = max(texturing[r + TX_SIZE + 1u] >> level, 1u);
    let start = texturing[r + TX_LEVEL_START + level];
    let tx = linear_taps(texturing[r + TX_WRAP], uv.x, w);
    // Rows count from the top of the image, v from its bottom.
    let ty = linear_taps(texturing[r + TX_WRAP + 1u], 1.0 - uv.y, h);
    var t: array<vec4<f32>, 4>;
    for (var i = 0u; i < 4u; i += 1u) {
        t[i] = texel_rgba(r, start, w, select(tx.i0, tx.i1, (i & 1u) != 0u),
            select(ty.i0, ty.i1, i >= 2u));
    }
    return mix(mix(t[0], t[1], tx.weight), mix(t[2], t[3], tx.weight), ty.weight);
}

// MipImage::trilinear: bilinear in the two levels around `lod`, blended by its fraction.
fn image_trilinear(r: u32, uv: vec2<f32>, lod: f32) -> vec4<f32> {
    let last = texturing[r + TX_LEVELS] - 1u;
    var level = 0u;
    var fraction = 0.0;
    if lod >= f32(last) {
        level = last;
    } else if lod > 0.0 {
        let below = floor(lod);
        level = u32(below);
        fraction = lod - below;
    }
    var v: array<vec4<f32>, 2>;
    let n = select(1u, 2u, fraction != 0.0);
    for (var i = 0u; i < n; i += 1u) {
        v[i] = image_bilinear(r, level + i, uv);
    }
    if n == 1u {
        return v[0];
    }
    return mix(v[0], v[1], fraction);
}

// 1 in a checkerboard's odd checks, 0 in the even ones.
fn odd_parity(p: vec2<f32>) -> f32 {
    return f32((i32(floor(p.x)) + i32(floor(p.y))) & 1);
}

// The length of [0, x] in odd stripes [2k + 1, 2k + 2) (x >= 0).
fn odd_length_to(x: f32) -> f32 {
    let periods = floor(0.5 * x);
    return periods + max(x - 2.0 * periods - 1.0, 0.0);
}

// The fraction of [start, start + width] (width > 0) in odd stripes.
fn odd_fraction(start_in: f32, width: f32) -> f32 {
    if !(width < 1e6) || abs(start_in) > 3e38 {
        return 0.5;
    }
    let start = start_in - 2.0 * floor(0.5 * start_in);
    return clamp((odd_length_to(start + width) - odd_length_to(start)) / width, 0.0, 1.0);
}

// Checkerboard::eval: the colour at uv box-filtered over a footprint `log2_width` wide.
fn checkerboard(r: u32, uv: vec2<f32>, log2_width: f32) -> vec4<f32> {
    let scale = tx_vec2(r + TX_SCALE);
    let p = uv * scale;
    var width = 0.0;
    if log2_width > -126.0 {
        width = exp2(min(log2_width, 127.0));
    }
    let half = 0.5 * width * abs(scale);
    let lo = p - half;
    let hi = p + half;
    var odd: f32;
    if !(width > 0.0) || all(floor(lo) == floor(hi)) {
        odd = odd_parity(p);
    } else {
        let fx = odd_fraction(lo.x, 2.0 * half.x);
        let fy = odd_fraction(lo.y, 2.0 * half.y);
        odd = fx + fy - 2.0 * fx * fy;
    }
    return vec4<f32>(mix(tx_vec3(r + TX_EVEN), tx_vec3(r + TX_ODD), odd), 1.0);
}

// Texture::eval: texture t's linear RGBA at uv over a footprint `log2_width` wide in uv
// (FOOTPRINT_POINT: level 0).
fn texture_eval(t: u32, uv: vec2<f32>, log2_width: f32) -> vec4<f32> {
    let r = texture_record(t);
    if texturing[r + TX_KIND] == TEXTURE_CHECKERBOARD {
        return checkerboard(r, uv, log2_width);
    }
    var lod = FOOTPRINT_POINT;
    if log2_width > FOOTPRINT_POINT {
        lod = log2_width + tx_f32(r + TX_LOG2_SIZE) + tx_f32(r + TX_LOG2_SCALE);
    }
    let moved = vec2<f32>(dot(tx_vec2(r + TX_ROW_U), uv), dot(tx_vec2(r + TX_ROW_V), uv))
        + tx_vec2(r + TX_OFFSET);
    let factor = vec4<f32>(tx_vec2(r + TX_FACTOR), tx_vec2(r + TX_FACTOR + 2u));
    return image_trilinear(r, moved, lod) * factor;
}

// Footprint::new: log2 of the width in uv of a cone `width` wide meeting a surface at
// cosine `cos`, where uv area per world area is `ratio`.
fn footprint(width: f32, cos: f32, ratio: f32) -> f32 {
    if !(width > 0.0) || !(ratio > 0.0) {
        return FOOTPRINT_POINT;
    }
    if !(abs(cos) > 0.0) || ratio > 3e38 {
        return FOOTPRINT_WIDEST;
    }
    return log2(width / abs(cos)) + 0.5 * log2(ratio);
}
