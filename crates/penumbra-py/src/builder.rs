//! The native builder behind `penumbra.SceneBuilder`: a thin layer over the library's
//! `SceneBuilder`, its arguments checked and converted.

use crate::appearance;
use crate::arrays::{float_array, index_triples};
use crate::SceneError;
use glam::DMat4;
use penumbra::geometry::TriangleMesh;
use penumbra::light::Light;
use penumbra::material::{BrdfKind, Material};
use penumbra::math::{Transform, Vec2, Vec3};
use penumbra::scene::{Scene, SceneBuilder};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::path::PathBuf;

use crate::scene::{native, NativeScene};

fn vec3(name: &str, v: [f64; 3]) -> PyResult<Vec3> {
    let r = Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32);
    if r.is_finite() {
        Ok(r)
    } else {
        Err(PyValueError::new_err(format!(
            "{name} must be finite, got {v:?}"
        )))
    }
}

/// A 4x4 matrix (row-major, acting on column vectors) as a transform.
fn transform(py: Python<'_>, m: Option<&Bound<'_, PyAny>>) -> PyResult<Transform> {
    let Some(m) = m else {
        return Ok(Transform::IDENTITY);
    };
    let a = float_array(py, "transform", m)?;
    if a.shape() != [4, 4] {
        return Err(PyValueError::new_err(format!(
            "transform must be a 4x4 matrix, got shape {}",
            crate::arrays::shape_str(a.shape())
        )));
    }
    let mut cols = [[0.0f64; 4]; 4];
    match &a {
        crate::arrays::FloatArray::F32(x) => {
            let v = x.as_array();
            for (j, col) in cols.iter_mut().enumerate() {
                for (i, c) in col.iter_mut().enumerate() {
                    *c = v[[i, j]] as f64;
                }
            }
        }
        crate::arrays::FloatArray::F64(x) => {
            let v = x.as_array();
            for (j, col) in cols.iter_mut().enumerate() {
                for (i, c) in col.iter_mut().enumerate() {
                    *c = v[[i, j]];
                }
            }
        }
    }
    let m = DMat4::from_cols_array_2d(&cols);
    if m.row(3) != glam::DVec4::new(0.0, 0.0, 0.0, 1.0) {
        return Err(PyValueError::new_err(
            "transform must be affine (last row 0 0 0 1)",
        ));
    }
    Transform::from_matrix(m)
        .ok_or_else(|| PyValueError::new_err("transform is singular or not finite"))
}

fn build_err(e: penumbra::scene::BuildError) -> PyErr {
    SceneError::new_err(e.to_string())
}

/// The native builder behind `penumbra.SceneBuilder`, which records its calls (so that a
/// built scene can be pickled and rebuilt on a Dask worker) and replays them here.
#[pyclass(module = "penumbra._penumbra")]
pub struct NativeBuilder {
    b: Option<SceneBuilder>,
}

impl NativeBuilder {
    /// Builds the scene, using the builder up (a second build is an error).
    pub(crate) fn build_scene(&mut self, py: Python<'_>) -> PyResult<Scene> {
        let b = self
            .b
            .take()
            .ok_or_else(|| PyRuntimeError::new_err("this builder has already built its scene"))?;
        py.detach(|| b.build()).map_err(build_err)
    }

    fn b(&mut self) -> PyResult<&mut SceneBuilder> {
        self.b
            .as_mut()
            .ok_or_else(|| PyRuntimeError::new_err("this builder has already built its scene"))
    }
}

pub(crate) fn keyword<T: Copy>(what: &str, s: &str, table: &[(&str, T)]) -> PyResult<T> {
    table
        .iter()
        .find(|(n, _)| *n == s)
        .map(|(_, v)| *v)
        .ok_or_else(|| {
            let names: Vec<&str> = table.iter().map(|(n, _)| *n).collect();
            PyValueError::new_err(format!(
                "{what} must be one of {}, got {s:?}",
                names.join(", ")
            ))
        })
}

#[pymethods]
impl NativeBuilder {
    #[new]
    fn new() -> Self {
        NativeBuilder {
            b: Some(SceneBuilder::new()),
        }
    }

    fn size(&mut self, width: u32, height: u32) -> PyResult<()> {
        if width == 0 || height == 0 {
            return Err(PyValueError::new_err("width and height must be positive"));
        }
        self.b()?.size(width, height);
        Ok(())
    }

    fn camera(&mut self, eye: [f64; 3], at: [f64; 3], up: [f64; 3], fovy: f64) -> PyResult<()> {
        let (e, a, u) = (vec3("eye", eye)?, vec3("at", at)?, vec3("up", up)?);
        self.b()?.camera(e, a, u, fovy as f32);
        Ok(())
    }

    /// Checked here, as the primitives are, so that the error comes from the call.
    fn orthographic_camera(
        &mut self,
        eye: [f64; 3],
        at: [f64; 3],
        up: [f64; 3],
        height: f64,
    ) -> PyResult<()> {
        let (e, a, u) = (vec3("eye", eye)?, vec3("at", at)?, vec3("up", up)?);
        let height = height as f32;
        SceneBuilder::check_orthographic_camera(e, a, u, height).map_err(build_err)?;
        self.b()?.orthographic_camera(e, a, u, height);
        Ok(())
    }

    #[allow(clippy::too_many_arguments)]
    fn material(
        &mut self,
        ambient: [f64; 3],
        diffuse: [f64; 3],
        specular: [f64; 3],
        shininess: f64,
        emission: [f64; 3],
        brdf: &str,
        roughness: f64,
        ior: f64,
        transmission: [f64; 3],
        metallic: f64,
        opacity: f64,
        maps: Vec<(String, u32, String)>,
        alpha_mode: &str,
        alpha_cutoff: f64,
        bump_scale: f64,
    ) -> PyResult<u32> {
        let mut m = Material {
            ambient: vec3("ambient", ambient)?,
            diffuse: vec3("diffuse", diffuse)?,
            specular: vec3("specular", specular)?,
            shininess: shininess as f32,
            emission: vec3("emission", emission)?,
            brdf: keyword(
                "brdf",
                brdf,
                &[
                    ("phong", BrdfKind::Phong),
                    ("ggx", BrdfKind::Ggx),
                    ("pbr", BrdfKind::Pbr),
                ],
            )?,
            roughness: roughness as f32,
            ior: ior as f32,
            transmission: vec3("transmission", transmission)?,
            metallic: appearance::unit("metallic", metallic)?,
            opacity: appearance::unit("opacity", opacity)?,
            ..Material::default()
        };
        let b = self.b()?;
        appearance::bind_maps(b, &mut m, &maps, alpha_mode, alpha_cutoff, bump_scale)?;
        if !(m.shininess.is_finite() && m.roughness.is_finite()) {
            return Err(PyValueError::new_err(
                "shininess and roughness must be finite",
            ));
        }
        if !(m.ior > 0.0 && m.ior.is_finite()) {
            return Err(PyValueError::new_err("ior must be a positive number"));
        }
        Ok(b.material(m))
    }

    #[pyo3(signature = (path, color_space, wrap, scale, offset))]
    fn image_texture(
        &mut self,
        path: PathBuf,
        color_space: &str,
        wrap: &str,
        scale: [f64; 2],
        offset: [f64; 2],
    ) -> PyResult<u32> {
        let b = self.b()?;
        appearance::image_texture(b, &path, color_space, wrap, scale, offset)
    }

    fn checkerboard(&mut self, even: [f64; 3], odd: [f64; 3], checks: [f64; 2]) -> PyResult<u32> {
        appearance::checkerboard(self.b()?, even, odd, checks)
    }

    fn environment_map(&mut self, path: PathBuf, scale: f64, rotation: f64) -> PyResult<()> {
        appearance::environment_map(self.b()?, &path, scale, rotation)
    }

    fn environment_color(&mut self, color: [f64; 3]) -> PyResult<()> {
        appearance::environment_color(self.b()?, color)
    }

    fn environment_visible(&mut self, visible: bool) -> PyResult<()> {
        self.b()?.environment_visible(visible);
        Ok(())
    }

    /// A world-space triangle; degenerate ones are skipped (as `tri` skips them).
    #[pyo3(signature = (p, material, normals=None, uvs=None))]
    fn triangle(
        &mut self,
        p: [[f64; 3]; 3],
        material: u32,
        normals: Option<[[f64; 3]; 3]>,
        uvs: Option<[[f64; 2]; 3]>,
    ) -> PyResult<()> {
        let corner = |name: &str, v: [[f64; 3]; 3]| -> PyResult<[Vec3; 3]> {
            Ok([vec3(name, v[0])?, vec3(name, v[1])?, vec3(name, v[2])?])
        };
        let p = corner("vertices", p)?;
        let normals = normals.map(|n| corner("normals", n)).transpose()?;
        let uvs = match uvs {
            Some(t) => {
                let mut c = [Vec2::ZERO; 3];
                for (c, t) in c.iter_mut().zip(t) {
                    *c = Vec2::new(
                        appearance::finite("uvs", t[0])?,
                        appearance::finite("uvs", t[1])?,
                    );
                }
                Some(c)
            }
            None => None,
        };
        self.b()?
            .triangle(p, normals, uvs, material)
            .map(|_| ())
            .map_err(build_err)
    }

    #[pyo3(signature = (center, radius, material, transform=None))]
    fn sphere(
        &mut self,
        py: Python<'_>,
        center: [f64; 3],
        radius: f64,
        material: u32,
        transform: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let t = self::transform(py, transform)?;
        let c = vec3("center", center)?;
        self.b()?
            .sphere(c, radius as f32, &t, material)
            .map_err(build_err)
    }

    #[pyo3(signature = (center, radius, ymin, ymax, phimax, material, transform=None))]
    #[allow(clippy::too_many_arguments)]
    fn partial_sphere(
        &mut self,
        py: Python<'_>,
        center: [f64; 3],
        radius: f64,
        ymin: f64,
        ymax: f64,
        phimax: f64,
        material: u32,
        transform: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let t = self::transform(py, transform)?;
        let c = vec3("center", center)?;
        let (lo, hi, phi) = (ymin as f32, ymax as f32, phimax as f32);
        self.b()?
            .partial_sphere(c, radius as f32, lo, hi, phi, &t, material)
            .map_err(build_err)
    }

    #[pyo3(signature = (kind, base, radius, height, open, material, transform=None))]
    #[allow(clippy::too_many_arguments)]
    fn round_solid(
        &mut self,
        py: Python<'_>,
        kind: &str,
        base: [f64; 3],
        radius: f64,
        height: f64,
        open: bool,
        material: u32,
        transform: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let t = self::transform(py, transform)?;
        let b = vec3("base", base)?;
        let (r, h) = (radius as f32, height as f32);
        let builder = self.b()?;
        match kind {
            "cylinder" => builder.cylinder(b, r, h, open, &t, material),
            _ => builder.cone(b, r, h, open, &t, material),
        }
        .map_err(build_err)
    }

    #[pyo3(signature = (min, max, material, transform=None))]
    fn cuboid(
        &mut self,
        py: Python<'_>,
        min: [f64; 3],
        max: [f64; 3],
        material: u32,
        transform: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let t = self::transform(py, transform)?;
        let (lo, hi) = (vec3("min", min)?, vec3("max", max)?);
        self.b()?.cuboid(lo, hi, &t, material).map_err(build_err)
    }

    #[pyo3(signature = (center, normal, radius, material, transform=None))]
    fn disk(
        &mut self,
        py: Python<'_>,
        center: [f64; 3],
        normal: [f64; 3],
        radius: f64,
        material: u32,
        transform: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let t = self::transform(py, transform)?;
        let (c, n) = (vec3("center", center)?, vec3("normal", normal)?);
        self.b()?
            .disk(c, n, radius as f32, &t, material)
            .map_err(build_err)
    }

    #[pyo3(signature = (vertices, material, transform=None))]
    fn polygon(
        &mut self,
        py: Python<'_>,
        vertices: Vec<[f64; 3]>,
        material: u32,
        transform: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let t = self::transform(py, transform)?;
        let mut p = Vec::with_capacity(vertices.len());
        for v in vertices {
            p.push(t.point(vec3("vertices", v)?));
        }
        self.b()?.polygon(&p, material).map_err(build_err)
    }

    #[pyo3(signature = (vertices, faces, normals=None, name="mesh", uvs=None, uv_indices=None))]
    #[allow(clippy::too_many_arguments)]
    fn add_mesh(
        &mut self,
        py: Python<'_>,
        vertices: &Bound<'_, PyAny>,
        faces: &Bound<'_, PyAny>,
        normals: Option<&Bound<'_, PyAny>>,
        name: &str,
        uvs: Option<&Bound<'_, PyAny>>,
        uv_indices: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<u32> {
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
        let mut mesh = TriangleMesh::new(positions, indices).expect("indices checked");
        if let Some(n) = normals {
            let a = float_array(py, "normals", n)?;
            let nv2 = a.rows3("normals")?;
            if a.shape()[0] != nv {
                return Err(PyValueError::new_err(format!(
                    "normals must have one row per vertex ({nv}), got {}",
                    a.shape()[0]
                )));
            }
            mesh.normals = (0..nv).map(|i| nv2.vec3(i)).collect();
            if let Some(i) = mesh.normals.iter().position(|p| !p.is_finite()) {
                return Err(PyValueError::new_err(format!("normals[{i}] is not finite")));
            }
            mesh.normal_indices = mesh.indices.clone();
        }
        if let Some(t) = uvs {
            (mesh.uvs, mesh.uv_indices) =
                appearance::mesh_uvs(py, t, uv_indices, &mesh.indices, nv)?;
        } else if uv_indices.is_some() {
            return Err(PyValueError::new_err("uv_indices needs uvs"));
        }
        Ok(self.b()?.mesh(mesh, Vec::new(), name))
    }

    #[pyo3(signature = (mesh, material, transform=None))]
    fn instance(
        &mut self,
        py: Python<'_>,
        mesh: u32,
        material: u32,
        transform: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let t = self::transform(py, transform)?;
        self.b()?.instance(mesh, &t, material).map_err(build_err)
    }

    fn point_light(
        &mut self,
        position: [f64; 3],
        color: [f64; 3],
        attenuation: [f64; 3],
    ) -> PyResult<()> {
        let a = vec3("attenuation", attenuation)?;
        if a.min_element() < 0.0 || a.max_element() <= 0.0 {
            return Err(PyValueError::new_err(
                "attenuation must be non-negative and not all zero",
            ));
        }
        let light = Light::Point {
            position: vec3("position", position)?,
            color: vec3("color", color)?,
            attenuation: a,
        };
        self.b()?.light(light).map_err(build_err)
    }

    /// A spot light; the cones' half-angles in degrees (`Light::spot_degrees` checks them,
    /// the builder the direction).
    fn spot_light(
        &mut self,
        position: [f64; 3],
        direction: [f64; 3],
        color: [f64; 3],
        inner_degrees: f64,
        outer_degrees: f64,
    ) -> PyResult<()> {
        let light = Light::spot_degrees(
            vec3("position", position)?,
            vec3("direction", direction)?,
            vec3("color", color)?,
            inner_degrees as f32,
            outer_degrees as f32,
        )
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
        self.b()?.light(light).map_err(build_err)
    }

    fn directional_light(&mut self, direction: [f64; 3], color: [f64; 3]) -> PyResult<()> {
        let direction = vec3("direction", direction)?
            .try_normalize()
            .ok_or_else(|| PyValueError::new_err("direction must not be zero"))?;
        let light = Light::Directional {
            direction,
            color: vec3("color", color)?,
        };
        self.b()?.light(light).map_err(build_err)
    }

    fn quad_light(
        &mut self,
        corner: [f64; 3],
        edge_ab: [f64; 3],
        edge_ac: [f64; 3],
        radiance: [f64; 3],
    ) -> PyResult<()> {
        let light = Light::Quad {
            corner: vec3("corner", corner)?,
            edge_ab: vec3("edge_ab", edge_ab)?,
            edge_ac: vec3("edge_ac", edge_ac)?,
            radiance: vec3("radiance", radiance)?,
        };
        self.b()?.light(light).map_err(build_err)
    }

    /// Sets one setting by name (the Python layer checks names and types).
    fn setting(&mut self, name: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        crate::settings::apply(&mut self.b()?.settings, name, value)
    }

    /// Warnings about the scene as a whole that its settings make true
    /// (`SceneBuilder::advisories`: an integrator that leaves some lights out, say).
    fn advisories(&self) -> PyResult<Vec<String>> {
        let b = self
            .b
            .as_ref()
            .ok_or_else(|| PyRuntimeError::new_err("this builder has already built its scene"))?;
        Ok(b.advisories())
    }

    /// Builds the scene (once; the builder is spent afterwards).
    fn build(&mut self, py: Python<'_>) -> PyResult<NativeScene> {
        Ok(native(self.build_scene(py)?))
    }
}
