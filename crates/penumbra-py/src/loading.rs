//! Loading scenes: a file of any format penumbra reads (with its `.test` text, for pickling)
//! or `.test` text, with the settings that replace the scene's own (`penumbra render`'s
//! `--size`, `--integrator`, `--maxdepth`, `--envmap`, `--camera`, `--gltf-scene`).

use crate::scene::{native, NativeScene};
use crate::to_py;
use penumbra::format::gltf::{CameraChoice, GltfOptions};
use penumbra::format::overrides::Overrides;
use penumbra::format::scene_file;
use penumbra::format::test_scene::{self, ParseOptions};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::PathBuf;

/// A glTF camera, by its index among those the scene places or by name.
#[derive(FromPyObject)]
pub(crate) enum CameraArg {
    /// An index, from 0.
    Index(i64),
    /// The camera's name or its node's.
    Name(String),
}

/// An index from 0 given as a Python int.
fn index(what: &str, i: i64) -> PyResult<usize> {
    usize::try_from(i)
        .map_err(|_| PyValueError::new_err(format!("{what}={i}: an index counts from 0")))
}

/// The glTF choices of the keyword arguments.
fn gltf_options(camera: Option<CameraArg>, gltf_scene: Option<i64>) -> PyResult<GltfOptions> {
    Ok(GltfOptions {
        scene: gltf_scene.map(|s| index("gltf_scene", s)).transpose()?,
        camera: match camera {
            None => None,
            Some(CameraArg::Index(i)) => Some(CameraChoice::Index(index("camera", i)?)),
            Some(CameraArg::Name(n)) => Some(CameraChoice::Name(n)),
        },
    })
}

/// The overrides of the keyword arguments, checked as the CLI checks its flags (Python ints
/// are taken as i64 so that any out-of-range value is a `ValueError` saying what to give).
pub(crate) fn overrides(
    size: Option<(i64, i64)>,
    integrator: Option<&str>,
    maxdepth: Option<i64>,
    envmap: Option<PathBuf>,
    gltf: GltfOptions,
) -> PyResult<Overrides> {
    let value_error = |e: String| PyValueError::new_err(e);
    let size = match size {
        None => None,
        Some((w, h)) => match (u32::try_from(w), u32::try_from(h)) {
            (Ok(w), Ok(h)) if w > 0 && h > 0 => Some((w, h)),
            _ => {
                return Err(value_error(format!(
                    "size=({w}, {h}): give (width, height), each from 1 to {}",
                    u32::MAX
                )))
            }
        },
    };
    Ok(Overrides {
        size,
        integrator: integrator
            .map(Overrides::parse_integrator)
            .transpose()
            .map_err(value_error)?,
        max_depth: maxdepth
            .map(Overrides::check_max_depth)
            .transpose()
            .map_err(value_error)?,
        envmap,
        gltf,
    })
}

/// The native scene of a loaded file or text named `name`.
fn native_loaded(name: &str, loaded: test_scene::LoadedScene) -> NativeScene {
    NativeScene {
        size_at: loaded.size_line.map(|line| (name.to_string(), line)),
        ..native(loaded.scene)
    }
}

/// Reads and builds a `.test` file, a glTF file, a pbrt-v4 scene, or a bare `.obj` / `.ply`
/// mesh as the CLI frames it, with the overrides put in; also returns `.test` text that [`load_text`] builds
/// the same scene from with the same `size`, `integrator`, `maxdepth` and `envmap` (the glTF
/// choices are written into it), and the warnings as strings. Mesh files are resolved
/// relative to the file.
#[pyfunction]
#[pyo3(signature = (path, strict=false, size=None, integrator=None, maxdepth=None, envmap=None,
                    camera=None, gltf_scene=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn load_file(
    py: Python<'_>,
    path: PathBuf,
    strict: bool,
    size: Option<(i64, i64)>,
    integrator: Option<&str>,
    maxdepth: Option<i64>,
    envmap: Option<PathBuf>,
    camera: Option<CameraArg>,
    gltf_scene: Option<i64>,
) -> PyResult<(NativeScene, String, Vec<String>)> {
    let gltf = gltf_options(camera, gltf_scene)?;
    let overrides = overrides(size, integrator, maxdepth, envmap, gltf)?;
    let name = path.display().to_string();
    let (loaded, text) = py
        .detach(|| {
            let (parsed, text) =
                scene_file::parse_with_text(&path, ParseOptions { strict }, &overrides)?;
            Ok::<_, penumbra::Error>((parsed.build(&name)?, text))
        })
        .map_err(to_py)?;
    let warnings = loaded.warnings.iter().map(|w| w.to_string()).collect();
    Ok((native_loaded(&name, loaded), text, warnings))
}

/// Builds `.test` scene text with the overrides put in; `name` labels messages and is the
/// path that relative mesh files are resolved against.
#[pyfunction]
#[pyo3(signature = (name, text, strict=false, size=None, integrator=None, maxdepth=None,
                    envmap=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn load_text(
    py: Python<'_>,
    name: &str,
    text: &str,
    strict: bool,
    size: Option<(i64, i64)>,
    integrator: Option<&str>,
    maxdepth: Option<i64>,
    envmap: Option<PathBuf>,
) -> PyResult<(NativeScene, Vec<String>)> {
    let overrides = overrides(size, integrator, maxdepth, envmap, GltfOptions::default())?;
    let loaded = py
        .detach(|| {
            scene_file::parse_text(name, text, ParseOptions { strict }, &overrides)?.build(name)
        })
        .map_err(to_py)?;
    let warnings = loaded.warnings.iter().map(|w| w.to_string()).collect();
    Ok((native_loaded(name, loaded), warnings))
}
