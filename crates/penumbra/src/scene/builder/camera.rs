//! The builder's camera: what the caller gave (look-at frame and a field of view or a view
//! height), kept until the build knows the image size and the lens.

use super::{finite, BuildError, SceneBuilder};
use crate::camera::{
    Camera, OrthographicCamera, PinholeCamera, ScreenWindow, ThinLens, ThinLensCamera,
};
use crate::math::Vec3;

/// How the camera projects, with the size that goes with it.
#[derive(Clone, Copy, Debug)]
enum Projection {
    /// A pinhole (a thin lens with `lens`) of this vertical field of view in degrees; with
    /// a window, the field of view is its unit instead ([`PinholeCamera::look_at_window`]).
    Perspective {
        fovy_degrees: f32,
        window: Option<ScreenWindow>,
    },
    /// Parallel rays over a view this many world units high, or over the window (world
    /// units about look-from, [`OrthographicCamera::look_at_window`]) where there is one.
    Orthographic {
        height: f32,
        window: Option<ScreenWindow>,
    },
}

/// A camera as given: checked once the image size is known.
#[derive(Clone, Copy, Debug)]
pub(super) struct CameraSpec {
    from: Vec3,
    at: Vec3,
    up: Vec3,
    projection: Projection,
}

impl CameraSpec {
    fn new(from: Vec3, at: Vec3, up: Vec3, projection: Projection) -> Self {
        CameraSpec {
            from,
            at,
            up,
            projection,
        }
    }

    /// The camera of these parameters for a `width x height` image with `lens` (a radius of
    /// 0 is none), or why there is none.
    pub(super) fn camera(
        &self,
        width: u32,
        height: u32,
        lens: Option<ThinLens>,
    ) -> Result<Camera, BuildError> {
        finite(self.from, "camera position")?;
        finite(self.at, "camera target")?;
        finite(self.up, "camera up vector")?;
        // Finite points can still be too far apart for f32.
        finite(self.from - self.at, "camera view direction")?;
        let (from, at, up) = (self.from, self.at, self.up);
        let lens = lens.filter(|l| l.aperture_radius > 0.0);
        let camera = match self.projection {
            Projection::Perspective {
                fovy_degrees,
                window,
            } => {
                let pinhole = match window {
                    None => PinholeCamera::look_at(from, at, up, fovy_degrees, width, height),
                    Some(w) => PinholeCamera::look_at_window(
                        from,
                        at,
                        up,
                        fovy_degrees,
                        w,
                        (width, height),
                    ),
                }
                .map_err(BuildError::Camera)?;
                match lens {
                    Some(lens) => Camera::ThinLens(ThinLensCamera::new(pinhole, lens)),
                    None => Camera::Pinhole(pinhole),
                }
            }
            Projection::Orthographic {
                height: view,
                window,
            } => {
                let c = match window {
                    None => OrthographicCamera::look_at(from, at, up, view, width, height),
                    Some(w) => OrthographicCamera::look_at_window(from, at, up, w, (width, height)),
                }
                .map_err(BuildError::Camera)?;
                // A lens would need a focus model of its own (a telecentric lens): refused
                // rather than given a meaning no format asks for.
                if lens.is_some() {
                    return Err(BuildError::LensWithOrthographic);
                }
                Camera::Orthographic(c)
            }
        };
        Ok(camera)
    }

    /// Checks everything [`CameraSpec::camera`] checks that does not depend on the image or
    /// the lens.
    fn check(self) -> Result<(), BuildError> {
        // Any non-empty image: the other checks do not depend on its size.
        self.camera(1, 1, None).map(|_| ())
    }
}

impl SceneBuilder {
    /// Checks camera parameters as [`SceneBuilder::build`] will, without an image size: a
    /// reader can call it at the command that gives them, so that its error names the place.
    pub fn check_camera(
        from: Vec3,
        at: Vec3,
        up: Vec3,
        fovy_degrees: f32,
    ) -> Result<(), BuildError> {
        let window = None;
        CameraSpec::new(
            from,
            at,
            up,
            Projection::Perspective {
                fovy_degrees,
                window,
            },
        )
        .check()
    }

    /// Sets the camera (validated in [`SceneBuilder::build`], once the image size is known;
    /// [`SceneBuilder::check_camera`] checks it earlier). It replaces any camera set before,
    /// of either kind.
    pub fn camera(&mut self, from: Vec3, at: Vec3, up: Vec3, fovy_degrees: f32) {
        let window = None;
        self.camera = Some(CameraSpec::new(
            from,
            at,
            up,
            Projection::Perspective {
                fovy_degrees,
                window,
            },
        ));
    }

    /// [`SceneBuilder::camera`] whose image covers `window` of the image plane, in units of
    /// the tangent of half of `fov_degrees` (pbrt's `screenwindow`; an off-centre window
    /// shifts the image, as a shift lens does). Checked in [`SceneBuilder::build`].
    pub fn camera_with_window(
        &mut self,
        from: Vec3,
        at: Vec3,
        up: Vec3,
        fov_degrees: f32,
        window: ScreenWindow,
    ) {
        self.camera = Some(CameraSpec::new(
            from,
            at,
            up,
            Projection::Perspective {
                fovy_degrees: fov_degrees,
                window: Some(window),
            },
        ));
    }

    /// Checks orthographic camera parameters as [`SceneBuilder::build`] will (see
    /// [`SceneBuilder::check_camera`]): finite points, look-from apart from look-at, an up
    /// vector not parallel to the view, a positive finite `height`.
    pub fn check_orthographic_camera(
        from: Vec3,
        at: Vec3,
        up: Vec3,
        height: f32,
    ) -> Result<(), BuildError> {
        let window = None;
        CameraSpec::new(from, at, up, Projection::Orthographic { height, window }).check()
    }

    /// Sets an orthographic camera: parallel rays along `at - from`, from the plane through
    /// `from` perpendicular to them, over a view `height` world units high (the width follows
    /// from the image's aspect ratio; glTF's `ymag` is half of it). Validated in
    /// [`SceneBuilder::build`] ([`SceneBuilder::check_orthographic_camera`] checks earlier),
    /// which refuses it with a thin lens. It replaces any camera set before, of either kind.
    pub fn orthographic_camera(&mut self, from: Vec3, at: Vec3, up: Vec3, height: f32) {
        let window = None;
        let projection = Projection::Orthographic { height, window };
        self.camera = Some(CameraSpec::new(from, at, up, projection));
    }

    /// [`SceneBuilder::orthographic_camera`] whose image covers `window` of the plane
    /// through `from`, in world units about it (pbrt's orthographic `screenwindow`: x to the
    /// right, y up). Checked in [`SceneBuilder::build`].
    pub fn orthographic_camera_with_window(
        &mut self,
        from: Vec3,
        at: Vec3,
        up: Vec3,
        window: ScreenWindow,
    ) {
        let height = window.y[1] - window.y[0];
        let projection = Projection::Orthographic {
            height,
            window: Some(window),
        };
        self.camera = Some(CameraSpec::new(from, at, up, projection));
    }
}

#[cfg(test)]
mod tests;
