//! Float textures (`Texture "name" "float" ...`): `constant`, `imagemap` (with `scale` and
//! `invert`), `checkerboard`, and `scale`/`mix` folded where they can be; and the material
//! parameters that take one (roughness), made into penumbra textures of the value the
//! material holds, since penumbra's roughness is not pbrt's (it is remapped texel by texel).

use super::params::{ParamType, Params};
use super::textures::ImageMap;
use super::{Fail, Reader};
use crate::error::Result;
use crate::math::{Vec2, Vec3, Vec4};
use crate::texture::{Checkerboard, ColorSpace, MipImage, Texture, UvTransform, Wrap};
use std::sync::Arc;

/// A float texture as penumbra can hold it.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum FloatDef {
    /// One value everywhere.
    Constant(f64),
    /// An image's first channel (pbrt-v4's `MIPMap::Texel<Float>` reads channel 0) through
    /// the map's inversion where it has one, times the factor.
    Image(ImageMap, f64),
    /// Checks of two values: `even` (pbrt's `tex1`) in check (0, 0), in uv times `scale`.
    Checker { even: f64, odd: f64, scale: Vec2 },
}

impl FloatDef {
    /// The mean value, for where only a constant can stand (half an image's range: the file
    /// is read only where it is drawn).
    pub(super) fn mean(&self) -> f64 {
        match self {
            FloatDef::Constant(v) => *v,
            FloatDef::Image(map, factor) => {
                factor
                    * map
                        .inverted_scale
                        .map_or(0.5, |s| (1.0 - 0.5 * s as f64).max(0.0))
            }
            FloatDef::Checker { even, odd, .. } => 0.5 * (even + odd),
        }
    }

    fn scaled(self, k: f64) -> FloatDef {
        match self {
            FloatDef::Constant(v) => FloatDef::Constant(v * k),
            FloatDef::Image(map, factor) => FloatDef::Image(map, factor * k),
            FloatDef::Checker { even, odd, scale } => FloatDef::Checker {
                even: even * k,
                odd: odd * k,
                scale,
            },
        }
    }

    /// `self` plus `c`, where penumbra can hold the sum (constants, checkerboards).
    fn plus(self, c: f64) -> Option<FloatDef> {
        match self {
            FloatDef::Constant(v) => Some(FloatDef::Constant(v + c)),
            FloatDef::Checker { even, odd, scale } => Some(FloatDef::Checker {
                even: even + c,
                odd: odd + c,
                scale,
            }),
            FloatDef::Image(..) => None,
        }
    }
}

/// How a material holds a roughness that a texture drives: the texture's values are made
/// into this, texel by texel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum RoughnessUse {
    /// Perceptual roughness, sqrt(alpha) (`brdf pbr`: conductors, `coateddiffuse`).
    Perceptual,
    /// The GGX alpha itself (rough dielectrics).
    Alpha,
}

/// An image of `channels` (1 or 3) linear 16-bit channels made from `image`'s level 0,
/// texel by texel, by `f` of its linear RGBA (values clamped to [0, 1]).
pub(super) fn derived_image<const N: usize>(
    image: &MipImage,
    f: impl Fn(Vec4) -> [f32; N],
) -> Result<MipImage> {
    let (w, h) = (image.width(), image.height());
    let mut data = Vec::with_capacity(w as usize * h as usize * N);
    for y in 0..h as i64 {
        for x in 0..w as i64 {
            let values = f(image.texel(0, x, y, Wrap::Clamp));
            data.extend(
                values
                    .iter()
                    .map(|v| (v.clamp(0.0, 1.0) * 65535.0).round() as u16),
            );
        }
    }
    MipImage::from_u16(w, h, N, data, ColorSpace::Linear)
}

impl Reader {
    /// `Texture "name" "float" "class"`'s definition.
    pub(super) fn float_texture(
        &mut self,
        class: &str,
        params: &Params,
        line: usize,
    ) -> std::result::Result<FloatDef, Fail> {
        Ok(match class {
            "constant" => FloatDef::Constant(params.float("value", 1.0)?),
            "imagemap" => {
                let (scale, offset) = self.uv_mapping(params, line)?;
                let (map, factor) = self.image_map(params, scale, offset, line)?;
                FloatDef::Image(map, factor as f64)
            }
            "checkerboard" => {
                let (scale, offset) = self.uv_mapping(params, line)?;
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
                let even = self.float_or_texture(params, "tex1", 1.0, line)?;
                let odd = self.float_or_texture(params, "tex2", 0.0, line)?;
                FloatDef::Checker { even, odd, scale }
            }
            "scale" => {
                let tex = self.float_def(params, "tex", 1.0, line)?.0;
                let k = self.float_def(params, "scale", 1.0, line)?.0;
                match (tex, k) {
                    (t, FloatDef::Constant(k)) | (FloatDef::Constant(k), t) => t.scaled(k),
                    (t, k) => {
                        self.unsupported(
                            "scale of float textures",
                            line,
                            "scale of two float textures: the second is averaged",
                        );
                        t.scaled(k.mean())
                    }
                }
            }
            "mix" => {
                let a = self.float_def(params, "tex1", 0.0, line)?.0;
                let b = self.float_def(params, "tex2", 1.0, line)?.0;
                let t = self.float_or_texture(params, "amount", 0.5, line)?;
                let folded = match (&a, &b) {
                    (FloatDef::Constant(a), FloatDef::Constant(b)) => {
                        Some(FloatDef::Constant(a * (1.0 - t) + b * t))
                    }
                    (FloatDef::Constant(a), b) => b.clone().scaled(t).plus(a * (1.0 - t)),
                    (a, FloatDef::Constant(b)) => a.clone().scaled(1.0 - t).plus(b * t),
                    _ => None,
                };
                folded.unwrap_or_else(|| {
                    self.unsupported(
                        "mix of float textures",
                        line,
                        "mix of float textures: the one of larger weight is used",
                    );
                    if t < 0.5 {
                        a
                    } else {
                        b
                    }
                })
            }
            other => {
                self.unsupported(
                    &format!("float texture {other}"),
                    line,
                    &format!("float Texture \"{other}\": not read; it stands for 0.5"),
                );
                params.skip_all();
                FloatDef::Constant(0.5)
            }
        })
    }

    /// A float parameter: a number, or a named float texture and its name.
    pub(super) fn float_def(
        &mut self,
        params: &Params,
        name: &str,
        default: f64,
        line: usize,
    ) -> std::result::Result<(FloatDef, Option<String>), Fail> {
        if params.get(name).map(|p| p.ty) != Some(ParamType::Texture) {
            return Ok((FloatDef::Constant(params.float(name, default)?), None));
        }
        let t = params
            .string(name, ParamType::Texture)?
            .unwrap_or_default()
            .to_string();
        let def = self
            .textures
            .float
            .get(&t)
            .cloned()
            .ok_or_else(|| Fail::at(line, format!("no float texture named \"{t}\"")))?;
        Ok((def, Some(t)))
    }

    /// A float parameter where penumbra takes a constant: a number, or a float texture's
    /// mean (warned where the texture varies).
    pub(super) fn float_or_texture(
        &mut self,
        params: &Params,
        name: &str,
        default: f64,
        line: usize,
    ) -> std::result::Result<f64, Fail> {
        let (def, _) = self.float_def(params, name, default, line)?;
        if !matches!(def, FloatDef::Constant(_)) {
            self.unsupported(
                &format!("float texture for {name}"),
                line,
                &format!("a float texture for \"{name}\": its mean is used"),
            );
        }
        Ok(def.mean())
    }

    /// The microfacet alpha of a material's `roughness` (or of `uroughness` and
    /// `vroughness`: their mean, or the u texture, where they differ), through pbrt-v4's
    /// `remaproughness` (on by default: alpha = sqrt(roughness), `RoughnessToAlpha`); and
    /// where a float texture gives it, the penumbra texture of the roughness as `used`, the
    /// alpha then that of the texture's mean.
    pub(super) fn alpha(
        &mut self,
        params: &Params,
        prefix: &str,
        used: RoughnessUse,
        line: usize,
    ) -> std::result::Result<(f32, Option<u32>), Fail> {
        let name = |n: &str| format!("{prefix}{n}");
        let r = self.float_def(params, &name("roughness"), 0.0, line)?;
        let side = |n: &str, reader: &mut Reader| match params.get(&name(n)) {
            Some(_) => reader.float_def(params, &name(n), 0.0, line),
            None => Ok(r.clone()),
        };
        let u = side("uroughness", self)?;
        let v = side("vroughness", self)?;
        let (def, texture_name) = if u.0 == v.0 {
            u
        } else {
            self.unsupported(
                "anisotropy",
                line,
                "anisotropic roughness: the mean of u and v is used (the u texture where one \
                 is textured)",
            );
            match (&u.0, &v.0) {
                (FloatDef::Constant(a), FloatDef::Constant(b)) => {
                    (FloatDef::Constant(0.5 * (a + b)), None)
                }
                (FloatDef::Constant(_), _) => v,
                _ => u,
            }
        };
        let remap = params.bool("remaproughness", true)?;
        let to_alpha = move |r: f64| if remap { r.max(0.0).sqrt() } else { r.max(0.0) };
        let held = move |r: f64| match used {
            RoughnessUse::Perceptual => to_alpha(r).sqrt(),
            RoughnessUse::Alpha => to_alpha(r),
        };
        let constant = match &def {
            FloatDef::Constant(r) => *r,
            other => other.mean(),
        };
        if !(constant >= 0.0 && constant.is_finite()) {
            return Err(Fail::at(
                line,
                format!("roughness {constant} must be at least 0"),
            ));
        }
        let alpha = to_alpha(constant) as f32;
        let Some(texture_name) = texture_name.filter(|_| !matches!(def, FloatDef::Constant(_)))
        else {
            return Ok((alpha, None));
        };
        // One penumbra texture per float texture and use.
        let key = format!("{texture_name}\0{used:?}\0{remap}");
        if let Some(&id) = self.textures.made.get(&key) {
            return Ok((alpha, Some(id)));
        }
        let texture = self.float_texture_of(&def, held, line)?;
        let id = self.builder.texture(texture);
        self.textures.made.insert(key, id);
        Ok((alpha, Some(id)))
    }

    /// The penumbra texture of `f` of a varying float texture's values: a derived image (one
    /// channel) or a checkerboard.
    fn float_texture_of(
        &mut self,
        def: &FloatDef,
        f: impl Fn(f64) -> f64,
        line: usize,
    ) -> std::result::Result<Texture, Fail> {
        Ok(match def {
            FloatDef::Constant(v) => {
                let v = Vec3::splat(f(*v) as f32);
                Texture::Checkerboard(Checkerboard {
                    even: v,
                    odd: v,
                    scale: Vec2::ONE,
                })
            }
            FloatDef::Checker { even, odd, scale } => Texture::Checkerboard(Checkerboard {
                even: Vec3::splat(f(*even) as f32),
                odd: Vec3::splat(f(*odd) as f32),
                scale: *scale,
            }),
            FloatDef::Image(map, factor) => {
                let image = self
                    .builder
                    .image(&map.path, map.space)
                    .map_err(|e| Fail::at(line, e.to_string()))?;
                let value = |v: f32| {
                    let v = match map.inverted_scale {
                        Some(s) => (1.0 - s * v).max(0.0),
                        None => v,
                    };
                    f(factor * v as f64) as f32
                };
                let derived = derived_image(&image, |t| [value(t.x)])
                    .map_err(|e| Fail::at(line, e.to_string()))?;
                Texture::Image {
                    image: Arc::new(derived),
                    wrap: map.wrap.into(),
                    transform: UvTransform::scale_offset(map.scale, map.offset),
                    factor: Vec4::ONE,
                }
            }
        })
    }
}
