//! The library's error type: every message names the file (and line, where there is one) and
//! says what was expected.

use crate::scene::BuildError;

/// Anything that can go wrong between a scene file and an image.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A scene file command could not be read.
    #[error("{file}:{line}: {command}: {message}")]
    Parse {
        /// File name as given.
        file: String,
        /// 1-based line number.
        line: usize,
        /// The command word of that line.
        command: String,
        /// What was wrong and what was expected.
        message: String,
    },
    /// A scene file without lines (glTF) could not be read; `at` says where in it (a JSON
    /// path such as `meshes[0].primitives[1]`; empty for the file as a whole).
    #[error("{file}: {}{message}", if at.is_empty() { String::new() } else { format!("{at}: ") })]
    Document {
        /// File name as given.
        file: String,
        /// Where in the file.
        at: String,
        /// What was wrong and what was expected.
        message: String,
    },
    /// The scene was read but cannot be built (no camera, ...).
    #[error("{file}: {source}")]
    Build {
        /// File name as given.
        file: String,
        /// The reason.
        source: BuildError,
    },
    /// An input file could not be read.
    #[error("{path}: cannot read: {source}")]
    Read {
        /// The path involved.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// An output file could not be written.
    #[error("{path}: cannot write: {source}")]
    Write {
        /// The path involved.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// Encoding an image failed.
    #[error("{path}: cannot encode image: {message}")]
    Image {
        /// The output path.
        path: String,
        /// The encoder's message.
        message: String,
    },
    /// An image file (an EXR to denoise) could not be decoded, or lacks what was asked of it.
    #[error("{path}: cannot read image: {message}")]
    ImageRead {
        /// The file.
        path: String,
        /// What was wrong and what was expected.
        message: String,
    },
    /// The denoiser could not be loaded, or Open Image Denoise reported an error.
    #[error("denoiser: {0}")]
    Denoise(String),
    /// A texture could not be decoded, or its texels make no texture (corrupt, truncated,
    /// empty, too large, an unknown format).
    #[error("{path}: cannot load texture: {message}")]
    Texture {
        /// The file (or, for texels from memory, `texels in memory`).
        path: String,
        /// What was wrong and what was expected.
        message: String,
    },
    /// The scene asks for something this build does not do yet.
    #[error("{0}")]
    Unsupported(String),
    /// The image's render buffers would take more memory than the render options allow.
    #[error("{0}: render a smaller size")]
    ImageTooLarge(crate::render::limits::OverLimit),
    /// The render was cancelled by the caller.
    #[error("render cancelled")]
    Cancelled,
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
