//! `Material` and `MakeNamedMaterial`: pbrt-v4's materials as penumbra's (Lambertian,
//! metallic-roughness, smooth and rough dielectrics), approximations said in warnings.

use super::float_textures::RoughnessUse;
use super::params::{ParamType, Params, Spectral, SpectrumValue};
use super::spectra::{self, SpectrumUse};
use super::{Fail, Reader};
use crate::material::{BrdfKind, Material, TextureSlot};
use crate::math::Vec3;

/// pbrt-v4's default material: `diffuse` of reflectance 0.5.
pub(super) fn default_material() -> Material {
    lambertian(Vec3::splat(0.5))
}

/// A Lambertian surface of albedo `kd` (the Phong model without its specular lobe).
fn lambertian(kd: Vec3) -> Material {
    Material {
        diffuse: kd,
        ..Material::BLACK
    }
}

/// F0, the reflectance at normal incidence, of a conductor of index `eta` + i `k`.
fn conductor_f0(eta: Vec3, k: Vec3) -> Vec3 {
    let k2 = k * k;
    let (a, b) = (eta - Vec3::ONE, eta + Vec3::ONE);
    ((a * a + k2) / (b * b + k2)).clamp(Vec3::ZERO, Vec3::ONE)
}

impl Reader {
    /// The material of type `kind` with `params`.
    pub(super) fn material(
        &mut self,
        kind: &str,
        params: &Params,
        line: usize,
    ) -> Result<Material, Fail> {
        let m = match kind {
            "diffuse" => self.textured_lambertian(params, "reflectance", Vec3::splat(0.5), line)?,
            "conductor" | "coatedconductor" => {
                let prefix = if kind == "conductor" {
                    ""
                } else {
                    "conductor."
                };
                let f0 = match params.spectrum_or_texture(&format!("{prefix}reflectance"))? {
                    Some(Spectral::Value(v)) => self.surface_rgb(&v, line)?,
                    Some(Spectral::Texture(_)) => {
                        self.unsupported(
                            "conductor texture",
                            line,
                            "conductor textures: the default metal is used",
                        );
                        conductor_f0(self.named_rgb("metal-Cu-eta"), self.named_rgb("metal-Cu-k"))
                    }
                    None => {
                        let eta =
                            self.metal(params, &format!("{prefix}eta"), "metal-Cu-eta", line)?;
                        let k = self.metal(params, &format!("{prefix}k"), "metal-Cu-k", line)?;
                        conductor_f0(eta, k)
                    }
                };
                let (alpha, roughness_map) =
                    self.alpha(params, prefix, RoughnessUse::Perceptual, line)?;
                if kind == "coatedconductor" {
                    self.unsupported(
                        "coatedconductor",
                        line,
                        "coatedconductor: approximated as its conductor without the coat",
                    );
                    params.skip_all();
                }
                let mut m = Material {
                    diffuse: f0,
                    brdf: BrdfKind::Pbr,
                    metallic: 1.0,
                    roughness: alpha.sqrt(),
                    ..Material::BLACK
                };
                m.maps.roughness = roughness_map.map(TextureSlot::new);
                m
            }
            "dielectric" | "thindielectric" => {
                let eta = self.index(params, line)?;
                let (alpha, roughness_map) = if kind == "dielectric" {
                    self.alpha(params, "", RoughnessUse::Alpha, line)?
                } else {
                    (0.0, None)
                };
                let (ior, brdf, roughness) = match kind {
                    "thindielectric" => {
                        self.unsupported(
                            "thindielectric",
                            line,
                            "thindielectric: approximated as a pane that passes light straight \
                             through (no reflection)",
                        );
                        (1.0, BrdfKind::Phong, 1.0)
                    }
                    // penumbra's GGX dielectric is smooth below its own threshold too.
                    _ if alpha == 0.0 && roughness_map.is_none() => (eta, BrdfKind::Phong, 1.0),
                    _ => (eta, BrdfKind::Ggx, alpha),
                };
                let mut m = Material {
                    transmission: Vec3::ONE,
                    ior,
                    brdf,
                    roughness,
                    ..Material::BLACK
                };
                m.maps.roughness = roughness_map.map(TextureSlot::new);
                m
            }
            "coateddiffuse" => {
                let base =
                    self.textured_lambertian(params, "reflectance", Vec3::splat(0.5), line)?;
                let (alpha, roughness_map) =
                    self.alpha(params, "", RoughnessUse::Perceptual, line)?;
                let ior = self.index(params, line)?;
                self.unsupported(
                    "coateddiffuse",
                    line,
                    "coateddiffuse: approximated by the metallic-roughness model (a dielectric \
                     specular lobe over the diffuse base, without the layer's inter-reflection)",
                );
                for p in ["thickness", "albedo", "g", "maxdepth", "nsamples"] {
                    params.get(p);
                }
                let mut m = Material {
                    brdf: BrdfKind::Pbr,
                    metallic: 0.0,
                    roughness: alpha.sqrt().max(0.0),
                    ior,
                    ..base
                };
                m.maps.roughness = roughness_map.map(TextureSlot::new);
                m
            }
            "diffusetransmission" => {
                let m = self.textured_lambertian(params, "reflectance", Vec3::splat(0.25), line)?;
                params.get("transmittance");
                params.get("scale");
                self.unsupported(
                    "diffusetransmission",
                    line,
                    "diffusetransmission: approximated as its diffuse reflection alone (the \
                     transmitted light is left out)",
                );
                m
            }
            "interface" | "" | "none" => {
                // A pane of index 1: every ray passes straight through.
                Material {
                    transmission: Vec3::ONE,
                    ior: 1.0,
                    ..Material::BLACK
                }
            }
            "mix" => {
                let names = match params.get("materials").map(|p| &p.values) {
                    Some(super::params::Values::Strings(s)) if s.len() == 2 => s.clone(),
                    _ => {
                        return Err(Fail::at(
                            line,
                            "mix needs \"string materials\" [ two names ]".to_string(),
                        ))
                    }
                };
                let t = self.float_or_texture(params, "amount", 0.5, line)?;
                self.unsupported(
                    "mix material",
                    line,
                    "mix material: the one of the two with the larger weight is used",
                );
                let chosen = if t <= 0.5 { &names[0] } else { &names[1] };
                *self
                    .named_materials
                    .get(chosen)
                    .ok_or_else(|| Fail::at(line, format!("no material named \"{chosen}\"")))?
            }
            other => {
                self.unsupported(
                    &format!("material {other}"),
                    line,
                    &format!("Material \"{other}\": rendered as diffuse grey 0.5"),
                );
                params.skip_all();
                default_material()
            }
        };
        let mut m = m;
        if let Some(file) = params.string("normalmap", ParamType::String)? {
            let path = self.resolve(file);
            let t = self
                .builder
                .image_texture(
                    &path,
                    crate::texture::ColorSpace::Linear,
                    crate::texture::Wrap::Repeat,
                )
                .map_err(|e| Fail::at(line, e.to_string()))?;
            m.maps.normal = Some(TextureSlot::new(t));
        }
        if params.get("displacement").is_some() {
            self.unsupported(
                "displacement",
                line,
                "displacement (bump) textures are not applied",
            );
        }
        Ok(m)
    }

    fn textured_lambertian(
        &mut self,
        params: &Params,
        name: &str,
        default: Vec3,
        line: usize,
    ) -> Result<Material, Fail> {
        let (kd, texture) = self.colour(params, name, default, line)?;
        let mut m = lambertian(kd.clamp(Vec3::ZERO, Vec3::ONE));
        m.maps.diffuse = texture.map(TextureSlot::new);
        Ok(m)
    }

    fn surface_rgb(&self, v: &SpectrumValue, line: usize) -> Result<Vec3, Fail> {
        spectra::rgb(v, SpectrumUse::Surface).map_err(|m| Fail::at(line, m))
    }

    fn named_rgb(&self, name: &str) -> Vec3 {
        spectra::rgb(
            &SpectrumValue::Named(name.to_string()),
            SpectrumUse::Surface,
        )
        .expect("a table entry")
    }

    /// A conductor's `eta` or `k`: a spectrum, or `default` (a named metal spectrum).
    fn metal(
        &mut self,
        params: &Params,
        name: &str,
        default: &str,
        line: usize,
    ) -> Result<Vec3, Fail> {
        match params.spectrum_or_texture(name)? {
            Some(Spectral::Value(v)) => self.surface_rgb(&v, line),
            Some(Spectral::Texture(_)) => {
                self.unsupported(
                    "conductor texture",
                    line,
                    "conductor textures: the default metal is used",
                );
                Ok(self.named_rgb(default))
            }
            None => Ok(self.named_rgb(default)),
        }
    }

    /// A dielectric's `eta`: a number or a spectrum, of which the mean is used.
    fn index(&mut self, params: &Params, line: usize) -> Result<f32, Fail> {
        let eta = match params.spectrum_or_texture("eta")? {
            None => 1.5,
            Some(Spectral::Value(v)) => {
                let rgb = self.surface_rgb(&v, line)?;
                if rgb.max_element() - rgb.min_element() > 1e-3 {
                    self.unsupported("dispersion", line, "dispersion: the mean index is used");
                }
                (rgb.x + rgb.y + rgb.z) / 3.0
            }
            Some(Spectral::Texture(_)) => {
                self.unsupported("eta texture", line, "textured eta: 1.5 is used");
                1.5
            }
        };
        if !(eta > 0.0 && eta.is_finite()) {
            return Err(Fail::at(line, format!("eta {eta} must be positive")));
        }
        Ok(eta)
    }
}
