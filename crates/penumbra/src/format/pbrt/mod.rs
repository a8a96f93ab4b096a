//! pbrt-v4 scenes (`.pbrt`): the statements, shapes, materials, textures, lights and camera
//! that research scenes use, mapped onto penumbra's; `docs/pbrt.md` gives the mapping
//! statement by statement.
//!
//! # Handedness
//!
//! pbrt's camera space is left-handed: `LookAt` makes x = up x view the image's right. The
//! course camera penumbra has is right-handed (gluLookAt: right = view x up), so the reader
//! mirrors the whole world (x -> -x) and places the camera in the mirrored world: the image
//! is pbrt's. A camera transform that mirrors itself (`Scale -1 1 1` before `LookAt`, as
//! exporters from right-handed tools write) is already right-handed, and then nothing is
//! mirrored. Triangle windings are chosen so that each surface's front (its emitting side, a
//! dielectric's outside) is the side pbrt's normal points to: pbrt's geometric normal
//! flipped by `ReverseOrientation` and by transforms that swap handedness, or, where a mesh
//! has normals, the side of its shading normals.
//!
//! # Bad input
//!
//! Errors name the file and line (`scene.pbrt:12: Shape: ...`): unterminated strings,
//! unbalanced `AttributeBegin`/`AttributeEnd` and `ObjectBegin`/`ObjectEnd`, unknown
//! statements, unknown parameter types, values of the wrong type or count, out-of-range
//! indices, missing files, includes that include themselves. What is understood but not
//! rendered warns once per kind, with the file and line of its first use, and is skipped.

mod camera;
mod float_textures;
mod lights;
mod materials;
mod octahedral;
mod params;
mod shapes;
mod spectra;
mod statements;
mod textures;
mod tokens;

use super::test_scene::Parsed;
use super::Warning;
use crate::error::{Error, Result};
use crate::material::Material;
use crate::scene::SceneBuilder;
use glam::DMat4;
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

/// The most bytes a `.pbrt` file (each included file) may have: 1 GiB.
pub const MAX_FILE_BYTES: u64 = 1 << 30;

/// How deep `Include` and `Import` may nest.
pub const MAX_INCLUDE_DEPTH: usize = 32;

/// How deep `AttributeBegin` blocks may nest.
pub const MAX_ATTRIBUTE_DEPTH: usize = 10_000;

/// The largest `xresolution` or `yresolution`.
pub const MAX_RESOLUTION: i64 = 32_768;

/// A problem at a line, before the file and statement are attached.
#[derive(Debug)]
pub(super) struct Fail {
    line: usize,
    message: String,
}

impl Fail {
    fn at(line: usize, message: String) -> Fail {
        Fail { line, message }
    }
}

impl From<tokens::TokenError> for Fail {
    fn from(e: tokens::TokenError) -> Fail {
        Fail::at(e.line, e.message)
    }
}

/// Reads the pbrt-v4 scene at `path` (and the files it includes) into a builder, not yet
/// built.
pub fn parse_file(path: &Path) -> Result<Parsed> {
    let mut reader = Reader::new();
    reader.include(path, 0)?;
    reader.finish(path)
}

/// [`parse_file`], and `.test` text that stands for the same scene (a `pbrt` command naming
/// the file, in its directory), for callers that ship scenes as text (the Python package's
/// pickling).
pub fn parse_with_text(path: &Path) -> Result<(Parsed, String)> {
    let file = super::command_file_name(path, "pbrt")?;
    Ok((parse_file(path)?, format!("pbrt {file}\n")))
}

/// [`parse_file`] of text held in memory: `file` names it in messages, and `Include`s and
/// other files resolve against `dir`.
pub fn parse_str(file: &str, text: &str, dir: &Path) -> Result<Parsed> {
    let mut reader = Reader::new();
    reader.run(file, text, dir)?;
    reader.finish(Path::new(file))
}

/// The graphics state that `AttributeBegin` saves and `AttributeEnd` restores.
#[derive(Clone, Debug)]
struct GraphicsState {
    /// pbrt's current transformation matrix (object to pbrt world).
    ctm: DMat4,
    /// `ReverseOrientation`.
    reverse: bool,
    /// The current material, its emission not yet set.
    material: Material,
    /// The current `AreaLightSource`: radiance, and whether both sides emit.
    area_light: Option<(crate::math::Vec3, bool)>,
}

/// What a block statement opened, for checking its close.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Block {
    Attribute,
    Transform,
    Object,
}

impl Block {
    fn opener(self) -> &'static str {
        match self {
            Block::Attribute => "AttributeBegin",
            Block::Transform => "TransformBegin",
            Block::Object => "ObjectBegin",
        }
    }
}

/// A saved state with the block that saved it and where.
struct Saved {
    state: GraphicsState,
    block: Block,
    file: String,
    line: usize,
}

/// A file being read: its name in messages and the directory its paths resolve against.
struct Place {
    file: String,
    dir: PathBuf,
}

/// One reading of a scene and everything it includes.
pub(super) struct Reader {
    builder: SceneBuilder,
    warnings: Vec<Warning>,
    noted: HashSet<String>,
    state: GraphicsState,
    saved: Vec<Saved>,
    named_coordinates: HashMap<String, DMat4>,
    named_materials: HashMap<String, Material>,
    textures: textures::Textures,
    objects: HashMap<String, shapes::ObjectDefinition>,
    /// The object being defined (between `ObjectBegin` and `ObjectEnd`).
    defining: Option<(String, shapes::ObjectDefinition)>,
    /// Whether `WorldBegin` was seen.
    in_world: bool,
    /// pbrt world to penumbra world: the mirror that makes the camera right-handed, or the
    /// identity (module docs).
    mirror: DMat4,
    options: camera::Options,
    /// Whether an infinite light was set.
    builder_has_environment: bool,
    /// The directory of the scene file: pbrt-v4 resolves every relative path against it.
    root_dir: Option<PathBuf>,
    /// The canonical paths of the files being read, outermost first.
    include_stack: Vec<PathBuf>,
    place: Place,
}

impl Reader {
    fn new() -> Reader {
        Reader {
            builder: SceneBuilder::new(),
            warnings: Vec::new(),
            noted: HashSet::new(),
            state: GraphicsState {
                ctm: DMat4::IDENTITY,
                reverse: false,
                material: materials::default_material(),
                area_light: None,
            },
            saved: Vec::new(),
            named_coordinates: HashMap::new(),
            named_materials: HashMap::new(),
            textures: Default::default(),
            objects: HashMap::new(),
            defining: None,
            in_world: false,
            mirror: camera::MIRROR,
            options: Default::default(),
            builder_has_environment: false,
            root_dir: None,
            include_stack: Vec::new(),
            place: Place {
                file: String::new(),
                dir: PathBuf::new(),
            },
        }
    }

    /// A warning at `line` of the current file.
    fn warn(&mut self, line: usize, message: String) {
        if self.warnings.len() < super::MAX_WARNINGS {
            self.warnings.push(Warning {
                file: self.place.file.clone(),
                line,
                message,
            });
        }
    }

    /// A warning said once per `kind` however often its cause appears.
    fn note_once(&mut self, kind: &str, line: usize, message: String) {
        if self.noted.insert(kind.to_string()) {
            self.warn(line, message);
        }
    }

    /// Something understood but not rendered as pbrt renders it (skipped or approximated):
    /// warned once per kind, naming the place of its first use.
    fn unsupported(&mut self, kind: &str, line: usize, what: &str) {
        self.note_once(kind, line, format!("{what} (warned once)"));
    }

    /// Reads the file at `path` at include depth `depth` (0: the scene file).
    fn include(&mut self, path: &Path, depth: usize) -> Result<()> {
        let name = path.display().to_string();
        let canonical = path.canonicalize().map_err(|source| Error::Read {
            path: name.clone(),
            source,
        })?;
        if self.include_stack.contains(&canonical) {
            let chain: Vec<String> = self
                .include_stack
                .iter()
                .chain([&canonical])
                .map(|p| p.display().to_string())
                .collect();
            return Err(Error::Unsupported(format!(
                "{name}: included again while it is being read (an include loop: {})",
                chain.join(" -> ")
            )));
        }
        if depth > MAX_INCLUDE_DEPTH {
            return Err(Error::Unsupported(format!(
                "{name}: includes nest more than {MAX_INCLUDE_DEPTH} deep"
            )));
        }
        let bytes = super::read_limited(path, MAX_FILE_BYTES)?;
        let text = String::from_utf8_lossy(&bytes);
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        self.include_stack.push(canonical);
        let result = self.run(&name, &text, &dir);
        self.include_stack.pop();
        result
    }

    /// Reads the statements of `text` (file `file`, paths resolving against `dir`).
    fn run(&mut self, file: &str, text: &str, dir: &Path) -> Result<()> {
        if self.root_dir.is_none() {
            self.root_dir = Some(dir.to_path_buf());
        }
        let outer = std::mem::replace(
            &mut self.place,
            Place {
                file: file.to_string(),
                dir: dir.to_path_buf(),
            },
        );
        let result = self.statements(text);
        self.place = outer;
        result
    }

    /// An error at `line` of the current file in `statement`.
    fn error(&self, statement: &str, fail: Fail) -> Error {
        Error::Parse {
            file: self.place.file.clone(),
            line: fail.line,
            command: statement.to_string(),
            message: fail.message,
        }
    }

    /// A path named in the current file: against its directory, or where nothing is there,
    /// against the scene file's (pbrt-v4's own rule, which scenes that include files from
    /// subdirectories rely on).
    fn resolve(&self, name: &str) -> PathBuf {
        let here = self.place.dir.join(name);
        match &self.root_dir {
            Some(root) if !here.exists() && root.join(name).exists() => root.join(name),
            _ => here,
        }
    }

    /// Checks that every block is closed, puts the camera and settings into the builder, and
    /// hands it over.
    fn finish(mut self, path: &Path) -> Result<Parsed> {
        if let Some(open) = self.saved.last() {
            return Err(Error::Parse {
                file: open.file.clone(),
                line: open.line,
                command: open.block.opener().to_string(),
                message: format!(
                    "never closed (no {} before the end of the scene)",
                    match open.block {
                        Block::Object => "ObjectEnd",
                        Block::Transform => "TransformEnd",
                        Block::Attribute => "AttributeEnd",
                    }
                ),
            });
        }
        let file = path.display().to_string();
        self.place.file = file.clone();
        self.apply_options(path)?;
        let advisories = self.builder.advisories();
        for message in advisories {
            self.warn(0, message);
        }
        Ok(Parsed {
            builder: self.builder,
            warnings: self.warnings,
            size_line: None,
        })
    }
}

#[cfg(test)]
mod light_tests;
#[cfg(test)]
mod shape_tests;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod texture_tests;

/// A statement's failure: at a line of the current file, or an error that already names
/// its place (a mesh file's).
#[derive(Debug)]
pub(super) enum Problem {
    At(Fail),
    Done(Error),
}

impl From<Fail> for Problem {
    fn from(f: Fail) -> Problem {
        Problem::At(f)
    }
}

impl From<Error> for Problem {
    fn from(e: Error) -> Problem {
        Problem::Done(e)
    }
}

impl Problem {
    fn into_error(self, reader: &Reader, statement: &str) -> Error {
        match self {
            Problem::At(f) => reader.error(statement, f),
            Problem::Done(e) => e,
        }
    }
}
