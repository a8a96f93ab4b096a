//! Reading numpy arrays without copying them: float32 or float64 of any layout (views with
//! strides), integer index arrays, and clear errors for the wrong shape or dtype.

use numpy::ndarray::{ArrayView1, ArrayView2, ArrayView3, Ix1, Ix2, Ix3};
use numpy::{
    PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArray,
    PyUntypedArrayMethods,
};
use penumbra::math::Vec3;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// A float array borrowed from numpy (float32 or float64).
pub enum FloatArray<'py> {
    F32(PyReadonlyArrayDyn<'py, f32>),
    F64(PyReadonlyArrayDyn<'py, f64>),
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into())
}

fn borrow_err(name: &str, e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{name}: cannot read the array: {e}"))
}

/// Arrays whose data is not aligned for their type (as can come out of a network buffer or a
/// pickle) are copied to aligned memory; others are returned as they are.
fn aligned<'py>(np: &Bound<'py, PyModule>, arr: Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    if arr
        .getattr("flags")?
        .getattr("aligned")?
        .extract::<bool>()?
    {
        Ok(arr)
    } else {
        np.call_method1("require", (arr, py_none(np.py()), "A"))
    }
}

fn py_none(py: Python<'_>) -> Bound<'_, PyAny> {
    py.None().into_bound(py)
}

/// `obj` as a float array: numpy arrays must be float32 or float64 (anything else is a
/// `TypeError`); other objects (lists, tuples) are converted to float64 first.
pub fn float_array<'py>(
    py: Python<'py>,
    name: &str,
    obj: &Bound<'py, PyAny>,
) -> PyResult<FloatArray<'py>> {
    let np = py.import("numpy")?;
    let arr = if obj.is_instance_of::<PyUntypedArray>() {
        obj.clone()
    } else {
        np.call_method1("asarray", (obj, "float64")).map_err(|_| {
            PyTypeError::new_err(format!(
                "{name} must be a float32 or float64 numpy array, got {}",
                type_name(obj)
            ))
        })?
    };
    let arr = aligned(&np, arr)?;
    let untyped = arr.cast::<PyUntypedArray>()?;
    let dtype = untyped.dtype();
    if dtype.is_equiv_to(&numpy::dtype::<f32>(py)) {
        let a = arr.cast::<PyArrayDyn<f32>>()?;
        Ok(FloatArray::F32(
            a.try_readonly().map_err(|e| borrow_err(name, e))?,
        ))
    } else if dtype.is_equiv_to(&numpy::dtype::<f64>(py)) {
        let a = arr.cast::<PyArrayDyn<f64>>()?;
        Ok(FloatArray::F64(
            a.try_readonly().map_err(|e| borrow_err(name, e))?,
        ))
    } else {
        Err(PyTypeError::new_err(format!(
            "{name} must be float32 or float64, got {}",
            dtype
        )))
    }
}

/// A 2-D float view.
pub enum View2<'a> {
    F32(ArrayView2<'a, f32>),
    F64(ArrayView2<'a, f64>),
}

impl View2<'_> {
    /// Row `i` as a vector (the array has 3 columns).
    #[inline]
    pub fn vec3(&self, i: usize) -> Vec3 {
        match self {
            View2::F32(a) => Vec3::new(a[[i, 0]], a[[i, 1]], a[[i, 2]]),
            View2::F64(a) => Vec3::new(a[[i, 0]] as f32, a[[i, 1]] as f32, a[[i, 2]] as f32),
        }
    }
}

/// A 3-D float view.
pub enum View3<'a> {
    F32(ArrayView3<'a, f32>),
    F64(ArrayView3<'a, f64>),
}

impl View3<'_> {
    /// Element (i, j, k) as f32.
    #[inline]
    pub fn get(&self, i: usize, j: usize, k: usize) -> f32 {
        match self {
            View3::F32(a) => a[[i, j, k]],
            View3::F64(a) => a[[i, j, k]] as f32,
        }
    }
}

/// A 1-D float view.
pub enum View1<'a> {
    F32(ArrayView1<'a, f32>),
    F64(ArrayView1<'a, f64>),
}

impl View1<'_> {
    /// Element `i` as f32.
    #[inline]
    pub fn get(&self, i: usize) -> f32 {
        match self {
            View1::F32(a) => a[i],
            View1::F64(a) => a[i] as f32,
        }
    }
}

impl<'py> FloatArray<'py> {
    /// The shape.
    pub fn shape(&self) -> &[usize] {
        match self {
            FloatArray::F32(a) => a.shape(),
            FloatArray::F64(a) => a.shape(),
        }
    }

    /// As (N, 3) rows; `ValueError` naming `name` for any other shape.
    pub fn rows3(&self, name: &str) -> PyResult<View2<'_>> {
        let s = self.shape();
        if s.len() != 2 || s[1] != 3 {
            return Err(PyValueError::new_err(format!(
                "{name} must have shape (N, 3), got {}",
                shape_str(s)
            )));
        }
        Ok(self.view2())
    }

    /// As a 2-D view (the caller checked the rank).
    pub fn view2(&self) -> View2<'_> {
        match self {
            FloatArray::F32(a) => {
                View2::F32(a.as_array().into_dimensionality::<Ix2>().expect("2-D"))
            }
            FloatArray::F64(a) => {
                View2::F64(a.as_array().into_dimensionality::<Ix2>().expect("2-D"))
            }
        }
    }

    /// As a 3-D view (the caller checked the rank).
    pub fn view3(&self) -> View3<'_> {
        match self {
            FloatArray::F32(a) => {
                View3::F32(a.as_array().into_dimensionality::<Ix3>().expect("3-D"))
            }
            FloatArray::F64(a) => {
                View3::F64(a.as_array().into_dimensionality::<Ix3>().expect("3-D"))
            }
        }
    }

    /// As a 1-D view (the caller checked the rank).
    pub fn view1(&self) -> View1<'_> {
        match self {
            FloatArray::F32(a) => {
                View1::F32(a.as_array().into_dimensionality::<Ix1>().expect("1-D"))
            }
            FloatArray::F64(a) => {
                View1::F64(a.as_array().into_dimensionality::<Ix1>().expect("1-D"))
            }
        }
    }
}

/// A shape as Python prints it: `(5, 2)`, `(3,)`.
pub fn shape_str(s: &[usize]) -> String {
    match s {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            s.iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// An (N, 3) integer array as u32 triples, each below `limit`: numpy integer arrays of any
/// width (other dtypes are a `TypeError`), or lists converted by numpy.
pub fn index_triples(
    py: Python<'_>,
    name: &str,
    obj: &Bound<'_, PyAny>,
    limit: usize,
) -> PyResult<Vec<[u32; 3]>> {
    let np = py.import("numpy")?;
    let arr = if obj.is_instance_of::<PyUntypedArray>() {
        obj.clone()
    } else {
        np.call_method1("asarray", (obj,))?
    };
    let untyped = arr.cast::<PyUntypedArray>()?;
    let dtype = untyped.dtype();
    let kind = dtype.kind();
    if kind != b'i' && kind != b'u' {
        return Err(PyTypeError::new_err(format!(
            "{name} must be an integer array, got {dtype}"
        )));
    }
    let shape = untyped.shape().to_vec();
    if shape.len() != 2 || shape[1] != 3 {
        return Err(PyValueError::new_err(format!(
            "{name} must have shape (F, 3), got {}",
            shape_str(&shape)
        )));
    }
    // uint64 values above i64::MAX would wrap: they are out of range anyway, and a cast to
    // int64 makes them negative, which is reported as such.
    let as_i64 = if dtype.is_equiv_to(&numpy::dtype::<i64>(py)) {
        aligned(&np, arr)?
    } else {
        arr.call_method1("astype", ("int64",))?
    };
    let a = as_i64.cast::<PyArrayDyn<i64>>()?;
    let ro = a.try_readonly().map_err(|e| borrow_err(name, e))?;
    let view = ro.as_array().into_dimensionality::<Ix2>().expect("2-D");
    let mut out = Vec::with_capacity(shape[0]);
    for (f, row) in view.outer_iter().enumerate() {
        let mut t = [0u32; 3];
        for k in 0..3 {
            let i = row[k];
            if i < 0 || i as u64 >= limit as u64 {
                return Err(PyValueError::new_err(format!(
                    "{name}[{f}] = [{}, {}, {}]: index {i} out of range for {limit} vertices",
                    row[0], row[1], row[2]
                )));
            }
            t[k] = i as u32;
        }
        out.push(t);
    }
    Ok(out)
}

/// A float scalar or a float array of shape (n,) (per-ray ray bounds).
pub enum PerRay<'py> {
    Scalar(f32),
    Array(FloatArray<'py>),
}

impl<'py> PerRay<'py> {
    /// Reads `obj` as a number or an (n,) array.
    pub fn new(py: Python<'py>, name: &str, obj: &Bound<'py, PyAny>, n: usize) -> PyResult<Self> {
        if !obj.is_instance_of::<PyUntypedArray>() {
            if let Ok(x) = obj.extract::<f64>() {
                return Ok(PerRay::Scalar(x as f32));
            }
        }
        let a = float_array(py, name, obj)?;
        match a.shape() {
            [] => Ok(PerRay::Scalar(match &a {
                FloatArray::F32(x) => *x.as_array().first().expect("0-d"),
                FloatArray::F64(x) => *x.as_array().first().expect("0-d") as f32,
            })),
            [m] if *m == n => Ok(PerRay::Array(a)),
            s => Err(PyValueError::new_err(format!(
                "{name} must be a number or have shape ({n},), got {}",
                shape_str(s)
            ))),
        }
    }

    /// A view that yields per-ray values.
    pub fn view(&self) -> PerRayView<'_> {
        match self {
            PerRay::Scalar(x) => PerRayView::Scalar(*x),
            PerRay::Array(a) => PerRayView::Array(a.view1()),
        }
    }
}

/// See [`PerRay::view`].
pub enum PerRayView<'a> {
    Scalar(f32),
    Array(View1<'a>),
}

impl PerRayView<'_> {
    /// The value for ray `i`.
    #[inline]
    pub fn get(&self, i: usize) -> f32 {
        match self {
            PerRayView::Scalar(x) => *x,
            PerRayView::Array(a) => a.get(i),
        }
    }
}
