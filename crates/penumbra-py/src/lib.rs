//! `penumbra._penumbra`: the extension module under the Python package `penumbra`.
//!
//! Scenes (loaded or built), rendering (whole images with the GIL released and Ctrl-C
//! honoured; tiles times sample ranges for distributed rendering, with an accumulator that
//! adds them in the order of the local renderer and takes adaptive sampling's decisions),
//! image output (a render's AOVs as the command line writes them), denoising with Open Image
//! Denoise 2, and batch ray queries against triangle meshes from numpy arrays. The Python
//! layer (`python/penumbra/`) adds the pickle-able scene wrapper, the builder's record of
//! calls, the Dask driver and `python -m penumbra`.

mod accumulator;
mod aov_files;
mod aovs;
mod appearance;
mod arrays;
mod builder;
mod denoise;
mod gpu;
mod images;
mod loading;
mod mesh;
mod render;
mod scene;
mod settings;
mod tile_sums;
mod view;

pub(crate) use images::{array_to_rgb, image_to_array};
use penumbra::render as prender;
use pyo3::create_exception;
use pyo3::exceptions::{
    PyFileNotFoundError, PyKeyboardInterrupt, PyOSError, PyRuntimeError, PyValueError,
};
use pyo3::prelude::*;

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

#[pymodule]
fn _penumbra(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("PASS_SAMPLES", prender::PASS_SAMPLES)?;
    m.add("DEFAULT_MAX_MEMORY", prender::limits::DEFAULT_MAX_MEMORY)?;
    m.add(
        "ADAPTIVE_DECISION_PASSES",
        prender::adaptive::DECISION_PASSES,
    )?;
    m.add("SceneError", m.py().get_type::<SceneError>())?;
    m.add_function(wrap_pyfunction!(render::render, m)?)?;
    m.add_function(wrap_pyfunction!(render::check_image_memory, m)?)?;
    m.add_function(wrap_pyfunction!(render::parse_size, m)?)?;
    m.add_function(wrap_pyfunction!(render::adaptive_settings, m)?)?;
    m.add_function(wrap_pyfunction!(aovs::aov_list, m)?)?;
    m.add_function(wrap_pyfunction!(tile_sums::passes, m)?)?;
    m.add_function(wrap_pyfunction!(tile_sums::render_tile_sums, m)?)?;
    m.add_function(wrap_pyfunction!(images::save_png, m)?)?;
    m.add_function(wrap_pyfunction!(images::save_exr, m)?)?;
    m.add_function(wrap_pyfunction!(aov_files::save_aovs, m)?)?;
    m.add_function(wrap_pyfunction!(denoise::denoise, m)?)?;
    m.add_function(wrap_pyfunction!(denoise::load_denoiser, m)?)?;
    m.add_function(wrap_pyfunction!(denoise::denoise_render, m)?)?;
    m.add_class::<accumulator::Accumulator>()?;
    scene::register(m)?;
    mesh::register(m)?;
    view::register(m)?;
    Ok(())
}
