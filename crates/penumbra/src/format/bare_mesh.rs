//! A bare `.obj` or `.ply` file as a scene (`penumbra render bunny.ply`): the mesh as the
//! `mesh` command reads it (an OBJ's MTL materials and textures included, a default grey
//! elsewhere), path traced, seen by a camera that frames its bounds and lit, where the file
//! has no emitter, by a uniform white sky.
//!
//! The defaults, stated once: 640 x 480, `pathtracer` with MIS next event estimation and
//! BSDF sampling, Russian roulette, `maxdepth 8`, 64 spp, gamma 2.2, output `STEM.png`. The
//! camera looks at the centre of the bounds from the +Z side, raised by 20 degrees and turned
//! 30 degrees toward +X (+Y up, the convention of most OBJ and PLY files), far enough that
//! the bounding sphere fills 90 % of the vertical field of view of 40 degrees. Every setting
//! can be replaced on the command line (`format::overrides`).

use super::test_scene::{parse, ParseOptions, Parsed};
use crate::error::{Error, Result};
use crate::light::EnvironmentLight;
use crate::math::Vec3;
use std::path::Path;

/// Vertical field of view of the framing camera, degrees.
pub const FIELD_OF_VIEW: f32 = 40.0;

/// The scene of the mesh file at `path`, not yet built.
pub fn parse_file(path: &Path, options: ParseOptions) -> Result<Parsed> {
    parse_with_text(path, options).map(|(parsed, _)| parsed)
}

/// [`parse_file`], and `.test` text that describes the same scene (in the mesh's directory:
/// the camera's numbers written to round-trip exactly), for callers that ship scenes as text
/// (the Python package's pickling).
pub fn parse_with_text(path: &Path, options: ParseOptions) -> Result<(Parsed, String)> {
    let name = path.display().to_string();
    // The file's own errors name it, not the synthetic scene's lines.
    if let Err(source) = std::fs::metadata(path) {
        return Err(Error::Read { path: name, source });
    }
    let file = path
        .file_name()
        .and_then(|f| f.to_str())
        .ok_or_else(|| Error::Unsupported(format!("{name}: not a file name penumbra can read")))?;
    let stem = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("render");
    // The mesh command's argument is one token: a name with spaces cannot be given there.
    if file.chars().any(char::is_whitespace) || file.starts_with('#') {
        return Err(Error::Unsupported(format!(
            "{name}: a mesh file name with spaces or a leading # cannot be read as a scene \
             (rename it, or place it with `mesh` in a .test file)"
        )));
    }
    let mut text = format!(
        "size 640 480\nintegrator pathtracer\nnexteventestimation mis\nimportancesampling brdf\n\
         russianroulette on\nmaxdepth 8\nspp 64\ngamma 2.2\noutput {stem}.png\nambient 0 0 0\n\
         specular 0 0 0\ndiffuse 0.7 0.7 0.7\nmesh {file}\n"
    );
    let mut parsed = parse(&name, &text, options)?;
    let b = parsed.builder.bounds();
    if b.is_empty() {
        return Err(Error::Unsupported(format!(
            "{name}: the mesh has no triangles to frame"
        )));
    }
    let (from, at) = framing(b.center(), 0.5 * b.diagonal().length());
    parsed.builder.camera(from, at, Vec3::Y, FIELD_OF_VIEW);
    // `{}` writes the shortest decimal that reads back as the same f32.
    text += &format!(
        "camera {} {} {} {} {} {} 0 1 0 {}\n",
        from.x, from.y, from.z, at.x, at.y, at.z, FIELD_OF_VIEW
    );
    if !parsed.builder.has_light() {
        parsed
            .builder
            .environment(Some(EnvironmentLight::constant(Vec3::ONE)));
        text += "envcolor 1 1 1\n";
    }
    Ok((parsed, text))
}

/// Eye and target of the camera framing a sphere of `radius` about `centre` (module docs).
pub(super) fn framing(centre: Vec3, radius: f32) -> (Vec3, Vec3) {
    let (up, round) = (20f32.to_radians(), 30f32.to_radians());
    let dir = Vec3::new(up.cos() * round.sin(), up.sin(), up.cos() * round.cos());
    framing_from(centre, radius, dir)
}

/// Eye and target of the camera that looks at `centre` from the unit direction `dir`, far
/// enough that the sphere of `radius` about it fills 90 % of [`FIELD_OF_VIEW`].
pub(super) fn framing_from(centre: Vec3, radius: f32, dir: Vec3) -> (Vec3, Vec3) {
    let radius = if radius > 0.0 { radius } else { 1.0 };
    let half = (0.5 * FIELD_OF_VIEW).to_radians();
    // The sphere seen under 90 % of the field of view.
    let distance = radius / (0.9 * half).sin();
    (centre + dir * distance, centre)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
        std::fs::create_dir_all(dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn a_bare_mesh_is_framed_and_lit_by_a_sky() {
        let dir = std::env::temp_dir().join(format!("penumbra-bare-{}", std::process::id()));
        let obj = write(
            &dir,
            "quad.obj",
            "v 10 0 0\nv 14 0 0\nv 14 2 0\nv 10 2 0\nf 1 2 3 4\n",
        );
        let parsed = parse_file(&obj, ParseOptions { strict: true }).unwrap();
        let scene = parsed.builder.build().unwrap();
        let s = &scene.settings;
        assert_eq!((s.width, s.height, s.spp), (640, 480, 64));
        assert_eq!(s.output, "quad.png");
        assert!(scene.environment.is_some(), "no emitter: a sky");
        // The camera's centre ray finds the middle of the quad.
        let ray = scene.camera.ray(320.0, 240.0, crate::math::Vec2::ZERO);
        let hit = scene.intersect(&ray).expect("the framed mesh is in view");
        let p = ray.at(hit.t);
        assert!((p - Vec3::new(12.0, 1.0, 0.0)).length() < 0.05, "{p:?}");
        // Its corners are inside the image: rays through the image's corners miss it.
        for (x, y) in [(0.5, 0.5), (639.5, 0.5), (0.5, 479.5), (639.5, 479.5)] {
            assert!(scene
                .intersect(&scene.camera.ray(x, y, crate::math::Vec2::ZERO))
                .is_none());
        }
        // An emissive material keeps the file's own light and no sky.
        write(&dir, "lit.mtl", "newmtl glow\nKe 5 5 5\nKd 0 0 0\n");
        let lit = write(
            &dir,
            "lit.obj",
            "mtllib lit.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl glow\nf 1 2 3\n",
        );
        let scene = parse_file(&lit, ParseOptions { strict: true })
            .unwrap()
            .builder
            .build()
            .unwrap();
        assert!(scene.environment.is_none());
        // The text describes the same scene: built from it, the camera's rays are the same.
        let (parsed, text) = parse_with_text(&obj, ParseOptions { strict: true }).unwrap();
        let direct = parsed.builder.build().unwrap();
        let from_text = crate::format::test_scene::load_str(
            &obj.display().to_string(),
            &text,
            ParseOptions { strict: true },
        )
        .unwrap()
        .scene;
        for (x, y) in [(0.5, 0.5), (320.0, 240.0), (639.5, 100.25)] {
            let a = direct.camera.ray(x, y, crate::math::Vec2::ZERO);
            let b = from_text.camera.ray(x, y, crate::math::Vec2::ZERO);
            assert_eq!((a.origin, a.dir), (b.origin, b.dir));
        }
        assert!(from_text.environment.is_some());
        let empty = write(&dir, "empty.obj", "# nothing\n");
        let e = parse_file(&empty, ParseOptions { strict: true }).unwrap_err();
        assert!(e.to_string().contains("no triangles"), "{e}");
    }
}
