//! Surface materials: the course's per-object material state, and its reflectance models;
//! `pbr.rs` the glTF metallic-roughness BSDF ([`PbrSurface`]).

mod brdf;
mod dielectric;
mod maps;
mod pbr;

pub use dielectric::{fresnel_dielectric, refract, BsdfSample};
pub use maps::{AlphaMode, MaterialMaps, TextureSlot};
pub use pbr::{PbrSample, PbrSurface};

use crate::math::Vec3;

/// Which reflectance model the CSE168 integrators use for a material (`brdf` command).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BrdfKind {
    /// Modified Phong: kd/pi + ks (s+2)/(2 pi) (r.wi)^s.
    #[default]
    Phong,
    /// Microfacet GGX with Smith shadowing and Schlick Fresnel.
    Ggx,
    /// glTF 2.0's metallic-roughness model (`brdf pbr`, [`PbrSurface`]): `diffuse` is the
    /// base colour, `roughness` the perceptual roughness, `metallic` the metalness and the
    /// largest component of `transmission` the thin-walled transmission.
    Pbr,
}

/// The material state that each object captures when declared.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Ambient term A, added as is (the course keeps it per object).
    pub ambient: Vec3,
    /// Diffuse reflectance D.
    pub diffuse: Vec3,
    /// Specular reflectance S; also the mirror weight of the `raytracer` integrator.
    pub specular: Vec3,
    /// Phong exponent s.
    pub shininess: f32,
    /// Emitted radiance E_m.
    pub emission: Vec3,
    /// Whether the surfaces emit from their back as from their front (`twosided`; pbrt-v4's
    /// two-sided area lights). One-sided emitters send nothing from their back.
    pub two_sided_emission: bool,
    /// Reflectance model for the CSE168 integrators.
    pub brdf: BrdfKind,
    /// GGX roughness alpha.
    pub roughness: f32,
    /// Index of refraction of the object's inside relative to its outside (`ior`, > 0).
    pub ior: f32,
    /// Transmittance T (`transmission`): the refracted ray's weight for `raytracer`, the
    /// tint of refracted light for the Monte Carlo integrators; nonzero makes a dielectric
    /// (under `brdf pbr`, its largest component is the thin-walled transmission factor).
    pub transmission: Vec3,
    /// Metalness of `brdf pbr` (0 dielectric, 1 metal).
    pub metallic: f32,
    /// Opacity (1 opaque); how it cuts the surface is `alpha_mode`.
    pub opacity: f32,
    /// How opacity below 1 lets rays through.
    pub alpha_mode: AlphaMode,
    /// Textures that replace the constants above where the surface has texture coordinates.
    pub maps: MaterialMaps,
    /// Whether rays see both sides. A one-sided surface (glTF `doubleSided: false`) is seen
    /// only from its front, the side its triangles' corners wind counter-clockwise around
    /// (a sphere's outside): every ray passes through its back, as a rasteriser culls it.
    pub double_sided: bool,
}

impl Material {
    /// Reflects and emits nothing (quad lights' surfaces).
    pub const BLACK: Material = Material {
        ambient: Vec3::ZERO,
        diffuse: Vec3::ZERO,
        specular: Vec3::ZERO,
        shininess: 1.0,
        emission: Vec3::ZERO,
        two_sided_emission: false,
        brdf: BrdfKind::Phong,
        roughness: 1.0,
        ior: DEFAULT_IOR,
        transmission: Vec3::ZERO,
        metallic: 0.0,
        opacity: 1.0,
        alpha_mode: AlphaMode::Blend,
        maps: MaterialMaps::NONE,
        double_sided: true,
    };

    /// The bit pattern of every field: equal keys mean identical materials (for sharing).
    pub fn key(&self) -> Vec<u32> {
        let v = |v: Vec3| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
        let mut k = Vec::with_capacity(40);
        for c in [
            self.ambient,
            self.diffuse,
            self.specular,
            self.emission,
            self.transmission,
        ] {
            k.extend(v(c));
        }
        k.extend([
            self.shininess.to_bits(),
            self.roughness.to_bits(),
            self.brdf as u32,
            self.ior.to_bits(),
            self.metallic.to_bits(),
            self.opacity.to_bits(),
            self.double_sided as u32,
            self.two_sided_emission as u32,
        ]);
        k.extend(self.alpha_mode.key());
        k.extend(self.maps.key());
        k
    }

    /// The metallic-roughness BSDF of a `brdf pbr` material.
    #[inline]
    pub fn pbr_surface(&self) -> PbrSurface {
        PbrSurface {
            base_color: self.diffuse,
            metallic: self.metallic,
            roughness: self.roughness,
            transmission: self.transmission.max_element(),
            ior: self.ior,
        }
    }

    /// Whether any texture drives the material.
    #[inline]
    pub fn is_textured(&self) -> bool {
        self.maps != MaterialMaps::NONE
    }

    /// A dielectric of index 1: it bends nothing, so light passes it straight, tinted by
    /// `transmission` (a window pane; shadow rays pass it too).
    #[inline]
    pub fn is_thin_pane(&self) -> bool {
        self.is_dielectric() && self.ior == 1.0
    }

    /// Whether rays may pass through the surface: where it is cut out or partly opaque, or
    /// everywhere from the back of a one-sided surface.
    #[inline]
    pub fn may_be_transparent(&self) -> bool {
        self.opacity < 1.0
            || self.maps.alpha.is_some()
            || self.maps.vertex_alpha
            || !self.double_sided
    }
}

impl Default for Material {
    /// The format's defaults: ambient 0.2, everything else 0, shininess 1, roughness 1,
    /// index of refraction 1.5 (glass; it matters only once `transmission` is nonzero).
    fn default() -> Self {
        Material {
            ambient: Vec3::splat(0.2),
            ..Material::BLACK
        }
    }
}

/// The `ior` of materials that set none (crown glass).
pub const DEFAULT_IOR: f32 = 1.5;
