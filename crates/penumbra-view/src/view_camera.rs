//! The viewer's camera: look-from, look-at, up and a projection as the page moves them,
//! made into the library's [`Camera`] at any image size, and written as `.test` lines whose
//! numbers read back as the same f32 values (so `penumbra render` of those lines renders
//! through the very camera the viewer used).

use penumbra::camera::{Camera, CameraError, OrthographicCamera, PinholeCamera, ThinLens};
use penumbra::math::{Ray, Vec3};
use penumbra::scene::Scene;
use serde::{Deserialize, Serialize};

/// How the camera projects.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Projection {
    /// Perspective with this vertical field of view in degrees, through a pinhole or, with
    /// an aperture above 0, a thin lens.
    Perspective {
        /// Vertical field of view in degrees.
        fovy: f32,
        /// Radius of the lens (0: a pinhole).
        aperture: f32,
        /// Distance of the plane in focus along the view.
        focus: f32,
    },
    /// Parallel rays over a view this many world units high.
    Orthographic {
        /// Height of the view in world units.
        height: f32,
    },
}

/// A camera as the page moves it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ViewCamera {
    /// Look-from.
    pub from: [f32; 3],
    /// Look-at: the point the camera orbits.
    pub at: [f32; 3],
    /// The up vector.
    pub up: [f32; 3],
    /// The projection.
    pub projection: Projection,
}

impl ViewCamera {
    /// The parameters of a scene's camera: its eye, frame and field of view (or view
    /// height), looking at the first surface on its central ray (or, where it sees none, at
    /// the distance of the scene's bounds' centre along the view).
    pub fn of_scene(scene: &Scene) -> ViewCamera {
        let camera = &scene.camera;
        let [_, v, w] = camera.frame();
        let eye = camera.eye();
        let forward = -w;
        let hit = scene.intersect(&Ray::new(eye, forward)).map(|h| h.t);
        let centre = scene.bounds().center();
        let fallback = (centre - eye).dot(forward).abs().max(1e-3);
        let distance = hit
            .filter(|t| t.is_finite() && *t > 1e-4)
            .unwrap_or(fallback);
        let projection = match (camera.fovy_degrees(), camera) {
            (_, Camera::Orthographic(c)) => Projection::Orthographic {
                height: c.view_size()[1],
            },
            (fovy, _) => {
                let lens = camera.lens();
                Projection::Perspective {
                    fovy: fovy.unwrap_or(45.0) as f32,
                    aperture: lens.map_or(0.0, |l| l.aperture_radius),
                    focus: lens.map_or(distance, |l| l.focus_distance),
                }
            }
        };
        ViewCamera {
            from: eye.to_array(),
            at: (eye + forward * distance).to_array(),
            up: v.to_array(),
            projection,
        }
    }

    /// The camera for a `width x height` image, or why these parameters make none.
    pub fn camera(&self, width: u32, height: u32) -> Result<Camera, CameraError> {
        let (from, at, up) = (self.from.into(), self.at.into(), self.up.into());
        let finite = |v: Vec3| v.is_finite();
        if !(finite(from) && finite(at) && finite(up) && finite(from - at)) {
            return Err(CameraError::NoViewDirection);
        }
        match self.projection {
            Projection::Perspective {
                fovy,
                aperture,
                focus,
            } => {
                let pinhole = PinholeCamera::look_at(from, at, up, fovy, width, height)?;
                let lens_valid = aperture.is_finite() && focus.is_finite() && focus > 0.0;
                Ok(match aperture > 0.0 && lens_valid {
                    true => Camera::ThinLens(penumbra::camera::ThinLensCamera::new(
                        pinhole,
                        ThinLens {
                            aperture_radius: aperture,
                            focus_distance: focus,
                        },
                    )),
                    false => Camera::Pinhole(pinhole),
                })
            }
            Projection::Orthographic { height: view } => Ok(Camera::Orthographic(
                OrthographicCamera::look_at(from, at, up, view, width, height)?,
            )),
        }
    }

    /// The `.test` lines of this camera: `camera` (or `orthocamera`) and `lens`, each
    /// number written so that the reader gets back the same f32.
    pub fn test_lines(&self) -> String {
        let v = |a: [f32; 3]| a.map(exact).join(" ");
        let (from, at, up) = (v(self.from), v(self.at), v(self.up));
        match self.projection {
            Projection::Perspective {
                fovy,
                aperture,
                focus,
            } => {
                let mut text = format!("camera {from} {at} {up} {}\n", exact(fovy));
                // A lens of radius 0 is the pinhole; it is written so that a lens earlier
                // in the file does not stay in force.
                let focus = if focus > 0.0 { focus } else { 1.0 };
                text += &format!("lens {} {}\n", exact(aperture.max(0.0)), exact(focus));
                text
            }
            Projection::Orthographic { height } => {
                format!("orthocamera {from} {at} {up} {}\n", exact(height))
            }
        }
    }
}

/// `x` as text that the `.test` reader (which parses f64 and rounds to f32) reads back as
/// `x`: Rust's shortest round-trip form, or, where rounding through f64 would move it, the
/// f64 form of the same value (exact in f64).
pub fn exact(x: f32) -> String {
    let short = format!("{x}");
    match short.parse::<f64>() {
        Ok(back) if back as f32 == x => short,
        _ => format!("{}", f64::from(x)),
    }
}

#[cfg(test)]
mod tests;
