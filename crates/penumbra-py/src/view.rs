//! `penumbra.view(scene)`: the interactive viewer of `penumbra view` (the `penumbra-view`
//! crate) serving a scene from Python, in background threads, until closed.
//!
//! The viewer moves its scene's camera (`Scene::set_view`), so it renders a scene of its own,
//! rebuilt from the Python scene's recipe rather than the shared, immutable one: a file
//! loaded with `penumbra.load` is read again (and watched: saving it or a file it reads
//! reloads the page's scene), `.test` text is parsed again, and a builder's recorded calls
//! are replayed by the Python layer into a fresh `NativeBuilder` that this takes.

use crate::builder::NativeBuilder;
use crate::loading::overrides;
use crate::to_py;
use penumbra::format::gltf::GltfOptions;
use penumbra::format::scene_file::{self, SceneFormat};
use penumbra::format::test_scene::ParseOptions;
use penumbra::render::RenderOptions;
use penumbra::scene::Scene;
use penumbra_view::watch::Reload;
use penumbra_view::{ViewDevice, Viewer, ViewerOptions};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use std::net::IpAddr;
use std::path::PathBuf;

/// What the page says where nothing is watched: a scene built in Python.
const UNWATCHED: &str = "a scene built in Python has no file to watch: edits are not reloaded";

/// A running viewer (wrapped by `penumbra.Viewer`); closing it, or dropping it, stops it.
#[pyclass(module = "penumbra._penumbra")]
pub struct NativeViewer {
    viewer: Option<Viewer>,
    url: String,
    watching: bool,
}

#[pymethods]
impl NativeViewer {
    /// The page's URL, token included.
    #[getter]
    fn url(&self) -> String {
        self.url.clone()
    }

    /// Whether the scene's files are watched (a scene loaded from a file).
    #[getter]
    fn watching(&self) -> bool {
        self.watching
    }

    /// Whether the viewer still serves.
    #[getter]
    fn serving(&self) -> bool {
        self.viewer.is_some()
    }

    /// Stops rendering and serving (pages are sent a close); closing twice does nothing.
    fn close(&mut self, py: Python<'_>) {
        if let Some(v) = self.viewer.take() {
            py.detach(|| v.stop());
        }
    }
}

/// How the viewer serves, from the keyword arguments.
fn viewer_options(
    host: &str,
    port: u16,
    threads: Option<usize>,
    spp: Option<u32>,
    output: Option<PathBuf>,
    scene_path: Option<PathBuf>,
) -> PyResult<ViewerOptions> {
    let host: IpAddr = host
        .parse()
        .map_err(|_| PyValueError::new_err(format!("host={host:?}: give an IP address")))?;
    if threads == Some(0) || spp == Some(0) {
        return Err(PyValueError::new_err("threads and spp must be at least 1"));
    }
    Ok(ViewerOptions {
        host,
        port,
        scene_path,
        output,
        render: RenderOptions {
            threads,
            spp,
            ..Default::default()
        },
        previews: true,
        unwatched: Some(UNWATCHED.to_string()),
        embeddable: true,
        device: ViewDevice::Cpu,
    })
}

/// Serves `scene` on `device` (checked, and the GPU opened, before serving).
fn serve(
    py: Python<'_>,
    scene: Scene,
    mut options: ViewerOptions,
    reload: Option<Reload>,
    device: &str,
) -> PyResult<NativeViewer> {
    let device = crate::gpu::device_named(device)?;
    if let Some(job) = crate::gpu::place(py, &scene, device, &[])? {
        options.device = ViewDevice::Gpu(job.device().clone());
    }
    let watching = reload.is_some();
    let (host, port) = (options.host, options.port);
    let viewer = Viewer::start_watching(scene, options, reload)
        .map_err(|e| PyOSError::new_err(format!("cannot serve on {host}:{port}: {e}")))?;
    Ok(NativeViewer {
        url: viewer.url(),
        viewer: Some(viewer),
        watching,
    })
}

/// Serves a viewer of the scene file `path` as `load_file` read it (`text`: the recipe's
/// text it gave), with these settings replaced, and watched: saving it or a file it reads
/// reloads the scene. A `.test` file is read again; a file of another format is placed
/// again by `text` (which keeps the glTF camera and scene `load` chose).
#[pyfunction]
#[pyo3(signature = (path, text, strict=false, size=None, integrator=None, maxdepth=None,
                    envmap=None, host="127.0.0.1", port=0, threads=None, spp=None,
                    output=None, device="cpu"))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn view_file(
    py: Python<'_>,
    path: PathBuf,
    text: String,
    strict: bool,
    size: Option<(i64, i64)>,
    integrator: Option<&str>,
    maxdepth: Option<i64>,
    envmap: Option<PathBuf>,
    host: &str,
    port: u16,
    threads: Option<usize>,
    spp: Option<u32>,
    output: Option<PathBuf>,
    device: &str,
) -> PyResult<NativeViewer> {
    let overrides = overrides(size, integrator, maxdepth, envmap, GltfOptions::default())?;
    let options = viewer_options(host, port, threads, spp, output, Some(path.clone()))?;
    let options_strict = ParseOptions { strict };
    let is_test = matches!(SceneFormat::of(&path), Ok(SceneFormat::Test));
    let load = move || {
        if is_test {
            return scene_file::load(&path, options_strict, &overrides, |_| {});
        }
        let name = path.display().to_string();
        scene_file::parse_text(&name, &text, options_strict, &overrides)?.build(&name)
    };
    let loaded = py.detach(&load).map_err(to_py)?;
    let reload = Reload {
        files: loaded.files,
        load: Box::new(move || {
            load()
                .map(|l| (l.scene, l.files))
                .map_err(|e| e.to_string())
        }),
    };
    serve(py, loaded.scene, options, Some(reload), device)
}

/// Serves a viewer of `.test` text (`name` labels messages and is where relative paths
/// start), with these settings replaced; nothing is watched.
#[pyfunction]
#[pyo3(signature = (name, text, strict=false, size=None, integrator=None, maxdepth=None,
                    envmap=None, host="127.0.0.1", port=0, threads=None, spp=None, output=None,
                    device="cpu"))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn view_text(
    py: Python<'_>,
    name: &str,
    text: &str,
    strict: bool,
    size: Option<(i64, i64)>,
    integrator: Option<&str>,
    maxdepth: Option<i64>,
    envmap: Option<PathBuf>,
    host: &str,
    port: u16,
    threads: Option<usize>,
    spp: Option<u32>,
    output: Option<PathBuf>,
    device: &str,
) -> PyResult<NativeViewer> {
    let overrides = overrides(size, integrator, maxdepth, envmap, GltfOptions::default())?;
    let options = viewer_options(host, port, threads, spp, output, None)?;
    let loaded = py
        .detach(|| {
            scene_file::parse_text(name, text, ParseOptions { strict }, &overrides)?.build(name)
        })
        .map_err(to_py)?;
    serve(py, loaded.scene, options, None, device)
}

/// Serves a viewer of the scene `builder` builds (a fresh builder the Python layer replayed
/// a recipe into; it is used up); nothing is watched.
#[pyfunction]
#[pyo3(signature = (builder, host="127.0.0.1", port=0, threads=None, spp=None, output=None,
                    device="cpu"))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn view_builder(
    py: Python<'_>,
    builder: &mut NativeBuilder,
    host: &str,
    port: u16,
    threads: Option<usize>,
    spp: Option<u32>,
    output: Option<PathBuf>,
    device: &str,
) -> PyResult<NativeViewer> {
    let options = viewer_options(host, port, threads, spp, output, None)?;
    let scene = builder.build_scene(py)?;
    serve(py, scene, options, None, device)
}

/// Registers the viewer's class and functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NativeViewer>()?;
    m.add_function(wrap_pyfunction!(view_file, m)?)?;
    m.add_function(wrap_pyfunction!(view_text, m)?)?;
    m.add_function(wrap_pyfunction!(view_builder, m)?)?;
    Ok(())
}
