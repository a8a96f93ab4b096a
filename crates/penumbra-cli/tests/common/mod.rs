//! Helpers shared by the CLI's integration tests: the binary and a scratch directory.
#![allow(dead_code)] // each test file uses a different subset

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `penumbra` binary under test.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_penumbra"))
}

/// Runs `cmd` in `cwd` to completion.
pub fn run(cmd: &mut Command, cwd: &Path) -> Output {
    cmd.current_dir(cwd).output().unwrap()
}

/// The command's standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fresh directory under the system temp dir, removed on drop.
pub struct TempDir(pub PathBuf);

impl TempDir {
    /// `penumbra-<tag>-<pid>`, emptied if it exists.
    pub fn new(tag: &str) -> Self {
        let p = std::env::temp_dir().join(format!("penumbra-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        TempDir(p)
    }

    /// A path inside the directory.
    pub fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    /// Writes a file and returns its path.
    pub fn file(&self, name: &str, bytes: impl AsRef<[u8]>) -> PathBuf {
        let p = self.0.join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    }

    /// The directory's entries, sorted.
    pub fn entries(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// An OpenEXR file as penumbra writes it: single part, uncompressed scanlines, FLOAT B, G, R.
pub struct Exr {
    /// Width and height (from the data window, which must start at 0, 0).
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `[r, g, b]` per pixel, rows from the top.
    pub pixels: Vec<[f32; 3]>,
    /// Attribute names in file order.
    pub attributes: Vec<String>,
}

/// Reads `bytes` as such a file, written for these tests alone (independent of the writer),
/// asserting the layout: magic, version 2 single-part scanline flags, the required header
/// attributes, uncompressed, channels B, G, R of FLOAT, increasing lines, and a file size
/// that is exactly header + offsets + scanlines.
pub fn read_exr(b: &[u8]) -> Exr {
    let u32_at = |i: usize| u32::from_le_bytes(b[i..i + 4].try_into().unwrap());
    let cstr = |at: &mut usize| {
        let end = *at + b[*at..].iter().position(|&c| c == 0).unwrap();
        let s = String::from_utf8(b[*at..end].to_vec()).unwrap();
        *at = end + 1;
        s
    };
    assert_eq!(&b[0..4], &[0x76, 0x2f, 0x31, 0x01], "EXR magic");
    assert_eq!(&b[4..8], &[2, 0, 0, 0], "version 2, single-part scanline");
    let mut at = 8;
    let (mut attributes, mut chlist, mut window, mut compression, mut order) =
        (Vec::new(), None, None, None, None);
    while b[at] != 0 {
        let name = cstr(&mut at);
        let kind = cstr(&mut at);
        let n = u32_at(at) as usize;
        let value = (at + 4, n);
        match (name.as_str(), kind.as_str()) {
            ("channels", "chlist") => chlist = Some(value),
            ("dataWindow", "box2i") => window = Some(value),
            ("compression", "compression") => compression = Some(b[value.0]),
            ("lineOrder", "lineOrder") => order = Some(b[value.0]),
            _ => {}
        }
        attributes.push(name);
        at += 4 + n;
    }
    at += 1;
    for want in [
        "channels",
        "compression",
        "dataWindow",
        "displayWindow",
        "lineOrder",
        "pixelAspectRatio",
        "screenWindowCenter",
        "screenWindowWidth",
    ] {
        assert!(attributes.iter().any(|a| a == want), "no {want}");
    }
    assert_eq!(compression, Some(0), "uncompressed");
    assert_eq!(order, Some(0), "increasing y");
    let (w0, n) = window.expect("a box2i dataWindow");
    assert_eq!(n, 16);
    assert_eq!((u32_at(w0), u32_at(w0 + 4)), (0, 0));
    let (width, height) = (u32_at(w0 + 8) as usize + 1, u32_at(w0 + 12) as usize + 1);
    let (c0, n) = chlist.expect("a chlist");
    let mut i = c0;
    let mut names = Vec::new();
    while b[i] != 0 {
        names.push(cstr(&mut i));
        assert_eq!(u32_at(i), 2, "FLOAT samples");
        assert_eq!((u32_at(i + 8), u32_at(i + 12)), (1, 1), "no subsampling");
        i += 16;
    }
    assert_eq!(i + 1, c0 + n);
    assert_eq!(names, ["B", "G", "R"]);
    let line = 8 + 12 * width;
    assert_eq!(b.len(), at + 8 * height + height * line, "file size");
    let f = |i: usize| f32::from_le_bytes(b[i..i + 4].try_into().unwrap());
    let mut pixels = Vec::with_capacity(width * height);
    for y in 0..height {
        let off = u64::from_le_bytes(b[at + 8 * y..at + 8 * y + 8].try_into().unwrap()) as usize;
        assert_eq!(off, at + 8 * height + y * line, "offset of line {y}");
        assert_eq!(
            (u32_at(off) as usize, u32_at(off + 4) as usize),
            (y, 12 * width)
        );
        let px = off + 8;
        for x in 0..width {
            let (b_, g, r) = (
                f(px + 4 * x),
                f(px + 4 * (width + x)),
                f(px + 4 * (2 * width + x)),
            );
            pixels.push([r, g, b_]);
        }
    }
    Exr {
        width,
        height,
        pixels,
        attributes,
    }
}
