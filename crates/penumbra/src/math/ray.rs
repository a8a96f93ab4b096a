use glam::Vec3;

/// A ray `origin + t * dir` for `t` in `(t_min, t_max)`.
///
/// `dir` need not be unit length; intersection routines return `t` in units of `dir`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct Ray {
    /// Start point.
    pub origin: Vec3,
    /// Direction (not necessarily normalised).
    pub dir: Vec3,
    /// Hits at or below this parameter are ignored.
    pub t_min: f32,
    /// Hits at or beyond this parameter are ignored.
    pub t_max: f32,
    /// When the ray is cast, within the camera's shutter interval (motion blur); 0 for
    /// scenes without motion.
    pub time: f32,
}

impl Ray {
    /// A ray over `(0, inf)`.
    #[inline]
    pub fn new(origin: Vec3, dir: Vec3) -> Self {
        Ray {
            origin,
            dir,
            t_min: 0.0,
            t_max: f32::INFINITY,
            time: 0.0,
        }
    }

    /// A ray over `(0, t_max)`.
    #[inline]
    pub fn segment(origin: Vec3, dir: Vec3, t_max: f32) -> Self {
        Ray {
            origin,
            dir,
            t_min: 0.0,
            t_max,
            time: 0.0,
        }
    }

    /// The same ray cast at `time`.
    #[inline]
    pub fn at_time(self, time: f32) -> Self {
        Ray { time, ..self }
    }

    /// The point at parameter `t`.
    #[inline]
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + self.dir * t
    }
}
