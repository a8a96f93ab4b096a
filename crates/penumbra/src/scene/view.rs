//! Moving the camera of a built scene: the interactive viewer renders one scene from many
//! cameras and sizes without rebuilding its geometry. The camera is the only view-dependent
//! state a build derives (besides the image size): its ray cone at the origin.

use super::Scene;
use crate::camera::Camera;

impl Scene {
    /// Renders from now on through `camera` at `width x height` pixels. The camera must have
    /// been made for that size (as [`crate::camera::PinholeCamera::look_at`] takes it); a
    /// render of the scene afterwards is the render of a scene built with that camera and
    /// size from the start.
    pub fn set_view(&mut self, camera: Camera, width: u32, height: u32) {
        self.camera_cone = match self.settings.mipmap {
            true => camera.pixel_cone(),
            false => crate::texture::RayCone::camera(0.0),
        };
        self.camera = camera;
        self.settings.width = width;
        self.settings.height = height;
    }
}

#[cfg(test)]
mod tests {
    use crate::camera::{Camera, PinholeCamera};
    use crate::format::test_scene::{load_str, ParseOptions};
    use crate::math::Vec3;
    use crate::render::{render, RenderOptions};

    const SCENE: &str = "spp 3\nmaxdepth 3\npoint 1 1 3 1 1 1\ndiffuse 1 0 0\n\
                         sphere 0 0 0 1\nsphere 1.2 0.5 -1 0.6\n";

    fn bits(scene: &crate::scene::Scene) -> Vec<u32> {
        let (img, _) = render(scene, &RenderOptions::default(), &|_, _| {}, None).unwrap();
        img.pixels
            .iter()
            .flat_map(|p| p.to_array())
            .map(f32::to_bits)
            .collect()
    }

    #[test]
    fn a_moved_view_renders_as_a_scene_built_with_it() {
        let load = |head: &str| {
            let text = format!("{head}{SCENE}");
            load_str("s", &text, ParseOptions::default()).unwrap().scene
        };
        let mut moved = load("size 30 20\ncamera 0 0 4 0 0 0 0 1 0 45\n");
        let want = load("size 17 11\ncamera 1 2 5 0.5 0 0 0 1 0 30\n");
        let (from, at) = (Vec3::new(1.0, 2.0, 5.0), Vec3::new(0.5, 0.0, 0.0));
        let pinhole = PinholeCamera::look_at(from, at, Vec3::Y, 30.0, 17, 11).unwrap();
        moved.set_view(Camera::Pinhole(pinhole), 17, 11);
        assert_eq!(moved.camera, want.camera);
        assert_eq!(bits(&moved), bits(&want));
    }
}
