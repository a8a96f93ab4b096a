//! Which textures drive a material, and how its opacity cuts the surface.

/// One texture binding: an index into the scene's textures, the channel that a scalar
/// parameter reads (colours read red, green and blue) and the mesh's texture-coordinate set
/// it is looked up at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TextureSlot {
    /// Index into [`crate::scene::Scene::textures`].
    pub texture: u32,
    /// Channel of a scalar parameter: 0-2 red, green, blue; 3 alpha.
    pub channel: u8,
    /// The texture-coordinate set: 0 a mesh's `uvs`, 1 its `uvs1`
    /// ([`crate::geometry::TriangleMesh::uv_set_corners`]; glTF's second set). Surfaces
    /// with a natural parameterisation (spheres, primitives, polygons) have one, which both
    /// read.
    pub uv_set: u8,
}

impl TextureSlot {
    /// Texture `texture`, scalar parameters reading its first channel, at the first set.
    pub const fn new(texture: u32) -> Self {
        TextureSlot {
            texture,
            channel: 0,
            uv_set: 0,
        }
    }

    /// This binding reading `channel`.
    pub const fn channel(self, channel: u8) -> Self {
        TextureSlot { channel, ..self }
    }

    /// This binding looked up at texture-coordinate set `uv_set` (0 or 1).
    pub const fn at_uv_set(self, uv_set: u8) -> Self {
        TextureSlot { uv_set, ..self }
    }

    fn key(slot: Option<TextureSlot>) -> [u32; 2] {
        // The set above the channel's bits: bindings of set 0 keep their keys.
        slot.map_or([u32::MAX; 2], |s| {
            [s.texture, s.channel as u32 | (s.uv_set as u32) << 8]
        })
    }
}

/// The textures bound to a material (`diffusemap`, ..., MTL `map_Kd`, ...). A bound texture
/// replaces the material's constant for that parameter.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct MaterialMaps {
    /// Diffuse reflectance (the base colour under `brdf pbr`).
    pub diffuse: Option<TextureSlot>,
    /// Specular reflectance.
    pub specular: Option<TextureSlot>,
    /// Roughness (GGX alpha for the course's GGX, perceptual roughness under `brdf pbr`).
    pub roughness: Option<TextureSlot>,
    /// Metalness (`brdf pbr`).
    pub metallic: Option<TextureSlot>,
    /// Phong exponent scale: the exponent is the material's `shininess` times the texel
    /// (MTL `map_Ns`, which multiplies `Ns`).
    pub shininess: Option<TextureSlot>,
    /// Emitted radiance (multiplies nothing: a bound map is the emission).
    pub emission: Option<TextureSlot>,
    /// Transmission of `brdf pbr` (one channel, all colours: glTF's `transmissionTexture`,
    /// red, times `transmissionFactor`).
    pub transmission: Option<TextureSlot>,
    /// Opacity.
    pub alpha: Option<TextureSlot>,
    /// Tangent-space normal map (MikkTSpace convention: red along +u, green along +v).
    pub normal: Option<TextureSlot>,
    /// Height map: shading normals from its gradient, scaled by `bump_scale`.
    pub bump: Option<TextureSlot>,
    /// Height of a bump map's full-scale value, in the surface's texture-coordinate units;
    /// for a normal map, the scale of its tangent-plane components (glTF's `normalTexture`
    /// `scale`).
    pub bump_scale: f32,
    /// Whether the mesh's vertex colours (glTF `COLOR_0`) multiply the diffuse reflectance
    /// (the base colour), after its texture.
    pub vertex_color: bool,
    /// Whether the vertex colours' alpha multiplies the opacity (glTF `COLOR_0` on a
    /// material whose alpha mode is not OPAQUE).
    pub vertex_alpha: bool,
}

impl MaterialMaps {
    /// Whether a normal or bump map bends the shading normal.
    #[inline]
    pub fn bends_normal(&self) -> bool {
        self.normal.is_some() || self.bump.is_some()
    }

    /// Whether some binding reads texture-coordinate set 1 (`Scene::shade` then interpolates
    /// both sets).
    pub fn reads_uv_set1(&self) -> bool {
        self.slots().iter().flatten().any(|s| s.uv_set != 0)
    }

    /// Every binding, in [`MaterialMaps::SLOT_NAMES`]' order.
    fn slots(&self) -> [Option<TextureSlot>; 10] {
        [
            self.diffuse,
            self.specular,
            self.roughness,
            self.metallic,
            self.shininess,
            self.emission,
            self.transmission,
            self.alpha,
            self.normal,
            self.bump,
        ]
    }

    /// The parameters a texture may drive, by name (`diffuse` for `diffusemap` and the
    /// Python `diffuse_map`).
    pub const SLOT_NAMES: [&'static str; 10] = [
        "diffuse",
        "specular",
        "roughness",
        "metallic",
        "shininess",
        "emission",
        "transmission",
        "alpha",
        "normal",
        "bump",
    ];

    /// The binding of the parameter named `name` (one of [`MaterialMaps::SLOT_NAMES`]).
    pub fn slot_mut(&mut self, name: &str) -> Option<&mut Option<TextureSlot>> {
        Some(match name {
            "diffuse" => &mut self.diffuse,
            "specular" => &mut self.specular,
            "roughness" => &mut self.roughness,
            "metallic" => &mut self.metallic,
            "shininess" => &mut self.shininess,
            "emission" => &mut self.emission,
            "transmission" => &mut self.transmission,
            "alpha" => &mut self.alpha,
            "normal" => &mut self.normal,
            "bump" => &mut self.bump,
            _ => return None,
        })
    }

    /// No textures.
    pub const NONE: MaterialMaps = MaterialMaps {
        diffuse: None,
        specular: None,
        roughness: None,
        metallic: None,
        shininess: None,
        emission: None,
        transmission: None,
        alpha: None,
        normal: None,
        bump: None,
        bump_scale: 1.0,
        vertex_color: false,
        vertex_alpha: false,
    };

    pub(super) fn key(&self) -> Vec<u32> {
        let mut k = Vec::with_capacity(23);
        for s in self.slots() {
            k.extend(TextureSlot::key(s));
        }
        k.push(self.bump_scale.to_bits());
        k.push(self.vertex_color as u32);
        k.push(self.vertex_alpha as u32);
        k
    }
}

/// How a surface with opacity below 1 lets rays through.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AlphaMode {
    /// A cut-out: opacity below the cutoff is a hole, at or above it the surface is opaque
    /// (glTF `MASK`, MTL `map_d`, `alphamap NAME CUTOFF`).
    Mask(f32),
    /// Stochastic transparency: a ray passes with probability 1 - opacity, drawn from a
    /// hash of the ray and the primitive, so images stay deterministic (glTF `BLEND`, MTL
    /// `d`).
    Blend,
}

impl AlphaMode {
    /// The cutoff that glTF and the `.test` format assume when none is given.
    pub const DEFAULT_CUTOFF: f32 = 0.5;

    pub(super) fn key(&self) -> [u32; 2] {
        match *self {
            AlphaMode::Mask(c) => [0, c.to_bits()],
            AlphaMode::Blend => [1, 0],
        }
    }

    /// Whether a ray passes through a point of opacity `alpha`, `u` uniform in [0, 1).
    #[inline]
    pub fn passes(&self, alpha: f32, u: f32) -> bool {
        match *self {
            AlphaMode::Mask(cutoff) => alpha < cutoff,
            AlphaMode::Blend => u >= alpha,
        }
    }
}
