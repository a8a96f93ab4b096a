//! What the page chooses about the render beyond the camera: the integrator, the samples
//! per pixel, the output channel shown and the denoiser. Every value is checked against a
//! closed set or a bounded range before it reaches the render ([`Controls::check`]); none
//! names a file.

use penumbra::aov::{Aov, AovSet};
use penumbra::denoise::render::with_denoiser_features;
use penumbra::format::overrides::Overrides;
use penumbra::scene::IntegratorKind;
use serde::{Deserialize, Serialize};

/// The most samples per pixel the page may ask for (4096 passes of 16).
pub const MAX_SPP: u64 = 1 << 16;

/// The image the page shows: the beauty or one of the AOVs a denoiser takes, and the depth.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Channel {
    /// The rendered picture.
    #[default]
    Beauty,
    /// The albedo AOV.
    Albedo,
    /// The normal AOV.
    Normal,
    /// The depth AOV.
    Depth,
}

impl Channel {
    /// The AOV shown (`None` for the beauty).
    pub fn aov(self) -> Option<Aov> {
        match self {
            Channel::Beauty => None,
            Channel::Albedo => Some(Aov::Albedo),
            Channel::Normal => Some(Aov::Normal),
            Channel::Depth => Some(Aov::Depth),
        }
    }
}

/// The page's choices; `None` where the page has not chosen, so that the scene file's value
/// (or the command line's) applies and follows a reload.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Controls {
    /// The integrator chosen.
    pub integrator: Option<IntegratorKind>,
    /// The samples per pixel chosen.
    pub spp: Option<u32>,
    /// The channel shown.
    pub channel: Channel,
    /// Whether the beauty is denoised.
    pub denoise: bool,
}

impl Controls {
    /// The AOVs the render needs: the channel's, and albedo and normal for the denoiser (as
    /// `penumbra render --aov CHANNEL --denoise` asks for them).
    pub fn aovs(&self) -> AovSet {
        let shown = AovSet::of(self.channel.aov().as_slice());
        match self.denoise {
            true => with_denoiser_features(shown),
            false => shown,
        }
    }

    /// The integrator named `name`, one of the scene format's.
    pub fn integrator_named(name: &str) -> Result<IntegratorKind, String> {
        Overrides::parse_integrator(name)
    }

    /// `spp` if it is from 1 to [`MAX_SPP`].
    pub fn checked_spp(spp: u64) -> Result<u32, String> {
        match spp {
            1..=MAX_SPP => Ok(spp as u32),
            _ => Err(format!("spp {spp}: give 1 to {MAX_SPP}")),
        }
    }

    /// The names of the integrators the page offers, in the format's order.
    pub fn integrator_names() -> Vec<&'static str> {
        IntegratorKind::ALL.map(IntegratorKind::name).to_vec()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_outside_the_closed_sets_and_ranges_are_refused() {
        assert_eq!(
            Controls::integrator_named("pathtracer"),
            Ok(IntegratorKind::PathTracer)
        );
        for bad in ["", "PathTracer", "../etc/passwd", "bdpt"] {
            assert!(Controls::integrator_named(bad).is_err(), "{bad}");
        }
        assert_eq!(Controls::checked_spp(1), Ok(1));
        assert_eq!(Controls::checked_spp(MAX_SPP), Ok(MAX_SPP as u32));
        for bad in [0, MAX_SPP + 1, u64::MAX] {
            assert!(Controls::checked_spp(bad).is_err(), "{bad}");
        }
        let c = |json: &str| serde_json::from_str::<Channel>(json);
        assert_eq!(c("\"depth\"").unwrap(), Channel::Depth);
        assert!(c("\"position\"").is_err() && c("\"Beauty\"").is_err());
    }

    #[test]
    fn the_aovs_are_the_channels_and_the_denoisers() {
        let mut controls = Controls::default();
        assert!(controls.aovs().is_empty());
        controls.channel = Channel::Depth;
        assert_eq!(controls.aovs(), AovSet::of(&[Aov::Depth]));
        controls.denoise = true;
        assert_eq!(
            controls.aovs(),
            AovSet::of(&[Aov::Albedo, Aov::Normal, Aov::Depth])
        );
    }
}
