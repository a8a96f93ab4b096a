//! The bytes a glTF document refers to: its buffers (the GLB `BIN` chunk, files beside it,
//! base64 data URIs) and its images' bytes (files, data URIs, buffer views).

use super::GltfError;
use base64::Engine;
use std::borrow::Cow;
use std::path::{Path, PathBuf};

/// The most bytes one buffer may declare: 2 GiB (a glTF `byteLength` is checked against it
/// before anything is read).
pub const MAX_BUFFER_BYTES: u64 = 1 << 31;

/// Where a URI points.
#[derive(Debug)]
pub(super) enum Uri<'a> {
    /// A file, relative to the glTF file's directory (percent-decoded).
    File(PathBuf),
    /// The bytes of a `data:` URI, decoded.
    Data(Vec<u8>),
    /// Something penumbra does not fetch (`http:`, ...).
    Other(&'a str),
}

/// Resolves `uri` (from the JSON at `what`) against `dir`.
pub(super) fn resolve<'a>(uri: &'a str, dir: &Path, what: &str) -> Result<Uri<'a>, GltfError> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (header, payload) = rest.split_once(',').ok_or_else(|| {
            GltfError::at(
                what,
                "a data URI without a comma before its data".to_string(),
            )
        })?;
        if !header.ends_with(";base64") {
            return Err(GltfError::at(
                what,
                "a data URI that is not base64 (`data:...;base64,`)".to_string(),
            ));
        }
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(payload.trim())
            .map_err(|e| GltfError::at(what, format!("its data URI is not valid base64: {e}")))?;
        return Ok(Uri::Data(bytes));
    }
    // A scheme (letters, then `:`) other than a Windows drive letter.
    if let Some((scheme, _)) = uri.split_once(':') {
        if scheme.len() > 1 && scheme.chars().all(|c| c.is_ascii_alphabetic()) {
            return Ok(Uri::Other(uri));
        }
    }
    let decoded = percent_decode(uri).ok_or_else(|| {
        GltfError::at(what, format!("URI {uri:?} is not valid UTF-8 once decoded"))
    })?;
    Ok(Uri::File(dir.join(decoded)))
}

/// `%XX` escapes decoded (RFC 3986); `None` if the result is not UTF-8.
fn percent_decode(s: &str) -> Option<String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let (Some(h), Some(l)) = (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8(out).ok()
}

/// The data of every buffer of `doc`, in order, each at least its declared `byteLength`;
/// `record` is told each file read.
pub(super) fn buffers(
    doc: &gltf::Document,
    blob: Option<Vec<u8>>,
    dir: &Path,
    record: &mut dyn FnMut(&Path),
) -> Result<Vec<Vec<u8>>, GltfError> {
    let mut blob = blob;
    let mut out = Vec::new();
    for b in doc.buffers() {
        let what = format!("buffers[{}]", b.index());
        let declared = b.length() as u64;
        if declared > MAX_BUFFER_BYTES {
            return Err(GltfError::at(
                &what,
                format!(
                    "byteLength {declared} is more than the {} GiB a buffer may have",
                    MAX_BUFFER_BYTES >> 30
                ),
            ));
        }
        let data = match b.source() {
            gltf::buffer::Source::Bin => blob.take().ok_or_else(|| {
                GltfError::at(
                    &what,
                    "refers to the GLB's binary chunk, which the file lacks (or a second \
                     buffer refers to it)"
                        .to_string(),
                )
            })?,
            gltf::buffer::Source::Uri(uri) => match resolve(uri, dir, &what)? {
                Uri::Data(bytes) => bytes,
                Uri::File(path) => {
                    record(&path);
                    read_capped(&path, MAX_BUFFER_BYTES, &what)?
                }
                Uri::Other(uri) => {
                    return Err(GltfError::at(
                        &what,
                        format!("URI {uri:?}: penumbra reads files and data URIs only"),
                    ))
                }
            },
        };
        if (data.len() as u64) < declared {
            return Err(GltfError::at(
                &what,
                format!(
                    "holds {} bytes but declares byteLength {declared}: the data is truncated",
                    data.len()
                ),
            ));
        }
        out.push(data);
    }
    Ok(out)
}

/// The file at `path`, refused past `cap` bytes before it is read.
fn read_capped(path: &Path, cap: u64, what: &str) -> Result<Vec<u8>, GltfError> {
    let cannot =
        |e: std::io::Error| GltfError::at(what, format!("cannot read {}: {e}", path.display()));
    let len = std::fs::metadata(path).map_err(cannot)?.len();
    if len > cap {
        return Err(GltfError::at(
            what,
            format!("{} is {len} bytes, more than {cap}", path.display()),
        ));
    }
    std::fs::read(path).map_err(cannot)
}

/// Where image `image`'s bytes are.
pub(super) enum ImageBytes<'a> {
    /// A file (decoded through the texture cache by path, once however many files name it).
    File(PathBuf),
    /// Bytes held in memory: a buffer view's or a data URI's.
    Memory(Cow<'a, [u8]>),
}

/// The bytes of `image`, and whether they are TGA by their MIME type or name.
pub(super) fn image_bytes<'a>(
    image: &gltf::Image<'a>,
    buffers: &'a [Vec<u8>],
    dir: &Path,
) -> Result<(ImageBytes<'a>, bool), GltfError> {
    let what = format!("images[{}]", image.index());
    match image.source() {
        gltf::image::Source::View { view, mime_type } => {
            let data = &buffers[view.buffer().index()];
            let range = view_range(view.offset(), view.length(), data.len())
                .ok_or_else(|| GltfError::at(&what, out_of_range(&view)))?;
            let tga = mime_type.contains("tga");
            Ok((ImageBytes::Memory(Cow::Borrowed(&data[range])), tga))
        }
        gltf::image::Source::Uri { uri, mime_type } => {
            let tga = mime_type.is_some_and(|m| m.contains("tga"))
                || uri.to_ascii_lowercase().ends_with(".tga");
            match resolve(uri, dir, &what)? {
                Uri::File(path) => Ok((ImageBytes::File(path), tga)),
                Uri::Data(bytes) => Ok((ImageBytes::Memory(Cow::Owned(bytes)), tga)),
                Uri::Other(uri) => Err(GltfError::at(
                    &what,
                    format!("URI {uri:?}: penumbra reads files and data URIs only"),
                )),
            }
        }
    }
}

/// The byte range of a view of `length` bytes at `offset` in a buffer of `buffer_len` bytes.
pub(super) fn view_range(
    offset: usize,
    length: usize,
    buffer_len: usize,
) -> Option<std::ops::Range<usize>> {
    let end = offset.checked_add(length)?;
    (end <= buffer_len).then_some(offset..end)
}

/// The message for a buffer view that reaches past its buffer.
pub(super) fn out_of_range(view: &gltf::buffer::View) -> String {
    format!(
        "bufferViews[{}] (bytes {} to {} of buffers[{}]) reaches past the end of its buffer",
        view.index(),
        view.offset(),
        view.offset() as u64 + view.length() as u64,
        view.buffer().index()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uris_resolve_to_files_data_or_other_schemes() {
        let dir = Path::new("/models");
        match resolve("tex%20ture.png", dir, "x").unwrap() {
            Uri::File(p) => assert_eq!(p, Path::new("/models/tex ture.png")),
            _ => panic!("a file"),
        }
        match resolve("data:application/octet-stream;base64,AAEC", dir, "x").unwrap() {
            Uri::Data(b) => assert_eq!(b, [0, 1, 2]),
            _ => panic!("data"),
        }
        assert!(matches!(
            resolve("https://example.com/a.bin", dir, "x").unwrap(),
            Uri::Other(_)
        ));
        let e = resolve("data:text/plain,hello", dir, "buffers[0]").unwrap_err();
        assert!(e.to_string().contains("buffers[0]"), "{e}");
        assert!(resolve("data:;base64,@@@", dir, "x").is_err());
        assert_eq!(percent_decode("a%2Fb%zz%4").unwrap(), "a/b%zz%4");
        assert_eq!(view_range(4, 4, 8), Some(4..8));
        assert_eq!(view_range(4, 5, 8), None);
        assert_eq!(view_range(usize::MAX, 2, 8), None);
    }
}
