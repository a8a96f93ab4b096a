//! What a scene keeps for its surfaces' appearance beyond the materials: the textures that
//! materials bind (each image file decoded once) and the environment light.

use super::SceneBuilder;
use crate::error::Result;
use crate::light::EnvironmentLight;
use crate::material::Material;
use crate::math::Vec2;
use crate::texture::{ColorSpace, MipImage, Texture, TextureCache, UvTransform, Wrap};
use std::path::Path;
use std::sync::Arc;

/// The textures and environment a [`SceneBuilder`] collects.
#[derive(Debug, Default)]
pub(super) struct Appearance {
    pub(super) textures: Vec<Texture>,
    pub(super) cache: TextureCache,
    pub(super) environment: Option<EnvironmentLight>,
    /// Whether camera rays that miss see the environment (`envvisible`).
    pub(super) environment_hidden: bool,
}

/// Per-material flags that the scene asks per hit.
pub(super) struct MaterialFlags {
    pub(super) textured: Vec<bool>,
    pub(super) see_through: Vec<bool>,
    pub(super) uv_set1_any: bool,
}

impl MaterialFlags {
    pub(super) fn new(materials: &[Material]) -> Self {
        MaterialFlags {
            textured: materials.iter().map(Material::is_textured).collect(),
            see_through: materials.iter().map(Material::may_be_transparent).collect(),
            uv_set1_any: materials.iter().any(|m| m.maps.reads_uv_set1()),
        }
    }
}

impl SceneBuilder {
    /// Adds a texture; returns its index for [`crate::material::TextureSlot`]s.
    pub fn texture(&mut self, texture: Texture) -> u32 {
        self.appearance.textures.push(texture);
        self.appearance.textures.len() as u32 - 1
    }

    /// Adds an image texture read from `path` (decoded once per file and colour space,
    /// however many textures use it).
    pub fn image_texture(&mut self, path: &Path, space: ColorSpace, wrap: Wrap) -> Result<u32> {
        self.image_texture_transformed(path, space, wrap, Vec2::ONE, Vec2::ZERO)
    }

    /// [`SceneBuilder::image_texture`] looked up at `uv * scale + offset` (MTL `-s`, `-o`).
    pub fn image_texture_transformed(
        &mut self,
        path: &Path,
        space: ColorSpace,
        wrap: Wrap,
        scale: Vec2,
        offset: Vec2,
    ) -> Result<u32> {
        let image = self.image(path, space)?;
        Ok(self.texture(Texture::Image {
            image,
            wrap: wrap.into(),
            transform: UvTransform::scale_offset(scale, offset),
            factor: crate::math::Vec4::ONE,
        }))
    }

    /// The image of the file at `path` in `space`, decoded once per file and colour space
    /// however many textures use it (for textures made by the caller: glTF's samplers).
    pub fn image(&mut self, path: &Path, space: ColorSpace) -> Result<Arc<MipImage>> {
        self.record_file(path);
        self.appearance.cache.load(path, space)
    }

    /// The image of bytes held in memory (a glTF file's embedded image), named `name` (which
    /// identifies the bytes: decoded once per name and colour space); see
    /// [`TextureCache::load_embedded`].
    pub fn embedded_image<'a>(
        &mut self,
        name: &str,
        bytes: impl FnOnce() -> Result<std::borrow::Cow<'a, [u8]>>,
        space: ColorSpace,
        tga: bool,
    ) -> Result<Arc<MipImage>> {
        self.appearance.cache.load_embedded(name, bytes, space, tga)
    }

    /// Texture `i` as added (for binding it again with other options).
    pub fn texture_at(&self, i: u32) -> Option<&Texture> {
        self.appearance.textures.get(i as usize)
    }

    /// Sets the environment light (`None`: black).
    pub fn environment(&mut self, env: Option<EnvironmentLight>) {
        self.appearance.environment = env;
    }

    /// Whether camera rays that miss everything see the environment (default yes).
    pub fn environment_visible(&mut self, visible: bool) {
        self.appearance.environment_hidden = !visible;
    }
}

impl super::Scene {
    /// The probability that next event estimation samples the environment
    /// ([`Scene::light_split`]); 0 without an environment.
    #[inline]
    pub fn environment_probability(&self) -> f32 {
        self.light_split.environment()
    }

    /// The environment's radiance along `ray`, which hit nothing (`camera_ray`: straight
    /// from the camera, which sees it only under `envvisible on`).
    #[inline]
    pub fn environment_seen(&self, ray: &crate::math::Ray, camera_ray: bool) -> crate::math::Vec3 {
        match &self.environment {
            Some(env) if self.environment_visible || !camera_ray => env.radiance(ray.dir),
            _ => crate::math::Vec3::ZERO,
        }
    }
}
