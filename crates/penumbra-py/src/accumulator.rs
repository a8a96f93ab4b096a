//! `penumbra.Accumulator`: the client side of a distributed render, adding the tasks' pass
//! sums per pixel in canonical order and, with adaptive sampling, taking the library's
//! decisions between rounds of passes from those sums, as the local render does.

use crate::aovs::{self, parse_aovs};
use crate::{arrays, image_to_array};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray2, PyArray3, PyUntypedArrayMethods};
use penumbra::render::{Accumulator as Acc, Adaptive, Tile, TileSums, PASS_SAMPLES};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Per-pixel f64 sums of whole passes, added exactly as the local renderer adds them.
#[pyclass(module = "penumbra._penumbra")]
pub(crate) struct Accumulator {
    acc: Acc,
}

#[pymethods]
impl Accumulator {
    /// Accumulator(width, height, aovs=None, noise_target=None, min_spp=None): an empty
    /// buffer, with sums for the AOVs named and, with `noise_target`, adaptive sampling's
    /// sums of squared pass sums, counts and active pixels (`min_spp` as `render` takes it, default 32).
    #[new]
    #[pyo3(signature = (width, height, aovs=None, noise_target=None, min_spp=None))]
    fn new(
        width: u32,
        height: u32,
        aovs: Option<Vec<String>>,
        noise_target: Option<f64>,
        min_spp: Option<u32>,
    ) -> PyResult<Self> {
        if width == 0 || height == 0 {
            return Err(PyValueError::new_err("width and height must be positive"));
        }
        let set = parse_aovs(aovs.as_deref())?.unwrap_or_default();
        let adaptive = match noise_target {
            // No render's spp here to cap min_spp: any count is allowed.
            Some(e) => Some(Adaptive::new(e, min_spp, u32::MAX).map_err(|e| {
                PyValueError::new_err(e.replace("the noise target", "noise_target"))
            })?),
            None if min_spp.is_some() => {
                return Err(PyValueError::new_err("min_spp needs noise_target"))
            }
            None => None,
        };
        Ok(Accumulator {
            acc: Acc::with_options(width, height, set, adaptive),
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

    /// Samples per pixel accumulated: the passes ended (`end_pass`), or set after adding
    /// them; with adaptive sampling the most any pixel has taken.
    #[getter]
    fn get_samples(&self) -> u32 {
        self.acc.samples
    }

    #[setter]
    fn set_samples(&mut self, n: u32) {
        self.acc.samples = n;
    }

    /// Adaptive sampling: bool (height, width), the pixels that still take samples (a
    /// stopped one never starts again); `None` without adaptive sampling.
    #[getter]
    fn active<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<bool>>> {
        let a = self.acc.adaptive.as_ref()?;
        let shape = (self.acc.height as usize, self.acc.width as usize);
        Some(
            Array2::from_shape_vec(shape, a.active.clone())
                .expect("sized")
                .into_pyarray(py),
        )
    }

    /// end_pass(sample_start, sample_end): ends the canonical pass [sample_start,
    /// sample_end), every tile of which was added: the pixels active during it (all without
    /// adaptive sampling) count its samples.
    fn end_pass(&mut self, sample_start: u32, sample_end: u32) -> PyResult<()> {
        if sample_start != self.acc.samples
            || sample_end <= sample_start
            || sample_end - sample_start > PASS_SAMPLES
        {
            return Err(PyValueError::new_err(format!(
                "[{sample_start}, {sample_end}) is not the next canonical pass: {} samples \
                 are done, a pass has at most {PASS_SAMPLES}",
                self.acc.samples
            )));
        }
        let mask = self.acc.adaptive.as_ref().map(|a| a.active.clone());
        self.acc
            .end_pass(&(sample_start..sample_end), mask.as_deref());
        Ok(())
    }

    /// decide(): takes adaptive sampling's decision where one is due (after an even number
    /// of passes ended), stopping the pixels whose window has converged, exactly as the local
    /// render decides; returns whether it decided (false without adaptive sampling).
    fn decide(&mut self) -> bool {
        self.acc.decide_if_due()
    }

    /// add(x0, y0, sums, aov_values=None, ids=None): adds one pass's sums of a tile, float64
    /// (rows, columns, 3), whose top-left pixel is (x0, y0), and, in an accumulator with AOVs,
    /// that pass's AOV sums (float64 (rows, columns, k), from `render_tile_sums(aovs=...)`)
    /// and, for the pass of sample 0, the ids (uint32 (rows, columns, 3)). Per pixel, passes
    /// must be added in canonical order. `pass_start`, the pass's first sample, says that the
    /// sums are one canonical pass's, whose squares adaptive sampling sums for its estimate:
    /// an accumulator with adaptive sampling needs it.
    #[pyo3(signature = (x0, y0, sums, aov_values=None, ids=None, pass_start=None))]
    #[allow(clippy::too_many_arguments)]
    fn add(
        &mut self,
        py: Python<'_>,
        x0: u32,
        y0: u32,
        sums: &Bound<'_, PyAny>,
        aov_values: Option<&Bound<'_, PyAny>>,
        ids: Option<&Bound<'_, PyAny>>,
        pass_start: Option<u32>,
    ) -> PyResult<()> {
        if self.acc.adaptive.is_some() && pass_start.is_none() {
            return Err(PyValueError::new_err(
                "this accumulator samples adaptively: pass pass_start (the pass's first sample)",
            ));
        }
        if pass_start.is_some_and(|s| !s.is_multiple_of(PASS_SAMPLES)) {
            return Err(PyValueError::new_err(format!(
                "pass_start must be the first sample of a canonical pass (a multiple of \
                 {PASS_SAMPLES})"
            )));
        }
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
        let sums = TileSums {
            tile: Tile {
                x0,
                y0,
                x1: x0 + tw,
                y1: y0 + th,
            },
            sums: flat,
            rays: 0,
            aov,
        };
        match pass_start {
            // One canonical pass's sums: adaptive sampling sums their squares too.
            Some(_) => self.acc.add_in_pass(&sums),
            None => self.acc.add(&sums),
        }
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
