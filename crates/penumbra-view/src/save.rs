//! Where the save button writes: the `-o` path when one was given, else beside the scene
//! file (`NAME-view-Nspp.png` or `.exr`), else (a scene without a file) in the working
//! directory. The page only picks PNG or EXR; it never names a path. Writes are atomic
//! (`penumbra::film::OutputFile`: a temporary file, fsync, rename).

use penumbra::film::ImageFormat;
use std::path::{Path, PathBuf};

/// The place saves go.
#[derive(Clone, Debug)]
pub enum SaveTarget {
    /// Exactly this file (its extension gives the format).
    Fixed(PathBuf),
    /// Files named after the scene in this directory.
    Beside {
        /// The directory.
        dir: PathBuf,
        /// The scene's file stem.
        stem: String,
    },
}

impl SaveTarget {
    /// Saves of a scene read from `scene` (none for a scene without a file), or to `output`.
    pub fn new(scene: Option<&Path>, output: Option<PathBuf>) -> SaveTarget {
        if let Some(o) = output {
            return SaveTarget::Fixed(o);
        }
        let dir = scene
            .and_then(Path::parent)
            .map(Path::to_path_buf)
            .unwrap_or_default();
        let stem = scene
            .and_then(Path::file_stem)
            .map_or("penumbra".into(), |s| s.to_string_lossy().into_owned());
        SaveTarget::Beside { dir, stem }
    }

    /// Where saves go, in words, for the page.
    pub fn describe(&self) -> String {
        match self {
            SaveTarget::Fixed(p) => p.display().to_string(),
            SaveTarget::Beside { dir, stem } => dir
                .join(format!("{stem}-view-<spp>spp.<png|exr>"))
                .display()
                .to_string(),
        }
    }

    /// The file a save of `spp` samples per pixel in `format` goes to, and its format (a
    /// fixed path's own, whatever the page asked).
    pub fn path(&self, spp: u32, format: ImageFormat) -> (PathBuf, ImageFormat) {
        match self {
            SaveTarget::Fixed(p) => (p.clone(), ImageFormat::from_path(p).unwrap_or(format)),
            SaveTarget::Beside { dir, stem } => {
                let ext = match format {
                    ImageFormat::Png => "png",
                    ImageFormat::Exr => "exr",
                };
                (dir.join(format!("{stem}-view-{spp}spp.{ext}")), format)
            }
        }
    }
}
