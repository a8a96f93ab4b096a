//! The scene's lights as the kernels read them: the environment's texels and sampling tables
//! in one array, and the point, spot and directional lights with the CPU's choice among them.

use crate::layout::{punctual_kind, GpuPunctual};
use penumbra::light::{Light, SpotFalloff};
use penumbra::scene::Scene;

/// Where the parts of [`crate::scene::SceneData::environment`] start, for an image `width` x `height`
/// (after padding): the distribution's cell values, its rows' cumulative distributions,
/// the marginal's values and its cumulative distribution.
pub fn environment_offsets(width: usize, height: usize) -> [usize; 4] {
    let rows = height - 1;
    let func = 3 * width * height;
    let cdf = func + width * rows;
    let marginal = cdf + (width + 1) * rows;
    [func, cdf, marginal, marginal + rows]
}

/// An image environment's texels and sampling tables, in one array (empty otherwise).
pub fn environment_tables(scene: &Scene) -> Vec<f32> {
    let Some(image) = scene.environment.as_ref().and_then(|e| e.image()) else {
        return Vec::new();
    };
    let d = image.distribution;
    let mut out: Vec<f32> = image.texels.iter().flat_map(|t| t.to_array()).collect();
    out.extend_from_slice(d.func());
    out.extend_from_slice(d.row_cdfs());
    out.extend_from_slice(d.marginal().func());
    out.extend_from_slice(d.marginal().cdf());
    debug_assert_eq!(
        environment_offsets(image.width, image.height)[3] + d.marginal().cdf().len(),
        out.len()
    );
    out
}

/// The scene's point, spot and directional lights with the CPU's choice among them.
pub fn punctual_lights(scene: &Scene) -> Vec<GpuPunctual> {
    scene
        .punctual_lights()
        .zip(scene.punctual_cdf())
        .filter_map(|(light, &cdf)| {
            let mut g = GpuPunctual {
                cdf,
                ..GpuPunctual::default()
            };
            match *light {
                Light::Point {
                    position,
                    color,
                    attenuation,
                } => {
                    g.kind = punctual_kind::POINT;
                    (g.position, g.color) = (position.to_array(), color.to_array());
                    g.attenuation = attenuation.to_array();
                }
                Light::Spot {
                    position,
                    direction,
                    color,
                    cos_inner,
                    cos_outer,
                    falloff,
                } => {
                    g.kind = match falloff {
                        SpotFalloff::Gltf => punctual_kind::SPOT_GLTF,
                        SpotFalloff::Smoothstep => punctual_kind::SPOT_SMOOTHSTEP,
                    };
                    (g.position, g.color) = (position.to_array(), color.to_array());
                    g.direction = direction.to_array();
                    (g.cos_inner, g.cos_outer) = (cos_inner, cos_outer);
                }
                Light::Directional { direction, color } => {
                    g.kind = punctual_kind::DIRECTIONAL;
                    (g.direction, g.color) = (direction.to_array(), color.to_array());
                }
                Light::Quad { .. } => return None,
            }
            Some(g)
        })
        .collect()
}
