//! The environment light: radiance arriving from infinitely far away, a constant colour or
//! an equirectangular (latitude-longitude) image, importance-sampled by the image's
//! luminance.
//!
//! # Orientation (the same as Mitsuba 3's `envmap` emitter)
//!
//! Directions are world directions from the shading point toward the environment; +Y is up.
//! Without rotation, the image point `(u, v)` (`u` from 0 at the left edge to 1 at the
//! right, `v` from 0 at the top edge to 1 at the bottom) lies in the direction
//!
//! ```text
//! (sin(2 pi u) sin(pi v),  cos(pi v),  -cos(2 pi u) sin(pi v))
//! ```
//!
//! (Mitsuba 3's `uv_to_direction` in `src/emitters/envmap.cpp`, the same from 3.0 to 3.9):
//! - `v = 0`, the top row of the image, is +Y (the zenith); `v = 1`, the bottom row, is -Y;
//!   `v = 1/2` is the horizon.
//! - The centre of the image (`u = v = 1/2`) faces +Z: `radiance(Vec3::Z)` is the colour at
//!   the image's centre, so that light travels along -Z.
//! - `u` runs from -Z at the left edge through +X (`u = 1/4`), +Z (the centre) and -X
//!   (`u = 3/4`) back to -Z: clockwise seen from above (from +Y).
//! - Texel centres: column `i` of `W` at `u = (i + 1/2) / W`, row `j` of `H` at
//!   `v = j / (H - 1)`, so the first and last rows sit on the poles. Radiance between them
//!   is interpolated bilinearly (periodic in `u`, clamped in `v`), as Mitsuba's texture
//!   lookup does; an image less than 2 texels wide or 3 high is first padded to that size
//!   by repeating its last column and row, as Mitsuba 3.9.1 pads it (earlier versions
//!   do not pad).
//!
//! `rotation_degrees` turns the map about +Y by the right-handed rotation
//! `R = [[cos a, 0, sin a], [0, 1, 0], [-sin a, 0, cos a]]` (map to world: the texel in map
//! direction `d` is seen in world direction `R d`, so a = 90 brings the image centre from +Z
//! to +X); this is Mitsuba's `<transform name="to_world"><rotate y="1" angle="a"/></transform>`
//! on the emitter. Seen toward a fixed world direction, the image moves from `u` to
//! `u + a / 360`.
//!
//! # Sampling
//!
//! pbrt-v3's scheme for its image infinite light: a piecewise-constant 2D distribution over
//! `(u, v)` proportional to luminance x sin(theta), mapped to directions with density
//! `pdf_uv / (2 pi^2 sin(theta))` per unit solid angle. Its cells lie between texel centres
//! (the patches of the bilinear interpolation), each weighted by the exact mean of the
//! interpolated luminance times sin(theta) over it, so that a cell is drawn wherever the
//! radiance is not zero. Within a cell the density is constant in `(u, v)` while the
//! radiance is bilinear: the density is not exactly proportional to the radiance, but a
//! sample and [`EnvironmentLight::pdf`] always agree, which is what MIS needs.

mod load;
mod mapping;
#[cfg(test)]
mod tests;

use crate::error::{Error, Result};
use crate::math::{Vec2, Vec3};
use crate::sampling::distribution::Distribution2D;
use crate::sampling::warp::{circle, uniform_cone};
use mapping::{direction_to_uv, uv_to_direction};
use std::f32::consts::{FRAC_1_PI, PI};
use std::fmt;

/// The largest width or height of an environment image, in texels.
pub const MAX_ENVIRONMENT_SIDE: usize = 32768;

/// Density of [`EnvironmentLight::sample_uniform`] per unit solid angle: 1 / (4 pi).
pub const UNIFORM_SPHERE_PDF: f32 = 0.25 * FRAC_1_PI;

/// Below this sin(theta) a direction counts as a pole, where the density per solid angle of
/// the `(u, v)` distribution is unbounded: such samples (`v` within 3.2e-7 of 0 or 1) are
/// dropped and their density is 0.
const MIN_SIN_THETA: f32 = 1e-6;

/// The narrowest image Mitsuba's `envmap` keeps; narrower ones are padded to it.
const MIN_WIDTH: usize = 2;
/// The lowest image Mitsuba's `envmap` keeps; lower ones are padded to it.
const MIN_HEIGHT: usize = 3;

/// A direction toward the environment, drawn by [`EnvironmentLight::sample`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvSample {
    /// Unit world direction from the shading point toward the environment.
    pub wi: Vec3,
    /// Radiance arriving from `wi` (scale applied).
    pub radiance: Vec3,
    /// Density of `wi` per unit solid angle (positive).
    pub pdf: f32,
}

/// Rec. 709 luminance, the weight of power and of importance sampling (as
/// [`super::emitter_power`] weighs area lights).
#[inline]
fn luminance(c: Vec3) -> f32 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}

/// An image light as stored ([`EnvironmentLight::image`]).
#[derive(Clone, Copy, Debug)]
pub struct EnvImage<'a> {
    /// Columns, after padding (at least 2).
    pub width: usize,
    /// Rows, after padding (at least 3); the first and last lie on the poles.
    pub height: usize,
    /// Radiance, scale applied, row by row from the top (+Y).
    pub texels: &'a [Vec3],
    /// Over the `width x (height - 1)` cells between texel centres, `u` shifted by half a
    /// texel: cell `(i, j)` spans columns `i` and `i + 1` (mod width), rows `j` and `j + 1`.
    pub distribution: &'a Distribution2D,
}

/// The emission of an environment light.
#[derive(Clone)]
enum Emission {
    /// The same radiance from every direction.
    Constant(Vec3),
    /// An equirectangular image.
    Image(LatLong),
}

/// An equirectangular image with its sampling distribution.
#[derive(Clone)]
struct LatLong {
    /// Columns (at least [`MIN_WIDTH`]).
    width: usize,
    /// Rows (at least [`MIN_HEIGHT`]).
    height: usize,
    /// Radiance, scale applied, row by row from the top (+Y).
    texels: Vec<Vec3>,
    /// Over the `width x (height - 1)` cells between texel centres, `u` shifted by half a
    /// texel: cell `(i, j)` spans columns `i` and `i + 1` (mod width), rows `j` and `j + 1`.
    distribution: Distribution2D,
}

impl LatLong {
    /// Half a texel in `u`: the distribution's cells start at the first column's centre.
    #[inline]
    fn half_texel(&self) -> f32 {
        0.5 / self.width as f32
    }

    /// The bilinearly interpolated radiance at image point `uv` (`u` in [0, 1), `v` in
    /// [0, 1]).
    #[inline]
    fn lookup(&self, uv: Vec2) -> Vec3 {
        let (w, h) = (self.width, self.height);
        // Column coordinate plus 1 (from 0.5 up to w + 0.5), positive so that truncation
        // is the floor (`floor` is a libm call on baseline x86-64).
        let c = (uv.x * w as f32 + 0.5).max(0.0);
        let i = (c as usize).min(w);
        let s = c - i as f32;
        // The columns on either side, wrapped (no division: `i` is at most `w`).
        let c0 = if i == 0 { w - 1 } else { i - 1 };
        let c1 = if i == w { 0 } else { i };
        let r = uv.y.clamp(0.0, 1.0) * (h - 1) as f32;
        let j = (r as usize).min(h - 2);
        let t = r - j as f32;
        let at = |row: usize, col: usize| self.texels[row * w + col];
        let top = at(j, c0) * (1.0 - s) + at(j, c1) * s;
        let bottom = at(j + 1, c0) * (1.0 - s) + at(j + 1, c1) * s;
        top * (1.0 - t) + bottom * t
    }

    /// Asks the cache for the texels that [`LatLong::lookup`] at `uv` reads (`u` may reach
    /// 1 + half a texel: it wraps).
    #[inline]
    fn prefetch(&self, uv: Vec2) {
        let (w, h) = (self.width, self.height);
        let i = ((uv.x * w as f32).max(0.0) as usize).min(2 * w - 1);
        let i = if i >= w { i - w } else { i };
        let j = ((uv.y.clamp(0.0, 1.0) * (h - 1) as f32) as usize).min(h - 2);
        crate::simd::prefetch(&self.texels[j * w + i], 1);
        crate::simd::prefetch(&self.texels[(j + 1) * w + i], 1);
    }

    /// The sampling distribution of `texels` (`width x height`, padded) and the integral of
    /// their interpolated luminance over the sphere.
    fn distribution(texels: &[Vec3], width: usize, height: usize) -> (Distribution2D, f32) {
        let rows = height - 1;
        let d_theta = PI as f64 / rows as f64;
        // The weights of a row's luminance in the mean of luminance x sin(theta) over a cell:
        // for luminance linear in theta from `a` at theta_j to `b` at theta_{j+1},
        // integral of ((a (theta_{j+1} - theta) + b (theta - theta_j)) / d) sin(theta)
        // = a (cos theta_j - s) + b (s - cos theta_{j+1}), s = (sin theta_{j+1} - sin
        // theta_j) / d, over d for the mean.
        let lum: Vec<f64> = texels.iter().map(|&c| luminance(c) as f64).collect();
        let mut func = vec![0.0f32; width * rows];
        for j in 0..rows {
            let (t0, t1) = (j as f64 * d_theta, (j + 1) as f64 * d_theta);
            let s = (t1.sin() - t0.sin()) / d_theta;
            let (w_top, w_bottom) = ((t0.cos() - s) / d_theta, (s - t1.cos()) / d_theta);
            for i in 0..width {
                let i1 = (i + 1) % width;
                let top = 0.5 * (lum[j * width + i] + lum[j * width + i1]);
                let bottom = 0.5 * (lum[(j + 1) * width + i] + lum[(j + 1) * width + i1]);
                func[j * width + i] = (w_top * top + w_bottom * bottom) as f32;
            }
        }
        let distribution = Distribution2D::new(&func, width, rows);
        // d omega = 2 pi^2 sin(theta) du dv, and the distribution's integral is the mean of
        // luminance x sin(theta) over [0, 1)^2.
        let integral = 2.0 * PI * PI * distribution.integral();
        (distribution, integral)
    }
}

/// An environment light: a constant colour or an equirectangular image, scaled and turned
/// about +Y (see the module documentation for the orientation).
#[derive(Clone)]
pub struct EnvironmentLight {
    emission: Emission,
    /// (cos a, sin a) of the rotation about +Y, map to world.
    rotation: Vec2,
    /// The rotation as given, for reports.
    rotation_degrees: f32,
    /// The scale as given, for reports (already applied to the texels).
    scale: f32,
    /// Integral of the radiance's luminance over the sphere of directions.
    luminance_integral: f32,
}

impl EnvironmentLight {
    /// The same radiance from every direction (sampled uniformly over the sphere).
    pub fn constant(radiance: Vec3) -> Self {
        EnvironmentLight {
            emission: Emission::Constant(radiance),
            rotation: Vec2::new(1.0, 0.0),
            rotation_degrees: 0.0,
            scale: 1.0,
            luminance_integral: 4.0 * PI * luminance(radiance),
        }
    }

    /// An equirectangular image of `width x height` texels, `rgb` holding linear radiance,
    /// three values a texel, row by row from the top (+Y); scaled by `scale` and turned by
    /// `rotation_degrees` about +Y. Refuses a zero or too large size
    /// ([`MAX_ENVIRONMENT_SIDE`]), a wrong number of values, NaN or infinite values and a
    /// negative or non-finite scale or rotation; negative values count as 0.
    pub fn from_texels(
        width: usize,
        height: usize,
        rgb: Vec<f32>,
        scale: f32,
        rotation_degrees: f32,
    ) -> Result<Self> {
        Self::from_named_texels(width, height, rgb, scale, rotation_degrees)
            .map_err(|m| Error::Unsupported(format!("environment map: {m}")))
    }

    /// Reads an equirectangular image, a Radiance `.hdr` (RGBE) or an OpenEXR `.exr` (its
    /// first layer with R, G and B channels, as f32; alpha is ignored), as
    /// [`EnvironmentLight::from_texels`] takes it. Every error names the file.
    pub fn load(path: &std::path::Path, scale: f32, rotation_degrees: f32) -> Result<Self> {
        let (width, height, rgb) = load::read_image(path)?;
        Self::from_named_texels(width, height, rgb, scale, rotation_degrees)
            .map_err(|m| load::invalid(path, m))
    }

    /// [`EnvironmentLight::from_texels`], its errors as bare messages.
    fn from_named_texels(
        width: usize,
        height: usize,
        mut rgb: Vec<f32>,
        scale: f32,
        rotation_degrees: f32,
    ) -> std::result::Result<Self, String> {
        check_size(width, height)?;
        if rgb.len() != 3 * width * height {
            return Err(format!(
                "{} values for {width} x {height} texels (expected {})",
                rgb.len(),
                3 * width * height
            ));
        }
        if !(scale.is_finite() && scale >= 0.0) {
            return Err(format!(
                "the scale must be a non-negative finite number, got {scale}"
            ));
        }
        if !rotation_degrees.is_finite() {
            return Err(format!(
                "the rotation must be a finite number of degrees, got {rotation_degrees}"
            ));
        }
        if let Some(k) = rgb.iter().position(|v| !v.is_finite()) {
            let texel = k / 3;
            return Err(format!(
                "texel ({}, {}) (column, row from the top) has a {} value: an environment \
                 map must be finite",
                texel % width,
                texel / width,
                if rgb[k].is_nan() { "NaN" } else { "infinite" }
            ));
        }
        for v in &mut rgb {
            *v = v.max(0.0) * scale;
        }
        let (texels, width, height) = padded(&rgb, width, height);
        let (distribution, luminance_integral) = LatLong::distribution(&texels, width, height);
        Ok(EnvironmentLight {
            emission: Emission::Image(LatLong {
                width,
                height,
                texels,
                distribution,
            }),
            rotation: circle((rotation_degrees / 360.0).rem_euclid(1.0)),
            rotation_degrees,
            scale,
            luminance_integral,
        })
    }

    /// The unit direction (in the map's frame, before any rotation) that image point `uv`
    /// of an equirectangular map shows: u across from the left edge, v down from the top
    /// edge, both in [0, 1]. For readers that resample maps of other projections into one.
    pub fn map_direction(uv: Vec2) -> Vec3 {
        uv_to_direction(uv).0
    }

    /// The linear RGB texels of an `.hdr` or `.exr` file, as [`EnvironmentLight::from_texels`]
    /// takes them (width, height, three values a texel from the top row); errors name the
    /// file.
    pub fn read_texels(path: &std::path::Path) -> Result<(usize, usize, Vec<f32>)> {
        load::read_image(path)
    }

    /// Whether the light is a constant colour.
    pub fn is_constant(&self) -> bool {
        matches!(self.emission, Emission::Constant(_))
    }

    /// The radiance of a constant light; `None` for an image.
    pub fn constant_radiance(&self) -> Option<Vec3> {
        match self.emission {
            Emission::Constant(c) => Some(c),
            Emission::Image(_) => None,
        }
    }

    /// An image light's texels and sampling distribution as stored (the GPU backend copies
    /// them); `None` for a constant light.
    pub fn image(&self) -> Option<EnvImage<'_>> {
        match &self.emission {
            Emission::Constant(_) => None,
            Emission::Image(map) => Some(EnvImage {
                width: map.width,
                height: map.height,
                texels: &map.texels,
                distribution: &map.distribution,
            }),
        }
    }

    /// (cos a, sin a) of the rotation about +Y, map to world (see the module documentation).
    pub fn rotation(&self) -> Vec2 {
        self.rotation
    }

    /// World direction `d` in the map's frame (the inverse rotation).
    #[inline]
    fn to_map(&self, d: Vec3) -> Vec3 {
        let Vec2 { x: c, y: s } = self.rotation;
        Vec3::new(c * d.x - s * d.z, d.y, s * d.x + c * d.z)
    }

    /// Map direction `d` in the world.
    #[inline]
    fn to_world(&self, d: Vec3) -> Vec3 {
        let Vec2 { x: c, y: s } = self.rotation;
        Vec3::new(c * d.x + s * d.z, d.y, c * d.z - s * d.x)
    }

    /// Radiance arriving from world direction `dir` (any length above 0), scale applied.
    #[inline]
    pub fn radiance(&self, dir: Vec3) -> Vec3 {
        match &self.emission {
            Emission::Constant(c) => *c,
            Emission::Image(map) => map.lookup(direction_to_uv(self.to_map(dir)).0),
        }
    }

    /// A direction drawn with `u` in [0, 1)^2 in proportion to the luminance (uniformly over
    /// the sphere for a constant light); `None` where the draw fell on a pole.
    #[inline]
    pub fn sample(&self, u: Vec2) -> Option<EnvSample> {
        let map = match &self.emission {
            Emission::Constant(_) => return Some(self.sample_uniform(u)),
            Emission::Image(map) => map,
        };
        let (p, pdf_uv) = map.distribution.sample_continuous(u);
        self.sample_at(map, p, pdf_uv)
    }

    /// [`EnvironmentLight::sample`] of each of `u` into `out` (as long), bit for bit, the
    /// distribution's steps taken across all of them at once
    /// ([`Distribution2D::sample_continuous_each`]).
    pub fn sample_each(&self, u: &[Vec2], out: &mut [Option<EnvSample>]) {
        assert_eq!(u.len(), out.len(), "one answer per draw");
        let map = match &self.emission {
            Emission::Constant(_) => {
                for (o, &u) in out.iter_mut().zip(u) {
                    *o = Some(self.sample_uniform(u));
                }
                return;
            }
            Emission::Image(map) => map,
        };
        let mut points = [(Vec2::ZERO, 0.0); 16];
        for (u, out) in u.chunks(16).zip(out.chunks_mut(16)) {
            let points = &mut points[..u.len()];
            map.distribution.sample_continuous_each(u, points);
            for &(p, _) in points.iter() {
                map.prefetch(Vec2::new(p.x + map.half_texel(), p.y));
            }
            for (o, &(p, pdf_uv)) in out.iter_mut().zip(points.iter()) {
                *o = self.sample_at(map, p, pdf_uv);
            }
        }
    }

    /// Asks the caches for what [`EnvironmentLight::radiance`] and [`EnvironmentLight::pdf`]
    /// read along `dir`, so that a batch of rays leaving the scene waits for its loads
    /// together rather than one ray after another.
    #[inline]
    pub fn prefetch(&self, dir: Vec3) {
        if let Emission::Image(map) = &self.emission {
            let (uv, _) = direction_to_uv(self.to_map(dir));
            map.prefetch(uv);
            let x = uv.x - map.half_texel();
            map.distribution
                .prefetch(Vec2::new(if x < 0.0 { x + 1.0 } else { x }, uv.y));
        }
    }

    /// The sample at the distribution's point `p` of density `pdf_uv`.
    #[inline]
    fn sample_at(&self, map: &LatLong, p: Vec2, pdf_uv: f32) -> Option<EnvSample> {
        let x = p.x + map.half_texel();
        let uv = Vec2::new(if x >= 1.0 { x - 1.0 } else { x }, p.y);
        let (d, sin_theta) = uv_to_direction(uv);
        if sin_theta < MIN_SIN_THETA || pdf_uv == 0.0 {
            return None;
        }
        Some(EnvSample {
            wi: self.to_world(d),
            radiance: map.lookup(uv),
            pdf: pdf_uv / (2.0 * PI * PI * sin_theta),
        })
    }

    /// The density of [`EnvironmentLight::sample`] for world direction `dir` (any length
    /// above 0), per unit solid angle.
    #[inline]
    pub fn pdf(&self, dir: Vec3) -> f32 {
        let map = match &self.emission {
            Emission::Constant(_) => return UNIFORM_SPHERE_PDF,
            Emission::Image(map) => map,
        };
        let (uv, sin_theta) = direction_to_uv(self.to_map(dir));
        if sin_theta < MIN_SIN_THETA {
            return 0.0;
        }
        let x = uv.x - map.half_texel();
        let cell = Vec2::new(if x < 0.0 { x + 1.0 } else { x }, uv.y);
        map.distribution.pdf(cell) / (2.0 * PI * PI * sin_theta)
    }

    /// A direction drawn uniformly over the sphere with `u` in [0, 1)^2, with the radiance
    /// from it: the brute-force strategy that importance sampling is checked against.
    #[inline]
    pub fn sample_uniform(&self, u: Vec2) -> EnvSample {
        let wi = uniform_cone(u, -1.0);
        EnvSample {
            wi,
            radiance: self.radiance(wi),
            pdf: UNIFORM_SPHERE_PDF,
        }
    }

    /// The density of [`EnvironmentLight::sample_uniform`]: 1 / (4 pi) everywhere.
    pub fn pdf_uniform(&self) -> f32 {
        UNIFORM_SPHERE_PDF
    }

    /// The integral over the sphere of the radiance's luminance (scale applied).
    pub fn luminance_integral(&self) -> f32 {
        self.luminance_integral
    }

    /// The power that light selection weighs this light by, for a scene within a sphere of
    /// radius `scene_radius`, in the measure of [`super::emitter_power`] (luminance x area,
    /// which is pbrt-v4's `DiffuseAreaLight::Phi` without its factor pi). pbrt-v4 gives an
    /// infinite light the flux through a disk of the scene's radius, pi r^2 times the
    /// integral of the radiance over the sphere (`ImageInfiniteLight::Phi`;
    /// `UniformInfiniteLight::Phi` = 4 pi^2 r^2 L), so here r^2 times that integral in
    /// luminance.
    pub fn power(&self, scene_radius: f32) -> f32 {
        scene_radius * scene_radius * self.luminance_integral
    }

    /// Bytes held on the heap: the texels and the sampling distribution.
    pub fn memory_bytes(&self) -> usize {
        match &self.emission {
            Emission::Constant(_) => 0,
            Emission::Image(map) => {
                map.texels.capacity() * std::mem::size_of::<Vec3>()
                    + map.distribution.memory_bytes()
            }
        }
    }
}

impl fmt::Debug for EnvironmentLight {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut s = f.debug_struct("EnvironmentLight");
        match &self.emission {
            Emission::Constant(c) => s.field("constant", c),
            Emission::Image(map) => s
                .field("width", &map.width)
                .field("height", &map.height)
                .field("scale", &self.scale)
                .field("rotation_degrees", &self.rotation_degrees),
        };
        s.field("luminance_integral", &self.luminance_integral)
            .field("memory_bytes", &self.memory_bytes())
            .finish()
    }
}

/// Refuses an image size of zero or over [`MAX_ENVIRONMENT_SIDE`].
fn check_size(width: usize, height: usize) -> std::result::Result<(), String> {
    if width == 0 || height == 0 {
        return Err(format!(
            "an image of {width} x {height} texels has no texels"
        ));
    }
    if width > MAX_ENVIRONMENT_SIDE || height > MAX_ENVIRONMENT_SIDE {
        return Err(format!(
            "an image of {width} x {height} texels is too large (at most \
             {MAX_ENVIRONMENT_SIDE} a side)"
        ));
    }
    Ok(())
}

/// The texels of `rgb` (`width x height`), padded to at least [`MIN_WIDTH`] x
/// [`MIN_HEIGHT`] by repeating the last column and row (as Mitsuba's `Bitmap::pad_to`), with
/// the padded size.
fn padded(rgb: &[f32], width: usize, height: usize) -> (Vec<Vec3>, usize, usize) {
    let (w, h) = (width.max(MIN_WIDTH), height.max(MIN_HEIGHT));
    let mut texels = Vec::with_capacity(w * h);
    for y in 0..h {
        let row = y.min(height - 1);
        for x in 0..w {
            let k = 3 * (row * width + x.min(width - 1));
            texels.push(Vec3::new(rgb[k], rgb[k + 1], rgb[k + 2]));
        }
    }
    (texels, w, h)
}
