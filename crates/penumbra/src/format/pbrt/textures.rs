//! `Texture`: `imagemap`, `checkerboard`, `scale`, `mix` and `constant`, folded into what
//! penumbra's textures are (an image or a checkerboard, times a colour) where they can be;
//! and the binding of a material's colour to a constant or a texture.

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

/// An `imagemap` as read: its file and how it is looked up.
#[derive(Clone, Debug, PartialEq)]
struct ImageMap {
    path: PathBuf,
    space: ColorSpace,
    wrap: Wrap,
    scale: Vec2,
    offset: Vec2,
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
            Definition::Image(_, factor) => *factor * 0.5,
            Definition::Checker(c) => (c.even + c.odd) * 0.5,
        }
    }
}

/// The file's named textures: spectrum ones as penumbra textures (made once, on first use)
/// and float ones as constants.
#[derive(Debug, Default)]
pub(super) struct Textures {
    spectrum: HashMap<String, Definition>,
    float: HashMap<String, f64>,
    made: HashMap<String, u32>,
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
                let value = match class {
                    "constant" => params.float("value", 1.0)?,
                    "scale" => params.float("tex", 1.0)? * params.float("scale", 1.0)?,
                    "mix" => {
                        let t = params.float("amount", 0.5)?;
                        (1.0 - t) * params.float("tex1", 0.0)? + t * params.float("tex2", 1.0)?
                    }
                    other => {
                        self.unsupported(
                            &format!("float texture {other}"),
                            line,
                            &format!(
                                "float Texture \"{other}\": only constants are read; it stands \
                                 for 0.5"
                            ),
                        );
                        params.skip_all();
                        0.5
                    }
                };
                self.textures.float.insert(name.to_string(), value);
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
        Ok(match class {
            "constant" => {
                Definition::Constant(self.colour_value(params, "value", Vec3::ONE, line)?)
            }
            "imagemap" => {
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
                if params.bool("invert", false)? {
                    self.unsupported("invert", line, "imagemap invert: not applied");
                }
                for ignored in ["filter", "maxanisotropy"] {
                    params.get(ignored);
                }
                let factor = Vec3::splat(params.float("scale", 1.0)? as f32);
                Definition::Image(
                    ImageMap {
                        path,
                        space,
                        wrap,
                        scale,
                        offset,
                    },
                    factor,
                )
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
                        .map(|&v| Definition::Constant(Vec3::splat(v as f32)))
                })
                .ok_or_else(|| Fail::at(line, format!("no texture named \"{t}\""))),
        }
    }

    /// A float parameter: a number or a named float texture (read as its constant).
    pub(super) fn float_or_texture(
        &mut self,
        params: &Params,
        name: &str,
        default: f64,
        line: usize,
    ) -> Result<f64, Fail> {
        match params.get(name).map(|p| p.ty) {
            Some(ParamType::Texture) => {
                let t = params
                    .string(name, ParamType::Texture)?
                    .unwrap_or_default()
                    .to_string();
                self.textures
                    .float
                    .get(&t)
                    .copied()
                    .ok_or_else(|| Fail::at(line, format!("no float texture named \"{t}\"")))
            }
            _ => params.float(name, default),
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
                let image = self
                    .builder
                    .image(&map.path, map.space)
                    .map_err(|e| Fail::at(line, e.to_string()))?;
                Texture::Image {
                    image,
                    wrap: map.wrap.into(),
                    transform: UvTransform::scale_offset(map.scale, map.offset),
                    factor: Vec4::from((factor, 1.0)),
                }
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
