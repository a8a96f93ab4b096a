//! Loading scenes: a file of any format penumbra reads (with its `.test` text, for pickling)
//! or `.test` text.

use crate::scene::{native, NativeScene};
use crate::to_py;
use penumbra::format::test_scene::{self, ParseOptions};
use pyo3::prelude::*;
use std::path::PathBuf;

/// The native scene of a loaded file or text named `name`.
fn native_loaded(name: &str, loaded: test_scene::LoadedScene) -> NativeScene {
    NativeScene {
        size_at: loaded.size_line.map(|line| (name.to_string(), line)),
        ..native(loaded.scene)
    }
}

/// Reads and builds a `.test` file, a glTF file, a pbrt-v4 scene, or a bare `.obj` / `.ply`
/// mesh as the CLI
/// frames it; also
/// returns its `.test` text (for pickling and hashing) and the warnings as strings. Mesh
/// files are resolved relative to the file.
#[pyfunction]
#[pyo3(signature = (path, strict=false))]
pub(crate) fn load_file(
    py: Python<'_>,
    path: PathBuf,
    strict: bool,
) -> PyResult<(NativeScene, String, Vec<String>)> {
    let options = ParseOptions { strict };
    let name = path.display().to_string();
    use penumbra::format::scene_file::SceneFormat;
    let format = SceneFormat::of(&path).map_err(to_py)?;
    if format != SceneFormat::Test {
        // A bare mesh, a glTF or a pbrt file: its scene as `.test` text too, so that it pickles like
        // any other.
        let (loaded, text) = py
            .detach(|| {
                let (parsed, text) = match format {
                    SceneFormat::Gltf => penumbra::format::gltf::parse_with_text(
                        &path,
                        &penumbra::format::gltf::GltfOptions::default(),
                    )?,
                    SceneFormat::Pbrt => penumbra::format::pbrt::parse_with_text(&path)?,
                    _ => penumbra::format::bare_mesh::parse_with_text(&path, options)?,
                };
                let mut loaded = parsed.build(&name)?;
                loaded.size_line = None;
                Ok::<_, penumbra::Error>((loaded, text))
            })
            .map_err(to_py)?;
        let warnings = loaded.warnings.iter().map(|w| w.to_string()).collect();
        return Ok((native_loaded(&name, loaded), text, warnings));
    }
    let bytes = std::fs::read(&path).map_err(|source| {
        to_py(penumbra::Error::Read {
            path: name.clone(),
            source,
        })
    })?;
    // The library's decoding: other bytes in comments become U+FFFD, and one in a command is
    // an error naming its line and column.
    let text = test_scene::decode(&name, &bytes)
        .map_err(to_py)?
        .into_owned();
    let loaded = py
        .detach(|| test_scene::load_str(&name, &text, options))
        .map_err(to_py)?;
    let warnings = loaded.warnings.iter().map(|w| w.to_string()).collect();
    Ok((native_loaded(&name, loaded), text, warnings))
}

/// Builds `.test` scene text; `name` labels messages and is the path that relative mesh files
/// are resolved against.
#[pyfunction]
#[pyo3(signature = (name, text, strict=false))]
pub(crate) fn load_text(
    py: Python<'_>,
    name: &str,
    text: &str,
    strict: bool,
) -> PyResult<(NativeScene, Vec<String>)> {
    let loaded = py
        .detach(|| test_scene::load_str(name, text, ParseOptions { strict }))
        .map_err(to_py)?;
    let warnings = loaded.warnings.iter().map(|w| w.to_string()).collect();
    Ok((native_loaded(name, loaded), warnings))
}
