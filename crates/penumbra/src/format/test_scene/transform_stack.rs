//! The parser's transform stack (`pushTransform`, `popTransform` and the transform
//! commands apply to its top; `motion` commands to its shutter-close twin) and what the
//! objects declared now get from it.

use super::lexer::Line;
use super::ParserState;
use crate::error::Result;
use crate::math::Transform;
use glam::DMat4;

impl ParserState {
    /// The transform at shutter open that objects declared now are placed by.
    pub(super) fn top(&self) -> DMat4 {
        *self
            .stack
            .last()
            .expect("the stack always holds the base entry")
    }

    /// Right-multiplies the top of the stack (at shutter open and close), as OpenGL does.
    pub(super) fn apply(&mut self, m: DMat4) {
        let top = self
            .stack
            .last_mut()
            .expect("the stack always holds the base entry");
        *top *= m;
        self.apply_at_close(m);
    }

    /// Right-multiplies the shutter-close transform only: what makes objects move.
    pub(super) fn apply_at_close(&mut self, m: DMat4) {
        *self
            .close_stack
            .last_mut()
            .expect("the stack always holds the base entry") *= m;
    }

    /// Tells the builder how the objects declared now move (checked like the transform).
    pub(super) fn sync_motion(&mut self, line: &Line) -> Result<()> {
        let (open, close) = (self.top(), *self.close_stack.last().expect("base entry"));
        if open == close {
            self.builder.set_motion(None);
            return Ok(());
        }
        if !close.is_finite() || Transform::from_matrix(close).is_none() {
            return Err(line.error(
                "the transform at shutter close is singular or not finite (check the motion commands)",
            ));
        }
        self.builder.set_motion(Some((open, close)));
        Ok(())
    }

    pub(super) fn current_transform(&self, line: &Line) -> Result<Transform> {
        let m = self.top();
        if !m.is_finite() {
            return Err(line.error(
                "the current transform is not finite (its scales or translations overflowed)",
            ));
        }
        let t = Transform::from_matrix(m)
            .ok_or_else(|| line.error("the current transform is singular (a zero scale?)"))?;
        // Kept in f32 for rendering: a product of large scales can overflow there.
        if !(t.matrix().is_finite() && t.inverse().matrix().is_finite()) {
            return Err(line.error(
                "the current transform is out of single-precision range (scales or \
                 translations too large or too small)",
            ));
        }
        Ok(t)
    }
}
