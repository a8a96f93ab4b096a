//! Cameras: how a point on the image plane (and a point on the lens) becomes a primary ray.

use crate::math::lanes::{F32s, Vec3s};
use crate::math::{Ray, Vec2, Vec3};
use crate::sampling::warp::{concentric_disk, concentric_disk_lanes};
use crate::texture::RayCone;
use std::ops::{Div, Sub};

mod orthographic;

pub use orthographic::OrthographicCamera;

/// The camera of a scene: a closed set, matched once per camera ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Camera {
    /// Every ray starts at the eye: everything is in focus.
    Pinhole(PinholeCamera),
    /// Rays start on a lens disk and meet on the plane of focus (depth of field).
    ThinLens(ThinLensCamera),
    /// Parallel rays along the view direction: sizes do not change with distance.
    Orthographic(OrthographicCamera),
}

impl Camera {
    /// The angle between the rays through neighbouring pixel centres at the image centre:
    /// the spread of a ray cone per pixel (Akenine-Moller et al. 2019); 0 for the
    /// orthographic camera, whose rays are parallel.
    pub fn pixel_spread(&self) -> f32 {
        let p = match self {
            Camera::Pinhole(p) => p,
            Camera::ThinLens(t) => &t.pinhole,
            Camera::Orthographic(_) => return 0.0,
        };
        (2.0 * p.tan_half_fovy / p.height).atan()
    }

    /// The ray cone of a camera ray at its origin: width 0 at a pinhole (the thin lens's
    /// cones are taken as the pinhole's) spreading at [`Camera::pixel_spread`]; an
    /// orthographic pixel's world size, spreading not at all.
    pub fn pixel_cone(&self) -> RayCone {
        match self {
            Camera::Orthographic(c) => RayCone::parallel(c.pixel_size()),
            _ => RayCone::camera(self.pixel_spread()),
        }
    }

    /// The ray through raster position (x, y), from lens position `lens` in [0, 1)^2 (used by
    /// the thin lens only).
    #[inline]
    pub fn ray(&self, x: f32, y: f32, lens: Vec2) -> Ray {
        match self {
            Camera::Pinhole(c) => c.ray(x, y),
            Camera::ThinLens(c) => c.ray(x, y, lens),
            Camera::Orthographic(c) => c.ray(x, y),
        }
    }

    /// [`Camera::ray`] of sixteen raster positions and lens positions at once, bit for
    /// bit: origins and directions per lane, in lane arithmetic.
    #[inline(always)]
    pub fn rays_lanes(&self, x: F32s, y: F32s, lens: [F32s; 2]) -> (Vec3s, Vec3s) {
        match self {
            Camera::Pinhole(c) => (Vec3s::splat(c.eye), c.directions(x, y)),
            Camera::ThinLens(c) => c.rays_lanes(x, y, lens),
            Camera::Orthographic(c) => c.rays_lanes(x, y),
        }
    }

    /// Whether rays depend on a lens sample.
    #[inline]
    pub fn has_lens(&self) -> bool {
        matches!(self, Camera::ThinLens(_))
    }

    /// The look-from point: the pinhole, the lens centre, or the centre of the orthographic
    /// camera's image plane (where its central ray starts; its other rays start elsewhere).
    pub fn eye(&self) -> Vec3 {
        match self {
            Camera::Pinhole(c) => c.eye(),
            Camera::ThinLens(c) => c.pinhole.eye(),
            Camera::Orthographic(c) => c.eye(),
        }
    }

    /// The look-at frame `[u, v, w]`: right, up and backward (the view is along -w), as
    /// built from look-from, look-at and the up vector.
    pub fn frame(&self) -> [Vec3; 3] {
        match self {
            Camera::Pinhole(c) | Camera::ThinLens(ThinLensCamera { pinhole: c, .. }) => {
                [c.u, c.v, c.w]
            }
            Camera::Orthographic(c) => c.frame(),
        }
    }

    /// The vertical field of view in degrees of a perspective camera (pinhole or thin lens).
    pub fn fovy_degrees(&self) -> Option<f64> {
        match self {
            Camera::Pinhole(p) | Camera::ThinLens(ThinLensCamera { pinhole: p, .. }) => {
                Some(p.fovy_degrees())
            }
            Camera::Orthographic(_) => None,
        }
    }

    /// The thin lens, for a thin-lens camera.
    pub fn lens(&self) -> Option<ThinLens> {
        match self {
            Camera::ThinLens(c) => Some(c.lens),
            _ => None,
        }
    }

    /// The kind of camera in words, for reports: `pinhole`, `thin lens` or `orthographic`.
    pub fn kind_name(&self) -> &'static str {
        match self {
            Camera::Pinhole(_) => "pinhole",
            Camera::ThinLens(_) => "thin lens",
            Camera::Orthographic(_) => "orthographic",
        }
    }
}

impl std::fmt::Display for Camera {
    /// The kind and its size: the vertical field of view, or the orthographic view's extent.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let kind = self.kind_name();
        match self {
            Camera::Pinhole(p) | Camera::ThinLens(ThinLensCamera { pinhole: p, .. }) => {
                write!(f, "{kind}, fovy {:.2} degrees", p.fovy_degrees())
            }
            Camera::Orthographic(c) => {
                let [w, h] = c.view_size();
                write!(f, "{kind}, view {w} x {h} (world units)")
            }
        }
    }
}

/// A raster coordinate: one (`f32`) or sixteen ([`F32s`]), for [`screen`].
trait RasterCoord: Sub<f32, Output = Self> + Div<f32, Output = Self> + Sized {
    /// `k * self`, in that order.
    fn scaled_by(self, k: f32) -> Self;
    /// `k - self`, in that order.
    fn subtracted_from(self, k: f32) -> Self;
}

impl RasterCoord for f32 {
    #[inline(always)]
    fn scaled_by(self, k: f32) -> f32 {
        k * self
    }
    #[inline(always)]
    fn subtracted_from(self, k: f32) -> f32 {
        k - self
    }
}

impl RasterCoord for F32s {
    #[inline(always)]
    fn scaled_by(self, k: f32) -> F32s {
        k * self
    }
    #[inline(always)]
    fn subtracted_from(self, k: f32) -> F32s {
        k - self
    }
}

/// The screen coordinates (alpha, beta) of raster point (x, y) on an image of `size`
/// pixels whose screen origin (where the view axis meets the image plane) lies at raster
/// point `origin`, and whose half width and half height span `half` on the screen: alpha
/// grows to the right, beta up. One expression for a point and for sixteen lanes, so that
/// their bits agree.
#[inline(always)]
fn screen<T: RasterCoord>(half: [f32; 2], size: [f32; 2], origin: [f32; 2], x: T, y: T) -> (T, T) {
    let (centre_x, centre_y) = (size[0] * 0.5, size[1] * 0.5);
    let alpha = (x - origin[0]).scaled_by(half[0]) / centre_x;
    let beta = y.subtracted_from(origin[1]).scaled_by(half[1]) / centre_y;
    (alpha, beta)
}

/// The part of the image plane that the image covers, in units of the tangent of half the
/// field of view (pbrt's `screenwindow`): the image's left and right edges at `x[0]` and
/// `x[1]`, its bottom and top at `y[0]` and `y[1]`. Without one the image is centred on the
/// view axis, the field of view spanning its height.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScreenWindow {
    /// Left and right edges.
    pub x: [f32; 2],
    /// Bottom and top edges.
    pub y: [f32; 2],
}

impl ScreenWindow {
    /// Whether both spans are finite and of positive width.
    pub fn is_valid(&self) -> bool {
        let span = |[lo, hi]: [f32; 2]| lo.is_finite() && hi.is_finite() && hi - lo > 0.0;
        span(self.x) && span(self.y)
    }

    /// The window on an image of `width x height` pixels, screen units `unit` long: the
    /// half extents of the image on the screen and the raster point of screen (0, 0), as
    /// [`screen`] takes them. Screen x runs from `x[0]` at raster 0 to `x[1]` at the width,
    /// screen y from `y[1]` at raster 0 down to `y[0]` at the height (pbrt-v4's raster
    /// from screen). Refused where the window is not valid or the result not finite.
    fn layout(&self, unit: f32, width: f32, height: f32) -> Result<Layout, CameraError> {
        if !self.is_valid() {
            return Err(CameraError::BadScreenWindow);
        }
        let ([x0, x1], [y0, y1]) = (self.x, self.y);
        let layout = Layout {
            half: [0.5 * (x1 - x0) * unit, 0.5 * (y1 - y0) * unit],
            origin: [-x0 / (x1 - x0) * width, y1 / (y1 - y0) * height],
        };
        // A span of positive f32 width can still overflow or vanish once scaled.
        let finite = [layout.half, layout.origin]
            .concat()
            .iter()
            .all(|v| v.is_finite());
        if !(finite && layout.half[0] > 0.0 && layout.half[1] > 0.0) {
            return Err(CameraError::BadScreenWindow);
        }
        Ok(layout)
    }
}

/// Where an image lies on the screen plane: what [`screen`] takes besides the image size.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Layout {
    /// Half the image's width and height on the screen.
    half: [f32; 2],
    /// The raster point of screen (0, 0), where the view axis meets the image plane.
    origin: [f32; 2],
}

/// The look-at frame of every camera: w = normalize(from - at), u = normalize(up x w),
/// v = w x u (the view looks along -w, with v up and u to the right).
fn look_at_frame(from: Vec3, at: Vec3, up: Vec3) -> Result<[Vec3; 3], CameraError> {
    let a = from - at;
    if !(a.length_squared() > 0.0) {
        return Err(CameraError::NoViewDirection);
    }
    let w = a.normalize();
    let ux = up.cross(w);
    if !(ux.length_squared() > 1e-12 * up.length_squared()) {
        return Err(CameraError::UpParallelToView);
    }
    let u = ux.normalize();
    Ok([u, w.cross(u), w])
}

/// A thin lens (`lens` command): aperture radius and focus distance in scene units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThinLens {
    /// Radius of the lens disk; 0 is a pinhole.
    pub aperture_radius: f32,
    /// Distance from the eye, along the view direction, of the plane that is in focus.
    pub focus_distance: f32,
}

/// The course camera with a thin lens in place of the pinhole (Cook 1984, pbrt-v4 5.2.3):
/// the ray of raster point (x, y) through the lens point leaves from that point toward where
/// the pinhole ray meets the plane of focus. Points on that plane are sharp; a point at
/// distance z is blurred into a circle of diameter `2 R |z - f| / z` on the plane of focus.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThinLensCamera {
    pinhole: PinholeCamera,
    lens: ThinLens,
}

impl ThinLensCamera {
    /// The pinhole camera given a lens.
    pub fn new(pinhole: PinholeCamera, lens: ThinLens) -> Self {
        ThinLensCamera { pinhole, lens }
    }

    /// The lens (aperture and focus distance).
    pub fn lens(&self) -> ThinLens {
        self.lens
    }

    /// The ray through raster position (x, y) and lens position `lens` in [0, 1)^2.
    #[inline]
    pub fn ray(&self, x: f32, y: f32, lens: Vec2) -> Ray {
        let c = &self.pinhole;
        let centre = c.ray(x, y);
        // Where the pinhole ray meets the plane of focus (perpendicular to the view).
        let focus = c.eye + centre.dir * (self.lens.focus_distance / -centre.dir.dot(c.w));
        let d = concentric_disk(lens) * self.lens.aperture_radius;
        let origin = c.eye + c.u * d.x + c.v * d.y;
        Ray::new(origin, (focus - origin).normalize())
    }

    /// The origins and directions of [`ThinLensCamera::ray`] for sixteen raster and lens
    /// positions at once, the same operations lane by lane.
    #[inline(always)]
    fn rays_lanes(&self, x: F32s, y: F32s, lens: [F32s; 2]) -> (Vec3s, Vec3s) {
        let c = &self.pinhole;
        let centre = c.directions(x, y);
        let eye = Vec3s::splat(c.eye);
        let focus = eye + centre * (self.lens.focus_distance / -centre.dot(Vec3s::splat(c.w)));
        let (dx, dy) = concentric_disk_lanes(lens);
        let r = self.lens.aperture_radius;
        let origin = eye + Vec3s::splat(c.u) * (dx * r) + Vec3s::splat(c.v) * (dy * r);
        (origin, (focus - origin).normalize())
    }
}

/// The course's pinhole camera, as in `gluLookAt` plus a vertical field of view.
///
/// Raster coordinates run from (0, 0) at the top-left corner of the image to (width, height);
/// pixel (i, j) (row i, column j) has its centre at (j + 0.5, i + 0.5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PinholeCamera {
    eye: Vec3,
    u: Vec3,
    v: Vec3,
    w: Vec3,
    tan_half_fovx: f32,
    tan_half_fovy: f32,
    width: f32,
    height: f32,
    /// Raster point of the view axis (the image's centre but for a screen window).
    origin: [f32; 2],
}

/// Why camera parameters were refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CameraError {
    /// Look-from and look-at are the same point.
    NoViewDirection,
    /// The up vector is zero or parallel to the view direction.
    UpParallelToView,
    /// The field of view is not strictly between 0 and 180 degrees.
    BadFov,
    /// A zero image dimension.
    EmptyImage,
    /// The orthographic view height is not a positive finite number.
    BadHeight,
    /// The orthographic view's corners are beyond single precision.
    ViewTooLarge,
    /// A screen window of no width or height, or not finite.
    BadScreenWindow,
}

impl std::fmt::Display for CameraError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            CameraError::NoViewDirection => "look-from and look-at are the same point",
            CameraError::UpParallelToView => "up vector is zero or parallel to the view direction",
            CameraError::BadFov => "fovy must be between 0 and 180 degrees (exclusive)",
            CameraError::EmptyImage => "image width and height must be positive",
            CameraError::BadHeight => "the view height must be a positive finite number",
            CameraError::BadScreenWindow => {
                "the screen window must have a finite positive width and height"
            }
            CameraError::ViewTooLarge => {
                "the view's corners (height x aspect ratio about look-from) are not finite"
            }
        })
    }
}

impl PinholeCamera {
    /// Builds the camera frame: w = normalize(from - at), u = normalize(up x w), v = w x u.
    pub fn look_at(
        from: Vec3,
        at: Vec3,
        up: Vec3,
        fovy_degrees: f32,
        width: u32,
        height: u32,
    ) -> Result<Self, CameraError> {
        if width == 0 || height == 0 {
            return Err(CameraError::EmptyImage);
        }
        if !(fovy_degrees > 0.0 && fovy_degrees < 180.0) {
            return Err(CameraError::BadFov);
        }
        let [u, v, w] = look_at_frame(from, at, up)?;
        let tan_half_fovy = (fovy_degrees.to_radians() * 0.5).tan();
        let (wf, hf) = (width as f32, height as f32);
        Ok(PinholeCamera {
            eye: from,
            u,
            v,
            w,
            tan_half_fovx: tan_half_fovy * wf / hf,
            tan_half_fovy,
            width: wf,
            height: hf,
            origin: [wf * 0.5, hf * 0.5],
        })
    }

    /// [`PinholeCamera::look_at`] whose image covers `window` of the image plane (a lens
    /// shift where it is off the view axis), the window in units of the tangent of half of
    /// `fov_degrees`.
    pub fn look_at_window(
        from: Vec3,
        at: Vec3,
        up: Vec3,
        fov_degrees: f32,
        window: ScreenWindow,
        (width, height): (u32, u32),
    ) -> Result<Self, CameraError> {
        let mut c = PinholeCamera::look_at(from, at, up, fov_degrees, width, height)?;
        let unit = (fov_degrees.to_radians() * 0.5).tan();
        let Layout { half, origin } = window.layout(unit, c.width, c.height)?;
        [c.tan_half_fovx, c.tan_half_fovy] = half;
        c.origin = origin;
        Ok(c)
    }

    /// The ray through raster position (x, y), with a unit direction.
    #[inline]
    pub fn ray(&self, x: f32, y: f32) -> Ray {
        let (alpha, beta) = self.screen(x, y);
        Ray::new(
            self.eye,
            (self.u * alpha + self.v * beta - self.w).normalize(),
        )
    }

    /// The directions of [`PinholeCamera::ray`] through sixteen raster positions at once,
    /// the same operations lane by lane.
    #[inline(always)]
    fn directions(&self, x: F32s, y: F32s) -> Vec3s {
        let (alpha, beta) = self.screen(x, y);
        (Vec3s::splat(self.u) * alpha + Vec3s::splat(self.v) * beta - Vec3s::splat(self.w))
            .normalize()
    }

    /// Raster point (x, y) on the image plane at distance 1: [`screen`] with the field of view.
    #[inline(always)]
    fn screen<T: RasterCoord>(&self, x: T, y: T) -> (T, T) {
        let half = [self.tan_half_fovx, self.tan_half_fovy];
        screen(half, [self.width, self.height], self.origin, x, y)
    }

    /// The eye point.
    pub fn eye(&self) -> Vec3 {
        self.eye
    }

    /// The vertical field of view in degrees (from its tangent, so within rounding of what
    /// was given).
    pub fn fovy_degrees(&self) -> f64 {
        2.0 * f64::from(self.tan_half_fovy).atan().to_degrees()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cam() -> PinholeCamera {
        PinholeCamera::look_at(
            Vec3::new(0.0, 0.0, 5.0),
            Vec3::ZERO,
            Vec3::Y,
            90.0,
            200,
            100,
        )
        .unwrap()
    }

    #[test]
    fn centre_ray_looks_at_target() {
        let r = cam().ray(100.0, 50.0);
        assert!((r.dir - -Vec3::Z).length() < 1e-6);
    }

    #[test]
    fn corners_follow_fov_and_aspect() {
        // fovy 90: top edge at 45 degrees up; fovx from the 2:1 aspect: tan = 2.
        let top = cam().ray(100.0, 0.0).dir;
        assert!((top.y / -top.z - 1.0).abs() < 1e-6);
        let right = cam().ray(200.0, 50.0).dir;
        assert!((right.x / -right.z - 2.0).abs() < 1e-5);
        // Image y runs down, world up is +y.
        assert!(cam().ray(100.0, 99.0).dir.y < 0.0);
    }

    #[test]
    fn up_need_not_be_perpendicular() {
        let c =
            PinholeCamera::look_at(Vec3::new(0.0, -4.0, 4.0), Vec3::ZERO, Vec3::Y, 45.0, 10, 10)
                .unwrap();
        let r = c.ray(5.0, 5.0);
        assert!((r.dir - Vec3::new(0.0, 4.0, -4.0).normalize()).length() < 1e-6);
    }

    /// A camera looking down -z from the origin whose 40 x 20 image covers the screen window
    /// [0, 2] x [-0.5, 0.5] in units of tan(30 degrees).
    fn shifted() -> PinholeCamera {
        let window = ScreenWindow {
            x: [0.0, 2.0],
            y: [-0.5, 0.5],
        };
        PinholeCamera::look_at_window(Vec3::ZERO, -Vec3::Z, Vec3::Y, 60.0, window, (40, 20))
            .unwrap()
    }

    #[test]
    fn a_screen_window_shifts_the_image_on_the_image_plane() {
        // Raster (x, y) sees screen (x0 + x / W (x1 - x0), y1 - y / H (y1 - y0)) times the
        // unit tan(30 degrees), on the plane one unit ahead: here (x / 20, 0.5 - y / 20).
        let t = 30f32.to_radians().tan();
        let c = shifted();
        for (x, y) in [(0.0f32, 0.0f32), (40.0, 20.0), (20.0, 5.0), (3.0, 17.0)] {
            let d = c.ray(x, y).dir;
            let want = Vec3::new(x / 20.0 * t, (0.5 - y / 20.0) * t, -1.0).normalize();
            assert!((d - want).length() < 1e-6, "({x}, {y}): {d} vs {want}");
        }
        // The centred window of the image's aspect is the camera without one.
        let centred = ScreenWindow {
            x: [-2.0, 2.0],
            y: [-1.0, 1.0],
        };
        let a =
            PinholeCamera::look_at_window(Vec3::ZERO, -Vec3::Z, Vec3::Y, 60.0, centred, (40, 20))
                .unwrap();
        let b = PinholeCamera::look_at(Vec3::ZERO, -Vec3::Z, Vec3::Y, 60.0, 40, 20).unwrap();
        for (x, y) in [(0.0f32, 0.0f32), (13.0, 7.5), (40.0, 20.0)] {
            assert!((a.ray(x, y).dir - b.ray(x, y).dir).length() < 1e-6);
        }
        for bad in [
            [1.0, 1.0],
            [2.0, -1.0],
            [f32::NAN, 1.0],
            [0.0, f32::INFINITY],
        ] {
            let w = ScreenWindow {
                x: bad,
                y: [-1.0, 1.0],
            };
            let e = PinholeCamera::look_at_window(Vec3::ZERO, -Vec3::Z, Vec3::Y, 60.0, w, (4, 4));
            assert_eq!(e.unwrap_err(), CameraError::BadScreenWindow, "{bad:?}");
        }
    }

    #[test]
    fn shifted_rays_in_lanes_are_the_rays_one_at_a_time_bit_for_bit() {
        let lens = ThinLens {
            aperture_radius: 0.1,
            focus_distance: 3.0,
        };
        let mut rng = crate::sampling::Pcg32::new(5, 3);
        for camera in [
            Camera::Pinhole(shifted()),
            Camera::ThinLens(ThinLensCamera::new(shifted(), lens)),
        ] {
            for _ in 0..10 {
                let mut draw = |scale: f32| F32s(std::array::from_fn(|_| rng.next_f32() * scale));
                let (x, y) = (draw(40.0), draw(20.0));
                let lens = [draw(1.0), draw(1.0)];
                let (origins, dirs) = camera.rays_lanes(x, y, lens);
                for k in 0..16 {
                    let ray = camera.ray(x.0[k], y.0[k], Vec2::new(lens[0].0[k], lens[1].0[k]));
                    assert_eq!((origins.lane(k), dirs.lane(k)), (ray.origin, ray.dir));
                }
            }
        }
    }

    #[test]
    fn degenerate_cameras_are_refused() {
        let e = |f, a, u, fov| PinholeCamera::look_at(f, a, u, fov, 10, 10).unwrap_err();
        assert_eq!(
            e(Vec3::ONE, Vec3::ONE, Vec3::Y, 45.0),
            CameraError::NoViewDirection
        );
        assert_eq!(
            e(Vec3::Y, Vec3::ZERO, Vec3::Y, 45.0),
            CameraError::UpParallelToView
        );
        assert_eq!(e(Vec3::Z, Vec3::ZERO, Vec3::Y, 180.0), CameraError::BadFov);
    }
}
