//! `penumbra._penumbra`: the extension module under the Python package `penumbra`.
//!
//! Scenes (loaded or built), rendering (whole images with the GIL released and Ctrl-C
//! honoured; tiles times sample ranges for distributed rendering, with an accumulator that
//! adds them in the order of the local renderer), image output, denoising with Open Image
//! Denoise 2, and batch ray queries against
//! triangle meshes from numpy arrays. The Python layer (`python/penumbra/`) adds the
//! pickle-able scene wrapper, the builder's record of calls, the Dask driver and
//! `python -m penumbra`.

mod aovs;
mod appearance;
mod arrays;
mod denoise;
mod loading;
mod mesh;
mod scene;
mod settings;
mod view;

use numpy::ndarray::{Array3, Array4};
use numpy::{IntoPyArray, PyArray3, PyUntypedArrayMethods};
use penumbra::aov::AovSet;
use penumbra::film::{Image, OutputFile};
use penumbra::integrator::Integrator;
use penumbra::math::Vec3;
use penumbra::render::{self as prender, Accumulator as Acc, RenderOptions, Tile, TileSums};
use pyo3::create_exception;
use pyo3::exceptions::{
    PyFileNotFoundError, PyKeyboardInterrupt, PyOSError, PyRuntimeError, PyValueError,
};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use rayon::prelude::*;
use scene::NativeScene;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

create_exception!(
    penumbra,
    SceneError,
    PyValueError,
    "A scene file or builder call that cannot be read or built; the message names file, line and command."
);

/// Maps the library's errors to Python exceptions.
pub(crate) fn to_py(e: penumbra::Error) -> PyErr {
    use penumbra::Error as E;
    let msg = e.to_string();
    #[allow(unreachable_patterns)]
    match e {
        E::Read { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(msg)
        }
        // A texture file that cannot be decoded is a bad file, as Pillow's OSError says.
        E::Read { .. }
        | E::Write { .. }
        | E::Image { .. }
        | E::ImageRead { .. }
        | E::Texture { .. } => PyOSError::new_err(msg),
        E::Parse { .. } | E::Document { .. } | E::Build { .. } => SceneError::new_err(msg),
        // Too large for the memory limit: bad input, as the command line says.
        E::Unsupported(_) | E::ImageTooLarge(_) => PyValueError::new_err(msg),
        E::Cancelled => PyKeyboardInterrupt::new_err(msg),
        _ => PyRuntimeError::new_err(msg),
    }
}

pub(crate) fn image_to_array<'py>(py: Python<'py>, image: Image) -> Bound<'py, PyArray3<f32>> {
    let (w, h) = (image.width as usize, image.height as usize);
    let flat: Vec<f32> = image.pixels.iter().flat_map(|p| p.to_array()).collect();
    Array3::from_shape_vec((h, w, 3), flat)
        .expect("h * w * 3 values")
        .into_pyarray(py)
}

/// Runs `work` on another thread with the GIL released, checking for signals (Ctrl-C) every
/// 50 ms; on one, sets `cancel`, waits for `work` to stop and returns the signal's exception.
fn run_interruptible<T: Send>(
    py: Python<'_>,
    cancel: &AtomicBool,
    work: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    std::thread::scope(|s| {
        let (tx, rx) = mpsc::channel();
        let rx = std::sync::Mutex::new(rx);
        s.spawn(move || {
            let _ = tx.send(work());
        });
        loop {
            match py.detach(|| {
                rx.lock()
                    .expect("not poisoned")
                    .recv_timeout(Duration::from_millis(50))
            }) {
                Ok(r) => return Ok(r),
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    if let Err(e) = py.check_signals() {
                        cancel.store(true, Ordering::SeqCst);
                        let _ = py.detach(|| rx.lock().expect("not poisoned").recv());
                        return Err(e);
                    }
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(PyRuntimeError::new_err("the render thread panicked"));
                }
            }
        }
    })
}

/// The refusal of an image over `max_memory`, named as the scene's `size` command where the
/// scene came from a file, with how to allow it from Python.
fn image_too_large(scene: &NativeScene, over: prender::limits::OverLimit) -> PyErr {
    let place = scene
        .size_at
        .as_ref()
        .map(|(file, line)| format!("{file}:{line}: size: "))
        .unwrap_or_default();
    PyValueError::new_err(format!(
        "{place}{over}: pass max_memory={} << 30 to allow it (if the machine has that much \
         memory), or render a smaller size",
        over.whole_gib()
    ))
}

/// Refuses (`ValueError`, as `render` does) a scene whose image buffers would take more than
/// `max_memory` bytes (`None`: no limit): for renders that Python assembles itself, such as
/// `penumbra.distributed`'s.
#[pyfunction]
#[pyo3(signature = (scene, max_memory=Some(prender::limits::DEFAULT_MAX_MEMORY)))]
fn check_image_memory(scene: &NativeScene, max_memory: Option<u64>) -> PyResult<()> {
    let settings = &scene.scene.settings;
    prender::limits::check_image(
        settings.width,
        settings.height,
        false,
        max_memory.unwrap_or(u64::MAX),
    )
    .map_err(|over| image_too_large(scene, over))
}

/// A size as the command lines' `--max-memory` takes it (`512M`, `16G`, bytes): its bytes,
/// or `None` for `none`; `ValueError` for anything else.
#[pyfunction]
fn parse_size(text: &str) -> PyResult<Option<u64>> {
    match prender::limits::parse_size(text) {
        Ok(u64::MAX) => Ok(None),
        Ok(bytes) => Ok(Some(bytes)),
        Err(e) => Err(PyValueError::new_err(e)),
    }
}

/// Renders a native scene; returns float32 (height, width, 3) linear radiance, or with `aovs`
/// (names) a dict of the beauty and the AOVs (`aovs::to_dict`). An image whose buffers would
/// take more than `max_memory` bytes (`None`: no limit) is refused before anything is
/// allocated; unknown AOV names are refused before that.
#[pyfunction]
#[pyo3(signature = (
    scene, spp=None, seed=0, threads=None, progress=true,
    max_memory=Some(prender::limits::DEFAULT_MAX_MEMORY), aovs=None,
    noise_target=None, min_spp=None, max_spp=None
))]
#[allow(clippy::too_many_arguments)]
fn render<'py>(
    py: Python<'py>,
    scene: &NativeScene,
    spp: Option<u32>,
    seed: u64,
    threads: Option<usize>,
    progress: bool,
    max_memory: Option<u64>,
    aovs: Option<Vec<String>>,
    noise_target: Option<f64>,
    min_spp: Option<u32>,
    max_spp: Option<u32>,
) -> PyResult<Bound<'py, PyAny>> {
    let aov_set = parse_aovs(aovs.as_deref())?;
    if spp == Some(0) || max_spp == Some(0) {
        return Err(PyValueError::new_err("spp must be at least 1"));
    }
    if spp.is_some() && max_spp.is_some() {
        return Err(PyValueError::new_err(
            "spp and max_spp are one setting: pass max_spp alone with noise_target",
        ));
    }
    let spp = max_spp.or(spp);
    let adaptive = match noise_target {
        Some(e) => {
            let max = spp.unwrap_or(scene.scene.settings.spp).max(1);
            let a = prender::Adaptive::new(e, min_spp, max).map_err(|e| {
                PyValueError::new_err(e.replace("the noise target", "noise_target"))
            })?;
            Some(a)
        }
        None if min_spp.is_some() || max_spp.is_some() => {
            return Err(PyValueError::new_err(
                "min_spp and max_spp need noise_target (adaptive sampling)",
            ))
        }
        None => None,
    };
    if threads == Some(0) {
        return Err(PyValueError::new_err("threads must be at least 1"));
    }
    let options = RenderOptions {
        threads,
        spp,
        seed,
        max_memory: max_memory.unwrap_or(u64::MAX),
        aovs: aov_set.unwrap_or_default(),
        adaptive,
        ..Default::default()
    };
    let native = scene;
    let scene = native.scene.clone();
    let cancel = AtomicBool::new(false);
    let bar = if progress {
        indicatif::ProgressBar::with_draw_target(Some(0), indicatif::ProgressDrawTarget::stderr())
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {wide_bar} {percent:>3}% ETA {eta}",
        )
        .expect("a valid template"),
    );
    let result = run_interruptible(py, &cancel, || {
        let tick = |done: usize, total: usize| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        };
        prender::render_aovs(&scene, &options, &tick, Some(&cancel))
    });
    bar.finish_and_clear();
    let (image, _stats) = result?.map_err(|e| match e {
        penumbra::Error::ImageTooLarge(over) => image_too_large(native, over),
        e => to_py(e),
    })?;
    match aov_set {
        Some(_) => Ok(aovs::to_dict(py, image)?.into_any()),
        None => Ok(image_to_array(py, image.beauty).into_any()),
    }
}

/// The canonical passes of a render of `spp` samples per pixel, as (start, end) pairs: the
/// unit of summation that a distributed render must keep to be bit-identical.
#[pyfunction]
fn passes(spp: u32) -> PyResult<Vec<(u32, u32)>> {
    if spp == 0 {
        return Err(PyValueError::new_err("spp must be at least 1"));
    }
    Ok(prender::passes(spp)
        .into_iter()
        .map(|r| (r.start, r.end))
        .collect())
}

/// Per-pass sums of samples [sample_start, sample_end) (of `spp`) of the pixels of the tile
/// [x0, x1) x [y0, y1): float64 (passes, y1 - y0, x1 - x0, 3), and the rays traced. The range
/// must consist of whole canonical passes (`passes(spp)`), so that adding the passes in order
/// reproduces the local render bit for bit. All but the scene are keyword-only: eight integers
/// in a row are too easy to pass in the wrong order.
#[pyfunction]
#[pyo3(signature = (scene, *, x0, y0, x1, y1, sample_start, sample_end, spp, seed=0, threads=None, aovs=None))]
#[allow(clippy::too_many_arguments)]
fn render_tile_sums<'py>(
    py: Python<'py>,
    scene: &NativeScene,
    x0: u32,
    y0: u32,
    x1: u32,
    y1: u32,
    sample_start: u32,
    sample_end: u32,
    spp: u32,
    seed: u64,
    threads: Option<usize>,
    aovs: Option<Vec<String>>,
) -> PyResult<Bound<'py, PyTuple>> {
    let aov_set = parse_aovs(aovs.as_deref())?;
    let s = scene.scene.clone();
    let (w, h) = (s.settings.width, s.settings.height);
    if !(x0 < x1 && x1 <= w && y0 < y1 && y1 <= h) {
        return Err(PyValueError::new_err(format!(
            "tile [{x0}, {x1}) x [{y0}, {y1}) is empty or outside the {w}x{h} image"
        )));
    }
    if spp == 0 {
        return Err(PyValueError::new_err("spp must be at least 1"));
    }
    let all = prender::passes(spp);
    let first = all.iter().position(|p| p.start == sample_start);
    let last = all.iter().position(|p| p.end == sample_end);
    let (first, last) = match (first, last) {
        (Some(a), Some(b)) if a <= b => (a, b),
        _ => {
            let n = prender::PASS_SAMPLES;
            let msg = format!(
                "samples [{sample_start}, {sample_end}) are not whole canonical passes of \
                 {spp} spp (passes of {n} samples)"
            );
            return Err(PyValueError::new_err(msg));
        }
    };
    let chosen: Vec<_> = all[first..=last].to_vec();
    if threads == Some(0) {
        return Err(PyValueError::new_err("threads must be at least 1"));
    }
    let integrator = Integrator::for_scene(&s).map_err(to_py)?;
    let tile = Tile { x0, y0, x1, y1 };
    let (tw, th) = ((x1 - x0) as usize, (y1 - y0) as usize);
    let sums = py
        .detach(|| {
            prender::with_threads(threads, || {
                // Parallel over 16-pixel sub-tiles and passes; a pixel's pass sum does not
                // depend on the rectangle it was rendered in.
                let subs: Vec<Tile> = prender::tiles(x1 - x0, y1 - y0, 16)
                    .into_iter()
                    .map(|t| Tile {
                        x0: t.x0 + x0,
                        y0: t.y0 + y0,
                        x1: t.x1 + x0,
                        y1: t.y1 + y0,
                    })
                    .collect();
                let work: Vec<(usize, Tile)> = (0..chosen.len())
                    .flat_map(|p| subs.iter().map(move |t| (p, *t)))
                    .collect();
                let parts: Vec<(usize, TileSums)> = work
                    .par_iter()
                    .map(|&(p, t)| {
                        let samples = chosen[p].clone();
                        let sums = prender::render_tile(
                            &s,
                            &integrator,
                            t,
                            samples,
                            spp,
                            seed,
                            aov_set.unwrap_or_default(),
                            None,
                        );
                        (p, sums)
                    })
                    .collect();
                let mut out = vec![0.0f64; chosen.len() * th * tw * 3];
                let mut aov_out = aov_set.map(|set| aovs::TaskSums::new(set, chosen.len(), tw, th));
                let mut rays = 0;
                for (p, part) in &parts {
                    rays += part.rays;
                    let ptw = (part.tile.x1 - part.tile.x0) as usize;
                    let x = (part.tile.x0 - tile.x0) as usize;
                    for (row, chunk) in part.sums.chunks(ptw).enumerate() {
                        let y = (part.tile.y0 - tile.y0) as usize + row;
                        let start = ((p * th + y) * tw + x) * 3;
                        for (k, v) in chunk.iter().enumerate() {
                            out[start + 3 * k..start + 3 * k + 3].copy_from_slice(v);
                        }
                    }
                    if let (Some(a), Some(sums)) = (&mut aov_out, &part.aov) {
                        let y = (part.tile.y0 - tile.y0) as usize;
                        a.place(*p, (x, y), ptw, sums, chosen[*p].start == 0);
                    }
                }
                (out, rays, aov_out)
            })
        })
        .map_err(to_py)?;
    let (sums, rays, aov_out) = sums;
    let arr = Array4::from_shape_vec((chosen.len(), th, tw, 3), sums).expect("sized above");
    match aov_out {
        None => PyTuple::new(
            py,
            [
                arr.into_pyarray(py).into_any(),
                rays.into_pyobject(py)?.into_any(),
            ],
        ),
        Some(a) => PyTuple::new(
            py,
            [
                arr.into_pyarray(py).into_any(),
                rays.into_pyobject(py)?.into_any(),
                a.into_py(py)?.into_any(),
            ],
        ),
    }
}

/// AOV names from Python as a set; unknown ones refused with `ValueError`.
fn parse_aovs(names: Option<&[String]>) -> PyResult<Option<AovSet>> {
    names
        .map(|n| AovSet::from_names(n.iter().map(String::as_str)))
        .transpose()
        .map_err(PyValueError::new_err)
}

/// Per-pixel f64 sums of whole passes, added exactly as the local renderer adds them.
#[pyclass(module = "penumbra._penumbra")]
struct Accumulator {
    acc: Acc,
}

#[pymethods]
impl Accumulator {
    /// Accumulator(width, height, aovs=None): an empty buffer, with sums for the AOVs named.
    #[new]
    #[pyo3(signature = (width, height, aovs=None))]
    fn new(width: u32, height: u32, aovs: Option<Vec<String>>) -> PyResult<Self> {
        if width == 0 || height == 0 {
            return Err(PyValueError::new_err("width and height must be positive"));
        }
        let set = parse_aovs(aovs.as_deref())?.unwrap_or_default();
        Ok(Accumulator {
            acc: Acc::with_aovs(width, height, set),
        })
    }

    /// Image width.
    #[getter]
    fn width(&self) -> u32 {
        self.acc.width
    }

    /// Image height.
    #[getter]
    fn height(&self) -> u32 {
        self.acc.height
    }

    /// Samples per pixel accumulated (set it after adding the passes).
    #[getter]
    fn get_samples(&self) -> u32 {
        self.acc.samples
    }

    #[setter]
    fn set_samples(&mut self, n: u32) {
        self.acc.samples = n;
    }

    /// add(x0, y0, sums, aov_values=None, ids=None): adds one pass's sums of a tile, float64
    /// (rows, columns, 3), whose top-left pixel is (x0, y0), and, in an accumulator with AOVs,
    /// that pass's AOV sums (float64 (rows, columns, k), from `render_tile_sums(aovs=...)`)
    /// and, for the pass of sample 0, the ids (uint32 (rows, columns, 3)). Per pixel, passes
    /// must be added in canonical order.
    #[pyo3(signature = (x0, y0, sums, aov_values=None, ids=None))]
    fn add(
        &mut self,
        py: Python<'_>,
        x0: u32,
        y0: u32,
        sums: &Bound<'_, PyAny>,
        aov_values: Option<&Bound<'_, PyAny>>,
        ids: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let sums = match arrays::float_array(py, "sums", sums)? {
            arrays::FloatArray::F64(a) => a,
            arrays::FloatArray::F32(_) => {
                return Err(pyo3::exceptions::PyTypeError::new_err(
                    "sums must be float64, got float32",
                ))
            }
        };
        let shape = sums.shape();
        if shape.len() != 3 || shape[2] != 3 {
            return Err(PyValueError::new_err(format!(
                "sums must have shape (rows, columns, 3), got {}",
                arrays::shape_str(shape)
            )));
        }
        let (th, tw) = (shape[0] as u32, shape[1] as u32);
        if x0 as u64 + tw as u64 > self.acc.width as u64
            || y0 as u64 + th as u64 > self.acc.height as u64
        {
            return Err(PyValueError::new_err(format!(
                "a {tw}x{th} tile at ({x0}, {y0}) does not fit the {}x{} image",
                self.acc.width, self.acc.height
            )));
        }
        let view = sums
            .as_array()
            .into_dimensionality::<numpy::Ix3>()
            .expect("3-D");
        let mut flat = Vec::with_capacity((th * tw) as usize);
        for row in view.outer_iter() {
            for px in row.outer_iter() {
                flat.push([px[0], px[1], px[2]]);
            }
        }
        let aov = aovs::tile_sums(self.acc.aovs(), (tw, th), aov_values, ids)?;
        self.acc.add(&TileSums {
            tile: Tile {
                x0,
                y0,
                x1: x0 + tw,
                y1: y0 + th,
            },
            sums: flat,
            rays: 0,
            aov,
        });
        Ok(())
    }

    /// The beauty and the AOVs so far, as `render(aovs=...)` returns them.
    fn aovs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        aovs::to_dict(py, self.acc.aov_image())
    }

    /// The mean radiance so far: float32 (height, width, 3), as the local render returns it.
    fn image<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f32>> {
        image_to_array(py, self.acc.image())
    }

    /// The raw sums: float64 (height, width, 3).
    fn sums<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        let flat: Vec<f64> = self.acc.sums.iter().flatten().copied().collect();
        Array3::from_shape_vec((self.acc.height as usize, self.acc.width as usize, 3), flat)
            .expect("sized")
            .into_pyarray(py)
    }
}

/// Writes float (height, width, 3) linear radiance as 8-bit PNG, encoded as c^(1/gamma),
/// clamped, rounded (as the CLI does); atomically (temporary file, flush, rename).
#[pyfunction]
#[pyo3(signature = (image, path, gamma=1.0))]
fn save_png(py: Python<'_>, image: &Bound<'_, PyAny>, path: PathBuf, gamma: f32) -> PyResult<()> {
    if !(gamma > 0.0 && gamma.is_finite()) {
        return Err(PyValueError::new_err("gamma must be a positive number"));
    }
    let img = array_to_image(py, image)?;
    py.detach(|| OutputFile::create(&path)?.write_png(&img, gamma))
        .map_err(to_py)
}

/// Writes float (height, width, 3) linear radiance as OpenEXR: 32-bit float B, G, R
/// scanlines, uncompressed, values as they are (as the CLI does); atomically.
#[pyfunction]
fn save_exr(py: Python<'_>, image: &Bound<'_, PyAny>, path: PathBuf) -> PyResult<()> {
    let img = array_to_image(py, image)?;
    py.detach(|| OutputFile::create(&path)?.write_exr(&img))
        .map_err(to_py)
}

/// A float (height, width, 3) array (float32, or float64 rounded to float32) as an image.
fn array_to_image(py: Python<'_>, image: &Bound<'_, PyAny>) -> PyResult<Image> {
    let (h, w, rgb) = array_to_rgb(py, "image", image)?;
    Ok(Image {
        width: w as u32,
        height: h as u32,
        pixels: rgb
            .chunks_exact(3)
            .map(|c| Vec3::new(c[0], c[1], c[2]))
            .collect(),
    })
}

/// A float (height, width, 3) array as `(height, width, values)`, three values per pixel,
/// rows from the top; `name` names it in errors.
pub(crate) fn array_to_rgb(
    py: Python<'_>,
    name: &str,
    image: &Bound<'_, PyAny>,
) -> PyResult<(usize, usize, Vec<f32>)> {
    let arr = arrays::float_array(py, name, image)?;
    let shape = arr.shape().to_vec();
    if shape.len() != 3 || shape[2] != 3 || shape[0] == 0 || shape[1] == 0 {
        return Err(PyValueError::new_err(format!(
            "{name} must have shape (height, width, 3), got {shape:?}"
        )));
    }
    let (h, w) = (shape[0], shape[1]);
    let mut values = Vec::with_capacity(h * w * 3);
    let view = arr.view3();
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                values.push(view.get(y, x, c));
            }
        }
    }
    Ok((h, w, values))
}

#[pymodule]
fn _penumbra(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("PASS_SAMPLES", prender::PASS_SAMPLES)?;
    m.add("DEFAULT_MAX_MEMORY", prender::limits::DEFAULT_MAX_MEMORY)?;
    m.add("SceneError", m.py().get_type::<SceneError>())?;
    m.add_function(wrap_pyfunction!(render, m)?)?;
    m.add_function(wrap_pyfunction!(check_image_memory, m)?)?;
    m.add_function(wrap_pyfunction!(parse_size, m)?)?;
    m.add_function(wrap_pyfunction!(passes, m)?)?;
    m.add_function(wrap_pyfunction!(render_tile_sums, m)?)?;
    m.add_function(wrap_pyfunction!(save_png, m)?)?;
    m.add_function(wrap_pyfunction!(save_exr, m)?)?;
    m.add_function(wrap_pyfunction!(denoise::denoise, m)?)?;
    m.add_class::<Accumulator>()?;
    scene::register(m)?;
    mesh::register(m)?;
    view::register(m)?;
    Ok(())
}
