//! Scenes: the built scene (wrapped by `penumbra.Scene`); its builder is `builder.rs`, loading
//! files and text `loading.rs`.

use penumbra::scene::Scene;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

/// A built, immutable scene (wrapped by `penumbra.Scene`).
#[pyclass(frozen, module = "penumbra._penumbra")]
pub struct NativeScene {
    pub scene: Arc<Scene>,
    /// The file and line of the `size` command of a scene read from text, so that a render
    /// refusing the image can name them as a parse error would.
    pub size_at: Option<(String, usize)>,
}

#[pymethods]
impl NativeScene {
    /// Image width.
    #[getter]
    fn width(&self) -> u32 {
        self.scene.settings.width
    }

    /// Image height.
    #[getter]
    fn height(&self) -> u32 {
        self.scene.settings.height
    }

    /// Samples per pixel the scene asks for.
    #[getter]
    fn spp(&self) -> u32 {
        self.scene.settings.spp
    }

    /// Output encoding exponent of the scene (`gamma`).
    #[getter]
    fn gamma(&self) -> f32 {
        self.scene.settings.gamma
    }

    /// The scene's `output` file name.
    #[getter]
    fn output(&self) -> String {
        self.scene.settings.output.clone()
    }

    /// Settings, counts and bounds as a dict.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.scene;
        let st = &s.settings;
        let d = PyDict::new(py);
        d.set_item("width", st.width)?;
        d.set_item("height", st.height)?;
        d.set_item("spp", st.spp)?;
        d.set_item("max_depth", st.max_depth)?;
        d.set_item("integrator", st.integrator.name())?;
        d.set_item("gamma", st.gamma)?;
        d.set_item("output", &st.output)?;
        d.set_item("accel", st.accel.name())?;
        d.set_item("camera", s.camera.kind_name())?;
        let c = s.counts();
        d.set_item("triangles", c.triangles)?;
        d.set_item("instanced_triangles", c.instanced_triangles)?;
        d.set_item("spheres", c.spheres)?;
        d.set_item("ellipsoids", c.ellipsoids)?;
        d.set_item("cylinders", c.cylinders)?;
        d.set_item("cones", c.cones)?;
        d.set_item("boxes", c.boxes)?;
        d.set_item("disks", c.disks)?;
        d.set_item("partial_spheres", c.partial_spheres)?;
        d.set_item("polygons", c.polygons)?;
        d.set_item("instances", c.instances)?;
        d.set_item("merged_meshes", c.merged)?;
        d.set_item("lights", s.lights.len())?;
        d.set_item("materials", s.materials.len())?;
        d.set_item("textures", s.textures.len())?;
        d.set_item("environment", s.environment.is_some())?;
        let b = s.bounds();
        d.set_item("bounds", (b.min.to_array(), b.max.to_array()))?;
        Ok(d)
    }
}

pub(crate) fn native(scene: Scene) -> NativeScene {
    NativeScene {
        scene: Arc::new(scene),
        size_at: None,
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NativeScene>()?;
    m.add_class::<crate::builder::NativeBuilder>()?;
    m.add_function(wrap_pyfunction!(crate::loading::load_file, m)?)?;
    m.add_function(wrap_pyfunction!(crate::loading::load_text, m)?)?;
    Ok(())
}
