//! The flags that replace a scene's own settings, the same for `render` and `info`
//! (`penumbra::format::overrides`).

use clap::Args;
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
}

impl OverrideArgs {
    /// The library's form.
    pub fn overrides(&self) -> Overrides {
        Overrides {
            size: self.size,
            integrator: self.integrator,
            max_depth: self.maxdepth,
            envmap: self.envmap.clone(),
        }
    }
}
