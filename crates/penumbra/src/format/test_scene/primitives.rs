//! The primitives besides triangles: `sphere` (with the partial sphere's clips *(ext)*) and
//! *(ext)* `cylinder`, `cone`, `box`, `disk` and `polygon`, each under the current transform
//! and material (see `docs/scene-format.md`).

use super::lexer::Line;
use super::ParserState;
use crate::error::Result;
use crate::math::Vec3;

impl ParserState {
    /// Applies `l` if it is one of these commands; false if it is not one.
    pub(super) fn primitive_command(&mut self, l: &Line) -> Result<bool> {
        match l.command {
            "sphere" => {
                // *(ext)*: `ymin ymax [phimax]` clip it as pbrt's zmin, zmax, phimax.
                let clip = match l.args.len() {
                    0..=4 => {
                        l.expect_args("x y z radius")?;
                        None
                    }
                    6 | 7 => Some((l.f32(4)?, l.f32(5)?)),
                    n => {
                        return Err(l.error(format!(
                            "expected 4 arguments (x y z radius), or 6 or 7 for a partial \
                             sphere (x y z radius ymin ymax [phimax]), got {n}"
                        )))
                    }
                };
                let center = l.vec3(0)?;
                let radius = l.f32(3)?;
                positive(l, "radius", radius)?;
                let phi_max = if l.args.len() == 7 { l.f32(6)? } else { 360.0 };
                if let Some((lo, hi)) = clip {
                    if !(lo < hi) {
                        return Err(
                            l.error(format!("ymin must be less than ymax, got {lo} and {hi}"))
                        );
                    }
                    if !(phi_max > 0.0 && phi_max <= 360.0) {
                        return Err(l.error(format!(
                            "phimax must be above 0 and at most 360 degrees, got {phi_max}"
                        )));
                    }
                }
                let (t, m) = self.placement(l)?;
                match clip {
                    None => self.builder.sphere(center, radius, &t, m),
                    Some((lo, hi)) => self
                        .builder
                        .partial_sphere(center, radius, lo, hi, phi_max, &t, m),
                }
                .map_err(|e| l.error(e.to_string()))?;
            }
            "cylinder" | "cone" => {
                let open = match l.args.len() {
                    5 => false,
                    6 => {
                        l.keyword(5, &["open"])?;
                        true
                    }
                    n => {
                        return Err(l.error(format!(
                            "expected 5 or 6 arguments (x y z radius height [open]), got {n}"
                        )))
                    }
                };
                let base = l.vec3(0)?;
                let radius = l.f32(3)?;
                let height = l.f32(4)?;
                positive(l, "radius", radius)?;
                positive(l, "height", height)?;
                let (t, m) = self.placement(l)?;
                let b = &mut self.builder;
                let done = match l.command {
                    "cylinder" => b.cylinder(base, radius, height, open, &t, m),
                    _ => b.cone(base, radius, height, open, &t, m),
                };
                done.map_err(|e| l.error(e.to_string()))?;
            }
            "box" => {
                l.expect_args("xmin ymin zmin xmax ymax zmax")?;
                let (min, max) = (l.vec3(0)?, l.vec3(3)?);
                for (axis, name) in ["x", "y", "z"].iter().enumerate() {
                    if !(min[axis] < max[axis]) {
                        return Err(l.error(format!(
                            "{name}min must be less than {name}max, got {} and {}",
                            min[axis], max[axis]
                        )));
                    }
                }
                let (t, m) = self.placement(l)?;
                self.builder
                    .cuboid(min, max, &t, m)
                    .map_err(|e| l.error(e.to_string()))?;
            }
            "disk" => {
                l.expect_args("x y z nx ny nz radius")?;
                let (center, normal, radius) = (l.vec3(0)?, l.vec3(3)?, l.f32(6)?);
                if normal == Vec3::ZERO {
                    return Err(l.error("the disk's normal must not be zero"));
                }
                positive(l, "radius", radius)?;
                let (t, m) = self.placement(l)?;
                self.builder
                    .disk(center, normal, radius, &t, m)
                    .map_err(|e| l.error(e.to_string()))?;
            }
            "polygon" => {
                if l.args.len() < 3 {
                    return Err(l.error(format!(
                        "expected at least 3 vertex indices (i j k ...), got {}",
                        l.args.len()
                    )));
                }
                let max = crate::geometry::MAX_POLYGON_VERTICES;
                if l.args.len() > max {
                    return Err(l.error(format!(
                        "at most {max} vertex indices, got {}",
                        l.args.len()
                    )));
                }
                let n = self.vertices.len();
                let mut idx = Vec::with_capacity(l.args.len());
                for i in 0..l.args.len() {
                    idx.push(self.vertex(l, i, n, "vertex")?);
                }
                // Placed like `tri`: the vertices transformed in f64.
                let top = self.top();
                let (_, m) = self.placement(l)?;
                let p: Vec<Vec3> = idx
                    .iter()
                    .map(|&i| top.transform_point3(self.vertices[i]).as_vec3())
                    .collect();
                self.builder
                    .polygon(&p, m)
                    .map_err(|e| l.error(e.to_string()))?;
            }
            _ => return Ok(false),
        }
        Ok(true)
    }

    /// The transform and material an object declared at `l` takes (its motion set too).
    fn placement(&mut self, l: &Line) -> Result<(crate::math::Transform, u32)> {
        let t = self.current_transform(l)?;
        let m = self.material_id();
        self.sync_motion(l)?;
        Ok((t, m))
    }
}

/// A size that must be positive.
fn positive(l: &Line, what: &str, x: f32) -> Result<()> {
    match x > 0.0 {
        true => Ok(()),
        false => Err(l.error(format!("{what} must be positive, got {x}"))),
    }
}
