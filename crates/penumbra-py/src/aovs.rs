//! A render's AOVs as Python sees them: a dict of numpy arrays named as `--aov` names them,
//! `beauty` included; and their sums as distributed tasks return them and the accumulator
//! takes them.

use numpy::ndarray::{Array2, Array3, Array4};
use numpy::{IntoPyArray, PyReadonlyArray3, PyUntypedArrayMethods};
use penumbra::aov::{AovImage, AovSet, AovSums, PlaneData};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// `{"beauty": float32 (h, w, 3), "albedo": float32 (h, w, 3), "depth": float32 (h, w),
/// "object": uint32 (h, w), ...}`: three-channel AOVs as (h, w, 3), one-channel ones as
/// (h, w); ids and sample counts uint32, the rest float32.
pub fn to_dict<'py>(py: Python<'py>, image: AovImage) -> PyResult<Bound<'py, PyDict>> {
    let (w, h) = (image.beauty.width as usize, image.beauty.height as usize);
    let out = PyDict::new(py);
    for plane in image.planes {
        let k = plane.channels();
        let name = plane.aov.name();
        let array = match (plane.data, k) {
            (PlaneData::F32(d), 1) => Array2::from_shape_vec((h, w), d)
                .expect("h * w values")
                .into_pyarray(py)
                .into_any(),
            (PlaneData::F32(d), _) => Array3::from_shape_vec((h, w, k), d)
                .expect("h * w * k values")
                .into_pyarray(py)
                .into_any(),
            (PlaneData::U32(d), _) => Array2::from_shape_vec((h, w), d)
                .expect("h * w values")
                .into_pyarray(py)
                .into_any(),
        };
        out.set_item(name, array)?;
    }
    out.set_item("beauty", crate::image_to_array(py, image.beauty))?;
    Ok(out)
}

/// The AOV sums of one distributed task (a tile, a run of passes), as `render_tile_sums`
/// returns them: f64 (passes, rows, columns, k) and, where the run holds sample 0 and the set
/// has ids, uint32 (rows, columns, 3).
pub struct TaskSums {
    stride: usize,
    passes: usize,
    size: (usize, usize),
    values: Vec<f64>,
    ids: Option<Vec<u32>>,
}

impl TaskSums {
    /// Zero sums of `set` for `passes` passes of a `tw x th` tile.
    pub fn new(set: AovSet, passes: usize, tw: usize, th: usize) -> TaskSums {
        let stride = AovSums::values_per_pixel(set);
        TaskSums {
            stride,
            passes,
            size: (tw, th),
            values: vec![0.0; passes * th * tw * stride],
            ids: None,
        }
    }

    /// Puts the sums `sums` of pass `pass` of a sub-tile `width` wide at `(x, y)` in the task's
    /// tile; `first`: the pass holds sample 0, whose ids are kept.
    pub fn place(
        &mut self,
        pass: usize,
        (x, y): (usize, usize),
        width: usize,
        sums: &AovSums,
        first: bool,
    ) {
        let (tw, th) = self.size;
        let k = self.stride;
        // A set of counts alone (`samples`) has no values per pixel: nothing to place.
        for (row, chunk) in sums.values().chunks(width * k.max(1)).enumerate() {
            let start = ((pass * th + y + row) * tw + x) * k;
            self.values[start..start + chunk.len()].copy_from_slice(chunk);
        }
        if first && sums.set().has_ids() {
            let ids = self.ids.get_or_insert_with(|| vec![u32::MAX; th * tw * 3]);
            for (row, chunk) in sums.ids().chunks(width).enumerate() {
                let start = ((y + row) * tw + x) * 3;
                let flat: Vec<u32> = chunk.iter().flatten().copied().collect();
                ids[start..start + flat.len()].copy_from_slice(&flat);
            }
        }
    }

    /// `(values, ids or None)` for Python.
    pub fn into_py(self, py: Python<'_>) -> PyResult<Bound<'_, PyTuple>> {
        let (tw, th) = self.size;
        let values = Array4::from_shape_vec((self.passes, th, tw, self.stride), self.values)
            .expect("sized")
            .into_pyarray(py)
            .into_any();
        let ids = match self.ids {
            Some(ids) => Array3::from_shape_vec((th, tw, 3), ids)
                .expect("sized")
                .into_pyarray(py)
                .into_any(),
            None => py.None().into_bound(py),
        };
        PyTuple::new(py, [values, ids])
    }
}

/// The AOV sums of one pass of a `tw x th` tile for an accumulator of the AOVs `set`, from
/// `Accumulator.add`'s `aov_values` (float64 (rows, columns, k)) and `ids` (uint32 (rows,
/// columns, 3), given for the pass of sample 0 only).
pub fn tile_sums(
    set: AovSet,
    (tw, th): (u32, u32),
    values: Option<&Bound<'_, PyAny>>,
    ids: Option<&Bound<'_, PyAny>>,
) -> PyResult<Option<AovSums>> {
    let Some(values) = values else {
        if set.is_empty() && ids.is_none() {
            return Ok(None);
        }
        return Err(PyValueError::new_err(format!(
            "this accumulator sums the AOVs {}: pass their aov_values",
            set.names()
        )));
    };
    if set.is_empty() {
        return Err(PyValueError::new_err(
            "aov_values given to an accumulator without AOVs (Accumulator(w, h, aovs=[...]))",
        ));
    }
    let (tw, th) = (tw as usize, th as usize);
    let k = AovSums::values_per_pixel(set);
    let values: PyReadonlyArray3<f64> = values.extract().map_err(|_| {
        PyTypeError::new_err("aov_values must be a float64 numpy array (rows, columns, k)")
    })?;
    if values.shape() != [th, tw, k] {
        return Err(PyValueError::new_err(format!(
            "aov_values must have shape ({th}, {tw}, {k}) for the AOVs {}, got {:?}",
            set.names(),
            values.shape()
        )));
    }
    let values: Vec<f64> = values.as_array().iter().copied().collect();
    let (ids, first) = match ids.filter(|i| !i.is_none()) {
        None => (
            vec![[u32::MAX; 3]; if set.has_ids() { th * tw } else { 0 }],
            false,
        ),
        Some(ids) => {
            let ids: PyReadonlyArray3<u32> = ids.extract().map_err(|_| {
                PyTypeError::new_err("ids must be a uint32 numpy array (rows, columns, 3)")
            })?;
            if ids.shape() != [th, tw, 3] || !set.has_ids() {
                return Err(PyValueError::new_err(format!(
                    "ids must have shape ({th}, {tw}, 3) and the AOVs an id, got {:?} for {}",
                    ids.shape(),
                    set.names()
                )));
            }
            let flat: Vec<u32> = ids.as_array().iter().copied().collect();
            (
                flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
                true,
            )
        }
    };
    Ok(AovSums::from_parts(set, tw * th, values, ids, first))
}

/// AOV names from Python as a set; unknown ones refused with `ValueError`.
pub(crate) fn parse_aovs(names: Option<&[String]>) -> PyResult<Option<AovSet>> {
    names
        .map(|n| AovSet::from_names(n.iter().map(String::as_str)))
        .transpose()
        .map_err(PyValueError::new_err)
}

/// aov_list(names, denoise): the AOVs named, checked (`ValueError` for unknown or repeated
/// names) and in their canonical order, with albedo and normal added when `denoise` (the
/// features `render --denoise` needs, as it adds them).
#[pyfunction]
pub(crate) fn aov_list(names: Vec<String>, denoise: bool) -> PyResult<Vec<&'static str>> {
    let mut set = parse_aovs(Some(&names))?.unwrap_or_default();
    if denoise {
        set = penumbra::denoise::render::with_denoiser_features(set);
    }
    Ok(set.iter().map(|a| a.name()).collect())
}
