//! Any scene file penumbra reads, chosen by its extension: `.test` (the course's format with
//! its extensions), glTF 2.0 (`.gltf`, `.glb`: [`super::gltf`]), pbrt-v4 (`.pbrt`:
//! [`super::pbrt`]) or a bare `.obj` / `.ply` mesh ([`super::bare_mesh`]). The command line
//! and the Python package load scenes through here, so every format takes the same
//! [`Overrides`].

use super::overrides::Overrides;
use super::test_scene::{self, LoadedScene, ParseOptions, Parsed};
use crate::error::{Error, Result};
use std::path::Path;

/// The formats, by extension (case-insensitive).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneFormat {
    /// `.test`.
    Test,
    /// `.gltf` or `.glb`.
    Gltf,
    /// `.obj` or `.ply`: a bare mesh.
    Mesh,
    /// `.pbrt`.
    Pbrt,
}

impl SceneFormat {
    /// The format of `path`, or an error naming what is read.
    pub fn of(path: &Path) -> Result<SceneFormat> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("test") => Ok(SceneFormat::Test),
            Some("gltf") | Some("glb") => Ok(SceneFormat::Gltf),
            Some("obj") | Some("ply") => Ok(SceneFormat::Mesh),
            Some("pbrt") => Ok(SceneFormat::Pbrt),
            other => Err(Error::Unsupported(format!(
                "{}: {} is not a scene format penumbra reads (give a .test scene, a .gltf or \
                 .glb file, a .pbrt scene, or a bare .obj or .ply mesh)",
                path.display(),
                match other {
                    Some(e) => format!(".{e}"),
                    None => "a file without an extension".to_string(),
                }
            ))),
        }
    }
}

/// Reads a scene of any format, puts `overrides` and then `adjust` (the settings a caller
/// fixes, such as the accelerator) into it, and builds it.
pub fn load(
    path: &Path,
    options: ParseOptions,
    overrides: &Overrides,
    adjust: impl FnOnce(&mut crate::scene::RenderSettings),
) -> Result<LoadedScene> {
    let mut parsed = parse(path, options, overrides)?;
    adjust(&mut parsed.builder.settings);
    parsed.build(&path.display().to_string())
}

/// Reads a scene of any format into a builder, with `overrides` put in.
pub fn parse(path: &Path, options: ParseOptions, overrides: &Overrides) -> Result<Parsed> {
    let format = format_for(path, overrides)?;
    let mut parsed = match format {
        SceneFormat::Test => {
            let name = path.display().to_string();
            test_scene::parse_bytes(&name, &test_scene::read(path)?, options)?
        }
        SceneFormat::Gltf => super::gltf::parse_file(path, &overrides.gltf)?,
        SceneFormat::Mesh => super::bare_mesh::parse_file(path, options)?,
        SceneFormat::Pbrt => super::pbrt::parse_file(path)?,
    };
    finish(format, path, &mut parsed, overrides)?;
    Ok(parsed)
}

/// [`parse`], and `.test` text that reads the same scene: the file's own text for `.test`,
/// for the other formats text in the file's directory that places it (with the glTF choices
/// of `overrides` written in). [`parse_text`] of that text with the same `overrides` gives
/// the same scene, which is how the Python package ships scenes to other processes.
pub fn parse_with_text(
    path: &Path,
    options: ParseOptions,
    overrides: &Overrides,
) -> Result<(Parsed, String)> {
    let format = format_for(path, overrides)?;
    let (mut parsed, text) = match format {
        SceneFormat::Test => {
            let name = path.display().to_string();
            let bytes = test_scene::read(path)?;
            // Other bytes in comments become U+FFFD; one in a command is an error naming its
            // line and column.
            let text = test_scene::decode(&name, &bytes)?.into_owned();
            (test_scene::parse(&name, &text, options)?, text)
        }
        SceneFormat::Gltf => super::gltf::parse_with_text(path, &overrides.gltf)?,
        SceneFormat::Mesh => super::bare_mesh::parse_with_text(path, options)?,
        SceneFormat::Pbrt => super::pbrt::parse_with_text(path)?,
    };
    finish(format, path, &mut parsed, overrides)?;
    Ok((parsed, text))
}

/// Parses `.test` text that [`parse_with_text`] gave, or any `.test` text, with `overrides`
/// put in (their glTF choices are in the text already); `file` names it in messages and is
/// where relative paths start from.
pub fn parse_text(
    file: &str,
    text: &str,
    options: ParseOptions,
    overrides: &Overrides,
) -> Result<Parsed> {
    let mut parsed = test_scene::parse(file, text, options)?;
    overrides.apply(&mut parsed)?;
    Ok(parsed)
}

/// The format of `path`, refusing glTF choices for the formats that have one scene and
/// camera.
fn format_for(path: &Path, overrides: &Overrides) -> Result<SceneFormat> {
    let format = SceneFormat::of(path)?;
    if format != SceneFormat::Gltf && overrides.gltf != Default::default() {
        return Err(Error::Unsupported(format!(
            "{}: --camera and --gltf-scene choose among a glTF file's cameras and scenes; \
             this file has one of each",
            path.display()
        )));
    }
    Ok(format)
}

/// Puts `overrides` into the parsed scene of the file at `path` (recorded among the files
/// it reads).
fn finish(
    format: SceneFormat,
    path: &Path,
    parsed: &mut Parsed,
    overrides: &Overrides,
) -> Result<()> {
    parsed.builder.record_file(path);
    if format != SceneFormat::Test {
        // The defaults' `size` line is no line of the file.
        parsed.size_line = None;
    }
    overrides.apply(parsed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_come_from_extensions_and_others_are_refused() {
        assert_eq!(
            SceneFormat::of(Path::new("a/b.test")).unwrap(),
            SceneFormat::Test
        );
        assert_eq!(
            SceneFormat::of(Path::new("B.OBJ")).unwrap(),
            SceneFormat::Mesh
        );
        assert_eq!(
            SceneFormat::of(Path::new("x.ply")).unwrap(),
            SceneFormat::Mesh
        );
        assert_eq!(
            SceneFormat::of(Path::new("s/kitchen.PBRT")).unwrap(),
            SceneFormat::Pbrt
        );
        for gltf in ["a.gltf", "b.GLB"] {
            assert_eq!(SceneFormat::of(Path::new(gltf)).unwrap(), SceneFormat::Gltf);
        }
        for bad in ["scene.usd", "scene.txt", "scene"] {
            let e = SceneFormat::of(Path::new(bad)).unwrap_err().to_string();
            assert!(e.contains(bad) && e.contains(".test"), "{e}");
        }
    }

    #[test]
    fn text_with_the_same_overrides_rebuilds_the_same_scene() {
        let dir = std::env::temp_dir().join(format!("penumbra-scene-file-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let quad = dir.join("quad.obj");
        std::fs::write(&quad, "v -1 0 0\nv 1 0 0\nv 1 1 0\nv -1 1 0\nf 1 2 3 4\n").unwrap();
        let overrides = Overrides {
            size: Some((24, 12)),
            integrator: Some(crate::scene::IntegratorKind::Direct),
            max_depth: Some(2),
            ..Overrides::default()
        };
        let options = ParseOptions::default();
        let (parsed, text) = parse_with_text(&quad, options, &overrides).unwrap();
        assert_eq!(parsed.size_line, None, "the size is the flag's");
        let name = quad.display().to_string();
        let again = parse_text(&name, &text, options, &overrides).unwrap();
        let (a, b) = (parsed.build(&name).unwrap(), again.build(&name).unwrap());
        let (sa, sb) = (&a.scene.settings, &b.scene.settings);
        assert_eq!((sa.width, sa.height, sa.max_depth), (24, 12, 2));
        assert_eq!(
            (sa.width, sa.height, sa.max_depth),
            (sb.width, sb.height, sb.max_depth)
        );
        assert_eq!(sa.integrator, sb.integrator);
        assert_eq!(a.scene.bounds(), b.scene.bounds());
        // glTF choices are refused for a file with one scene and one camera.
        let gltf = Overrides {
            gltf: super::super::gltf::GltfOptions {
                scene: Some(1),
                camera: None,
            },
            ..Overrides::default()
        };
        let e = parse_with_text(&quad, options, &gltf)
            .unwrap_err()
            .to_string();
        assert!(e.contains("--gltf-scene") && e.contains("quad.obj"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
