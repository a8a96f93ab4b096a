//! glTF 2.0 scenes (`.gltf` with external or data-URI buffers and images, and `.glb`),
//! through the `gltf` crate's parsing and validation.
//!
//! # What is read
//!
//! - The default scene (or `--gltf-scene N`; the first where the file names none), its node
//!   hierarchy with TRS or matrix transforms; a mesh placed by several nodes is stored once
//!   and instanced. Triangle lists, strips and fans; points and lines are skipped with a
//!   warning. Indexed or not, sparse and normalized accessors; POSITION, NORMAL, up to two
//!   TEXCOORD sets per primitive (v flipped to penumbra's bottom-left origin), TANGENT and
//!   COLOR_0. Each texture reads the set its `texCoord` names (or its
//!   `KHR_texture_transform`'s `texCoord`): a material's first texture's set becomes the
//!   mesh's first set, a second set named by its other textures the mesh's second (kept only
//!   for primitives whose material reads it), so that single-set materials, on whichever
//!   set, store one. A third set in one material warns and reads the first; a set the
//!   primitive lacks (invalid glTF) warns, naming the primitive, and that set's textures are
//!   not drawn on it. Normal maps use TANGENT where a primitive has it (the bitangent
//!   `w * (n x t)`, interpolated per vertex, the sign kept through mirroring nodes), else
//!   MikkTSpace tangents built at load from the normal map's own set, else a tangent from
//!   each triangle's texture coordinates of that set.
//!   COLOR_0's RGB multiplies the base colour (after its texture), its alpha the base
//!   colour's alpha under MASK and BLEND (OPAQUE ignores alpha, as the specification says).
//! - Materials as `brdf pbr` (glTF's metallic-roughness BSDF): base colour factor times its
//!   sRGB texture; metallic and roughness factors times the blue and green channels of their
//!   texture; the normal texture with its `scale`; emission (factor times
//!   `KHR_materials_emissive_strength`) makes the surface an area light. An emissive
//!   texture (times the factor) is its radiance point by point, for rays that see it and
//!   for light sampling alike; each triangle's power for light choice is the texture's
//!   mean over it (`scene/emission_maps.rs`). `alphaMode` OPAQUE ignores alpha, MASK cuts at `alphaCutoff` (0.5), BLEND is
//!   stochastic transparency. `doubleSided: false` surfaces are seen from their front only:
//!   every ray (camera, bounce, shadow) passes through their back, as a rasteriser culls it.
//!   Occlusion textures are ignored (path tracing computes the occlusion they stand for).
//!   `KHR_materials_transmission` (its factor times the red channel of its texture) with
//!   `KHR_materials_ior` is thin-walled transmission; `KHR_texture_transform` on every
//!   texture read (the normal texture's from its JSON). `KHR_materials_specular`
//!   only where it turns the specular lobe off (`specularFactor` 0, with metalness 0, no
//!   metallic texture and no transmission): the surface is then exactly Lambertian with the base colour;
//!   other values warn and are left out. Samplers' wrap modes per
//!   axis; their filters are replaced by penumbra's trilinear filtering.
//! - `KHR_lights_punctual`: point and spot lights with intensity in candela taken as W/sr
//!   (inverse-square falloff; spots with the extension's smooth cone falloff), directional
//!   lights in lux as W/m^2 (as the Khronos sample viewer); `range` is ignored with a
//!   warning.
//! - Cameras, perspective and orthographic, chosen by `--camera NAME|INDEX` among those the
//!   scene's nodes place (in depth-first order; a name matches the camera's or its node's);
//!   the first by default. The image is 640 pixels wide, as high as the camera's aspect
//!   ratio says (480 without one). A file without a camera gets one framing its bounds from
//!   the front (+Z, where glTF assets face), 40 degrees high, the bounding sphere filling
//!   90 % of it; a file without punctual lights gets a uniform white sky (emissive
//!   surfaces glow, but seldom light a whole model; `--envmap` replaces the sky).
//! - Path traced: `pathtracer`, MIS next event estimation, BSDF sampling, Russian roulette,
//!   `maxdepth 8`, 64 spp, gamma 2.2, output `STEM.png`, each replaceable on the command
//!   line. Animations, skins and morph targets are not applied (skinned meshes are drawn in
//!   their bind pose).
//!
//! # Bad input
//!
//! Errors name the file and the JSON path of what is wrong (`meshes[0].primitives[1].indices
//! (accessors[4])`): malformed JSON (with its line and column), a truncated GLB, buffer
//! views or accessors reaching past their data, wrong element types, out-of-range indices,
//! missing buffer or image files, node graphs that are not trees (a cycle, two parents),
//! absurd counts. `extensionsRequired`
//! naming an extension penumbra does not read is an error listing them; each unknown
//! `extensionsUsed` warns once.

mod accessors;
mod materials;
mod meshes;
mod nodes;
mod source;

pub use accessors::{MAX_ELEMENTS, MAX_SPARSE_ONLY_ELEMENTS};
pub use nodes::MAX_NODE_DEPTH;
pub use source::MAX_BUFFER_BYTES;

use super::test_scene::Parsed;
use super::Warning;
use crate::error::{Error, Result};
use crate::light::EnvironmentLight;
use crate::math::Vec3;
use crate::scene::{
    ImportanceSampling, IntegratorKind, NextEventEstimation, RenderSettings, SceneBuilder,
};
use glam::DMat4;
use nodes::{PlacedCamera, Projection};
use std::collections::HashSet;
use std::path::{Path, PathBuf};

/// The most bytes a `.gltf` or `.glb` file may have: 2 GiB.
pub const MAX_FILE_BYTES: u64 = 1 << 31;

/// The extensions penumbra reads (the others in `extensionsRequired` are refused).
pub const SUPPORTED_EXTENSIONS: [&str; 6] = [
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_materials_ior",
    "KHR_materials_specular",
    "KHR_materials_transmission",
    "KHR_texture_transform",
];

/// Which of a file's cameras renders (`--camera`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum CameraChoice {
    /// By position among the cameras the scene places, from 0.
    Index(usize),
    /// By the camera's name or its node's.
    Name(String),
}

impl CameraChoice {
    /// A number is an index, anything else a name.
    pub fn parse(text: &str) -> CameraChoice {
        match text.trim().parse() {
            Ok(i) => CameraChoice::Index(i),
            Err(_) => CameraChoice::Name(text.to_string()),
        }
    }
}

/// What a glTF file's own choices are replaced by.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct GltfOptions {
    /// The scene, by index (`--gltf-scene`).
    pub scene: Option<usize>,
    /// The camera (`--camera`).
    pub camera: Option<CameraChoice>,
}

/// A problem at a place in the document (a JSON path), before the file's name is known.
#[derive(Debug)]
pub(crate) struct GltfError {
    at: String,
    message: String,
}

impl GltfError {
    fn at(at: &str, message: String) -> GltfError {
        GltfError {
            at: at.to_string(),
            message,
        }
    }

    fn into_error(self, file: &str) -> Error {
        Error::Document {
            file: file.to_string(),
            at: self.at,
            message: self.message,
        }
    }
}

impl std::fmt::Display for GltfError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.at, self.message)
    }
}

/// One file being read: the document, its buffers, and what was noticed.
pub(crate) struct Reading<'a> {
    doc: &'a gltf::Document,
    buffers: &'a [Vec<u8>],
    /// The directory relative URIs resolve against.
    dir: PathBuf,
    /// The file's canonical path: names its embedded images in the texture cache.
    key: String,
    file: String,
    textures: materials::TextureTable,
    warnings: Vec<Warning>,
    noted: HashSet<&'static str>,
}

impl Reading<'_> {
    fn warn(&mut self, message: String) {
        if self.warnings.len() < super::MAX_WARNINGS {
            self.warnings.push(Warning {
                file: self.file.clone(),
                line: 0,
                message,
            });
        }
    }

    /// A warning said once per file, however often its cause appears.
    fn note_once(&mut self, key: &'static str, message: String) {
        if self.noted.insert(key) {
            self.warn(message);
        }
    }
}

/// The bytes of the file at `path`, refused past [`MAX_FILE_BYTES`] before they are read.
pub(crate) fn read_file(path: &Path) -> Result<Vec<u8>> {
    super::read_limited(path, MAX_FILE_BYTES)
}

/// The document and binary chunk of a glTF file's `bytes`, its extensions checked and then
/// validated (`file` names it in messages and warnings).
fn open(
    file: &str,
    bytes: &[u8],
    warnings: &mut Vec<Warning>,
) -> Result<(gltf::Document, Option<Vec<u8>>)> {
    let fail = |at: &str, message: String| Error::Document {
        file: file.to_string(),
        at: at.to_string(),
        message,
    };
    let gltf =
        gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| fail("", describe(&e)))?;
    let required: Vec<&str> = gltf
        .extensions_required()
        .filter(|e| !SUPPORTED_EXTENSIONS.contains(e))
        .collect();
    if !required.is_empty() {
        return Err(fail(
            "extensionsRequired",
            format!(
                "the file needs {}, which penumbra does not read (it reads {})",
                required.join(", "),
                SUPPORTED_EXTENSIONS.join(", ")
            ),
        ));
    }
    for e in gltf.extensions_used() {
        if !SUPPORTED_EXTENSIONS.contains(&e) {
            warnings.push(Warning {
                file: file.to_string(),
                line: 0,
                message: format!("extension {e} is not read: what it adds is left out"),
            });
        }
    }
    let gltf::Gltf { document, blob } = gltf;
    let json = document.into_json();
    // The crate's validation indexes a primitive's POSITION accessor unchecked.
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            for (semantic, index) in &primitive.attributes {
                if index.value() >= json.accessors.len() {
                    return Err(fail(
                        &format!("meshes[{m}].primitives[{p}].attributes"),
                        format!(
                            "{semantic:?} names accessors[{}], which does not exist",
                            index.value()
                        ),
                    ));
                }
            }
        }
    }
    // And the crate's accessors unwrap what the specification requires of images and
    // cameras without its validation checking it.
    for (i, image) in json.images.iter().enumerate() {
        let at = format!("images[{i}]");
        match (&image.buffer_view, &image.uri) {
            (Some(_), _) if image.mime_type.is_none() => {
                return Err(fail(
                    &at,
                    "an image in a bufferView needs a mimeType".to_string(),
                ))
            }
            (None, None) => {
                return Err(fail(&at, "has neither a uri nor a bufferView".to_string()))
            }
            _ => {}
        }
    }
    for (i, camera) in json.cameras.iter().enumerate() {
        use gltf::json::camera::Type;
        let present = match camera.type_ {
            gltf::json::validation::Checked::Valid(Type::Perspective) => {
                camera.perspective.is_some()
            }
            gltf::json::validation::Checked::Valid(Type::Orthographic) => {
                camera.orthographic.is_some()
            }
            // An unknown type: the validation below names it.
            _ => true,
        };
        if !present {
            return Err(fail(
                &format!("cameras[{i}]"),
                "lacks the projection object its type names".to_string(),
            ));
        }
    }
    let document = gltf::Document::from_json(json).map_err(|e| fail("", describe(&e)))?;
    Ok((document, blob))
}

/// The `gltf` crate's error said for a user.
fn describe(e: &gltf::Error) -> String {
    match e {
        gltf::Error::Deserialize(j) => format!("malformed JSON: {j}"),
        gltf::Error::Binary(b) => format!("not a valid GLB file: {b:?}"),
        gltf::Error::Validation(list) => {
            let shown: Vec<String> = list
                .iter()
                .take(5)
                .map(|(path, err)| format!("{path}: {err}"))
                .collect();
            let more = match list.len() {
                n if n > 5 => format!(" (and {} more)", n - 5),
                _ => String::new(),
            };
            format!("invalid glTF: {}{more}", shown.join("; "))
        }
        other => other.to_string(),
    }
}

/// Reads the glTF file at `path` as a scene of its own (module docs: camera, lights,
/// settings), not yet built.
pub fn parse_file(path: &Path, options: &GltfOptions) -> Result<Parsed> {
    parse_with_text(path, options).map(|(parsed, _)| parsed)
}

/// [`parse_file`], and `.test` text that describes the same scene (a `gltf` command placing
/// the file, in its directory, with the chosen camera's numbers written to round-trip
/// exactly), for callers that ship scenes as text (the Python package's pickling).
pub fn parse_with_text(path: &Path, options: &GltfOptions) -> Result<(Parsed, String)> {
    let file = super::command_file_name(path, "glTF")?;
    let bytes = read_file(path)?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let key = path
        .canonicalize()
        .map(|p| p.display().to_string())
        .unwrap_or_else(|_| path.display().to_string());
    let source = Source {
        file: &path.display().to_string(),
        bytes: &bytes,
        dir: &dir,
        key: &key,
    };
    let (parsed, lines) = parse_source(&source, options, path)?;
    let scene = options.scene.map_or(String::new(), |s| format!(" {s}"));
    Ok((parsed, format!("{lines}gltf {file}{scene}\n")))
}

/// [`parse_file`] of a glTF file's `bytes` held in memory: `file` names it, relative URIs
/// resolve against `dir`.
pub fn parse_bytes(file: &str, bytes: &[u8], dir: &Path, options: &GltfOptions) -> Result<Parsed> {
    let source = Source {
        file,
        bytes,
        dir,
        key: file,
    };
    parse_source(&source, options, Path::new(file)).map(|(parsed, _)| parsed)
}

/// A glTF file's bytes and where they came from.
pub(crate) struct Source<'a> {
    /// The name in messages.
    pub(crate) file: &'a str,
    pub(crate) bytes: &'a [u8],
    /// The directory relative URIs resolve against.
    pub(crate) dir: &'a Path,
    /// Names the file's embedded images in the texture cache (its canonical path).
    pub(crate) key: &'a str,
}

/// The scene of `source` and the `.test` lines of its settings, camera and sky.
fn parse_source(source: &Source, options: &GltfOptions, path: &Path) -> Result<(Parsed, String)> {
    let file = source.file.to_string();
    let mut builder = SceneBuilder::new();
    let mut lines = default_settings(&mut builder.settings, path);
    let (walk, mut warnings) = read_into(&mut builder, source, options.scene, DMat4::IDENTITY)?;
    let camera = choose_camera(&walk.cameras, options.camera.as_ref()).map_err(|message| {
        Error::Document {
            file: file.clone(),
            at: String::new(),
            message,
        }
    })?;
    match camera {
        Some(c) => {
            lines += &place_camera(&mut builder, c).map_err(|e| Error::Document {
                file: file.clone(),
                at: "cameras".to_string(),
                message: e.to_string(),
            })?
        }
        None => {
            let b = builder.bounds();
            if b.is_empty() {
                return Err(Error::Document {
                    file,
                    at: String::new(),
                    message: "the scene has no triangles to frame and no camera".to_string(),
                });
            }
            // glTF assets face +Z: the camera looks at their front.
            let radius = 0.5 * b.diagonal().length();
            let (from, at) = super::bare_mesh::framing_from(b.center(), radius, Vec3::Z);
            let fov = super::bare_mesh::FIELD_OF_VIEW;
            builder.camera(from, at, Vec3::Y, fov);
            builder.size(640, 480);
            lines += &format!(
                "size 640 480\n{}\n",
                camera_line("camera", from, at, Vec3::Y, fov)
            );
        }
    }
    // Emissive surfaces glow but seldom light a model: without punctual lights, a sky.
    if walk.lights == 0 {
        builder.environment(Some(EnvironmentLight::constant(Vec3::ONE)));
        lines += "envcolor 1 1 1\n";
    }
    warnings.extend(builder.advisories().into_iter().map(|message| Warning {
        file: file.clone(),
        line: 0,
        message,
    }));
    let parsed = Parsed {
        builder,
        warnings,
        size_line: None,
    };
    Ok((parsed, lines))
}

/// A `.test` camera command (`camera` or `orthocamera`) whose numbers read back exactly:
/// `{}` writes the shortest decimal of each f32.
fn camera_line(command: &str, from: Vec3, at: Vec3, up: Vec3, last: f32) -> String {
    let v = |v: Vec3| format!("{} {} {}", v.x, v.y, v.z);
    format!("{command} {} {} {} {last}", v(from), v(at), v(up))
}

/// Adds the geometry, materials and lights of scene `scene` (the default where `None`) of
/// the glTF file `src` to `builder` under `root`; returns the cameras it places and the
/// warnings.
pub(crate) fn read_into(
    builder: &mut SceneBuilder,
    src: &Source,
    scene: Option<usize>,
    root: DMat4,
) -> Result<(nodes::Walk, Vec<Warning>)> {
    let file = src.file.to_string();
    let mut warnings = Vec::new();
    let (doc, blob) = open(&file, src.bytes, &mut warnings)?;
    let buffers = source::buffers(&doc, blob, src.dir, &mut |p| builder.record_file(p))
        .map_err(|e| e.into_error(&file))?;
    let mut reading = Reading {
        doc: &doc,
        buffers: &buffers,
        dir: src.dir.to_path_buf(),
        key: src.key.to_string(),
        file: file.clone(),
        textures: Default::default(),
        warnings,
        noted: HashSet::new(),
    };
    let chosen = match scene {
        Some(n) => doc.scenes().nth(n).ok_or_else(|| Error::Document {
            file: file.clone(),
            at: "scenes".to_string(),
            message: format!(
                "--gltf-scene {n}: the file has {} scene(s), numbered from 0",
                doc.scenes().len()
            ),
        })?,
        None => doc
            .default_scene()
            .or_else(|| doc.scenes().next())
            .ok_or_else(|| Error::Document {
                file: file.clone(),
                at: "scenes".to_string(),
                message: "the file has no scene to render".to_string(),
            })?,
    };
    let walk = (|| {
        let materials = reading.materials(builder)?;
        reading.walk(builder, &chosen, &materials, root)
    })()
    .map_err(|e| e.into_error(&file))?;
    Ok((walk, reading.warnings))
}

/// The settings of a glTF scene (module docs), and their `.test` lines.
fn default_settings(s: &mut RenderSettings, path: &Path) -> String {
    s.integrator = IntegratorKind::PathTracer;
    s.nee = NextEventEstimation::Mis;
    s.importance_sampling = ImportanceSampling::Brdf;
    s.russian_roulette = true;
    s.max_depth = 8;
    s.spp = 64;
    s.gamma = 2.2;
    let stem = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("render");
    s.output = format!("{stem}.png");
    format!(
        "integrator pathtracer\nnexteventestimation mis\nimportancesampling brdf\n\
         russianroulette on\nmaxdepth 8\nspp 64\ngamma 2.2\noutput {}\n",
        s.output
    )
}

/// The camera that `choice` names among `cameras` (the first without a choice; `None`
/// when there are none and nothing was asked).
fn choose_camera<'c>(
    cameras: &'c [PlacedCamera],
    choice: Option<&CameraChoice>,
) -> std::result::Result<Option<&'c PlacedCamera>, String> {
    let list = || {
        let names: Vec<String> = cameras
            .iter()
            .enumerate()
            .map(|(i, c)| match c.name.as_ref().or(c.node_name.as_ref()) {
                Some(n) => format!("{i} ({n})"),
                None => i.to_string(),
            })
            .collect();
        match names.is_empty() {
            true => "the scene places no camera".to_string(),
            false => format!("the scene's cameras: {}", names.join(", ")),
        }
    };
    match choice {
        None => Ok(cameras.first()),
        Some(CameraChoice::Index(i)) => cameras
            .get(*i)
            .map(Some)
            .ok_or_else(|| format!("--camera {i}: no such camera ({})", list())),
        Some(CameraChoice::Name(n)) => cameras
            .iter()
            .find(|c| c.name.as_deref() == Some(n) || c.node_name.as_deref() == Some(n))
            .map(Some)
            .ok_or_else(|| format!("--camera {n:?}: no camera of that name ({})", list())),
    }
}

/// Sets the builder's camera and image size from `c`; returns them as `.test` lines.
fn place_camera(
    builder: &mut SceneBuilder,
    c: &PlacedCamera,
) -> std::result::Result<String, crate::scene::BuildError> {
    let width = 640u32;
    let (aspect, line) = match c.projection {
        Projection::Perspective { fovy, aspect } => {
            SceneBuilder::check_camera(c.from, c.at, c.up, fovy)?;
            builder.camera(c.from, c.at, c.up, fovy);
            (aspect, camera_line("camera", c.from, c.at, c.up, fovy))
        }
        Projection::Orthographic { xmag, ymag } => {
            let height = 2.0 * ymag;
            SceneBuilder::check_orthographic_camera(c.from, c.at, c.up, height)?;
            builder.orthographic_camera(c.from, c.at, c.up, height);
            let line = camera_line("orthocamera", c.from, c.at, c.up, height);
            (Some(xmag / ymag), line)
        }
    };
    let height = match aspect {
        Some(a) if a.is_finite() && a > 0.0 => ((width as f32 / a).round() as u32).clamp(1, 16384),
        _ => 480,
    };
    builder.size(width, height);
    Ok(format!("size {width} {height}\n{line}\n"))
}

#[cfg(test)]
mod samples;

#[cfg(test)]
mod tests;

#[cfg(test)]
mod vertex_attribute_tests;

#[cfg(test)]
mod uv_set_tests;
