//! Checks of an output image path, made before any work: its format, that it is not the
//! input, that it is not a directory.

use crate::Failure;
use penumbra::film::ImageFormat;
use std::path::Path;

/// Whether `a` and `b` name the same existing file.
pub fn same_file(a: &Path, b: &Path) -> bool {
    matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
}

/// The format of `out` (by its extension), or a bad-input failure where it has none, is the
/// `input` file itself (`input_kind` names it: "scene", "image") or is a directory.
pub fn checked_format(out: &Path, input: &Path, input_kind: &str) -> Result<ImageFormat, Failure> {
    let Some(format) = ImageFormat::from_path(out) else {
        return Err(Failure::input(format!(
            "{}: unsupported output format (use a .png or .exr file name)",
            out.display()
        )));
    };
    if same_file(out, input) {
        return Err(Failure::input(format!(
            "{}: refusing to write the image over the input {input_kind}",
            out.display()
        )));
    }
    if out.is_dir() {
        let dir = out.display();
        return Err(Failure::input(format!(
            "{dir}: is a directory (give an image file name)"
        )));
    }
    Ok(format)
}
