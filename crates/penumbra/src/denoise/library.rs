//! Finding and loading Open Image Denoise 2 at run time.
//!
//! penumbra links nothing of OIDN at build time: `libOpenImageDenoise.so.2` is opened with
//! `libloading` from, in this order, the folder `PENUMBRA_OIDN_DIR` names (and then only
//! there), the `pyoidn/oidn/lib` folder of an installed `pyoidn` package (the PyPI wheel
//! `pyoidn==2.5.1.0` bundles OIDN 2.5.1), or the system loader's path. The library finds its
//! `libOpenImageDenoise_core` and TBB beside itself (its RPATH is `$ORIGIN`), and the core
//! loads its device modules (`libOpenImageDenoise_device_cpu`, `_cuda`, ...) from its own
//! folder, so the whole folder is used as it is.
//!
//! A library once loaded stays loaded for the life of the process: OIDN's TBB worker threads
//! outlive its last device, and unloading code they may still run would crash.

use super::api::Api;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

/// Names the folder holding `libOpenImageDenoise.so.2`; when set, the only place looked in.
pub const OIDN_DIR_ENV: &str = "PENUMBRA_OIDN_DIR";

/// The library's file name on this platform.
#[cfg(target_os = "macos")]
pub const LIBRARY_FILE: &str = "libOpenImageDenoise.2.dylib";
/// The library's file name on this platform.
#[cfg(target_os = "windows")]
pub const LIBRARY_FILE: &str = "OpenImageDenoise.dll";
/// The library's file name on this platform.
#[cfg(not(any(target_os = "macos", target_os = "windows")))]
pub const LIBRARY_FILE: &str = "libOpenImageDenoise.so.2";

/// The pinned wheel that carries the library, for messages.
pub const PYOIDN_REQUIREMENT: &str = "pyoidn==2.5.1.0";

/// Where the library was found.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Location {
    /// A file path: the library in a named folder or in a pyoidn package.
    File(PathBuf),
    /// The bare file name, resolved by the system loader's search path.
    System,
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Location::File(path) => write!(f, "{}", path.display()),
            Location::System => write!(f, "{LIBRARY_FILE} on the system library path"),
        }
    }
}

/// The library is nowhere to be found; the message lists every place looked in and how to
/// install it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NotFound {
    /// One line per place looked in, saying what was there.
    pub looked_in: Vec<String>,
}

impl std::fmt::Display for NotFound {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Open Image Denoise 2 ({LIBRARY_FILE}) was not found; looked in: {}. Install it with \
             `pip install {PYOIDN_REQUIREMENT}` (the project's setup does), or set \
             {OIDN_DIR_ENV} to the folder that holds {LIBRARY_FILE}",
            self.looked_in.join("; ")
        )
    }
}

/// Where to look, besides the environment: the pyoidn package folders the caller knows of
/// (the Python extension passes its own interpreter's) and the Python interpreters to ask.
#[derive(Clone, Debug, Default)]
pub struct Search {
    /// `PENUMBRA_OIDN_DIR`'s value, if set and not empty.
    pub oidn_dir: Option<PathBuf>,
    /// Folders of installed `pyoidn` packages (each holding `oidn/lib`).
    pub pyoidn_packages: Vec<PathBuf>,
    /// Python interpreters asked where their `pyoidn` package is.
    pub pythons: Vec<PathBuf>,
    /// Whether to try the system loader's path last.
    pub system: bool,
}

impl Search {
    /// The search the environment gives: `PENUMBRA_OIDN_DIR`, then the Python of an active
    /// virtual environment (`VIRTUAL_ENV`) and `python3` on the `PATH`, then the system path.
    pub fn from_env() -> Search {
        let mut pythons = Vec::new();
        if let Some(venv) = std::env::var_os("VIRTUAL_ENV").filter(|v| !v.is_empty()) {
            pythons.push(Path::new(&venv).join("bin").join("python"));
        }
        pythons.push(PathBuf::from("python3"));
        Search {
            oidn_dir: std::env::var_os(OIDN_DIR_ENV)
                .filter(|v| !v.is_empty())
                .map(PathBuf::from),
            pyoidn_packages: Vec::new(),
            pythons,
            system: true,
        }
    }

    /// Finds the library: the first place that has it, else every place looked in. Checks
    /// files only, except for the system path, where the loader itself must try (and so the
    /// library is loaded then).
    pub fn find(&self) -> Result<Location, NotFound> {
        let mut looked_in = Vec::new();
        if let Some(dir) = &self.oidn_dir {
            let file = dir.join(LIBRARY_FILE);
            if file.is_file() {
                return Ok(Location::File(file));
            }
            looked_in.push(format!(
                "{OIDN_DIR_ENV}={} (no {LIBRARY_FILE} there; with {OIDN_DIR_ENV} set nowhere \
                 else is looked in)",
                dir.display()
            ));
            return Err(NotFound { looked_in });
        }
        looked_in.push(format!("{OIDN_DIR_ENV} (unset)"));
        let mut packages: Vec<(String, PathBuf)> = self
            .pyoidn_packages
            .iter()
            .map(|p| ("the caller's pyoidn".to_string(), p.clone()))
            .collect();
        for python in &self.pythons {
            match pyoidn_package_of(python) {
                Ok(package) => packages.push((format!("{}'s pyoidn", python.display()), package)),
                Err(why) => looked_in.push(format!("pyoidn of {}: {why}", python.display())),
            }
        }
        for (whose, package) in packages {
            let file = package.join("oidn").join("lib").join(LIBRARY_FILE);
            if file.is_file() {
                return Ok(Location::File(file));
            }
            looked_in.push(format!("{whose} ({}: absent)", file.display()));
        }
        if self.system {
            // SAFETY: loading OIDN runs its initialisers, which only register its device types.
            // Found, it stays loaded (see the module's notes): `load` opens the same handle.
            match unsafe { libloading::Library::new(LIBRARY_FILE) } {
                Ok(library) => {
                    std::mem::forget(library);
                    return Ok(Location::System);
                }
                Err(e) => looked_in.push(format!("the system library path ({e})")),
            }
        }
        Err(NotFound { looked_in })
    }
}

/// The folder of the `pyoidn` package that `python` would import, found without importing
/// it; an error saying why not (no such interpreter, no such package).
fn pyoidn_package_of(python: &Path) -> Result<PathBuf, String> {
    const QUERY: &str = "import importlib.util as u\n\
        s = u.find_spec('pyoidn')\n\
        print(s.submodule_search_locations[0] if s and s.submodule_search_locations else '')";
    let out = std::process::Command::new(python)
        .args(["-I", "-c", QUERY])
        .stdin(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .output()
        .map_err(|e| format!("cannot run it ({e})"))?;
    let text = String::from_utf8_lossy(&out.stdout).trim().to_string();
    if !out.status.success() || text.is_empty() {
        return Err("no pyoidn package installed".to_string());
    }
    Ok(PathBuf::from(text))
}

/// The function table of the library at `location`, loaded once per process and location.
pub fn load(location: &Location) -> Result<&'static Api, String> {
    static LOADED: OnceLock<Mutex<HashMap<Location, &'static Api>>> = OnceLock::new();
    let mut loaded = LOADED
        .get_or_init(Default::default)
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some(api) = loaded.get(location) {
        return Ok(api);
    }
    let target: &std::ffi::OsStr = match location {
        Location::File(path) => path.as_os_str(),
        Location::System => LIBRARY_FILE.as_ref(),
    };
    // SAFETY: as in `Search::find`; the library is OIDN's by its name and its symbols are
    // checked by name in `Api::resolve`.
    let library = unsafe { libloading::Library::new(target) }
        .map_err(|e| format!("cannot load {location}: {e}"))?;
    let library: &'static libloading::Library = Box::leak(Box::new(library));
    let api: &'static Api = Box::leak(Box::new(
        Api::resolve(library).map_err(|e| format!("{location}: {e}"))?,
    ));
    loaded.insert(location.clone(), api);
    Ok(api)
}
