//! `TriangleMesh`: batch ray queries against a mesh from numpy arrays, in the style of embreex
//! and trimesh, on the library's mesh structure (wide BVH with triangle packets).

use crate::arrays::{float_array, index_triples, PerRay, PerRayView, View2};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use penumbra::accel::AccelKind;
use penumbra::geometry::{BatchTraversal, MeshAccel, TriangleMesh as Mesh};
use penumbra::math::{Ray, Vec3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;

/// Rays per parallel work item.
const CHUNK: usize = 2048;

/// A triangle mesh with its acceleration structure, for ray queries.
///
/// `TriangleMesh(vertices, faces)`: vertices float32 or float64 (V, 3), faces an integer
/// array (F, 3) of vertex indices. The structure is built once, with the GIL released.
#[pyclass(frozen, module = "penumbra._penumbra")]
pub struct TriangleMesh {
    mesh: Mesh,
    accel: MeshAccel,
}

/// Nearest hits of a batch of rays: arrays of length N.
///
/// `t`: float32 hit distance in units of the ray direction (inf on a miss); `prim`: int32
/// triangle index (-1 on a miss); `uv`: float32 (N, 2) barycentrics of the second and third
/// vertex; `normal`: float32 (N, 3) unit geometric normal of the triangle hit,
/// (v1 - v0) x (v2 - v0) normalised (zero on a miss).
#[pyclass(frozen, get_all, module = "penumbra._penumbra")]
pub struct Hits {
    t: Py<PyArray1<f32>>,
    prim: Py<PyArray1<i32>>,
    uv: Py<PyArray2<f32>>,
    normal: Py<PyArray2<f32>>,
}

#[pymethods]
impl Hits {
    fn __len__(&self, py: Python<'_>) -> usize {
        self.t.bind(py).len().unwrap_or(0)
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let n = self.__len__(py);
        let hits = self
            .prim
            .bind(py)
            .readonly()
            .as_array()
            .iter()
            .filter(|&&p| p >= 0)
            .count();
        format!("Hits({n} rays, {hits} hit)")
    }
}

use numpy::PyArrayMethods;

/// Rays read in place from the caller's arrays.
struct RaySource<'a> {
    origins: View2<'a>,
    directions: View2<'a>,
    tmin: PerRayView<'a>,
    tmax: PerRayView<'a>,
}

impl RaySource<'_> {
    /// Ray `i`, or `None` when its direction is zero (reported as a miss).
    #[inline]
    fn ray(&self, i: usize) -> Option<Ray> {
        let dir = self.directions.vec3(i);
        (dir != Vec3::ZERO).then(|| Ray {
            origin: self.origins.vec3(i),
            dir,
            t_min: self.tmin.get(i),
            t_max: self.tmax.get(i),
            time: 0.0,
        })
    }

    /// The first ray with a NaN or infinite origin or direction, or a NaN bound.
    fn first_bad(&self, n: usize) -> Option<usize> {
        (0..n).into_par_iter().find_first(|&i| {
            let (o, d) = (self.origins.vec3(i), self.directions.vec3(i));
            !(o.is_finite() && d.is_finite())
                || self.tmin.get(i).is_nan()
                || self.tmax.get(i).is_nan()
        })
    }
}

/// The rays of work chunk `c` (`len` rays from `c * CHUNK`) that can be traced, and each
/// one's position in the chunk: a batch for the accelerator's batch queries, which interleave
/// incoherent rays.
fn chunk_rays(src: &RaySource<'_>, c: usize, len: usize) -> (Vec<Ray>, Vec<usize>) {
    let mut rays = Vec::with_capacity(len);
    let mut index = Vec::with_capacity(len);
    for k in 0..len {
        if let Some(r) = src.ray(c * CHUNK + k) {
            rays.push(r);
            index.push(k);
        }
    }
    (rays, index)
}

/// The batch traversal named `name` (the `traversal` keyword of the queries).
fn traversal_of(name: &str) -> PyResult<BatchTraversal> {
    BatchTraversal::parse(name).ok_or_else(|| {
        let names: Vec<&str> = BatchTraversal::ALL.iter().map(|t| t.name()).collect();
        PyValueError::new_err(format!(
            "unknown traversal {name:?} (use {})",
            names.join(", ")
        ))
    })
}

impl TriangleMesh {
    /// Reads the four ray arguments, checks them and runs `f` on the rays with the GIL released.
    fn with_rays<T: Send>(
        &self,
        py: Python<'_>,
        origins: &Bound<'_, PyAny>,
        directions: &Bound<'_, PyAny>,
        tmin: &Bound<'_, PyAny>,
        tmax: &Bound<'_, PyAny>,
        f: impl FnOnce(&RaySource<'_>, usize) -> T + Send,
    ) -> PyResult<T> {
        let o = float_array(py, "origins", origins)?;
        let d = float_array(py, "directions", directions)?;
        let (ov, dv) = (o.rows3("origins")?, d.rows3("directions")?);
        let n = o.shape()[0];
        if d.shape()[0] != n {
            return Err(PyValueError::new_err(format!(
                "origins and directions must have the same length, got {} and {}",
                n,
                d.shape()[0]
            )));
        }
        let lo = PerRay::new(py, "tmin", tmin, n)?;
        let hi = PerRay::new(py, "tmax", tmax, n)?;
        let src = RaySource {
            origins: ov,
            directions: dv,
            tmin: lo.view(),
            tmax: hi.view(),
        };
        let bad = py.detach(|| src.first_bad(n));
        if let Some(i) = bad {
            return Err(PyValueError::new_err(format!(
                "ray {i} has a NaN or infinite origin or direction, or a NaN tmin/tmax"
            )));
        }
        Ok(py.detach(|| f(&src, n)))
    }
}

#[pymethods]
impl TriangleMesh {
    #[new]
    fn new(
        py: Python<'_>,
        vertices: &Bound<'_, PyAny>,
        faces: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let v = float_array(py, "vertices", vertices)?;
        let vv = v.rows3("vertices")?;
        let nv = v.shape()[0];
        let positions: Vec<Vec3> = (0..nv).map(|i| vv.vec3(i)).collect();
        if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "vertices[{i}] is not finite"
            )));
        }
        let indices = index_triples(py, "faces", faces, nv)?;
        let mesh = Mesh::new(positions, indices).expect("indices checked against the vertex count");
        let accel = py.detach(|| MeshAccel::build(&mesh, AccelKind::Bvh));
        Ok(TriangleMesh { mesh, accel })
    }

    /// Number of vertices.
    #[getter]
    fn vertex_count(&self) -> usize {
        self.mesh.positions.len()
    }

    /// Number of triangles.
    fn __len__(&self) -> usize {
        self.mesh.len()
    }

    /// The vertices (a float32 copy, (V, 3)).
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        let flat: Vec<f32> = self
            .mesh
            .positions
            .iter()
            .flat_map(|p| p.to_array())
            .collect();
        Array2::from_shape_vec((self.mesh.positions.len(), 3), flat)
            .expect("sized")
            .into_pyarray(py)
    }

    /// The faces (an int64 copy, (F, 3)).
    #[getter]
    fn faces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        let flat: Vec<i64> = self
            .mesh
            .indices
            .iter()
            .flatten()
            .map(|&i| i as i64)
            .collect();
        Array2::from_shape_vec((self.mesh.len(), 3), flat)
            .expect("sized")
            .into_pyarray(py)
    }

    /// Axis-aligned bounds as ((xmin, ymin, zmin), (xmax, ymax, zmax)).
    #[getter]
    fn bounds(&self) -> ([f32; 3], [f32; 3]) {
        let b = self.mesh.bounds();
        (b.min.to_array(), b.max.to_array())
    }

    fn __repr__(&self) -> String {
        format!(
            "TriangleMesh({} vertices, {} triangles)",
            self.mesh.positions.len(),
            self.mesh.len()
        )
    }

    /// Nearest hits of N rays: origins and directions float32 or float64 (N, 3) (read in
    /// place, any strides), tmin (default 0) and tmax (default inf; None also means inf)
    /// numbers or (N,) arrays; hits have t in (tmin, tmax) in units of the direction.
    /// Returns `Hits`. Multi-threaded, with the GIL released.
    ///
    /// `traversal` picks how the rays walk the BVH: "auto" (coherent rays in packets of
    /// eight, incoherent ones interleaved through large trees), "single", "interleaved",
    /// "packets" or "exact" (small meshes in 16-ray packets, the rest one by one: what the
    /// path tracer uses). The hits are the same whichever is chosen, except that packets may
    /// report the other triangle of a near tie (two within a few ulps of the same t).
    #[pyo3(signature = (origins, directions, tmin=None, tmax=None, *, traversal="auto"), text_signature = "(self, origins, directions, tmin=0.0, tmax=None, *, traversal='auto')")]
    #[allow(clippy::too_many_arguments)]
    fn intersect(
        &self,
        py: Python<'_>,
        origins: &Bound<'_, PyAny>,
        directions: &Bound<'_, PyAny>,
        tmin: Option<&Bound<'_, PyAny>>,
        tmax: Option<&Bound<'_, PyAny>>,
        traversal: &str,
    ) -> PyResult<Hits> {
        let traversal = traversal_of(traversal)?;
        let zero = 0.0f64.into_pyobject(py)?.into_any();
        let inf = f64::INFINITY.into_pyobject(py)?.into_any();
        let (tmin, tmax) = (tmin.unwrap_or(&zero), tmax.unwrap_or(&inf));
        let (t, prim, uv, normal) =
            self.with_rays(py, origins, directions, tmin, tmax, |src, n| {
                let mut t = vec![f32::INFINITY; n];
                let mut prim = vec![-1i32; n];
                let mut uv = vec![0.0f32; 2 * n];
                let mut normal = vec![0.0f32; 3 * n];
                t.par_chunks_mut(CHUNK)
                    .zip(prim.par_chunks_mut(CHUNK))
                    .zip(uv.par_chunks_mut(2 * CHUNK))
                    .zip(normal.par_chunks_mut(3 * CHUNK))
                    .enumerate()
                    .for_each(|(c, (((t, prim), uv), normal))| {
                        let (rays, index) = chunk_rays(src, c, t.len());
                        self.accel
                            .intersect_batch(&self.mesh, &rays, traversal, &mut |j, h| {
                                let Some(h) = h else { return };
                                let k = index[j];
                                t[k] = h.t;
                                prim[k] = h.prim as i32;
                                uv[2 * k] = h.u;
                                uv[2 * k + 1] = h.v;
                                let ng = self.mesh.triangle(h.prim).normal().normalize_or_zero();
                                normal[3 * k..3 * k + 3].copy_from_slice(&ng.to_array());
                            });
                    });
                (t, prim, uv, normal)
            })?;
        let n = t.len();
        Ok(Hits {
            t: t.into_pyarray(py).unbind(),
            prim: prim.into_pyarray(py).unbind(),
            uv: Array2::from_shape_vec((n, 2), uv)
                .expect("sized")
                .into_pyarray(py)
                .unbind(),
            normal: Array2::from_shape_vec((n, 3), normal)
                .expect("sized")
                .into_pyarray(py)
                .unbind(),
        })
    }

    /// Whether anything blocks each ray within (tmin, tmax): a bool array (N,). Arguments as
    /// for `intersect` (`traversal` too); faster, since any hit ends a ray's search.
    #[pyo3(signature = (origins, directions, tmin=None, tmax=None, *, traversal="auto"), text_signature = "(self, origins, directions, tmin=0.0, tmax=None, *, traversal='auto')")]
    #[allow(clippy::too_many_arguments)]
    fn occluded<'py>(
        &self,
        py: Python<'py>,
        origins: &Bound<'py, PyAny>,
        directions: &Bound<'py, PyAny>,
        tmin: Option<&Bound<'py, PyAny>>,
        tmax: Option<&Bound<'py, PyAny>>,
        traversal: &str,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let traversal = traversal_of(traversal)?;
        let zero = 0.0f64.into_pyobject(py)?.into_any();
        let inf = f64::INFINITY.into_pyobject(py)?.into_any();
        let (tmin, tmax) = (tmin.unwrap_or(&zero), tmax.unwrap_or(&inf));
        let out = self.with_rays(py, origins, directions, tmin, tmax, |src, n| {
            let mut out = vec![false; n];
            out.par_chunks_mut(CHUNK).enumerate().for_each(|(c, o)| {
                let (rays, index) = chunk_rays(src, c, o.len());
                self.accel
                    .occluded_batch(&self.mesh, &rays, traversal, &mut |j, b| o[index[j]] = b);
            });
            out
        })?;
        Ok(out.into_pyarray(py))
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<TriangleMesh>()?;
    m.add_class::<Hits>()?;
    Ok(())
}
