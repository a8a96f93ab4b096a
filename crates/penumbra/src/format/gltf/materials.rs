//! glTF materials as penumbra's: `pbrMetallicRoughness` as `brdf pbr`, with its textures,
//! normal map, emission, alpha mode, `doubleSided` and the `KHR_materials_*` extensions
//! penumbra reads (module docs of [`super`] give the mapping).

use super::source::{image_bytes, ImageBytes};
use super::{GltfError, Reading};
use crate::material::{AlphaMode, BrdfKind, Material, TextureSlot};
use crate::math::{Vec2, Vec3, Vec4};
use crate::scene::SceneBuilder;
use crate::texture::{ColorSpace, Texture, UvTransform, Wrap, Wraps};
use std::collections::HashMap;

/// A glTF material as the builder holds it, and what its primitives need from it.
#[derive(Clone, Copy, Debug)]
pub(super) struct MaterialInfo {
    /// The builder's material.
    pub id: u32,
    /// Its index in the document (`None`: the default material), for messages.
    pub index: Option<usize>,
    /// The glTF sets (TEXCOORD_n) that the mesh's two texture-coordinate sets hold for it
    /// ([`crate::material::TextureSlot::uv_set`] 0 and 1), where its textures read them.
    pub uv_sets: UvSets,
    /// Its alpha mode is MASK or BLEND: vertex colours' alpha multiplies the opacity.
    pub uses_alpha: bool,
}

/// Which glTF texture-coordinate sets a material's textures read, as penumbra's two: the
/// first texture's set is penumbra's set 0 (so that a material on one set, whichever it
/// is, needs one), the next different one set 1.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct UvSets {
    /// The glTF set of penumbra's set 0 and of its set 1.
    pub sets: [Option<u32>; 2],
}

impl UvSets {
    /// Penumbra's set for a texture on glTF set `tex_coord`, or `None` when the material
    /// already reads two others.
    fn of(&mut self, tex_coord: u32) -> Option<u8> {
        for (i, s) in self.sets.iter_mut().enumerate() {
            match *s {
                None => *s = Some(tex_coord),
                Some(t) if t != tex_coord => continue,
                Some(_) => {}
            }
            return Some(i as u8);
        }
        None
    }

    /// The glTF set penumbra's set 0 holds (TEXCOORD_0 where no texture says).
    pub fn first(&self) -> u32 {
        self.sets[0].unwrap_or(0)
    }
}

/// The textures made so far, by glTF texture, colour space, transform and factor.
#[derive(Default)]
pub(super) struct TextureTable {
    made: HashMap<(usize, bool, [u32; 9]), u32>,
}

/// A texture reference: glTF's `textureInfo` (or a normal texture's) with what it reads.
struct TextureRef<'a> {
    texture: gltf::Texture<'a>,
    tex_coord: u32,
    transform: UvTransform,
}

impl<'a> TextureRef<'a> {
    fn of_info(info: &gltf::texture::Info<'a>) -> TextureRef<'a> {
        let (mut tex_coord, mut transform) = (info.tex_coord(), UvTransform::IDENTITY);
        if let Some(t) = info.texture_transform() {
            let (o, s) = (t.offset(), t.scale());
            transform = UvTransform::gltf(Vec2::from(o), t.rotation(), Vec2::from(s));
            tex_coord = t.tex_coord().unwrap_or(tex_coord);
        }
        TextureRef {
            texture: info.texture(),
            tex_coord,
            transform,
        }
    }
}

impl<'a> TextureRef<'a> {
    /// A normal texture's reference. The crate types `KHR_texture_transform` on
    /// `textureInfo` only, so a normal texture's is read from its JSON; a member of the
    /// wrong type is an error at its path.
    fn of_normal(
        n: &gltf::material::NormalTexture<'a>,
        at: &str,
    ) -> Result<TextureRef<'a>, GltfError> {
        let mut r = TextureRef {
            texture: n.texture(),
            tex_coord: n.tex_coord(),
            transform: UvTransform::IDENTITY,
        };
        let Some(t) = n.extension_value("KHR_texture_transform") else {
            return Ok(r);
        };
        let at = format!("{at}.normalTexture.extensions.KHR_texture_transform");
        let bad =
            |key: &str, what: &str| GltfError::at(&format!("{at}.{key}"), format!("is not {what}"));
        let number = |v: &gltf::json::Value, key: &str| {
            v.as_f64()
                .map(|x| x as f32)
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(key, "a finite number"))
        };
        let pair = |key: &str, default: Vec2| match t.get(key) {
            None => Ok(default),
            Some(v) => match v.as_array().map(Vec::as_slice) {
                Some([x, y]) => Ok(Vec2::new(number(x, key)?, number(y, key)?)),
                _ => Err(bad(key, "an array of two numbers")),
            },
        };
        let offset = pair("offset", Vec2::ZERO)?;
        let scale = pair("scale", Vec2::ONE)?;
        let rotation = t
            .get("rotation")
            .map_or(Ok(0.0), |v| number(v, "rotation"))?;
        if let Some(v) = t.get("texCoord") {
            r.tex_coord = v
                .as_u64()
                .and_then(|c| u32::try_from(c).ok())
                .ok_or_else(|| bad("texCoord", "a set index"))?;
        }
        r.transform = UvTransform::gltf(offset, rotation, scale);
        Ok(r)
    }
}

fn wrap(mode: gltf::texture::WrappingMode) -> Wrap {
    match mode {
        gltf::texture::WrappingMode::ClampToEdge => Wrap::Clamp,
        gltf::texture::WrappingMode::MirroredRepeat => Wrap::Mirror,
        gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
    }
}

impl Reading<'_> {
    /// Every material of the document, in order, then the default material (for primitives
    /// that name none).
    pub(super) fn materials(
        &mut self,
        builder: &mut SceneBuilder,
    ) -> Result<Vec<MaterialInfo>, GltfError> {
        let mut out = Vec::new();
        for m in self.doc.materials() {
            out.push(self.material(builder, &m)?);
        }
        // The specification's default material: white, metallic 1, roughness 1, one-sided.
        let default = Material {
            diffuse: Vec3::ONE,
            metallic: 1.0,
            double_sided: false,
            ..base_material()
        };
        out.push(MaterialInfo {
            id: builder.material(default),
            index: None,
            uv_sets: UvSets::default(),
            uses_alpha: false,
        });
        Ok(out)
    }

    fn material(
        &mut self,
        builder: &mut SceneBuilder,
        m: &gltf::Material,
    ) -> Result<MaterialInfo, GltfError> {
        let at = format!("materials[{}]", m.index().unwrap_or(0));
        let pbr = m.pbr_metallic_roughness();
        let base = Vec4::from(pbr.base_color_factor());
        let emissive = Vec3::from(m.emissive_factor()) * m.emissive_strength().unwrap_or(1.0);
        let mut mat = Material {
            diffuse: base.truncate(),
            roughness: pbr.roughness_factor(),
            metallic: pbr.metallic_factor(),
            emission: emissive,
            ior: m.ior().unwrap_or(crate::material::DEFAULT_IOR),
            transmission: Vec3::splat(m.transmission().map_or(0.0, |t| t.transmission_factor())),
            double_sided: m.double_sided(),
            ..base_material()
        };
        let mut sets = UvSets::default();
        // Penumbra's set of each texture: a third glTF set reads the first (with a warning).
        let mut set_of = |r: &TextureRef, reading: &mut Self| {
            sets.of(r.tex_coord).unwrap_or_else(|| {
                reading.warn(format!(
                    "{at}: its textures read more than two texture-coordinate sets; those on \
                     TEXCOORD_{} read TEXCOORD_{}",
                    r.tex_coord,
                    sets.first()
                ));
                0
            })
        };
        match m.alpha_mode() {
            gltf::material::AlphaMode::Opaque => {}
            mode => {
                mat.opacity = base.w;
                mat.alpha_mode = match mode {
                    gltf::material::AlphaMode::Mask => {
                        AlphaMode::Mask(m.alpha_cutoff().unwrap_or(AlphaMode::DEFAULT_CUTOFF))
                    }
                    _ => AlphaMode::Blend,
                };
            }
        }
        if let Some(info) = pbr.base_color_texture() {
            let r = TextureRef::of_info(&info);
            let set = set_of(&r, self);
            // The alpha factor is the material's opacity, which multiplies the texel's.
            let factor = base.truncate().extend(1.0);
            let t = self.texture(builder, &r, ColorSpace::Srgb, factor, &at)?;
            let slot = TextureSlot::new(t).at_uv_set(set);
            mat.maps.diffuse = Some(slot);
            if m.alpha_mode() != gltf::material::AlphaMode::Opaque {
                mat.maps.alpha = Some(slot.channel(3));
            }
        }
        if let Some(info) = pbr.metallic_roughness_texture() {
            let r = TextureRef::of_info(&info);
            let set = set_of(&r, self);
            // Green is roughness, blue metalness.
            let factor = Vec4::new(1.0, mat.roughness, mat.metallic, 1.0);
            let t = self.texture(builder, &r, ColorSpace::Linear, factor, &at)?;
            let slot = TextureSlot::new(t).at_uv_set(set);
            mat.maps.roughness = Some(slot.channel(1));
            mat.maps.metallic = Some(slot.channel(2));
        }
        if let Some(n) = m.normal_texture() {
            let r = TextureRef::of_normal(&n, &at)?;
            let set = set_of(&r, self);
            let t = self.texture(builder, &r, ColorSpace::Linear, Vec4::ONE, &at)?;
            mat.maps.normal = Some(TextureSlot::new(t).at_uv_set(set));
            mat.maps.bump_scale = n.scale();
        }
        if let Some(info) = m.emissive_texture() {
            if emissive != Vec3::ZERO {
                // The emission map, its factor included, makes the surface's emitters
                // textured lights (`scene/emission_maps.rs`).
                let r = TextureRef::of_info(&info);
                let set = set_of(&r, self);
                let factor = emissive.extend(1.0);
                let t = self.texture(builder, &r, ColorSpace::Srgb, factor, &at)?;
                mat.maps.emission = Some(TextureSlot::new(t).at_uv_set(set));
            }
        }
        if let Some(t) = m.transmission() {
            if let Some(info) = t.transmission_texture() {
                // Its red channel times the factor (KHR_materials_transmission).
                let r = TextureRef::of_info(&info);
                let set = set_of(&r, self);
                let factor = Vec4::splat(t.transmission_factor());
                let id = self.texture(builder, &r, ColorSpace::Linear, factor, &at)?;
                mat.maps.transmission = Some(TextureSlot::new(id).at_uv_set(set));
            }
        }
        if m.occlusion_texture().is_some() {
            self.note_once(
                "occlusion",
                "occlusion textures are ignored: a path tracer computes the occlusion they \
                 approximate"
                    .to_string(),
            );
        }
        if let Some(sp) = m.specular() {
            let off = sp.specular_factor() == 0.0 && sp.specular_texture().is_none();
            let plain = mat.metallic == 0.0 && mat.maps.metallic.is_none();
            if off && plain && mat.transmission == Vec3::ZERO {
                // No specular lobe, metal or transmission: the base colour's diffuse alone.
                mat.brdf = BrdfKind::Phong;
                mat.maps.roughness = None;
            } else {
                self.warn(format!(
                    "{at}: KHR_materials_specular is read only where it turns the specular \
                     lobe off (specularFactor 0 on an opaque non-metal): left out"
                ));
            }
        }
        mat.roughness = mat.roughness.clamp(0.0, 1.0);
        mat.metallic = mat.metallic.clamp(0.0, 1.0);
        check_material(&mat).map_err(|e| GltfError::at(&at, e))?;
        Ok(MaterialInfo {
            id: builder.material(mat),
            index: m.index(),
            uv_sets: sets,
            uses_alpha: m.alpha_mode() != gltf::material::AlphaMode::Opaque,
        })
    }

    /// The builder's texture for `r` decoded in `space` with `factor`.
    fn texture(
        &mut self,
        builder: &mut SceneBuilder,
        r: &TextureRef,
        space: ColorSpace,
        factor: Vec4,
        at: &str,
    ) -> Result<u32, GltfError> {
        let t = &r.transform;
        let mut key = [0u32; 9];
        for (k, v) in key.iter_mut().zip([
            t.row_u.x, t.row_u.y, t.row_v.x, t.row_v.y, t.offset.x, t.offset.y, factor.x, factor.y,
            factor.z,
        ]) {
            *k = v.to_bits();
        }
        let key = (r.texture.index(), space == ColorSpace::Srgb, key);
        if let Some(&i) = self.textures.made.get(&key) {
            return Ok(i);
        }
        let source = r.texture.source();
        let what = format!(
            "{at}: textures[{}]: images[{}]",
            r.texture.index(),
            source.index()
        );
        let (bytes, tga) = image_bytes(&source, self.buffers, &self.dir)
            .map_err(|e| GltfError::at(&what, e.to_string()))?;
        let image = match bytes {
            ImageBytes::File(path) => builder.image(&path, space),
            ImageBytes::Memory(data) => {
                let name = format!("{}#images[{}]", self.key, source.index());
                builder.embedded_image(&name, || Ok(data), space, tga)
            }
        }
        .map_err(|e| GltfError::at(&what, e.to_string()))?;
        let sampler = r.texture.sampler();
        let texture = Texture::Image {
            image,
            wrap: Wraps {
                u: wrap(sampler.wrap_s()),
                v: wrap(sampler.wrap_t()),
            },
            transform: r.transform,
            factor,
        };
        let i = builder.texture(texture);
        self.textures.made.insert(key, i);
        Ok(i)
    }
}

/// What every glTF material starts from: `brdf pbr`, nothing ambient or specular.
fn base_material() -> Material {
    Material {
        brdf: BrdfKind::Pbr,
        ..Material::BLACK
    }
}

/// Numbers a material cannot render with.
fn check_material(m: &Material) -> Result<(), String> {
    let finite = m.diffuse.is_finite()
        && m.emission.is_finite()
        && m.roughness.is_finite()
        && m.metallic.is_finite()
        && m.opacity.is_finite()
        && m.ior.is_finite()
        && m.transmission.is_finite();
    if !finite {
        return Err("a factor is not a finite number".to_string());
    }
    if m.diffuse.min_element() < 0.0 || m.emission.min_element() < 0.0 {
        return Err("colour and emissive factors must not be negative".to_string());
    }
    if !(m.ior > 0.0) {
        return Err(format!("ior {} must be positive", m.ior));
    }
    Ok(())
}

#[cfg(test)]
#[path = "materials_tests.rs"]
mod tests;
