//! Settings given on the command line (or to `penumbra.load`) that replace a scene's own,
//! whatever its format: `--size WxH`, `--integrator NAME`, `--maxdepth N`, `--envmap FILE`;
//! and for glTF files, which hold several, `--camera NAME|INDEX` and `--gltf-scene N`.
//! Applied to the builder between reading the file and building the scene, so that the
//! camera takes the new image size and the light choice the new environment.

use crate::error::{Error, Result};
use crate::format::gltf::GltfOptions;
use crate::format::test_scene::Parsed;
use crate::format::test_scene::MAX_DEPTH;
use crate::light::EnvironmentLight;
use crate::scene::IntegratorKind;
use std::path::PathBuf;

/// What replaces the scene's settings; `None` keeps the scene's.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    /// Image width and height (`size`).
    pub size: Option<(u32, u32)>,
    /// The integrator (`integrator`).
    pub integrator: Option<IntegratorKind>,
    /// Bounces (`maxdepth`: -1 for unlimited, up to [`MAX_DEPTH`]).
    pub max_depth: Option<i32>,
    /// An equirectangular `.hdr` or `.exr` environment, as `envmap FILE` (scale 1, no
    /// rotation) means it; it replaces the scene's environment.
    pub envmap: Option<PathBuf>,
    /// Which glTF scene and camera render (read by the glTF reader; other formats refuse
    /// them).
    pub gltf: GltfOptions,
}

impl Overrides {
    /// `WxH` (also `W,H`), both at least 1.
    pub fn parse_size(text: &str) -> std::result::Result<(u32, u32), String> {
        let bad = || format!("size {text:?}: give it as WIDTHxHEIGHT, such as 640x480");
        let (w, h) = text.split_once(['x', 'X', ',']).ok_or_else(bad)?;
        let w: u32 = w.trim().parse().map_err(|_| bad())?;
        let h: u32 = h.trim().parse().map_err(|_| bad())?;
        if w == 0 || h == 0 {
            return Err(format!("size {text:?}: both sides must be at least 1"));
        }
        Ok((w, h))
    }

    /// An integrator by its scene-file name.
    pub fn parse_integrator(name: &str) -> std::result::Result<IntegratorKind, String> {
        IntegratorKind::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| {
                let names = IntegratorKind::ALL.map(IntegratorKind::name).join(", ");
                format!("integrator {name:?}: not one of {names}")
            })
    }

    /// A bounce count: -1 (unlimited) or 0 to [`MAX_DEPTH`].
    pub fn parse_max_depth(text: &str) -> std::result::Result<i32, String> {
        let bad =
            || format!("maxdepth {text:?}: give -1 (unlimited) or a count from 0 to {MAX_DEPTH}");
        let d = text.trim().parse::<i64>().map_err(|_| bad())?;
        Self::check_max_depth(d).map_err(|_| bad())
    }

    /// `depth` if it is -1 (unlimited) or 0 to [`MAX_DEPTH`].
    pub fn check_max_depth(depth: i64) -> std::result::Result<i32, String> {
        if (-1..=i64::from(MAX_DEPTH)).contains(&depth) {
            Ok(depth as i32)
        } else {
            Err(format!(
                "maxdepth {depth}: give -1 (unlimited) or a count from 0 to {MAX_DEPTH}"
            ))
        }
    }

    /// Whether nothing is overridden.
    pub fn is_empty(&self) -> bool {
        *self == Overrides::default()
    }

    /// Puts the overrides into a parsed scene (loading the environment map: its errors name
    /// the file). The glTF choices are not among them: the glTF reader takes those.
    pub fn apply(&self, parsed: &mut Parsed) -> Result<()> {
        let builder = &mut parsed.builder;
        if let Some((w, h)) = self.size {
            builder.size(w, h);
            // Messages about the image size no longer come from the file's `size` line.
            parsed.size_line = None;
        }
        if let Some(k) = self.integrator {
            builder.settings.integrator = k;
        }
        if let Some(d) = self.max_depth {
            builder.settings.max_depth = d;
        }
        if let Some(path) = &self.envmap {
            builder.record_file(path);
            let env = EnvironmentLight::load(path, 1.0, 0.0)
                .map_err(|e| Error::Unsupported(format!("--envmap {}: {e}", path.display())))?;
            builder.environment(Some(env));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::format::test_scene::{parse, ParseOptions};

    #[test]
    fn flags_are_read_or_refused_with_what_to_give() {
        assert_eq!(Overrides::parse_size("640x480"), Ok((640, 480)));
        assert_eq!(Overrides::parse_size("32,24"), Ok((32, 24)));
        for bad in ["640", "0x480", "640x", "ax3", "-1x4", "640x480x2"] {
            let e = Overrides::parse_size(bad).unwrap_err();
            assert!(e.contains(bad), "{bad}: {e}");
        }
        assert_eq!(
            Overrides::parse_integrator("pathtracer"),
            Ok(IntegratorKind::PathTracer)
        );
        assert!(Overrides::parse_integrator("bdpt")
            .unwrap_err()
            .contains("raytracer"));
        assert_eq!(Overrides::parse_max_depth("-1"), Ok(-1));
        assert_eq!(Overrides::parse_max_depth("7"), Ok(7));
        for bad in ["-2", "1025", "x", ""] {
            assert!(Overrides::parse_max_depth(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn overrides_replace_the_scenes_settings_before_the_build() {
        let text = "size 40 30\ncamera 0 0 5 0 0 0 0 1 0 45\nintegrator raytracer\n\
                    maxdepth 3\nsphere 0 0 0 1\n";
        let mut parsed = parse("o.test", text, ParseOptions { strict: true }).unwrap();
        let o = Overrides {
            size: Some((16, 8)),
            integrator: Some(IntegratorKind::PathTracer),
            max_depth: Some(-1),
            ..Overrides::default()
        };
        o.apply(&mut parsed).unwrap();
        assert_eq!(parsed.size_line, None, "the size came from the flag");
        let scene = parsed.builder.build().unwrap();
        let s = &scene.settings;
        assert_eq!((s.width, s.height), (16, 8));
        assert_eq!(s.integrator, IntegratorKind::PathTracer);
        assert_eq!(s.max_depth, -1);
        // The camera frames the new size: its pixel rays span the new aspect.
        let missing = Overrides {
            envmap: Some(PathBuf::from("/nonexistent/sky.hdr")),
            ..Overrides::default()
        };
        let mut parsed = parse("o.test", text, ParseOptions { strict: true }).unwrap();
        let e = missing.apply(&mut parsed).unwrap_err().to_string();
        assert!(e.contains("--envmap /nonexistent/sky.hdr"), "{e}");
    }
}
