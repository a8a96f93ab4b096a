//! The flags that replace a scene's own settings, the same for `render` and `info`
//! (`penumbra::format::overrides`).

use clap::Args;
use penumbra::format::gltf::{CameraChoice, GltfOptions};
use penumbra::format::overrides::Overrides;
use penumbra::scene::IntegratorKind;
use std::path::PathBuf;

/// Scene overrides on the command line.
#[derive(Args, Clone, Debug, Default)]
pub struct OverrideArgs {
    /// Image size, replacing the scene's `size` (the camera keeps its vertical field of view).
    #[arg(long, value_name = "WxH", value_parser = Overrides::parse_size)]
    size: Option<(u32, u32)>,
    /// Integrator, replacing the scene's `integrator`: raytracer, analyticdirect, direct or
    /// pathtracer.
    #[arg(long, value_name = "NAME", value_parser = Overrides::parse_integrator)]
    integrator: Option<IntegratorKind>,
    /// Bounces, replacing the scene's `maxdepth` (-1: unlimited).
    #[arg(long, value_name = "N", allow_negative_numbers = true,
          value_parser = Overrides::parse_max_depth)]
    maxdepth: Option<i32>,
    /// An equirectangular .hdr or .exr sky replacing the scene's environment, as
    /// `envmap FILE` means it (scale 1, no rotation).
    #[arg(long, value_name = "FILE")]
    envmap: Option<PathBuf>,
    /// The camera of a glTF file: its index among those the scene places (from 0) or its
    /// name (the camera's or its node's); default the first.
    #[arg(long, value_name = "NAME|INDEX")]
    camera: Option<String>,
    /// The scene of a glTF file, by index (default: the file's default scene).
    #[arg(long, value_name = "N")]
    gltf_scene: Option<usize>,
}

impl OverrideArgs {
    /// The library's form.
    pub fn overrides(&self) -> Overrides {
        Overrides {
            size: self.size,
            integrator: self.integrator,
            max_depth: self.maxdepth,
            envmap: self.envmap.clone(),
            gltf: GltfOptions {
                scene: self.gltf_scene,
                camera: self.camera.as_deref().map(CameraChoice::parse),
            },
        }
    }
}
