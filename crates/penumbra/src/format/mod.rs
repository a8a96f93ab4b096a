//! Scene and mesh file parsers. Each turns a file into [`crate::scene::SceneBuilder`] calls.

pub mod bare_mesh;
pub mod gltf;
pub mod mesh;
pub mod obj;
pub mod overrides;
pub mod pbrt;
pub mod ply;
pub mod scene_file;
pub mod test_scene;
mod text;

/// Warnings a reader keeps per file; past this many it counts the rest and says so in one
/// last warning, so a file of a million bad lines cannot fill memory with messages.
pub const MAX_WARNINGS: usize = 1000;

/// The bytes of the file at `path`, refused past `max_bytes` before they are read (an error
/// naming the file and the limit).
pub(crate) fn read_limited(
    path: &std::path::Path,
    max_bytes: u64,
) -> crate::error::Result<Vec<u8>> {
    let file = path.display().to_string();
    let read_error = |source| crate::error::Error::Read {
        path: file.clone(),
        source,
    };
    let len = std::fs::metadata(path).map_err(read_error)?.len();
    if len > max_bytes {
        return Err(crate::error::Error::Document {
            file,
            at: String::new(),
            message: format!("{len} bytes: larger than the {} GiB limit", max_bytes >> 30),
        });
    }
    std::fs::read(path).map_err(read_error)
}

/// The file name of `path` as a `.test` command (`gltf FILE`, `pbrt FILE`) can name it: no
/// spaces, no leading `#`; `what` names the format in the error.
pub(crate) fn command_file_name(
    path: &std::path::Path,
    what: &str,
) -> crate::error::Result<String> {
    path.file_name()
        .and_then(|f| f.to_str())
        .filter(|f| !f.chars().any(char::is_whitespace) && !f.starts_with('#'))
        .map(str::to_string)
        .ok_or_else(|| {
            crate::error::Error::Unsupported(format!(
                "{}: a {what} file name with spaces or a leading # cannot be read as a scene \
                 (rename it)",
                path.display()
            ))
        })
}

/// A non-fatal problem found while reading a file (unknown command, skipped geometry).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Warning {
    /// File name as given.
    pub file: String,
    /// 1-based line number; 0 for formats without lines (glTF: the message names the JSON
    /// path).
    pub line: usize,
    /// What happened.
    pub message: String,
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.line {
            0 => write!(f, "{}: warning: {}", self.file, self.message),
            line => write!(f, "{}:{}: warning: {}", self.file, line, self.message),
        }
    }
}
