//! The `.test` scene format of the CSE167/CSE168 courses (see `docs/scene-format.md`).
//!
//! Commands are applied in order to a parser state (material, transform stack, vertex lists,
//! attenuation) and turned into [`SceneBuilder`] calls: objects capture the state in force
//! when they are declared.

mod appearance;
mod camera;
mod effects;
mod lexer;
mod material_ext;
mod meshes;
mod mtl_material;
mod primitives;
mod settings;
mod transform_stack;

use super::Warning;
use crate::error::{Error, Result};
use crate::light::Light;
use crate::material::{BrdfKind, Material};
use crate::math::elementary;
use crate::math::Vec3;
use crate::scene::{Scene, SceneBuilder};
use glam::{DMat4, DVec3};
pub use lexer::decode;
use lexer::Line;
use std::path::Path;

/// How strictly to read a file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ParseOptions {
    /// Unknown commands are errors instead of warnings.
    pub strict: bool,
}

/// A parsed file: the builder, ready to build, and what was noticed on the way.
#[derive(Debug)]
pub struct Parsed {
    /// Scene contents.
    pub builder: SceneBuilder,
    /// Non-fatal problems, in file order.
    pub warnings: Vec<Warning>,
    /// Line of the `size` command that set the image size (the last one), for messages about
    /// the image that come after the file is read.
    pub size_line: Option<usize>,
}

/// A built scene and the warnings of its file.
#[derive(Debug)]
pub struct LoadedScene {
    /// The scene.
    pub scene: Scene,
    /// Non-fatal problems, in file order.
    pub warnings: Vec<Warning>,
    /// Line of the `size` command that set the image size, as in [`Parsed::size_line`].
    pub size_line: Option<usize>,
    /// Every file the scene was read from ([`SceneBuilder::files_read`]): what a viewer
    /// watches to reload it.
    pub files: Vec<std::path::PathBuf>,
}

impl Parsed {
    /// Builds the scene; `file` names it in messages.
    pub fn build(self, file: &str) -> Result<LoadedScene> {
        let files = self.builder.files_read().to_vec();
        let scene = self.builder.build().map_err(|source| Error::Build {
            file: file.into(),
            source,
        })?;
        Ok(LoadedScene {
            scene,
            warnings: self.warnings,
            size_line: self.size_line,
            files,
        })
    }
}

/// Reads, parses and builds a scene file.
pub fn load(path: &Path, options: ParseOptions) -> Result<LoadedScene> {
    load_with(path, options, |_| {})
}

/// Reads and parses a scene file, lets `adjust` override its settings (command-line flags),
/// then builds it.
pub fn load_with(
    path: &Path,
    options: ParseOptions,
    adjust: impl FnOnce(&mut crate::scene::RenderSettings),
) -> Result<LoadedScene> {
    let name = path.display().to_string();
    let mut parsed = parse_bytes(&name, &read(path)?, options)?;
    adjust(&mut parsed.builder.settings);
    parsed.build(&name)
}

/// The bytes of a scene file; an error names it.
pub(crate) fn read(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|source| Error::Read {
        path: path.display().to_string(),
        source,
    })
}

/// Parses and builds scene text; `file` names it in messages.
pub fn load_str(file: &str, text: &str, options: ParseOptions) -> Result<LoadedScene> {
    parse(file, text, options)?.build(file)
}

/// Decodes file contents (see [`decode`]: UTF-8 commands, any bytes in comments) and parses
/// them into a builder; `file` names it in messages and is where relative `mesh` paths start
/// from.
pub fn parse_bytes(file: &str, bytes: &[u8], options: ParseOptions) -> Result<Parsed> {
    let text = decode(file, bytes)?;
    parse(file, &text, options)
}

/// Deepest `pushTransform` nesting accepted. Each level holds a matrix, so a runaway file (a
/// million pushes) fails at once with a message instead of taking memory without bound.
pub const MAX_TRANSFORM_DEPTH: usize = 10_000;

/// Largest `maxdepth` kept: larger values are cut to it with a warning (the integrators cut
/// `maxdepth -1`, unlimited, at the same depth), so two facing mirrors cannot stall a render.
pub const MAX_DEPTH: i32 = 1024;

/// Largest `lightsamples` kept (shadow rays per light per shading point); larger values are
/// cut to it with a warning, as a few billion per hit would stall the first pixel.
pub const MAX_LIGHT_SAMPLES: u32 = 65_536;

/// Parses scene text into a builder; `file` names it in messages. A leading byte-order mark
/// is skipped; lines may end in `\n`, `\r\n` or a lone `\r`.
pub fn parse(file: &str, text: &str, options: ParseOptions) -> Result<Parsed> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut p = ParserState::new(file);
    let mut last = 1;
    for line in lexer::lines(file, text) {
        last = line.number;
        p.command(&line, options)?;
    }
    p.check_camera_and_lens()?;
    p.finish(last);
    Ok(Parsed {
        builder: p.builder,
        warnings: p.warnings,
        size_line: p.size_line,
    })
}

struct ParserState {
    file: String,
    /// Directory that relative mesh paths are resolved against.
    dir: std::path::PathBuf,
    /// Meshes loaded so far, by path: a file placed many times is read and stored once.
    mesh_cache: std::collections::HashMap<std::path::PathBuf, u32>,
    builder: SceneBuilder,
    warnings: Vec<Warning>,
    stack: Vec<DMat4>,
    /// Per stack entry, the transform at shutter close: equal to the entry in `stack` unless a
    /// motion command (`motionTranslate`, ...) gave it a motion.
    close_stack: Vec<DMat4>,
    vertices: Vec<DVec3>,
    normal_vertices: Vec<(DVec3, DVec3)>,
    /// `vertextex` vertices: position and texture coordinates.
    textured_vertices: Vec<(DVec3, glam::Vec2)>,
    /// `texture` names: the texture's index, or `None` for a file that was not found (its
    /// bindings keep the material's constants).
    texture_names: std::collections::HashMap<String, Option<u32>>,
    material: Material,
    /// Index of `material` in the builder, registered on first use after a change.
    material_id: Option<u32>,
    attenuation: Vec3,
    /// Warnings not kept (past [`super::MAX_WARNINGS`]).
    suppressed: usize,
    /// Line of the last `size` command.
    size_line: Option<usize>,
    /// Lines of the camera and lens in force.
    camera_lines: camera::CameraLines,
}

impl ParserState {
    fn new(file: &str) -> Self {
        ParserState {
            file: file.to_string(),
            dir: Path::new(file)
                .parent()
                .map(Path::to_path_buf)
                .unwrap_or_default(),
            mesh_cache: Default::default(),
            builder: SceneBuilder::new(),
            warnings: Vec::new(),
            stack: vec![DMat4::IDENTITY],
            close_stack: vec![DMat4::IDENTITY],
            vertices: Vec::new(),
            normal_vertices: Vec::new(),
            textured_vertices: Vec::new(),
            texture_names: Default::default(),
            material: Material::default(),
            material_id: None,
            attenuation: Vec3::new(1.0, 0.0, 0.0),
            suppressed: 0,
            size_line: None,
            camera_lines: Default::default(),
        }
    }

    /// `n` lowered to `max`, with a warning at `line` when it was above.
    fn capped(&mut self, line: &Line, n: i64, max: i64) -> i64 {
        if n > max {
            let command = line.command;
            self.warn(
                line,
                format!("{command} {n} is more than {max}; using {max}"),
            );
        }
        n.min(max)
    }

    fn warn(&mut self, line: &Line, message: String) {
        if self.warnings.len() >= super::MAX_WARNINGS {
            self.suppressed += 1;
            return;
        }
        self.warnings.push(Warning {
            file: self.file.clone(),
            line: line.number,
            message,
        });
    }

    /// End-of-file warnings: warnings not listed, the count of skipped degenerate triangles,
    /// and a scene without geometry. `last` is the last line's number.
    fn finish(&mut self, last: usize) {
        let mut note = |message: String| {
            self.warnings.push(Warning {
                file: self.file.clone(),
                line: last,
                message,
            })
        };
        if self.suppressed > 0 {
            note(format!(
                "{} more warnings not listed (only the first {} are kept)",
                self.suppressed,
                super::MAX_WARNINGS
            ));
        }
        let degenerate = self.builder.degenerate_triangles();
        if degenerate > 1 {
            note(format!(
                "{degenerate} degenerate triangles (zero area) skipped in all"
            ));
        }
        for advisory in self.builder.advisories() {
            note(advisory);
        }
        if self.builder.is_empty() {
            note(
                "the scene has no geometry (no sphere, tri, trinormal, quadLight, mesh with \
                 triangles or other primitive): the image will show only the background"
                    .to_string(),
            );
        }
    }

    fn material_id(&mut self) -> u32 {
        *self
            .material_id
            .get_or_insert_with(|| self.builder.material(self.material))
    }

    fn set_material(&mut self, f: impl FnOnce(&mut Material)) {
        f(&mut self.material);
        self.material_id = None;
    }

    fn vertex(&self, line: &Line, i: usize, list_len: usize, list: &str) -> Result<usize> {
        let idx = line.integer(i)?;
        if idx < 0 || idx as usize >= list_len {
            return Err(line.error(format!(
                "{list} index {idx} out of range ({list_len} {list}s declared so far)"
            )));
        }
        Ok(idx as usize)
    }

    fn command(&mut self, line: &Line, options: ParseOptions) -> Result<()> {
        let l = line;
        match l.command {
            "size" => {
                l.expect_args("width height")?;
                let w = l.integer_at_least(0, 1)?;
                let h = l.integer_at_least(1, 1)?;
                if w > u32::MAX as i64 || h > u32::MAX as i64 {
                    return Err(l.error("image dimensions must fit in 32 bits"));
                }
                self.builder.size(w as u32, h as u32);
                self.size_line = Some(l.number);
            }
            "maxdepth" => {
                l.expect_args("depth")?;
                let d = l.integer_at_least(0, -1)?;
                self.builder.settings.max_depth = self.capped(l, d, MAX_DEPTH as i64) as i32;
            }
            "output" => {
                l.expect_args("filename")?;
                self.builder.settings.output = l.args[0].to_string();
            }
            "maxverts" | "maxvertnorms" => {
                // Capacity hints only: nothing is allocated from them.
                l.expect_args("count")?;
                l.integer_at_least(0, 0)?;
            }
            "vertex" => {
                l.expect_args("x y z")?;
                self.vertices.push(l.dvec3(0)?);
            }
            "vertexnormal" => {
                l.expect_args("x y z nx ny nz")?;
                self.normal_vertices.push((l.dvec3(0)?, l.dvec3(3)?));
            }
            "tri" => {
                l.expect_args("i j k")?;
                let n = self.vertices.len();
                let idx = [
                    self.vertex(l, 0, n, "vertex")?,
                    self.vertex(l, 1, n, "vertex")?,
                    self.vertex(l, 2, n, "vertex")?,
                ];
                let m = self.top();
                self.current_transform(l)?;
                let p = idx.map(|i| m.transform_point3(self.vertices[i]).as_vec3());
                self.add_triangle(l, p, None, None)?;
            }
            "trinormal" => {
                l.expect_args("i j k")?;
                let n = self.normal_vertices.len();
                let idx = [
                    self.vertex(l, 0, n, "vertexnormal")?,
                    self.vertex(l, 1, n, "vertexnormal")?,
                    self.vertex(l, 2, n, "vertexnormal")?,
                ];
                let m = self.top();
                let t = self.current_transform(l)?;
                let p = idx.map(|i| m.transform_point3(self.normal_vertices[i].0).as_vec3());
                let normals = idx.map(|i| {
                    let n = t.normal(self.normal_vertices[i].1.as_vec3());
                    n.try_normalize().unwrap_or(Vec3::ZERO)
                });
                if normals.contains(&Vec3::ZERO) {
                    return Err(l.error("vertex normals must not be zero"));
                }
                self.add_triangle(l, p, Some(normals), None)?;
            }
            "translate" => {
                l.expect_args("x y z")?;
                let v = l.dvec3(0)?;
                self.apply(elementary::translate(v.x, v.y, v.z));
            }
            "rotate" => {
                l.expect_args("axisx axisy axisz degrees")?;
                let r = elementary::rotate(l.dvec3(0)?, l.number(3)?)
                    .ok_or_else(|| l.error("rotation axis must not be zero"))?;
                self.apply(r);
            }
            "scale" => {
                l.expect_args("x y z")?;
                let v = l.dvec3(0)?;
                if v.x == 0.0 || v.y == 0.0 || v.z == 0.0 {
                    return Err(l.error(
                        "scale factors must be non-zero (the transform would be singular)",
                    ));
                }
                self.apply(elementary::scale(v.x, v.y, v.z));
            }
            "pushTransform" => {
                l.expect_args("")?;
                if self.stack.len() > MAX_TRANSFORM_DEPTH {
                    return Err(l.error(format!(
                        "more than {MAX_TRANSFORM_DEPTH} nested pushTransform (popTransform missing?)"
                    )));
                }
                self.stack.push(self.top());
                self.close_stack
                    .push(*self.close_stack.last().expect("base entry"));
            }
            "popTransform" => {
                l.expect_args("")?;
                if self.stack.len() == 1 {
                    return Err(
                        l.error("transform stack is empty (more popTransform than pushTransform)")
                    );
                }
                self.stack.pop();
                self.close_stack.pop();
            }
            "directional" => {
                l.expect_args("x y z r g b")?;
                let direction = l
                    .vec3(0)?
                    .try_normalize()
                    .ok_or_else(|| l.error("light direction must not be zero"))?;
                let color = l.color(3)?;
                self.add_light(l, Light::Directional { direction, color })?;
            }
            "point" => {
                l.expect_args("x y z r g b")?;
                let light = Light::Point {
                    position: l.vec3(0)?,
                    color: l.color(3)?,
                    attenuation: self.attenuation,
                };
                self.add_light(l, light)?;
            }
            "spot" => {
                l.expect_args("x y z dx dy dz r g b inner_degrees outer_degrees")?;
                let light =
                    Light::spot_degrees(l.vec3(0)?, l.vec3(3)?, l.color(6)?, l.f32(9)?, l.f32(10)?)
                        .map_err(|e| l.error(e.to_string()))?;
                self.add_light(l, light)?;
            }
            "attenuation" => {
                l.expect_args("constant linear quadratic")?;
                let a = l.vec3(0)?;
                if a.min_element() < 0.0 || a.max_element() <= 0.0 {
                    return Err(l.error("coefficients must be non-negative and not all zero"));
                }
                self.attenuation = a;
            }
            "ambient" => {
                l.expect_args("r g b")?;
                let c = l.color(0)?;
                self.set_material(|m| m.ambient = c);
            }
            "diffuse" => {
                l.expect_args("r g b")?;
                let c = l.color(0)?;
                self.set_material(|m| m.diffuse = c);
            }
            "specular" => {
                l.expect_args("r g b")?;
                let c = l.color(0)?;
                self.set_material(|m| m.specular = c);
            }
            "emission" => {
                l.expect_args("r g b")?;
                let c = l.color(0)?;
                self.set_material(|m| m.emission = c);
            }
            "twosided" => {
                l.expect_args("on|off")?;
                let both = l.keyword(0, &["on", "off"])? == 0;
                self.set_material(|m| m.two_sided_emission = both);
            }
            "shininess" => {
                l.expect_args("s")?;
                let s = l.f32(0)?;
                if s < 0.0 {
                    return Err(l.error(format!("shininess must not be negative, got {s}")));
                }
                self.set_material(|m| m.shininess = s);
            }
            "brdf" => {
                l.expect_args("phong|ggx|pbr")?;
                let kinds = [BrdfKind::Phong, BrdfKind::Ggx, BrdfKind::Pbr];
                let b = kinds[l.keyword(0, &["phong", "ggx", "pbr"])?];
                self.set_material(|m| m.brdf = b);
            }
            "roughness" => {
                l.expect_args("alpha")?;
                let a = l.f32(0)?;
                if a < 0.0 {
                    return Err(l.error(format!("roughness must not be negative, got {a}")));
                }
                self.set_material(|m| m.roughness = a);
            }
            "quadLight" => {
                l.expect_args("ax ay az abx aby abz acx acy acz r g b")?;
                let light = Light::Quad {
                    corner: l.vec3(0)?,
                    edge_ab: l.vec3(3)?,
                    edge_ac: l.vec3(6)?,
                    radiance: l.color(9)?,
                };
                if let Light::Quad {
                    edge_ab, edge_ac, ..
                } = light
                {
                    if edge_ab.cross(edge_ac).length_squared() == 0.0 {
                        return Err(l.error("the light's edges are parallel or zero (no area)"));
                    }
                }
                self.add_light(l, light)?;
            }
            "mesh" => {
                l.expect_args("filename")?;
                self.mesh_command(l)?;
            }
            "gltf" => {
                if l.args.len() != 2 {
                    l.expect_args("filename")?;
                }
                self.gltf_command(l)?;
            }
            "pbrt" => {
                l.expect_args("filename")?;
                self.pbrt_command(l)?;
            }
            _ if self.camera_command(l)?
                || self.primitive_command(l)?
                || self.settings_command(l)?
                || self.effect_command(l)?
                || self.material_command(l)?
                || self.appearance_command(l, options.strict)? => {}
            other => {
                if options.strict {
                    return Err(l.error("unknown command (strict mode)"));
                }
                self.warn(
                    l,
                    format!("unknown command `{}` ignored", super::text::shown(other)),
                );
            }
        }
        Ok(())
    }

    fn add_triangle(
        &mut self,
        l: &Line,
        p: [Vec3; 3],
        normals: Option<[Vec3; 3]>,
        uvs: Option<[glam::Vec2; 3]>,
    ) -> Result<()> {
        let m = self.material_id();
        self.sync_motion(l)?;
        let kept = self
            .builder
            .triangle(p, normals, uvs, m)
            .map_err(|e| l.error(e.to_string()))?;
        if !kept {
            self.warn(l, "degenerate triangle (zero area) skipped".to_string());
        }
        Ok(())
    }

    fn add_light(&mut self, l: &Line, light: Light) -> Result<()> {
        self.builder
            .light(light)
            .map_err(|e| l.error(e.to_string()))
    }
}

#[cfg(test)]
mod tests;
