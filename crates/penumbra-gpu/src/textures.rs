//! Textures for the kernels (`kernels/textures.wgsl`): the scene's images and checkerboards,
//! the maps of its materials and the texture coordinates of its primitives, flattened into two
//! `u32` arrays.
//!
//! Texels stay the CPU's stored codes (8 or 16 bits a channel, the file's 1 to 4 channels,
//! packed four or two to a word), every MIP level the CPU built, and the kernels decode them
//! through the CPU's own tables (uploaded beside them): each texel then decodes to exactly the
//! CPU's value, sRGB included, at a quarter of the memory of f32 RGBA. Everything else
//! (a header, the material maps, the texture records, the primitives' texture coordinates and
//! the decoding tables) lies in the other array ([`Texturing::words`]), found through
//! [`TexturingHeader`].

use crate::error::{GpuError, Result};
use crate::layout::{prim_kind, GpuPrim, NONE};
use crate::scene::SceneData;
use bytemuck::{Pod, Zeroable};
use penumbra::light::Emitter;
use penumbra::material::{AlphaMode, BrdfKind, Material, MaterialMaps, TextureSlot};
use penumbra::scene::{EmissionMap, EmissionUv, Scene, Shape};
use penumbra::texture::{LevelCodes, Texture, Wrap};

/// Where the parts of [`Texturing::words`] start (word indices).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct TexturingHeader {
    /// The material maps ([`MAP_WORDS`] a material, the black material last).
    pub maps_at: u32,
    /// The texture records ([`GpuTexture`]).
    pub textures_at: u32,
    /// Per primitive (traversal order), where its surface data starts, or [`NONE`]: a
    /// triangle's three corners' uv (six values) and its tangents (a flag, then three corners'
    /// xyz and sign where its mesh has them), an ellipsoid's centre, radius and curvature
    /// (five values).
    pub prim_data_at: u32,
    /// Number of textures.
    pub texture_count: u32,
    /// 1 when some used material may let rays through (`Material::may_be_transparent`).
    pub see_through: u32,
    /// Per emitter (the CPU's order), where its emission map's data start, or [`NONE`]:
    /// the binding, then 0 and a triangle's corners' uv, or 1 and a sphere's centre.
    pub emission_maps_at: u32,
}
const _: () = assert!(std::mem::size_of::<TexturingHeader>() == 24);

/// Words of a material's maps: one texture binding per parameter in the order of
/// [`map_slot`], a flag word ([`map_flag`]), and how the material lets rays through.
pub const MAP_WORDS: usize = 16;

/// The parameters the GPU textures, in their order in a material's maps.
pub mod map_slot {
    /// Diffuse reflectance (the base colour under `brdf pbr`).
    pub const DIFFUSE: usize = 0;
    /// Specular reflectance.
    pub const SPECULAR: usize = 1;
    /// Roughness.
    pub const ROUGHNESS: usize = 2;
    /// Metalness.
    pub const METALLIC: usize = 3;
    /// The Phong exponent's scale.
    pub const SHININESS: usize = 4;
    /// `brdf pbr`'s transmission.
    pub const TRANSMISSION: usize = 5;
    /// The flag word.
    pub const FLAGS: usize = 6;
    /// Opacity (`alphamap`, glTF's base colour alpha): a binding.
    pub const ALPHA: usize = 7;
    /// The constant opacity (f32).
    pub const OPACITY: usize = 8;
    /// A cut-out's cutoff (f32).
    pub const CUTOFF: usize = 9;
    /// 1 for stochastic opacity (`AlphaMode::Blend`), 0 for a cut-out.
    pub const BLEND: usize = 10;
    /// 1 when rays see both sides.
    pub const DOUBLE_SIDED: usize = 11;
    /// The normal or bump map: a binding ([`super::map_flag`] says which).
    pub const NORMAL: usize = 12;
    /// `MaterialMaps::bump_scale` (f32).
    pub const BUMP_SCALE: usize = 13;
    /// A bump map's texel size in uv (two f32: `Texture::texel_size`).
    pub const TEXEL: usize = 14;
}

/// The bits of a material's flag word.
pub mod map_flag {
    /// Some parameter's map is bound.
    pub const TEXTURED: u32 = 1;
    /// Rays may pass through the surface (`Material::may_be_transparent`).
    pub const SEE_THROUGH: u32 = 2;
    /// The normal binding is a tangent-space normal map.
    pub const NORMAL_MAP: u32 = 4;
    /// The normal binding is a bump (height) map.
    pub const BUMP_MAP: u32 = 8;
}

/// The kinds of [`GpuTexture`].
pub mod texture_kind {
    /// An image with its MIP pyramid.
    pub const IMAGE: u32 = 0;
    /// A procedural checkerboard.
    pub const CHECKERBOARD: u32 = 1;
}

/// The most MIP levels an image has (32768 texels a side: 16).
pub const MAX_LEVELS: usize = 16;

/// A texture as the kernels read it.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuTexture {
    /// One of [`texture_kind`].
    pub kind: u32,
    /// Wrap along u and along v: 0 repeat, 1 mirror, 2 clamp.
    pub wrap: [u32; 2],
    /// Channels a texel stores (1 to 4).
    pub channels: u32,
    /// Bits a channel (8 or 16).
    pub bits: u32,
    /// MIP levels.
    pub levels: u32,
    /// Level 0's width and height.
    pub size: [u32; 2],
    /// 0.5 log2(width height) (`MipImage::lod`).
    pub log2_size: f32,
    /// The uv transform's length scale, as a log2 (`UvTransform::log2_length_scale`).
    pub log2_scale: f32,
    /// Where the colour channels' and the alpha channel's decoding tables start.
    pub tables: [u32; 2],
    /// The uv transform's rows and offset: uv' = (row_u . uv, row_v . uv) + offset.
    pub row_u: [f32; 2],
    /// Second row.
    pub row_v: [f32; 2],
    /// Offset.
    pub offset: [f32; 2],
    /// The first word of its texels in the texel array.
    pub base: u32,
    /// Padding.
    pub pad: u32,
    /// The factor multiplying the linear texels.
    pub factor: [f32; 4],
    /// Where each level's codes start, counted in codes from `base`.
    pub level_start: [u32; MAX_LEVELS],
    /// A checkerboard's even and odd colours (linear) and checks per unit of u and v.
    pub even: [f32; 3],
    /// Odd colour.
    pub odd: [f32; 3],
    /// Checks per unit.
    pub scale: [f32; 2],
}
const _: () = assert!(std::mem::size_of::<GpuTexture>() == 48 * 4);

/// The scene's textures for the kernels: [`Texturing::words`] at binding 9 of the path
/// kernel, [`Texturing::texels`] at binding 10. Both empty in a scene without textures.
#[derive(Debug, Default)]
pub struct Texturing {
    /// Header, material maps, texture records, primitive data and decoding tables.
    pub words: Vec<u32>,
    /// Every image's codes, level after level, packed into words.
    pub texels: Vec<u32>,
}

/// Why the GPU cannot texture `m` as the CPU does, if it cannot; binding set 1 is checked
/// by the caller first.
pub fn check_maps(m: &Material) -> Result<()> {
    let unsupported = |what: &str| Err(GpuError::Unsupported(what.to_string()));
    let maps = &m.maps;
    if maps.vertex_color || maps.vertex_alpha {
        return unsupported("vertex colours (glTF COLOR_0)");
    }
    if m.brdf != BrdfKind::Pbr
        && (m.is_dielectric() || maps.transmission.is_some())
        && *maps != MaterialMaps::NONE
    {
        return unsupported("textured dielectrics (transmission under brdf phong or ggx)");
    }
    Ok(())
}

/// A texture binding's word: the texture's index, its channel above bit 24.
fn slot_word(slot: Option<TextureSlot>) -> u32 {
    slot.map_or(NONE, |s| s.texture | (s.channel as u32) << 24)
}

/// A material's maps as the kernels read them (`textures`: the scene's); all unbound where
/// the GPU cannot texture it (a material the scene declares but does not use).
fn map_words(m: &Material, textures: &[Texture]) -> [u32; MAP_WORDS] {
    let mut w = [NONE; MAP_WORDS];
    w[map_slot::FLAGS] = 0;
    if check_maps(m).is_err() || m.maps.reads_uv_set1() {
        return w;
    }
    let maps = &m.maps;
    w[map_slot::DIFFUSE] = slot_word(maps.diffuse);
    w[map_slot::SPECULAR] = slot_word(maps.specular);
    w[map_slot::ROUGHNESS] = slot_word(maps.roughness);
    w[map_slot::METALLIC] = slot_word(maps.metallic);
    w[map_slot::SHININESS] = slot_word(maps.shininess);
    w[map_slot::TRANSMISSION] = slot_word(maps.transmission);
    if w[..map_slot::FLAGS].iter().any(|&s| s != NONE) {
        w[map_slot::FLAGS] |= map_flag::TEXTURED;
    }
    if m.may_be_transparent() {
        w[map_slot::FLAGS] |= map_flag::SEE_THROUGH;
    }
    w[map_slot::ALPHA] = slot_word(maps.alpha);
    w[map_slot::OPACITY] = m.opacity.to_bits();
    (w[map_slot::CUTOFF], w[map_slot::BLEND]) = match m.alpha_mode {
        AlphaMode::Mask(cutoff) => (cutoff.to_bits(), 0),
        AlphaMode::Blend => (0, 1),
    };
    w[map_slot::DOUBLE_SIDED] = m.double_sided as u32;
    // The normal map wins where both are bound, as on the CPU.
    if let Some(slot) = maps.normal.or(maps.bump) {
        w[map_slot::NORMAL] = slot_word(Some(slot));
        w[map_slot::FLAGS] |= match maps.normal {
            Some(_) => map_flag::NORMAL_MAP,
            None => map_flag::BUMP_MAP,
        };
        let texel = textures[slot.texture as usize].texel_size();
        w[map_slot::TEXEL] = texel.x.to_bits();
        w[map_slot::TEXEL + 1] = texel.y.to_bits();
    }
    w[map_slot::BUMP_SCALE] = maps.bump_scale.to_bits();
    w
}

fn wrap_code(w: Wrap) -> u32 {
    match w {
        Wrap::Repeat => 0,
        Wrap::Mirror => 1,
        Wrap::Clamp => 2,
    }
}

/// The decoding tables uploaded so far, by their address (the CPU's tables are statics).
struct Tables<'a> {
    words: &'a mut Vec<u32>,
    placed: Vec<(*const f32, u32)>,
}

impl Tables<'_> {
    fn place(&mut self, table: &'static [f32]) -> u32 {
        if let Some(&(_, at)) = self.placed.iter().find(|(p, _)| *p == table.as_ptr()) {
            return at;
        }
        let at = self.words.len() as u32;
        self.words.extend(table.iter().map(|v| v.to_bits()));
        self.placed.push((table.as_ptr(), at));
        at
    }
}

/// Appends `codes` to `texels` from a word boundary; returns the first word.
fn pack_codes(texels: &mut Vec<u32>, codes: &[LevelCodes<'_>]) -> u32 {
    let base = texels.len() as u32;
    let mut bytes: Vec<u8> = Vec::new();
    for c in codes {
        match c {
            LevelCodes::U8(v) => bytes.extend_from_slice(v),
            LevelCodes::U16(v) => bytes.extend(v.iter().flat_map(|x| x.to_le_bytes())),
        }
    }
    bytes.resize(bytes.len().next_multiple_of(4), 0);
    texels.extend(
        bytes
            .chunks_exact(4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
    );
    base
}

/// The record of `texture`, its texels appended to `texels` and its tables placed.
fn texture_record(texture: &Texture, texels: &mut Vec<u32>, tables: &mut Tables) -> GpuTexture {
    match texture {
        Texture::Image {
            image,
            wrap,
            transform,
            factor,
        } => {
            let levels = image.levels();
            let codes: Vec<LevelCodes<'_>> = (0..levels).map(|l| image.level_codes(l)).collect();
            let mut level_start = [0u32; MAX_LEVELS];
            let mut at = 0usize;
            for (l, c) in codes.iter().enumerate() {
                level_start[l] = at as u32;
                at += match c {
                    LevelCodes::U8(v) => v.len(),
                    LevelCodes::U16(v) => v.len(),
                };
            }
            GpuTexture {
                kind: texture_kind::IMAGE,
                wrap: [wrap_code(wrap.u), wrap_code(wrap.v)],
                channels: image.channels() as u32,
                bits: image.bits_per_channel(),
                levels: levels as u32,
                size: [image.width(), image.height()],
                log2_size: (0.5 * (image.width() as f64 * image.height() as f64).log2()) as f32,
                log2_scale: transform.log2_length_scale(),
                tables: [
                    tables.place(image.decode_table(false)),
                    tables.place(image.decode_table(true)),
                ],
                row_u: transform.row_u.to_array(),
                row_v: transform.row_v.to_array(),
                offset: transform.offset.to_array(),
                base: pack_codes(texels, &codes),
                factor: factor.to_array(),
                level_start,
                ..GpuTexture::default()
            }
        }
        Texture::Checkerboard(board) => GpuTexture {
            kind: texture_kind::CHECKERBOARD,
            even: board.even.to_array(),
            odd: board.odd.to_array(),
            scale: board.scale.to_array(),
            ..GpuTexture::default()
        },
    }
}

/// The surface data of primitive `prim` (from (object, primitive) `origin` of the CPU
/// scene): a textured triangle's corners' uv, in the corner order of the GPU record (a
/// mirroring instance swaps two), then 1 and its corners' world-space tangents (xyz, sign)
/// where its mesh has them, else 0; or an ellipsoid's centre, radius and curvature.
fn prim_data(scene: &Scene, prim: &GpuPrim, (object, t): (u32, u32)) -> Option<Vec<f32>> {
    let object = &scene.objects[object as usize];
    match &object.shape {
        Shape::Mesh { mesh, to_world } => {
            let mesh = &scene.meshes[*mesh as usize].mesh;
            let mut uv = mesh.uv_set_corners(0, t)?;
            let mut tangents = mesh.tangent_corners(t);
            if let (Some(m), Some(c)) = (to_world, &mut tangents) {
                // penumbra's world_tangent: the vector moved, the sign flipped by a mirror.
                let sign = if m.matrix().determinant() < 0.0 {
                    -1.0
                } else {
                    1.0
                };
                *c = c.map(|v| m.vector(v.truncate()).extend(v.w * sign));
            }
            if to_world.is_some_and(|m| m.matrix().determinant() < 0.0) {
                uv.swap(1, 2);
                if let Some(c) = &mut tangents {
                    c.swap(1, 2);
                }
            }
            let mut d: Vec<f32> = uv.iter().flat_map(|v| v.to_array()).collect();
            d.push(f32::from_bits(tangents.is_some() as u32));
            if let Some(c) = tangents {
                d.extend(c.iter().flat_map(|v| v.to_array()));
            }
            Some(d)
        }
        Shape::Sphere(s) => Some(vec![s.center.x, s.center.y, s.center.z, s.radius, {
            1.0 / s.radius
        }]),
        Shape::Ellipsoid(e) => {
            let c = e.to_world.point(e.sphere.center);
            let scale = e.to_world.ball_half_extent();
            let curvature = 1.0 / (e.sphere.radius * (scale.x * scale.y * scale.z).cbrt());
            Some(vec![c.x, c.y, c.z, e.sphere.radius, curvature])
        }
        _ => {
            debug_assert_ne!(prim.shape_kind(), prim_kind::TRIANGLE);
            None
        }
    }
}

/// The words of an emitter's emission map: the binding, then how its points find their uv.
fn emission_map_words(map: &EmissionMap) -> Vec<u32> {
    let mut w = vec![slot_word(Some(map.slot))];
    match map.uv {
        EmissionUv::Corners(uv) => {
            w.push(0);
            w.extend(uv.iter().flat_map(|v| v.to_array()).map(f32::to_bits));
        }
        EmissionUv::Sphere { centre } => {
            w.push(1);
            w.extend(centre.to_array().map(f32::to_bits));
        }
    }
    w
}

impl Texturing {
    /// Where emitter `i`'s emission map's data start ([`GpuEmitter::emission_map`]), or
    /// [`NONE`].
    ///
    /// [`GpuEmitter::emission_map`]: crate::layout::GpuEmitter::emission_map
    pub fn emission_map_of(&self, i: usize) -> u32 {
        if self.words.is_empty() {
            return NONE;
        }
        let h: TexturingHeader = bytemuck::pod_read_unaligned(bytemuck::cast_slice(
            &self.words[..std::mem::size_of::<TexturingHeader>() / 4],
        ));
        self.words[h.emission_maps_at as usize + i]
    }

    /// The textures of `scene`, whose primitives were flattened as `prims` (from `origin`;
    /// see `SceneData`), for the materials `used` (others' maps are left unbound). Empty
    /// when no used material has a texture.
    pub fn new(scene: &Scene, data: &SceneData, used: &[bool]) -> Result<Self> {
        let (prims, origin) = (&data.prims, &data.origin);
        if scene.textures.len() >= 1 << 24 {
            return Err(GpuError::Unsupported(
                "more than 16777215 textures (a binding's word holds the index in 24 bits)".into(),
            ));
        }
        let maps: Vec<[u32; MAP_WORDS]> = scene
            .materials
            .iter()
            .zip(used)
            .map(|(m, &u)| {
                if u {
                    map_words(m, &scene.textures)
                } else {
                    map_words(&Material::BLACK, &scene.textures)
                }
            })
            .chain([map_words(&Material::BLACK, &scene.textures)])
            .collect();
        let mapped_emitters = scene
            .emitters
            .iter()
            .any(|e| e.texture != Emitter::UNTEXTURED);
        if maps.iter().all(|m| m[map_slot::FLAGS] == 0) && !mapped_emitters {
            return Ok(Texturing::default());
        }
        let header_words = std::mem::size_of::<TexturingHeader>() / 4;
        let mut header = TexturingHeader {
            maps_at: header_words as u32,
            texture_count: scene.textures.len() as u32,
            see_through: maps
                .iter()
                .any(|m| m[map_slot::FLAGS] & map_flag::SEE_THROUGH != 0)
                as u32,
            ..TexturingHeader::default()
        };
        let mut words = vec![0u32; header_words];
        words.extend(maps.iter().flatten());
        header.textures_at = words.len() as u32;
        let record_words = std::mem::size_of::<GpuTexture>() / 4;
        words.resize(words.len() + record_words * scene.textures.len(), 0);
        header.prim_data_at = words.len() as u32;
        words.resize(words.len() + prims.len(), NONE);
        for (i, (p, &o)) in prims.iter().zip(origin).enumerate() {
            if let Some(d) = prim_data(scene, p, o) {
                let at = words.len() as u32;
                words.extend(d.iter().map(|v| v.to_bits()));
                words[header.prim_data_at as usize + i] = at;
            }
        }
        header.emission_maps_at = words.len() as u32;
        words.resize(words.len() + scene.emitters.len(), NONE);
        for (i, e) in scene.emitters.iter().enumerate() {
            if e.texture != Emitter::UNTEXTURED {
                let at = words.len() as u32;
                words.extend(emission_map_words(&scene.emission_maps[e.texture as usize]));
                words[header.emission_maps_at as usize + i] = at;
            }
        }
        // Only the images a used material or an emitter reads are uploaded.
        let mut wanted = vec![false; scene.textures.len()];
        for m in &scene.emission_maps {
            wanted[m.slot.texture as usize] = true;
        }
        for m in &maps {
            let others = [m[map_slot::ALPHA], m[map_slot::NORMAL]];
            for &s in m[..map_slot::FLAGS].iter().chain(&others) {
                if s != NONE {
                    wanted[(s & 0xff_ffff) as usize] = true;
                }
            }
        }
        let mut texels = Vec::new();
        let mut records = Vec::with_capacity(scene.textures.len());
        {
            let mut tables = Tables {
                words: &mut words,
                placed: Vec::new(),
            };
            for (t, &want) in scene.textures.iter().zip(&wanted) {
                records.push(match want {
                    true => texture_record(t, &mut texels, &mut tables),
                    false => GpuTexture::default(),
                });
            }
        }
        let at = header.textures_at as usize;
        let record_bytes: &[u32] = bytemuck::cast_slice(&records);
        words[at..at + record_bytes.len()].copy_from_slice(record_bytes);
        words[..header_words].copy_from_slice(bytemuck::cast_slice(&[header]));
        Ok(Texturing { words, texels })
    }
}
