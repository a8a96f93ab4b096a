//! Reloading on save: the files a scene was read from (every one its readers record: the
//! scene file, meshes, material libraries, textures, environment maps, glTF buffers, pbrt scenes) are
//! polled for a new modification time or size (a few stat calls every [`POLL`], so no
//! watcher thread or platform API is needed), and a change reloads the scene through the
//! caller's loader; the files of the scene loaded are watched from then on. A scene that
//! fails to load leaves the last good one rendering, and its files watched (a file that
//! only the failed load named, say a mesh not yet written, is not: saving the scene again
//! retries); the error (with file and line, as the reader gives it) is shown on the page.

use penumbra::scene::Scene;
use std::path::PathBuf;
use std::time::{Duration, Instant, SystemTime};

/// How often the files are looked at.
const POLL: Duration = Duration::from_millis(250);

/// Loads the scene again, with the files it read (its error as the reader words it).
pub type Loader = Box<dyn FnMut() -> Result<(Scene, Vec<PathBuf>), String> + Send>;

/// The files to watch and how to load the scene again.
pub struct Reload {
    /// The files the scene reads.
    pub files: Vec<PathBuf>,
    /// The loader.
    pub load: Loader,
}

/// What a file looked like: modification time and size (`None`: unreadable).
type Stamp = Option<(SystemTime, u64)>;

fn stamp(path: &PathBuf) -> Stamp {
    let m = std::fs::metadata(path).ok()?;
    Some((m.modified().ok()?, m.len()))
}

/// The watched files with their stamps.
pub struct Watcher {
    reload: Reload,
    stamps: Vec<Stamp>,
    checked: Instant,
}

impl Watcher {
    /// Watches `reload.files` from their state now.
    pub fn new(reload: Reload) -> Watcher {
        let stamps = reload.files.iter().map(stamp).collect();
        Watcher {
            reload,
            stamps,
            checked: Instant::now(),
        }
    }

    /// Whether a file changed since the last look (looking at most every [`POLL`]).
    pub fn changed(&mut self) -> bool {
        if self.checked.elapsed() < POLL {
            return false;
        }
        self.checked = Instant::now();
        let now: Vec<Stamp> = self.reload.files.iter().map(stamp).collect();
        let changed = now != self.stamps;
        self.stamps = now;
        changed
    }

    /// The number of files watched.
    pub fn watched(&self) -> usize {
        self.reload.files.len()
    }

    /// Loads the scene again, watching its files from now on if it loads.
    pub fn load(&mut self) -> Result<Scene, String> {
        let (scene, files) = (self.reload.load)()?;
        // A file watched already keeps the stamp taken before the load, so that an edit
        // saved while the load ran is seen at the next look; a new one is stamped now.
        self.stamps = files
            .iter()
            .map(|f| match self.reload.files.iter().position(|g| g == f) {
                Some(i) => self.stamps[i],
                None => stamp(f),
            })
            .collect();
        self.reload.files = files;
        Ok(scene)
    }
}
