//! [`TextureCache`]: each texture file decoded once per colour space, however many materials
//! name it and however they spell its path.

use super::{ColorSpace, MipImage};
use crate::error::{Error, Result};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The decoded images of a scene, by canonical path and colour space.
///
/// A file read as sRGB colour and as linear data (a texture used both as albedo and as a
/// mask) is two images: the pyramid's levels are filtered in linear space, which depends on
/// the decoding.
#[derive(Debug, Default)]
pub struct TextureCache {
    images: HashMap<(Source, ColorSpace), Arc<MipImage>>,
}

/// Where an image's bytes come from.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
enum Source {
    /// A file, by canonical path.
    File(PathBuf),
    /// Bytes inside another file (a glTF buffer or data URI), by the caller's name for them.
    Embedded(String),
}

impl TextureCache {
    /// An empty cache.
    pub fn new() -> TextureCache {
        TextureCache::default()
    }

    /// The image of the file at `path` decoded in `space`: read and built on the first
    /// request for that file (by its canonical path: `a/./t.png`, `a/../a/t.png` and a link
    /// to it are one file) and colour space, shared after that.
    ///
    /// Errors as [`MipImage::open`]; a file that cannot be found is an [`Error::Read`] naming
    /// `path` as given. Failures are not cached: a later request tries again.
    pub fn load(&mut self, path: &Path, space: ColorSpace) -> Result<Arc<MipImage>> {
        let canonical = path.canonicalize().map_err(|source| Error::Read {
            path: path.display().to_string(),
            source,
        })?;
        self.get_or_insert((Source::File(canonical), space), || {
            MipImage::open(path, space)
        })
    }

    /// The image of the bytes `bytes()` gives (an image file held in memory, such as one
    /// embedded in a glTF file) decoded in `space`, decoded on the first request for `name`
    /// (which must identify the bytes: the glTF reader gives the file's canonical path and
    /// the image's index) and colour space, shared after that. `tga`: the bytes are a TGA
    /// image (which has no signature). Errors as [`MipImage::decode_bytes`], naming `name`.
    pub fn load_embedded<'a>(
        &mut self,
        name: &str,
        bytes: impl FnOnce() -> Result<std::borrow::Cow<'a, [u8]>>,
        space: ColorSpace,
        tga: bool,
    ) -> Result<Arc<MipImage>> {
        self.get_or_insert((Source::Embedded(name.to_string()), space), || {
            MipImage::decode_bytes(&bytes()?, name, space, tga)
        })
    }

    fn get_or_insert(
        &mut self,
        key: (Source, ColorSpace),
        decode: impl FnOnce() -> Result<MipImage>,
    ) -> Result<Arc<MipImage>> {
        if let Some(image) = self.images.get(&key) {
            return Ok(Arc::clone(image));
        }
        let image = Arc::new(decode()?);
        self.images.insert(key, Arc::clone(&image));
        Ok(image)
    }

    /// The number of images held.
    pub fn len(&self) -> usize {
        self.images.len()
    }

    /// Whether the cache holds no image.
    pub fn is_empty(&self) -> bool {
        self.images.is_empty()
    }

    /// The bytes of all the images held (each once, however many textures share it), for
    /// memory limits and reports.
    pub fn memory_bytes(&self) -> usize {
        self.images.values().map(|i| i.memory_bytes()).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "penumbra-texture-cache-{}-{name}",
            std::process::id()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn write_grey_png(path: &Path, value: u8) {
        image::GrayImage::from_pixel(3, 2, image::Luma([value]))
            .save(path)
            .unwrap();
    }

    #[test]
    fn each_file_is_decoded_once_per_colour_space() {
        let dir = scratch("once");
        let path = dir.join("t.png");
        write_grey_png(&path, 200);
        let mut cache = TextureCache::new();
        let first = cache.load(&path, ColorSpace::Srgb).unwrap();
        // Another spelling of the same file: the same image.
        let again = cache
            .load(&dir.join(".").join("t.png"), ColorSpace::Srgb)
            .unwrap();
        assert!(Arc::ptr_eq(&first, &again));
        // The file changed on disk is not read again: the cache decoded it once.
        write_grey_png(&path, 10);
        let third = cache.load(&path, ColorSpace::Srgb).unwrap();
        assert!(Arc::ptr_eq(&first, &third));
        assert_eq!(third.texel(0, 0, 0, crate::texture::Wrap::Clamp).x, {
            crate::texture::texel::srgb_to_linear(200.0 / 255.0) as f32
        });
        // Another colour space is another image.
        let linear = cache.load(&path, ColorSpace::Linear).unwrap();
        assert!(!Arc::ptr_eq(&first, &linear));
        assert_eq!(cache.len(), 2);
        assert_eq!(
            cache.memory_bytes(),
            first.memory_bytes() + linear.memory_bytes()
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn embedded_images_are_decoded_once_per_name_and_colour_space() {
        let dir = scratch("embedded");
        let path = dir.join("t.png");
        write_grey_png(&path, 200);
        let bytes = std::fs::read(&path).unwrap();
        let mut cache = TextureCache::new();
        let load = |cache: &mut TextureCache, name: &str, calls: &mut u32| {
            cache
                .load_embedded(
                    name,
                    || {
                        *calls += 1;
                        Ok(std::borrow::Cow::Borrowed(&bytes[..]))
                    },
                    ColorSpace::Linear,
                    false,
                )
                .unwrap()
        };
        let mut calls = 0;
        let a = load(&mut cache, "scene.glb#0", &mut calls);
        let b = load(&mut cache, "scene.glb#0", &mut calls);
        assert!(Arc::ptr_eq(&a, &b));
        assert_eq!(calls, 1, "the bytes are fetched once");
        let c = load(&mut cache, "scene.glb#1", &mut calls);
        assert!(!Arc::ptr_eq(&a, &c));
        assert_eq!(
            a.texel(0, 0, 0, crate::texture::Wrap::Clamp).x,
            200.0 / 255.0
        );
        let e = cache
            .load_embedded(
                "scene.glb#2",
                || Ok(std::borrow::Cow::Borrowed(&b"not an image"[..])),
                ColorSpace::Srgb,
                false,
            )
            .unwrap_err();
        assert!(e.to_string().contains("scene.glb#2"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_missing_file_is_an_error_naming_it_and_is_not_cached() {
        let dir = scratch("missing");
        let path = dir.join("absent.png");
        let mut cache = TextureCache::new();
        let e = cache.load(&path, ColorSpace::Srgb).unwrap_err();
        assert!(matches!(e, Error::Read { .. }), "{e:?}");
        assert!(e.to_string().contains("absent.png"), "{e}");
        assert!(cache.is_empty());
        write_grey_png(&path, 1);
        assert!(cache.load(&path, ColorSpace::Srgb).is_ok());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
