//! Distributed rendering's unit of work: the per-pass sums of a tile and a run of canonical
//! passes, which `Accumulator` adds up on the client exactly as the local renderer does.

use crate::aovs::{self, parse_aovs};
use crate::scene::NativeScene;
use crate::to_py;
use numpy::ndarray::Array4;
use numpy::{IntoPyArray, PyReadonlyArray2, PyUntypedArrayMethods};
use penumbra::integrator::Integrator;
use penumbra::render::{self as prender, Tile, TileSums};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rayon::prelude::*;

/// The canonical passes of a render of `spp` samples per pixel, as (start, end) pairs: the
/// unit of summation that a distributed render must keep to be bit-identical.
#[pyfunction]
pub(crate) fn passes(spp: u32) -> PyResult<Vec<(u32, u32)>> {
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
/// reproduces the local render bit for bit. With `active` (bool (y1 - y0, x1 - x0)) only the
/// pixels it marks are sampled, as adaptive sampling samples those that have not stopped; the
/// others' sums stay 0. All but the scene are keyword-only: eight integers in a row are too
/// easy to pass in the wrong order.
#[pyfunction]
#[pyo3(signature = (scene, *, x0, y0, x1, y1, sample_start, sample_end, spp, seed=0, threads=None, aovs=None, active=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn render_tile_sums<'py>(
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
    active: Option<PyReadonlyArray2<'py, bool>>,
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
    let mask = active.map(|a| image_mask(&a, tile, w, h)).transpose()?;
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
                            mask.as_deref(),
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

/// The tile's mask `active` (rows, columns) as the renderer takes it: over the whole `w x h`
/// image, row-major, false outside the tile (whose pixels alone are rendered).
fn image_mask(
    active: &PyReadonlyArray2<'_, bool>,
    tile: Tile,
    w: u32,
    h: u32,
) -> PyResult<Vec<bool>> {
    let (tw, th) = ((tile.x1 - tile.x0) as usize, (tile.y1 - tile.y0) as usize);
    if active.shape() != [th, tw] {
        return Err(PyValueError::new_err(format!(
            "active must have shape ({th}, {tw}) (the tile's rows, columns), got {}",
            crate::arrays::shape_str(active.shape())
        )));
    }
    let mut mask = vec![false; w as usize * h as usize];
    for ((r, c), &on) in active.as_array().indexed_iter() {
        mask[(tile.y0 as usize + r) * w as usize + tile.x0 as usize + c] = on;
    }
    Ok(mask)
}
