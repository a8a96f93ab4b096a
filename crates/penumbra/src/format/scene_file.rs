//! Any scene file penumbra reads, chosen by its extension: `.test` (the course's format with
//! its extensions), glTF 2.0 (`.gltf`, `.glb`: [`super::gltf`]), pbrt-v4 (`.pbrt`:
//! [`super::pbrt`]) or a bare `.obj` / `.ply` mesh ([`super::bare_mesh`]). The command line
//! and the Python package load scenes through here, so every format takes the same
//! [`Overrides`].

use super::overrides::Overrides;
use super::test_scene::{self, LoadedScene, ParseOptions};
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
    let format = SceneFormat::of(path)?;
    if format != SceneFormat::Gltf && overrides.gltf != Default::default() {
        return Err(Error::Unsupported(format!(
            "{}: --camera and --gltf-scene choose among a glTF file's cameras and scenes; \
             this file has one of each",
            path.display()
        )));
    }
    let mut parsed = match format {
        SceneFormat::Test => return test_scene::load_overridden(path, options, overrides, adjust),
        SceneFormat::Gltf => super::gltf::parse_file(path, &overrides.gltf)?,
        SceneFormat::Mesh => super::bare_mesh::parse_file(path, options)?,
        SceneFormat::Pbrt => super::pbrt::parse_file(path)?,
    };
    overrides.apply(&mut parsed.builder)?;
    adjust(&mut parsed.builder.settings);
    // The defaults' `size` line is no line of the file.
    parsed.size_line = None;
    parsed.build(&path.display().to_string())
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
}
