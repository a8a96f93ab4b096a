//! `LightSource` (`point`, `spot`, `distant`, `infinite`) and `AreaLightSource "diffuse"`,
//! their spectra normalised as pbrt-v4 does (see [`super::spectra`]).

use super::octahedral;
use super::params::{ParamType, Params, Spectral};
use super::spectra::{self, SpectrumUse};
use super::{Fail, Reader};
use crate::light::{EnvironmentLight, Light, SpotFalloff};
use crate::math::{Vec2, Vec3};
use glam::{DMat4, DVec3};
use std::f64::consts::PI;

/// The largest side of an infinite light's image.
const MAX_ENVIRONMENT_SIDE: usize = 8192;

impl Reader {
    /// A light's spectrum parameter `name` (white where absent), normalised, times `scale`.
    fn emitted(&mut self, params: &Params, name: &str, line: usize) -> Result<Vec3, Fail> {
        let colour = match params.spectrum_or_texture(name)? {
            None => Vec3::ONE,
            Some(Spectral::Value(v)) => {
                spectra::rgb(&v, SpectrumUse::Light).map_err(|m| Fail::at(line, m))?
            }
            Some(Spectral::Texture(_)) => {
                return Err(Fail::at(
                    line,
                    format!("\"{name}\" of a light cannot be a texture"),
                ))
            }
        };
        let scale = params.float("scale", 1.0)? as f32;
        let c = colour * scale;
        if !(c.min_element() >= 0.0 && c.is_finite()) {
            return Err(Fail::at(
                line,
                format!("light colour {c} must be finite and not negative"),
            ));
        }
        Ok(c)
    }

    /// pbrt world to penumbra world under the current transform.
    fn light_to_world(&self) -> DMat4 {
        self.mirror * self.state.ctm
    }

    /// `AreaLightSource "diffuse"`: the shapes that follow emit.
    pub(super) fn area_light_source(
        &mut self,
        kind: &str,
        params: &Params,
        line: usize,
    ) -> Result<(), Fail> {
        if kind != "diffuse" {
            self.unsupported(
                &format!("area light {kind}"),
                line,
                &format!("AreaLightSource \"{kind}\": not read; the shapes do not emit"),
            );
            self.state.area_light = None;
            return Ok(());
        }
        let radiance = self.emitted(params, "L", line)?;
        let two_sided = params.bool("twosided", false)?;
        if params.get("filename").is_some() {
            self.unsupported(
                "area light image",
                line,
                "AreaLightSource image: its mean is not taken; L is used",
            );
        }
        if params.float("power", -1.0)? > 0.0 {
            self.unsupported(
                "area power",
                line,
                "AreaLightSource power: not applied; L and scale are used",
            );
        }
        self.state.area_light = Some((radiance, two_sided));
        Ok(())
    }

    /// `LightSource "kind"`.
    pub(super) fn light_source(
        &mut self,
        kind: &str,
        params: &Params,
        line: usize,
    ) -> Result<(), Fail> {
        let m = self.light_to_world();
        let point = |name: &str, default: DVec3| -> Result<Vec3, Fail> {
            let p = match params.numbers(name, ParamType::Point3)? {
                Some(v) if v.len() == 3 => DVec3::new(v[0], v[1], v[2]),
                Some(_) => return Err(Fail::at(line, format!("\"{name}\" takes one point"))),
                None => default,
            };
            Ok(m.transform_point3(p).as_vec3())
        };
        let add = |r: &mut Reader, light: Light| {
            r.builder
                .light(light)
                .map_err(|e| Fail::at(line, e.to_string()))
        };
        match kind {
            "point" => {
                let mut intensity = self.emitted(params, "I", line)?;
                let power = params.float("power", -1.0)?;
                if power > 0.0 {
                    intensity *= (power / (4.0 * PI)) as f32;
                }
                let position = point("from", DVec3::ZERO)?;
                add(
                    self,
                    Light::Point {
                        position,
                        color: intensity,
                        attenuation: Vec3::new(0.0, 0.0, 1.0),
                    },
                )
            }
            "spot" => {
                let mut intensity = self.emitted(params, "I", line)?;
                let from = point("from", DVec3::ZERO)?;
                let to = point("to", DVec3::Z)?;
                let angle = params.float("coneangle", 30.0)?;
                let delta = params.float("conedeltaangle", 5.0)?;
                // pbrt-v4 takes the cosine of `coneangle - conedeltaangle`, so a negative
                // difference is its magnitude.
                let inner = (angle - delta).abs().min(angle);
                let power = params.float("power", -1.0)?;
                if power > 0.0 {
                    // pbrt-v4's k_e: the integral of the smoothstep falloff over the sphere.
                    let (cs, ce) = (inner.to_radians().cos(), angle.to_radians().cos());
                    intensity *= (power / (2.0 * PI * ((1.0 - cs) + (cs - ce) / 2.0))) as f32;
                }
                let light =
                    Light::spot_degrees(from, to - from, intensity, inner as f32, angle as f32)
                        .map_err(|e| Fail::at(line, e.to_string()))?
                        .with_spot_falloff(SpotFalloff::Smoothstep);
                add(self, light)
            }
            "distant" => {
                let mut irradiance = self.emitted(params, "L", line)?;
                let illuminance = params.float("illuminance", -1.0)?;
                if illuminance > 0.0 {
                    irradiance *= illuminance as f32;
                }
                let from = params
                    .numbers("from", ParamType::Point3)?
                    .map_or(DVec3::ZERO, |v| DVec3::new(v[0], v[1], v[2]));
                let to = params
                    .numbers("to", ParamType::Point3)?
                    .map_or(DVec3::Z, |v| DVec3::new(v[0], v[1], v[2]));
                let toward = m.transform_vector3(from - to).normalize_or_zero().as_vec3();
                if toward == Vec3::ZERO {
                    return Err(Fail::at(
                        line,
                        "distant light: from and to coincide".to_string(),
                    ));
                }
                add(
                    self,
                    Light::Directional {
                        direction: toward,
                        color: irradiance,
                    },
                )
            }
            "infinite" => self.infinite(params, line),
            other => {
                self.unsupported(
                    &format!("light {other}"),
                    line,
                    &format!("LightSource \"{other}\" is not rendered"),
                );
                params.skip_all();
                Ok(())
            }
        }
    }

    /// `LightSource "infinite"`: a constant `L` or an equal-area octahedral image.
    fn infinite(&mut self, params: &Params, line: usize) -> Result<(), Fail> {
        if params.get("portal").is_some() {
            self.unsupported("portal", line, "infinite light portals are not used");
        }
        if params.float("illuminance", -1.0)? > 0.0 {
            self.unsupported(
                "illuminance",
                line,
                "infinite light illuminance: not applied",
            );
        }
        let env = match params.string("filename", ParamType::String)? {
            None => EnvironmentLight::constant(self.emitted(params, "L", line)?),
            Some(file) => {
                let scale = params.float("scale", 1.0)? as f32;
                let path = self.resolve(file);
                self.builder.record_file(&path);
                self.octahedral_environment(&path, scale, line)?
            }
        };
        if self.builder_has_environment {
            self.warn(
                line,
                "a second infinite light replaces the first".to_string(),
            );
        }
        self.builder_has_environment = true;
        self.builder.environment(Some(env));
        Ok(())
    }

    /// The image at `path` (an equal-area square) resampled into an equirectangular map in
    /// penumbra's world, under the light's transform.
    fn octahedral_environment(
        &mut self,
        path: &std::path::Path,
        scale: f32,
        line: usize,
    ) -> Result<EnvironmentLight, Fail> {
        let (w, h, rgb) =
            EnvironmentLight::read_texels(path).map_err(|e| Fail::at(line, e.to_string()))?;
        if w != h || w > MAX_ENVIRONMENT_SIDE {
            return Err(Fail::at(
                line,
                format!(
                    "{}: {w} x {h} texels; pbrt's infinite light images are squares (equal-area \
                     octahedral), at most {MAX_ENVIRONMENT_SIDE} on a side",
                    path.display()
                ),
            ));
        }
        let light_from_world = self.light_to_world().inverse();
        let (ow, oh) = (2 * w, w);
        let mut out = Vec::with_capacity(3 * ow * oh);
        for row in 0..oh {
            for col in 0..ow {
                let uv = Vec2::new(
                    (col as f32 + 0.5) / ow as f32,
                    (row as f32 + 0.5) / oh as f32,
                );
                let d = EnvironmentLight::map_direction(uv).as_dvec3();
                let local = light_from_world
                    .transform_vector3(d)
                    .normalize_or_zero()
                    .as_vec3();
                let c = octahedral::lookup(&rgb, w, octahedral::sphere_to_square(local));
                out.extend([c.x, c.y, c.z]);
            }
        }
        EnvironmentLight::from_texels(ow, oh, out, scale, 0.0)
            .map_err(|e| Fail::at(line, e.to_string()))
    }
}
