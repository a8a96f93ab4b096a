//! The orthographic camera: parallel rays, so that an object's image has the same size at
//! any distance (plans, elevations, glTF's `orthographic` cameras).

use super::{look_at_frame, screen, CameraError, Layout, RasterCoord, ScreenWindow};
use crate::math::lanes::{F32s, Vec3s};
use crate::math::{Ray, Vec3};

/// Parallel rays along the view direction -w of the pinhole's look-at frame, each from its
/// raster point on the plane through look-from perpendicular to the view. For a W x H image
/// the view is `height` world units high and `height W / H` wide, centred on look-from (or
/// covers a screen window, [`OrthographicCamera::look_at_window`]); the raster convention is [`super::PinholeCamera`]'s (pixel (i, j) has its centre at
/// (j + 0.5, i + 0.5), (0, 0) the top-left corner).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrthographicCamera {
    eye: Vec3,
    u: Vec3,
    v: Vec3,
    w: Vec3,
    /// Half the view's width in world units.
    half_width: f32,
    /// Half the view's height in world units.
    half_height: f32,
    /// The image's width in pixels.
    width: f32,
    /// The image's height in pixels.
    height: f32,
    /// Raster point of look-from (the image's centre but for a screen window).
    origin: [f32; 2],
}

impl OrthographicCamera {
    /// The camera at `from` looking toward `at` (the frame of
    /// [`super::PinholeCamera::look_at`]) whose view is `view_height` world units high,
    /// for a `width x height` image.
    pub fn look_at(
        from: Vec3,
        at: Vec3,
        up: Vec3,
        view_height: f32,
        width: u32,
        height: u32,
    ) -> Result<Self, CameraError> {
        if width == 0 || height == 0 {
            return Err(CameraError::EmptyImage);
        }
        if !(view_height > 0.0 && view_height.is_finite()) {
            return Err(CameraError::BadHeight);
        }
        let [u, v, w] = look_at_frame(from, at, up)?;
        let (wf, hf) = (width as f32, height as f32);
        let half_height = 0.5 * view_height;
        let half_width = half_height * wf / hf;
        // Every ray origin lies within these bounds of look-from, coordinate by coordinate.
        if !(from.abs().max_element() + half_width + half_height).is_finite() {
            return Err(CameraError::ViewTooLarge);
        }
        Ok(OrthographicCamera {
            eye: from,
            u,
            v,
            w,
            half_width,
            half_height,
            width: wf,
            height: hf,
            origin: [wf * 0.5, hf * 0.5],
        })
    }

    /// The camera of [`OrthographicCamera::look_at`] whose image covers `window` of the
    /// plane through look-from, in world units about look-from (pbrt-v4's orthographic
    /// `screenwindow`: x to the right, y up).
    pub fn look_at_window(
        from: Vec3,
        at: Vec3,
        up: Vec3,
        window: ScreenWindow,
        (width, height): (u32, u32),
    ) -> Result<Self, CameraError> {
        let view_height = window.y[1] - window.y[0];
        if !(view_height > 0.0 && view_height.is_finite()) {
            return Err(CameraError::BadScreenWindow);
        }
        let mut c = OrthographicCamera::look_at(from, at, up, view_height, width, height)?;
        let Layout { half, origin } = window.layout(1.0, c.width, c.height)?;
        // Every ray origin lies within the window's extent of look-from.
        let reach = |[lo, hi]: [f32; 2]| lo.abs().max(hi.abs());
        if !(from.abs().max_element() + reach(window.x) + reach(window.y)).is_finite() {
            return Err(CameraError::ViewTooLarge);
        }
        [c.half_width, c.half_height] = half;
        c.origin = origin;
        Ok(c)
    }

    /// The ray through raster position (x, y): from that point of the image plane, along
    /// the view (a unit direction).
    #[inline]
    pub fn ray(&self, x: f32, y: f32) -> Ray {
        let (a, b) = self.screen(x, y);
        Ray::new(self.eye + self.u * a + self.v * b, -self.w)
    }

    /// The origins and directions of [`OrthographicCamera::ray`] for sixteen raster
    /// positions at once, the same operations lane by lane.
    #[inline(always)]
    pub(super) fn rays_lanes(&self, x: F32s, y: F32s) -> (Vec3s, Vec3s) {
        let (a, b) = self.screen(x, y);
        let origin = Vec3s::splat(self.eye) + Vec3s::splat(self.u) * a + Vec3s::splat(self.v) * b;
        (origin, Vec3s::splat(-self.w))
    }

    /// Raster point (x, y) on the image plane in world units from its centre.
    #[inline(always)]
    fn screen<T: RasterCoord>(&self, x: T, y: T) -> (T, T) {
        let half = [self.half_width, self.half_height];
        screen(half, [self.width, self.height], self.origin, x, y)
    }

    /// Look-from: the centre of the image plane (but for an off-centre screen window).
    pub fn eye(&self) -> Vec3 {
        self.eye
    }

    /// The look-at frame `[u, v, w]` ([`super::Camera::frame`]).
    pub(super) fn frame(&self) -> [Vec3; 3] {
        [self.u, self.v, self.w]
    }

    /// The view's width and height in world units.
    pub fn view_size(&self) -> [f32; 2] {
        [2.0 * self.half_width, 2.0 * self.half_height]
    }

    /// The side of one (square) pixel in world units: view height / image height.
    pub fn pixel_size(&self) -> f32 {
        2.0 * self.half_height / self.height
    }
}

#[cfg(test)]
mod tests;
