//! The files a scene is read from, recorded as the readers open them (the scene file, the
//! meshes, material libraries, textures, environment maps, included files, glTF buffers), so
//! that a viewer can watch every one and reload the scene when any changes.

use super::SceneBuilder;
use std::path::{Path, PathBuf};

impl SceneBuilder {
    /// Records that the scene reads the file at `path` (once however often it is recorded).
    pub fn record_file(&mut self, path: &Path) {
        if !self.files_read.iter().any(|p| p == path) {
            self.files_read.push(path.to_path_buf());
        }
    }

    /// Records every file of `paths` ([`SceneBuilder::record_file`]).
    pub fn record_files<'a>(&mut self, paths: impl IntoIterator<Item = &'a PathBuf>) {
        for p in paths {
            self.record_file(p);
        }
    }

    /// The files recorded so far, in the order they were first read.
    pub fn files_read(&self) -> &[PathBuf] {
        &self.files_read
    }
}
