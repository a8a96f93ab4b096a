//! `Texture`: `imagemap`, `checkerboard`, `scale`, `mix` and `constant`, folded into what
//! penumbra's textures are (an image or a checkerboard, times a colour) where they can be;
//! and the binding of a material's colour to a constant or a texture.

use super::float_textures::{derived_image, FloatDef};
use super::params::{ParamType, Params, Spectral};
use super::spectra::{self, SpectrumUse};
use super::{Fail, Reader};
use crate::math::{Vec2, Vec3, Vec4};
use crate::texture::{Checkerboard, ColorSpace, Texture, UvTransform, Wrap};
use std::collections::HashMap;
use std::path::PathBuf;

/// A spectrum texture as penumbra can hold it.
#[derive(Clone, Debug, PartialEq)]
enum Definition {
    Constant(Vec3),
    /// An image times a colour.
    Image(ImageMap, Vec3),
    Checker(Checkerboard),
}

/// An `imagemap` as read: its file, how it is looked up, and pbrt-v4's `invert` of its
/// `scale`d values (`max(0, 1 - scale v)`, `SpectrumImageTexture::Evaluate` and
/// `FloatImageTexture::Evaluate`), `None` where it is not inverted (the scale is then a
/// factor of the texture).
#[derive(Clone, Debug, PartialEq)]
pub(super) struct ImageMap {
    pub(super) path: PathBuf,
    pub(super) space: ColorSpace,
    pub(super) wrap: Wrap,
    pub(super) scale: Vec2,
    pub(super) offset: Vec2,
    pub(super) inverted_scale: Option<f32>,
}

impl Definition {
    fn scaled(self, k: Vec3) -> Definition {
        match self {
            Definition::Constant(c) => Definition::Constant(c * k),
            Definition::Image(map, factor) => Definition::Image(map, factor * k),
            Definition::Checker(c) => Definition::Checker(Checkerboard {
                even: c.even * k,
                odd: c.odd * k,
                ..c
            }),
        }
    }

    /// The mean colour, for where only a constant can stand.
    fn mean(&self) -> Vec3 {
        match self {
            Definition::Constant(c) => *c,
            // Half the image's range, not its mean: the file is read where it is drawn.
            Definition::Image(_, factor) => *factor * 0.5,
            Definition::Checker(c) => (c.even + c.odd) * 0.5,
        }
    }
}

/// The file's named textures, spectrum and float, made into penumbra textures once, on
/// first use (float ones once per use, [`FloatDef`]).
#[derive(Debug, Default)]
pub(super) struct Textures {
    spectrum: HashMap<String, Definition>,
    pub(super) float: HashMap<String, FloatDef>,
    pub(super) made: HashMap<String, u32>,
}

impl Reader {
    /// `Texture "name" "spectrum"|"float" "class"` with its parameters.
    pub(super) fn texture_statement(
        &mut self,
        name: &str,
        ty: &str,
        class: &str,
        params: &Params,
        line: usize,
    ) -> Result<(), Fail> {
        match ty {
            "spectrum" | "color" => {
                let def = self.spectrum_texture(class, params, line)?;
                self.textures.made.remove(name);
                self.textures.spectrum.insert(name.to_string(), def);
            }
            "float" => {
                let def = self.float_texture(class, params, line)?;
                self.textures
                    .made
                    .retain(|k, _| k.split('\0').next() != Some(name));
                self.textures.float.insert(name.to_string(), def);
            }
            other => {
                return Err(Fail::at(
                    line,
                    format!("texture type \"{other}\": give \"spectrum\" or \"float\""),
                ))
            }
        }
        Ok(())
    }

    fn spectrum_texture(
        &mut self,
        class: &str,
        params: &Params,
        line: usize,
    ) -> Result<Definition, Fail> {
        let (scale, offset) = self.uv_mapping(params, line)?;
        Ok(match class {
            "constant" => {
                Definition::Constant(self.colour_value(params, "value", Vec3::ONE, line)?)
            }
            "imagemap" => {
                let (map, factor) = self.image_map(params, scale, offset, line)?;
                Definition::Image(map, Vec3::splat(factor))
            }
            "checkerboard" => {
                if params.int("dimension", 2)? != 2 {
                    self.unsupported("checkerboard 3d", line, "3D checkerboards: drawn in uv");
                }
                if offset != Vec2::ZERO {
                    self.unsupported(
                        "checker offset",
                        line,
                        "checkerboard udelta/vdelta: not applied",
                    );
                }
                let even = self
                    .texture_or_colour(params, "tex1", Vec3::ONE, line)?
                    .mean();
                let odd = self
                    .texture_or_colour(params, "tex2", Vec3::ZERO, line)?
                    .mean();
                Definition::Checker(Checkerboard { even, odd, scale })
            }
            "scale" => {
                let tex = self.texture_or_colour(params, "tex", Vec3::ONE, line)?;
                let k = self.texture_or_colour(params, "scale", Vec3::ONE, line)?;
                match (tex, k) {
                    (t, Definition::Constant(k)) | (Definition::Constant(k), t) => t.scaled(k),
                    (t, k) => {
                        self.unsupported(
                            "scale of textures",
                            line,
                            "scale of two textures: the second is averaged",
                        );
                        t.scaled(k.mean())
                    }
                }
            }
            "mix" => {
                let a = self.texture_or_colour(params, "tex1", Vec3::ZERO, line)?;
                let b = self.texture_or_colour(params, "tex2", Vec3::ONE, line)?;
                let t = self.float_or_texture(params, "amount", 0.5, line)? as f32;
                match (a, b) {
                    (Definition::Constant(a), Definition::Constant(b)) => {
                        Definition::Constant(a * (1.0 - t) + b * t)
                    }
                    (Definition::Constant(a), b) => {
                        self.note_mix(line);
                        b.scaled(Vec3::splat(t)).plus(a * (1.0 - t))
                    }
                    (a, Definition::Constant(b)) => {
                        self.note_mix(line);
                        a.scaled(Vec3::splat(1.0 - t)).plus(b * t)
                    }
                    (a, b) => {
                        self.note_mix(line);
                        if t < 0.5 {
                            a
                        } else {
                            b
                        }
                    }
                }
            }
            other => {
                self.unsupported(
                    &format!("texture {other}"),
                    line,
                    &format!("spectrum Texture \"{other}\": not read; it stands for grey 0.5"),
                );
                params.skip_all();
                Definition::Constant(Vec3::splat(0.5))
            }
        })
    }

    /// pbrt-v4's `uv` texture mapping: (`uscale`, `vscale`) and (`udelta`, `vdelta`), uv
    /// mapped to uv scale + delta; other mappings are warned and read as uv.
    pub(super) fn uv_mapping(
        &mut self,
        params: &Params,
        line: usize,
    ) -> Result<(Vec2, Vec2), Fail> {
        let mapping = params.string("mapping", ParamType::String)?.unwrap_or("uv");
        if mapping != "uv" {
            self.unsupported(
                "texture mapping",
                line,
                &format!("texture mapping \"{mapping}\": uv mapping is used"),
            );
        }
        let scale = Vec2::new(
            params.float("uscale", 1.0)? as f32,
            params.float("vscale", 1.0)? as f32,
        );
        let offset = Vec2::new(
            params.float("udelta", 0.0)? as f32,
            params.float("vdelta", 0.0)? as f32,
        );
        Ok((scale, offset))
    }

    /// An `imagemap`'s parameters, spectrum and float alike (pbrt-v4's `TexInfo` and
    /// `scale`, `invert`): the map, and the factor its values are multiplied by (1 where
    /// it is inverted: the scale is inside the inversion).
    pub(super) fn image_map(
        &mut self,
        params: &Params,
        scale: Vec2,
        offset: Vec2,
        line: usize,
    ) -> Result<(ImageMap, f32), Fail> {
        let file = params
            .string("filename", ParamType::String)?
            .ok_or_else(|| Fail::at(line, "imagemap needs \"string filename\"".into()))?;
        let path = self.resolve(file);
        let space = match params.string("encoding", ParamType::String)? {
            None => {
                let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
                if ["exr", "hdr", "pfm"]
                    .iter()
                    .any(|e| ext.eq_ignore_ascii_case(e))
                {
                    ColorSpace::Linear
                } else {
                    ColorSpace::Srgb
                }
            }
            Some("sRGB") => ColorSpace::Srgb,
            Some("linear") => ColorSpace::Linear,
            Some(other) => {
                self.warn(line, format!("encoding \"{other}\": read as sRGB"));
                ColorSpace::Srgb
            }
        };
        let wrap = match params
            .string("wrap", ParamType::String)?
            .unwrap_or("repeat")
        {
            "repeat" => Wrap::Repeat,
            "clamp" => Wrap::Clamp,
            other => {
                self.warn(line, format!("wrap \"{other}\": repeated instead"));
                Wrap::Repeat
            }
        };
        for ignored in ["filter", "maxanisotropy"] {
            params.get(ignored);
        }
        let value_scale = params.float("scale", 1.0)? as f32;
        if !value_scale.is_finite() {
            return Err(Fail::at(
                line,
                format!("imagemap scale {value_scale}: give a number"),
            ));
        }
        let invert = params.bool("invert", false)?;
        let map = ImageMap {
            path,
            space,
            wrap,
            scale,
            offset,
            inverted_scale: invert.then_some(value_scale),
        };
        Ok((map, if invert { 1.0 } else { value_scale }))
    }

    /// The penumbra texture of `map`, its values times `factor`: the file's image, or where
    /// `map` is inverted an image of `max(0, 1 - scale v)` made from it, texel by texel.
    pub(super) fn image_texture(
        &mut self,
        map: &ImageMap,
        factor: Vec4,
        line: usize,
    ) -> Result<Texture, Fail> {
        let image = self
            .builder
            .image(&map.path, map.space)
            .map_err(|e| Fail::at(line, e.to_string()))?;
        let image = match map.inverted_scale {
            None => image,
            Some(s) => {
                let invert = |v: f32| (1.0 - s * v).max(0.0);
                let inverted = derived_image(&image, |t| [invert(t.x), invert(t.y), invert(t.z)]);
                std::sync::Arc::new(inverted.map_err(|e| Fail::at(line, e.to_string()))?)
            }
        };
        Ok(Texture::Image {
            image,
            wrap: map.wrap.into(),
            transform: UvTransform::scale_offset(map.scale, map.offset),
            factor,
        })
    }

    fn note_mix(&mut self, line: usize) {
        self.unsupported(
            "mix of textures",
            line,
            "mix of a texture: a constant part is added to its colours only where penumbra can \
             (checkerboards); images keep their own colours",
        );
    }

    /// A colour parameter as a constant.
    fn colour_value(
        &mut self,
        params: &Params,
        name: &str,
        default: Vec3,
        line: usize,
    ) -> Result<Vec3, Fail> {
        Ok(self.texture_or_colour(params, name, default, line)?.mean())
    }

    /// A colour parameter: a value or a named spectrum texture.
    fn texture_or_colour(
        &mut self,
        params: &Params,
        name: &str,
        default: Vec3,
        line: usize,
    ) -> Result<Definition, Fail> {
        match params.spectrum_or_texture(name)? {
            None => Ok(Definition::Constant(default)),
            Some(Spectral::Value(v)) => spectra::rgb(&v, SpectrumUse::Surface)
                .map(Definition::Constant)
                .map_err(|m| Fail::at(line, m)),
            Some(Spectral::Texture(t)) => self
                .textures
                .spectrum
                .get(&t)
                .cloned()
                .or_else(|| {
                    self.textures
                        .float
                        .get(&t)
                        .map(|f| Definition::Constant(Vec3::splat(f.mean() as f32)))
                })
                .ok_or_else(|| Fail::at(line, format!("no texture named \"{t}\""))),
        }
    }

    /// A material's colour parameter: the constant, and the penumbra texture that replaces it
    /// where it is textured.
    pub(super) fn colour(
        &mut self,
        params: &Params,
        name: &str,
        default: Vec3,
        line: usize,
    ) -> Result<(Vec3, Option<u32>), Fail> {
        let texture_name = match params.spectrum_or_texture(name)? {
            Some(Spectral::Texture(t)) => t,
            _ => return Ok((self.colour_value(params, name, default, line)?, None)),
        };
        if let Some(&id) = self.textures.made.get(&texture_name) {
            return Ok((Vec3::ONE, Some(id)));
        }
        let def = self.texture_or_colour(params, name, default, line)?;
        let texture = match def {
            Definition::Constant(c) => return Ok((c, None)),
            Definition::Checker(c) => Texture::Checkerboard(c),
            Definition::Image(map, factor) => {
                self.image_texture(&map, Vec4::from((factor, 1.0)), line)?
            }
        };
        let id = self.builder.texture(texture);
        self.textures.made.insert(texture_name, id);
        Ok((Vec3::ONE, Some(id)))
    }
}

impl Definition {
    /// Adds a constant colour where penumbra can (checkerboards, constants).
    fn plus(self, c: Vec3) -> Definition {
        match self {
            Definition::Constant(k) => Definition::Constant(k + c),
            Definition::Checker(k) => Definition::Checker(Checkerboard {
                even: k.even + c,
                odd: k.odd + c,
                ..k
            }),
            image => image,
        }
    }
}
