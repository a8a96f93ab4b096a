//! Appearance extension commands *(ext)*: texture coordinates, textures bound to the
//! current material, the metallic-roughness material and the environment light.
//!
//! - `vertextex x y z u v` declares a vertex with texture coordinates (its own list, as
//!   `vertexnormal` has), `tritex i j k` a triangle of three of them;
//! - `texture NAME FILE [srgb|linear] [repeat|mirror|clamp]` declares an image texture
//!   (default srgb, repeat); a file that does not exist is a warning (an error under
//!   `--strict`) and its bindings keep the material's constants;
//! - `checkerboard NAME r g b r g b [checks_u checks_v]`: a procedural checkerboard texture
//!   (default 8 x 8 checks over the unit square);
//! - `diffusemap`, `specularmap`, `emissionmap NAME` bind a colour texture to the current
//!   material (an emission map makes the surface's emitters textured lights);
//!   `roughnessmap`, `metallicmap NAME [r|g|b|a]` a scalar one (default channel r);
//!   `shininessmap NAME [r|g|b|a]` scales the Phong exponent (`shininess` times the texel);
//!   `transmissionmap NAME [r|g|b|a]` gives `brdf pbr`'s transmission (all colours);
//!   `alphamap NAME [cutoff|blend]` the opacity (its alpha channel where the image has one,
//!   else red; a cut-out at 0.5 by default); `normalmap NAME` a tangent-space normal map;
//!   `bumpmap NAME [scale]` a height map (scale: world units of height at value 1, default
//!   1). `none` instead of NAME unbinds;
//! - `metallic m`: the metalness of `brdf pbr`, in [0, 1];
//! - `envmap FILE [scale] [rotation]`: the environment light from an equirectangular `.hdr`
//!   or `.exr` image, times `scale` (default 1), turned by `rotation` degrees about +Y;
//!   `envcolor r g b` a constant one; `envvisible on|off` whether camera rays see it.

use super::lexer::Line;
use super::ParserState;
use crate::error::{Error, Result};
use crate::light::EnvironmentLight;
use crate::material::{AlphaMode, MaterialMaps, TextureSlot};
use crate::math::Vec2;
use crate::texture::{Checkerboard, ColorSpace, Texture, Wrap};

impl ParserState {
    /// Applies `l` if it is an appearance command; false if it is not one.
    pub(super) fn appearance_command(&mut self, l: &Line, strict: bool) -> Result<bool> {
        // `diffusemap`, ...: the slot's name and `map`.
        if let Some(slot) = l.command.strip_suffix("map") {
            if MaterialMaps::SLOT_NAMES.contains(&slot) {
                self.bind_texture(l, slot)?;
                return Ok(true);
            }
        }
        match l.command {
            "vertextex" => {
                l.expect_args("x y z u v")?;
                let uv = Vec2::new(l.f32(3)?, l.f32(4)?);
                self.textured_vertices.push((l.dvec3(0)?, uv));
            }
            "tritex" => {
                l.expect_args("i j k")?;
                let n = self.textured_vertices.len();
                let idx = [
                    self.vertex(l, 0, n, "vertextex")?,
                    self.vertex(l, 1, n, "vertextex")?,
                    self.vertex(l, 2, n, "vertextex")?,
                ];
                let m = self.top();
                self.current_transform(l)?;
                let p = idx.map(|i| m.transform_point3(self.textured_vertices[i].0).as_vec3());
                let uv = idx.map(|i| self.textured_vertices[i].1);
                self.add_triangle(l, p, None, Some(uv))?;
            }
            "texture" => self.texture_command(l, strict)?,
            "checkerboard" => {
                if l.args.len() != 7 && l.args.len() != 9 {
                    l.expect_args("name r g b r g b [checks_u checks_v]")?;
                }
                let scale = match l.args.len() {
                    9 => Vec2::new(l.f32(7)?, l.f32(8)?),
                    _ => Vec2::splat(8.0),
                };
                if !(scale.min_element() > 0.0) {
                    return Err(l.error("check counts must be positive"));
                }
                let checker = Checkerboard {
                    even: l.color(1)?,
                    odd: l.color(4)?,
                    scale,
                };
                let id = self.builder.texture(Texture::Checkerboard(checker));
                self.texture_names.insert(l.args[0].to_string(), Some(id));
            }
            "metallic" => {
                l.expect_args("m")?;
                let m = l.f32(0)?;
                if !(0.0..=1.0).contains(&m) {
                    return Err(l.error(format!("metallic must be in [0, 1], got {m}")));
                }
                self.set_material(|mat| mat.metallic = m);
            }
            "envmap" => {
                if l.args.is_empty() || l.args.len() > 3 {
                    l.expect_args("file [scale] [rotation]")?;
                }
                let scale = if l.args.len() > 1 { l.f32(1)? } else { 1.0 };
                let rotation = if l.args.len() > 2 { l.f32(2)? } else { 0.0 };
                if !(scale >= 0.0) {
                    return Err(l.error(format!("scale must not be negative, got {scale}")));
                }
                let path = self.dir.join(l.args[0]);
                self.builder.record_file(&path);
                let env = EnvironmentLight::load(&path, scale, rotation)
                    .map_err(|e| l.error(format!("cannot use environment map: {e}")))?;
                self.builder.environment(Some(env));
            }
            "envcolor" => {
                l.expect_args("r g b")?;
                let c = l.color(0)?;
                self.builder
                    .environment(Some(EnvironmentLight::constant(c)));
            }
            "envvisible" => {
                l.expect_args("on|off")?;
                let on = l.keyword(0, &["on", "off"])? == 0;
                self.builder.environment_visible(on);
            }
            _ => return Ok(false),
        }
        Ok(true)
    }

    /// `texture NAME FILE [srgb|linear] [repeat|mirror|clamp]`.
    fn texture_command(&mut self, l: &Line, strict: bool) -> Result<()> {
        if !(2..=4).contains(&l.args.len()) {
            l.expect_args("name file [srgb|linear] [repeat|mirror|clamp]")?;
        }
        let (mut space, mut wrap) = (ColorSpace::Srgb, Wrap::Repeat);
        for i in 2..l.args.len() {
            let k = l.keyword(i, &["srgb", "linear", "repeat", "mirror", "clamp"])?;
            match k {
                0 => space = ColorSpace::Srgb,
                1 => space = ColorSpace::Linear,
                2 => wrap = Wrap::Repeat,
                3 => wrap = Wrap::Mirror,
                _ => wrap = Wrap::Clamp,
            }
        }
        let path = self.dir.join(l.args[1]);
        let name = l.args[0].to_string();
        // Recorded even when missing: creating it is a change a viewer reloads on.
        self.builder.record_file(&path);
        if !path.exists() {
            let message = format!(
                "texture file {} not found; materials binding `{name}` keep their constant values",
                path.display()
            );
            if strict {
                return Err(l.error(format!("{message} (strict mode)")));
            }
            self.warn(l, message);
            self.texture_names.insert(name, None);
            return Ok(());
        }
        let id = self
            .builder
            .image_texture(&path, space, wrap)
            .map_err(|e| match e {
                Error::Parse { .. } => e,
                other => l.error(format!("cannot use texture: {other}")),
            })?;
        self.texture_names.insert(name, Some(id));
        Ok(())
    }

    /// `diffusemap NAME`, ...: binds the named texture to the current material's slot.
    fn bind_texture(&mut self, l: &Line, slot: &str) -> Result<()> {
        let (extra, usage) = match l.command {
            "roughnessmap" | "metallicmap" | "shininessmap" | "transmissionmap" => {
                (true, "name [r|g|b|a]")
            }
            "alphamap" => (true, "name [cutoff|blend]"),
            "bumpmap" => (true, "name [scale]"),
            _ => (false, "name"),
        };
        if l.args.is_empty() || l.args.len() > 1 + extra as usize {
            l.expect_args(usage)?;
        }
        if l.args[0] == "none" {
            self.set_material(|m| *m.maps.slot_mut(slot).expect("a slot name") = None);
            return Ok(());
        }
        let Some(&found) = self.texture_names.get(l.args[0]) else {
            return Err(l.error(format!(
                "no texture named `{}` (declare it with `texture` first)",
                super::super::text::shown(l.args[0])
            )));
        };
        let Some(texture) = found else {
            // Its file was missing: warned where it was declared.
            return Ok(());
        };
        let mut bound = TextureSlot::new(texture);
        let mut alpha_mode = None;
        let mut bump_scale = None;
        match l.command {
            "roughnessmap" | "metallicmap" | "shininessmap" | "transmissionmap"
                if l.args.len() == 2 =>
            {
                bound.channel = l.keyword(1, &["r", "g", "b", "a"])? as u8;
            }
            "alphamap" => {
                if self
                    .builder
                    .texture_at(texture)
                    .is_some_and(Texture::has_alpha)
                {
                    bound.channel = 3;
                }
                alpha_mode = Some(match l.args.get(1) {
                    None => AlphaMode::Mask(AlphaMode::DEFAULT_CUTOFF),
                    Some(&"blend") => AlphaMode::Blend,
                    Some(_) => {
                        let c = l.f32(1)?;
                        if !(0.0..=1.0).contains(&c) {
                            return Err(l.error(format!("cutoff must be in [0, 1], got {c}")));
                        }
                        AlphaMode::Mask(c)
                    }
                });
            }
            "bumpmap" if l.args.len() == 2 => bump_scale = Some(l.f32(1)?),
            _ => {}
        }
        self.set_material(|m| {
            *m.maps.slot_mut(slot).expect("a slot name") = Some(bound);
            if let Some(a) = alpha_mode {
                m.alpha_mode = a;
            }
            if let Some(s) = bump_scale {
                m.maps.bump_scale = s;
            }
        });
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::format::test_scene::tests::assert_errors_name_their_lines;
    use crate::format::test_scene::{load_str, parse, ParseOptions};
    use crate::material::{AlphaMode, BrdfKind, TextureSlot};
    use std::path::PathBuf;

    /// A 2 x 2 RGB PNG in a fresh directory (red, green / blue, white from the top row).
    fn png(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("penumbra-app-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.png");
        let c = [[255, 0, 0], [0, 255, 0], [0, 0, 255], [255, 255, 255]];
        image::RgbImage::from_fn(2, 2, |x, y| image::Rgb(c[(y * 2 + x) as usize]))
            .save(&path)
            .unwrap();
        path
    }

    const HEAD: &str = "size 4 4\ncamera 0 0 5 0 0 0 0 1 0 45\n";

    #[test]
    fn bindings_are_captured_per_object() {
        let p = png("bind");
        let text = format!(
            "{HEAD}texture t {} linear clamp\ncheckerboard c 1 1 1 0 0 0 4 2\n\
             diffusemap t\nroughnessmap t g\nmetallicmap c\nalphamap t blend\nbumpmap c 0.5\n\
             brdf pbr\nmetallic 0.25\nsphere 0 0 0 1\n\
             diffusemap none\nroughnessmap none\nmetallicmap none\nalphamap t 0.3\n\
             bumpmap none\nnormalmap t\nsphere 3 0 0 1\n",
            p.display()
        );
        let scene = load_str("b.test", &text, ParseOptions { strict: true })
            .unwrap()
            .scene;
        assert_eq!(scene.textures.len(), 2);
        let first = scene.material_at(scene.objects[0].material);
        let second = scene.material_at(scene.objects[1].material);
        assert_eq!(first.maps.diffuse, Some(TextureSlot::new(0)));
        assert_eq!(first.maps.roughness.map(|s| s.channel), Some(1));
        assert_eq!(first.maps.metallic, Some(TextureSlot::new(1)));
        assert_eq!(first.alpha_mode, AlphaMode::Blend);
        assert_eq!(
            (first.maps.bump, first.maps.bump_scale),
            (Some(TextureSlot::new(1)), 0.5)
        );
        assert_eq!((first.brdf, first.metallic), (BrdfKind::Pbr, 0.25));
        assert_eq!(second.maps.diffuse, None);
        assert_eq!(
            second.maps.alpha,
            Some(TextureSlot::new(0)),
            "RGB: its red channel"
        );
        assert_eq!(second.alpha_mode, AlphaMode::Mask(0.3));
        assert_eq!(second.maps.normal, Some(TextureSlot::new(0)));
        assert!(first.is_textured() && second.may_be_transparent());
    }

    #[test]
    fn a_missing_texture_file_warns_or_fails_under_strict() {
        let text = format!("{HEAD}texture t nowhere.png\ndiffusemap t\nsphere 0 0 0 1\n");
        let parsed = parse("m.test", &text, ParseOptions { strict: false }).unwrap();
        assert_eq!(parsed.warnings.len(), 1, "{:?}", parsed.warnings);
        assert_eq!(parsed.warnings[0].line, 3);
        assert!(parsed.warnings[0].message.contains("nowhere.png"));
        let scene = parsed.builder.build().unwrap();
        assert!(
            !scene.materials.iter().any(|m| m.is_textured()),
            "constants kept"
        );
        let err = parse("m.test", &text, ParseOptions { strict: true }).unwrap_err();
        assert!(err.to_string().contains("m.test:3"), "{err}");
    }

    #[test]
    fn a_corrupt_texture_is_an_error_at_its_line() {
        let dir = png("corrupt").parent().unwrap().to_path_buf();
        let bad = dir.join("bad.png");
        std::fs::write(&bad, b"\x89PNG\r\n\x1a\nnot really").unwrap();
        let text = format!("{HEAD}\ntexture t {}\n", bad.display());
        let err = parse("c.test", &text, ParseOptions { strict: false }).unwrap_err();
        assert!(err.to_string().contains("c.test:4"), "{err}");
        assert!(err.to_string().contains("bad.png"), "{err}");
    }

    #[test]
    fn argument_errors_name_the_line() {
        assert_errors_name_their_lines(&[
            ("size 4 4\ndiffusemap nothing\n", 2, "no texture named"),
            ("size 4 4\ntexture\n", 2, "expected 4 arguments"),
            ("size 4 4\ntexture a b.png sepia\n", 2, "must be one of"),
            ("size 4 4\ncheckerboard c 1 1 1 0 0 0 0 2\n", 2, "positive"),
            ("size 4 4\ncheckerboard c 1 1 1 0 0\n", 2, "expected"),
            ("size 4 4\nmetallic 2\n", 2, "[0, 1]"),
            ("size 4 4\nvertextex 0 0 0 0\n", 2, "expected 5 arguments"),
            ("size 4 4\ntritex 0 1 2\n", 2, "out of range"),
            ("size 4 4\nenvmap\n", 2, "expected"),
            ("size 4 4\nenvmap sky.hdr -1\n", 2, "negative"),
            ("size 4 4\nenvmap missing.hdr\n", 2, "missing.hdr"),
            ("size 4 4\nenvcolor 1 -1 1\n", 2, "negative"),
            ("size 4 4\nenvvisible maybe\n", 2, "must be one of"),
            ("size 4 4\nmipmap sometimes\n", 2, "must be one of"),
            ("size 4 4\nbrdf matte\n", 2, "must be one of"),
        ]);
    }
}
