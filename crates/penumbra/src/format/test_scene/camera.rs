//! The camera commands: `camera` (the course's pinhole) and `orthocamera` *(ext)*. The last
//! of them sets the scene's camera; a thin lens with an orthographic camera is refused once
//! the file is read, at the later of the two lines, since a later `camera` or `lens 0 f`
//! would have made the pair valid.

use super::lexer::Line;
use super::ParserState;
use crate::error::{Error, Result};
use crate::scene::{BuildError, SceneBuilder};

/// Where the camera and the lens that are in force were set, for the message that refuses
/// the two together.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct CameraLines {
    /// Line of the `orthocamera` command in force (`None` after a later `camera`).
    orthographic: Option<usize>,
    /// Line of the `lens` command in force with a radius above 0.
    lens: Option<usize>,
}

impl CameraLines {
    /// Notes the `lens` command at `line`; a radius of 0 is the pinhole, no lens.
    pub(super) fn lens(&mut self, line: usize, aperture_radius: f32) {
        self.lens = (aperture_radius > 0.0).then_some(line);
    }
}

impl ParserState {
    /// Applies `l` if it is a camera command; false if it is not one.
    pub(super) fn camera_command(&mut self, l: &Line) -> Result<bool> {
        let orthographic = match l.command {
            "camera" => {
                l.expect_args("fromx fromy fromz atx aty atz upx upy upz fovy")?;
                false
            }
            "orthocamera" => {
                l.expect_args("fromx fromy fromz atx aty atz upx upy upz height")?;
                true
            }
            _ => return Ok(false),
        };
        let (from, at, up, size) = (l.vec3(0)?, l.vec3(3)?, l.vec3(6)?, l.f32(9)?);
        // The builder checks again when it builds (for its other callers); here the error
        // can still name this line.
        let checked = match orthographic {
            false => SceneBuilder::check_camera(from, at, up, size),
            true => SceneBuilder::check_orthographic_camera(from, at, up, size),
        };
        checked.map_err(|e| match e {
            BuildError::Camera(reason) => l.error(reason.to_string()),
            other => l.error(other.to_string()),
        })?;
        match orthographic {
            false => self.builder.camera(from, at, up, size),
            true => self.builder.orthographic_camera(from, at, up, size),
        }
        self.camera_lines.orthographic = orthographic.then_some(l.number);
        Ok(true)
    }

    /// At the end of the file: refuses a thin lens with an orthographic camera, naming the
    /// later of their lines.
    pub(super) fn check_camera_and_lens(&self) -> Result<()> {
        let CameraLines {
            orthographic: Some(camera),
            lens: Some(lens),
        } = self.camera_lines
        else {
            return Ok(());
        };
        let (line, command) = match camera > lens {
            true => (camera, "orthocamera"),
            false => (lens, "lens"),
        };
        Err(Error::Parse {
            file: self.file.clone(),
            line,
            command: command.into(),
            message: format!(
                "a thin lens (line {lens}) cannot be used with an orthographic camera (line \
                 {camera}): give the lens radius 0, or use `camera`"
            ),
        })
    }
}

#[cfg(test)]
mod tests;
