//! Where the texture file a material names is: relative to the MTL file's folder, with
//! backslashes read as separators, and, where the exact path does not exist, each component
//! matched ignoring case (files made on Windows name `SP_LUK.JPG` for `sp_luk.JPG`).

use std::collections::HashMap;
use std::path::{Component, Path, PathBuf};

/// Texture lookups relative to one folder, each name looked up once (a file may name one
/// texture in hundreds of materials).
pub(super) struct TextureLookup<'a> {
    dir: &'a Path,
    found: HashMap<String, Result<PathBuf, PathBuf>>,
}

impl<'a> TextureLookup<'a> {
    pub(super) fn new(dir: &'a Path) -> Self {
        TextureLookup {
            dir,
            found: HashMap::new(),
        }
    }

    /// The existing file `name` names, or `Err` with the path tried.
    pub(super) fn find(&mut self, name: &str) -> Result<PathBuf, PathBuf> {
        if let Some(r) = self.found.get(name) {
            return r.clone();
        }
        let r = find_texture(self.dir, name);
        self.found.insert(name.to_string(), r.clone());
        r
    }
}

/// The existing file `name` names relative to `dir` (absolute names are kept), or `Err` with
/// the exact path that was tried.
pub(super) fn find_texture(dir: &Path, name: &str) -> Result<PathBuf, PathBuf> {
    // On Unix a backslash is a legal file name byte, but in an MTL file it is a Windows
    // separator far more often than part of a name.
    let name = name.replace('\\', "/");
    let name = Path::new(&name);
    let exact = dir.join(name);
    if exact.is_file() {
        return Ok(exact);
    }
    match_ignoring_case(dir, name).ok_or(exact)
}

/// Walks `name` from `dir` (or from its root when absolute), taking at each step the entry
/// that matches the component exactly or, failing that, ignoring case (the first such entry in
/// name order, so the answer does not depend on the order the system lists a folder in).
fn match_ignoring_case(dir: &Path, name: &Path) -> Option<PathBuf> {
    let mut at = if name.has_root() {
        PathBuf::new()
    } else {
        dir.to_path_buf()
    };
    for component in name.components() {
        match component {
            Component::Prefix(_) | Component::RootDir | Component::ParentDir => at.push(component),
            Component::CurDir => {}
            Component::Normal(part) => {
                let exact = at.join(part);
                if exact.exists() {
                    at = exact;
                    continue;
                }
                let wanted = part.to_str()?.to_lowercase();
                // `Path::new("")` names the current folder, but `read_dir("")` fails.
                let listed = if at.as_os_str().is_empty() {
                    Path::new(".")
                } else {
                    at.as_path()
                };
                let entry = std::fs::read_dir(listed)
                    .ok()?
                    .flatten()
                    .map(|e| e.file_name())
                    .filter(|n| n.to_str().is_some_and(|n| n.to_lowercase() == wanted))
                    .min()?;
                at.push(entry);
            }
        }
    }
    at.is_file().then_some(at)
}
