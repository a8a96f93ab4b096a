//! The builder's appearance calls: textures, the maps and opacity of materials, texture
//! coordinates of meshes and the environment light, with the `.test` format's settings and
//! meanings (its `texture`, `checkerboard`, `diffusemap`..., `envmap`, `envcolor` commands).

use crate::arrays::{float_array, index_triples, shape_str};
use crate::to_py;
use penumbra::light::EnvironmentLight;
use penumbra::material::{AlphaMode, Material, MaterialMaps, TextureSlot};
use penumbra::math::{Vec2, Vec3};
use penumbra::scene::SceneBuilder;
use penumbra::texture::{Checkerboard, ColorSpace, Texture, Wrap};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::Path;

/// The channels a scalar map may read, as `roughnessmap NAME [r|g|b|a]` names them.
const CHANNELS: [&str; 4] = ["r", "g", "b", "a"];

fn value_err(message: String) -> PyErr {
    PyValueError::new_err(message)
}

/// `v` as a finite f32, or a `ValueError` naming `name`.
pub fn finite(name: &str, v: f64) -> PyResult<f32> {
    let r = v as f32;
    if r.is_finite() {
        Ok(r)
    } else {
        Err(value_err(format!("{name} must be finite, got {v}")))
    }
}

/// `v` as a number in [0, 1], or a `ValueError` naming `name`.
pub fn unit(name: &str, v: f64) -> PyResult<f32> {
    if (0.0..=1.0).contains(&v) {
        Ok(v as f32)
    } else {
        Err(value_err(format!("{name} must be in [0, 1], got {v}")))
    }
}

/// A finite, non-negative colour.
fn radiance(name: &str, c: [f64; 3]) -> PyResult<Vec3> {
    let v = Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32);
    if v.is_finite() && v.min_element() >= 0.0 {
        Ok(v)
    } else {
        Err(value_err(format!(
            "{name} must be finite and non-negative, got {c:?}"
        )))
    }
}

/// An image texture read from `path` (`texture NAME FILE [srgb|linear] [repeat|mirror|clamp]`),
/// looked up at `uv * scale + offset`.
pub fn image_texture(
    b: &mut SceneBuilder,
    path: &Path,
    color_space: &str,
    wrap: &str,
    scale: [f64; 2],
    offset: [f64; 2],
) -> PyResult<u32> {
    let space: ColorSpace = color_space
        .parse()
        .map_err(|e: penumbra::texture::UnknownName| value_err(e.to_string()))?;
    let wrap: Wrap = wrap
        .parse()
        .map_err(|e: penumbra::texture::UnknownName| value_err(e.to_string()))?;
    let scale = Vec2::new(finite("scale", scale[0])?, finite("scale", scale[1])?);
    let offset = Vec2::new(finite("offset", offset[0])?, finite("offset", offset[1])?);
    b.image_texture_transformed(path, space, wrap, scale, offset)
        .map_err(to_py)
}

/// A checkerboard of `checks` checks over the unit square (`checkerboard NAME ...`).
pub fn checkerboard(
    b: &mut SceneBuilder,
    even: [f64; 3],
    odd: [f64; 3],
    checks: [f64; 2],
) -> PyResult<u32> {
    let scale = Vec2::new(checks[0] as f32, checks[1] as f32);
    if !(scale.is_finite() && scale.min_element() > 0.0) {
        return Err(value_err(format!(
            "checks must be positive and finite, got {checks:?}"
        )));
    }
    let checker = Checkerboard {
        even: radiance("even", even)?,
        odd: radiance("odd", odd)?,
        scale,
    };
    Ok(b.texture(Texture::Checkerboard(checker)))
}

/// Binds `maps` (slot name, texture index, channel name or "" for the slot's default) to
/// `m`, with the alpha mode (`"mask"` at `alpha_cutoff`, or `"blend"`) and bump scale.
/// As `alphamap` does, an alpha map reads the texture's alpha channel where it has one.
pub fn bind_maps(
    b: &SceneBuilder,
    m: &mut Material,
    maps: &[(String, u32, String)],
    alpha_mode: &str,
    alpha_cutoff: f64,
    bump_scale: f64,
) -> PyResult<()> {
    let cutoff = unit("alpha_cutoff", alpha_cutoff)?;
    m.alpha_mode = match alpha_mode {
        "mask" => AlphaMode::Mask(cutoff),
        "blend" => AlphaMode::Blend,
        other => {
            return Err(value_err(format!(
                "alpha_mode must be one of mask, blend, got {other:?}"
            )))
        }
    };
    m.maps.bump_scale = finite("bump_scale", bump_scale)?;
    for (slot_name, texture, channel) in maps {
        if !MaterialMaps::SLOT_NAMES.contains(&slot_name.as_ref()) {
            return Err(value_err(format!("unknown texture slot {slot_name:?}")));
        }
        let Some(tex) = b.texture_at(*texture) else {
            return Err(value_err(format!(
                "{slot_name}_map: no texture {texture} (declare it with texture() or \
                 checkerboard() first)"
            )));
        };
        let mut bound = TextureSlot::new(*texture);
        if slot_name == "alpha" && tex.has_alpha() {
            bound.channel = 3;
        }
        if !channel.is_empty() {
            bound.channel = CHANNELS.iter().position(|c| c == channel).ok_or_else(|| {
                value_err(format!(
                    "{slot_name}_channel must be one of r, g, b, a, got {channel:?}"
                ))
            })? as u8;
        }
        *m.maps.slot_mut(slot_name).expect("checked above") = Some(bound);
    }
    Ok(())
}

/// The texture coordinates of a mesh of `vertex_count` vertices and `faces`: `uvs` (T, 2)
/// floats, indexed per face corner by `uv_indices` (F, 3), or one per vertex without them.
pub fn mesh_uvs(
    py: Python<'_>,
    uvs: &Bound<'_, PyAny>,
    uv_indices: Option<&Bound<'_, PyAny>>,
    faces: &[[u32; 3]],
    vertex_count: usize,
) -> PyResult<(Vec<Vec2>, Vec<[u32; 3]>)> {
    let a = float_array(py, "uvs", uvs)?;
    let s = a.shape();
    if s.len() != 2 || s[1] != 2 {
        return Err(value_err(format!(
            "uvs must have shape (T, 2), got {}",
            shape_str(s)
        )));
    }
    let view = a.view2();
    let get = |i: usize, j: usize| match &view {
        crate::arrays::View2::F32(x) => x[[i, j]],
        crate::arrays::View2::F64(x) => x[[i, j]] as f32,
    };
    let coords: Vec<Vec2> = (0..s[0]).map(|i| Vec2::new(get(i, 0), get(i, 1))).collect();
    if let Some(i) = coords.iter().position(|t| !t.is_finite()) {
        return Err(value_err(format!("uvs[{i}] is not finite")));
    }
    let indices = match uv_indices {
        Some(idx) => {
            let t = index_triples(py, "uv_indices", idx, coords.len())?;
            if t.len() != faces.len() {
                return Err(value_err(format!(
                    "uv_indices must have one row per face ({}), got {}",
                    faces.len(),
                    t.len()
                )));
            }
            t
        }
        None if coords.len() == vertex_count => faces.to_vec(),
        None => {
            return Err(value_err(format!(
                "uvs without uv_indices must have one row per vertex ({vertex_count}), got {}",
                coords.len()
            )))
        }
    };
    Ok((coords, indices))
}

/// The environment light read from an equirectangular `.hdr` or `.exr` file (`envmap`).
pub fn environment_map(
    b: &mut SceneBuilder,
    path: &Path,
    scale: f64,
    rotation: f64,
) -> PyResult<()> {
    if !(scale >= 0.0 && scale.is_finite()) {
        return Err(value_err(format!(
            "scale must be non-negative and finite, got {scale}"
        )));
    }
    let rotation = finite("rotation", rotation)?;
    let env = EnvironmentLight::load(path, scale as f32, rotation).map_err(to_py)?;
    b.environment(Some(env));
    Ok(())
}

/// A constant environment light (`envcolor`).
pub fn environment_color(b: &mut SceneBuilder, color: [f64; 3]) -> PyResult<()> {
    let c = radiance("color", color)?;
    b.environment(Some(EnvironmentLight::constant(c)));
    Ok(())
}
