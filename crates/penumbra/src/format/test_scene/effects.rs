//! Distributed ray tracing extension commands *(ext)*: sampler, pixel filter, thin lens,
//! shutter and object motion.

use super::lexer::Line;
use super::ParserState;
use crate::camera::ThinLens;
use crate::error::Result;
use crate::math::elementary;
use crate::sampling::{PixelFilter, SamplerKind};

impl ParserState {
    /// Applies `l` if it is one of these commands; false if it is not one.
    pub(super) fn effect_command(&mut self, l: &Line) -> Result<bool> {
        match l.command {
            "sampler" => {
                l.expect_args("stratified|sobol")?;
                let names = SamplerKind::ALL.map(SamplerKind::name);
                self.builder.settings.sampler = SamplerKind::ALL[l.keyword(0, &names)?];
            }
            "filter" => {
                if l.args.len() == 2 {
                    l.expect_args("box|tent|gaussian|mitchell radius")?;
                } else {
                    l.expect_args("box|tent|gaussian|mitchell")?;
                }
                let mut f = PixelFilter::named(l.keyword(0, &PixelFilter::NAMES)?);
                if l.args.len() == 2 {
                    let r = l.f32(1)?;
                    if !(r > 0.0 && r <= 16.0) {
                        return Err(
                            l.error(format!("filter radius must be in (0, 16] pixels, got {r}"))
                        );
                    }
                    f = f.with_radius(r);
                }
                self.builder.settings.filter = f;
            }
            "lens" => {
                l.expect_args("aperture_radius focus_distance")?;
                let (aperture_radius, focus_distance) = (l.f32(0)?, l.f32(1)?);
                if aperture_radius < 0.0 {
                    return Err(l.error(format!(
                        "aperture radius must not be negative, got {aperture_radius}"
                    )));
                }
                if focus_distance <= 0.0 {
                    return Err(l.error(format!(
                        "focus distance must be positive, got {focus_distance}"
                    )));
                }
                self.builder.settings.lens = Some(ThinLens {
                    aperture_radius,
                    focus_distance,
                });
                self.camera_lines.lens(l.number, aperture_radius);
            }
            "shutter" => {
                l.expect_args("open close")?;
                let (open, close) = (l.f32(0)?, l.f32(1)?);
                if close < open {
                    return Err(l.error(format!(
                        "the shutter closes ({close}) before it opens ({open})"
                    )));
                }
                self.builder.settings.shutter = [open, close];
            }
            "motionTranslate" => {
                l.expect_args("x y z")?;
                let v = l.dvec3(0)?;
                self.apply_at_close(elementary::translate(v.x, v.y, v.z));
            }
            "motionRotate" => {
                l.expect_args("axisx axisy axisz degrees")?;
                let degrees = l.number(3)?;
                if degrees.abs() >= 180.0 {
                    return Err(l.error(format!(
                        "a motion rotates by less than 180 degrees (interpolated along the \
                         shorter arc), got {degrees}: split the motion into steps"
                    )));
                }
                let r = elementary::rotate(l.dvec3(0)?, degrees)
                    .ok_or_else(|| l.error("rotation axis must not be zero"))?;
                self.apply_at_close(r);
            }
            "motionScale" => {
                l.expect_args("x y z")?;
                let v = l.dvec3(0)?;
                if v.x <= 0.0 || v.y <= 0.0 || v.z <= 0.0 {
                    return Err(l.error(
                        "motion scale factors must be positive (the object cannot pass through \
                         zero size while it moves)",
                    ));
                }
                self.apply_at_close(elementary::scale(v.x, v.y, v.z));
            }
            _ => return Ok(false),
        }
        Ok(true)
    }
}

#[cfg(test)]
mod tests {
    use crate::camera::ThinLens;
    use crate::format::test_scene::tests::assert_errors_name_their_lines;
    use crate::format::test_scene::{parse, ParseOptions};
    use crate::sampling::{PixelFilter, SamplerKind};

    const HEAD: &str = "size 4 4\ncamera 0 0 5 0 0 0 0 1 0 45\n";

    #[test]
    fn settings_are_read() {
        let text = format!(
            "{HEAD}sampler sobol\nfilter gaussian 2\nlens 0.5 7\nshutter 0.25 0.75\nsphere 0 0 0 1\n"
        );
        let scene = parse("e.test", &text, ParseOptions { strict: true })
            .unwrap()
            .builder
            .build()
            .unwrap();
        let s = &scene.settings;
        assert_eq!(s.sampler, SamplerKind::Sobol);
        assert_eq!(
            s.filter,
            PixelFilter::Gaussian {
                radius: 2.0,
                sigma: 0.5
            }
        );
        assert_eq!(
            s.lens,
            Some(ThinLens {
                aperture_radius: 0.5,
                focus_distance: 7.0
            })
        );
        assert_eq!(s.shutter, [0.25, 0.75]);
        assert!(scene.camera.has_lens());
    }

    #[test]
    fn moving_triangles_are_not_counted_as_instances() {
        let text = format!(
            "{HEAD}shutter 0 1\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\ntri 0 1 2\n\
             pushTransform\nmotionTranslate 1 0 0\ntri 0 1 2\npopTransform\n"
        );
        let scene = parse("e.test", &text, ParseOptions { strict: true })
            .unwrap()
            .builder
            .build()
            .unwrap();
        let c = scene.counts();
        assert_eq!((c.triangles, c.instances), (2, 0));
    }

    #[test]
    fn motion_applies_until_the_enclosing_pop() {
        let text = format!(
            "{HEAD}shutter 0 1\npushTransform\nmotionTranslate 1 0 0\nsphere 0 0 0 1\n\
             pushTransform\ntranslate 0 2 0\nsphere 0 0 0 1\npopTransform\npopTransform\n\
             sphere 0 0 0 1\n"
        );
        let scene = parse("e.test", &text, ParseOptions { strict: true })
            .unwrap()
            .builder
            .build()
            .unwrap();
        let moving = scene
            .objects
            .iter()
            .filter(|o| o.motion != crate::scene::Object::STATIC)
            .count();
        // The two spheres inside the entry move (each with its own pair of transforms), the
        // last one does not.
        assert_eq!(moving, 2);
        assert_eq!(scene.motions.len(), 2);
    }

    #[test]
    fn argument_errors_name_the_line() {
        assert_errors_name_their_lines(&[
            ("size 4 4\nsampler halton\n", 2, "sampler"),
            ("size 4 4\nsampler\n", 2, "expected 1 argument"),
            ("size 4 4\nfilter lanczos\n", 2, "filter"),
            ("size 4 4\nfilter box 0\n", 2, "radius must be in (0, 16]"),
            ("size 4 4\nfilter tent 1 2\n", 2, "expected"),
            ("size 4 4\nlens 0.1\n", 2, "expected 2 arguments"),
            ("size 4 4\nlens -0.1 3\n", 2, "must not be negative"),
            ("size 4 4\n\nlens 0.1 0\n", 3, "must be positive"),
            ("size 4 4\nshutter 1 0\n", 2, "closes"),
            ("size 4 4\nshutter 0 inf\n", 2, ""),
            ("size 4 4\nmotionTranslate 1 0\n", 2, "expected 3 arguments"),
            (
                "size 4 4\nmotionRotate 0 0 1 180\n",
                2,
                "less than 180 degrees",
            ),
            (
                "size 4 4\nmotionRotate 0 0 0 30\n",
                2,
                "axis must not be zero",
            ),
            ("size 4 4\nmotionScale 1 0 1\n", 2, "must be positive"),
            ("size 4 4\nmotionScale 1 -1 1\n", 2, "must be positive"),
        ]);
    }

    #[test]
    fn emissive_objects_cannot_move() {
        let text =
            format!("{HEAD}shutter 0 1\nemission 1 1 1\nmotionTranslate 1 0 0\nsphere 0 0 0 1\n");
        let err = parse("e.test", &text, ParseOptions { strict: true })
            .unwrap()
            .builder
            .build()
            .unwrap_err();
        assert!(err.to_string().contains("cannot move"), "{err}");
    }
}
