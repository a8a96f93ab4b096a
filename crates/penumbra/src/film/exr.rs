//! Linear OpenEXR output of the beauty alone: the image as rendered (scene-referred radiance,
//! no gamma, no clamping), its `R`, `G`, `B` channels written by the named-channel writer of
//! [`super::exr_channels`] (one part of 32-bit float B, G, R scanlines, uncompressed; see there
//! why). Non-finite values are written as they are.

use super::exr_channels::{ChannelImage, RGB};
use super::{Image, OutputFile};
use crate::error::Result;

impl Image {
    /// The image as a [`ChannelImage`] of channels `R`, `G`, `B`; an error message where its
    /// pixel count does not match its size.
    pub fn to_channel_image(&self) -> std::result::Result<ChannelImage, String> {
        let (w, h) = (self.width as usize, self.height as usize);
        if self.pixels.len() != w * h {
            return Err(format!(
                "{} pixels for an image of {w}x{h}",
                self.pixels.len()
            ));
        }
        let mut channels = ChannelImage::new(self.width, self.height);
        channels.push_layer("", RGB, &self.interleaved())?;
        Ok(channels)
    }

    /// The beauty (`R`, `G`, `B`) of a [`ChannelImage`] as an image; an error message where
    /// it has none.
    pub fn from_channel_image(channels: &ChannelImage) -> std::result::Result<Image, String> {
        let rgb = channels.layer_interleaved_as("", &[RGB])?;
        Ok(Image::from_interleaved(
            channels.width,
            channels.height,
            &rgb,
        ))
    }

    /// The bytes of a linear OpenEXR file holding the image; an image with no pixels, one too
    /// large for EXR's 32-bit coordinates, or one whose pixel count does not match its size
    /// gives an error message.
    pub fn to_exr(&self) -> std::result::Result<Vec<u8>, String> {
        self.to_channel_image()?.to_exr()
    }
}

impl OutputFile {
    /// Writes `image` as linear 32-bit float OpenEXR and moves it into place.
    pub fn write_exr(self, image: &Image) -> Result<()> {
        let channels = image
            .to_channel_image()
            .map_err(|message| self.encode_error(message))?;
        self.write_channel_exr(&channels)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;
    use std::collections::BTreeMap;
    use std::io::Cursor;
    use std::path::Path;

    fn u32_at(b: &[u8], i: usize) -> u32 {
        u32::from_le_bytes(b[i..i + 4].try_into().unwrap())
    }

    fn f32_at(b: &[u8], i: usize) -> f32 {
        f32::from_le_bytes(b[i..i + 4].try_into().unwrap())
    }

    /// An EXR reader of our own for the layout we write (single part, uncompressed scanlines,
    /// FLOAT channels), independent of the crate: the header's attributes by name (type, value
    /// bytes) and the pixels, each channel's rows as the file orders them.
    struct Parsed {
        attrs: BTreeMap<String, (String, Vec<u8>)>,
        channels: Vec<String>,
        /// `rows[y][c][x]`.
        rows: Vec<Vec<Vec<f32>>>,
    }

    fn cstr(b: &[u8], at: &mut usize) -> String {
        let end = *at + b[*at..].iter().position(|&c| c == 0).unwrap();
        let s = String::from_utf8(b[*at..end].to_vec()).unwrap();
        *at = end + 1;
        s
    }

    fn parse(b: &[u8]) -> Parsed {
        assert_eq!(u32_at(b, 0), 20000630, "magic");
        assert_eq!(b[4], 2, "version 2");
        assert_eq!(&b[5..8], &[0, 0, 0], "single part, scanlines, short names");
        let mut at = 8;
        let mut attrs = BTreeMap::new();
        while b[at] != 0 {
            let name = cstr(b, &mut at);
            let kind = cstr(b, &mut at);
            let n = u32_at(b, at) as usize;
            attrs.insert(name, (kind, b[at + 4..at + 4 + n].to_vec()));
            at += 4 + n;
        }
        at += 1;
        let chlist = &attrs["channels"].1;
        let (mut channels, mut i) = (Vec::new(), 0);
        while chlist[i] != 0 {
            channels.push(cstr(chlist, &mut i));
            assert_eq!(u32_at(chlist, i), 2, "FLOAT");
            assert_eq!((u32_at(chlist, i + 8), u32_at(chlist, i + 12)), (1, 1));
            i += 16;
        }
        let win = &attrs["dataWindow"].1;
        let (w, h) = (u32_at(win, 8) as usize + 1, u32_at(win, 12) as usize + 1);
        let mut rows = Vec::new();
        for y in 0..h {
            let off = u64::from_le_bytes(b[at + 8 * y..at + 8 * y + 8].try_into().unwrap());
            let off = off as usize;
            assert_eq!(u32_at(b, off) as usize, y, "scanline y");
            assert_eq!(u32_at(b, off + 4) as usize, 4 * w * channels.len());
            let row = (0..channels.len())
                .map(|c| {
                    (0..w)
                        .map(|x| f32_at(b, off + 8 + 4 * (c * w + x)))
                        .collect()
                })
                .collect();
            rows.push(row);
        }
        Parsed {
            attrs,
            channels,
            rows,
        }
    }

    fn sample() -> Image {
        let mut img = Image::new(3, 2);
        img.pixels[0] = Vec3::new(4.5, 0.25, 1e-6); // above 1 and tiny: unclamped, exact
        img.pixels[1] = Vec3::new(-0.5, 0.0, 1.0);
        img.pixels[4] = Vec3::new(1.0, 2.0, 3.0);
        img.pixels[5] = Vec3::new(f32::NAN, f32::INFINITY, f32::NEG_INFINITY);
        img
    }

    #[test]
    fn header_and_pixels_are_linear_float_bgr_scanlines() {
        let img = sample();
        let b = img.to_exr().unwrap();
        let p = parse(&b);
        assert_eq!(p.channels, ["B", "G", "R"]);
        let attr = |n: &str| p.attrs.get(n).unwrap_or_else(|| panic!("no {n}"));
        let typed = |n: &str, kind: &str| {
            let (k, v) = attr(n);
            assert_eq!(k, kind, "{n}");
            v.clone()
        };
        assert_eq!(typed("compression", "compression"), [0], "none");
        let window: Vec<u8> = [0u32, 0, 2, 1]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        assert_eq!(typed("dataWindow", "box2i"), window);
        assert_eq!(typed("displayWindow", "box2i"), window);
        assert_eq!(typed("lineOrder", "lineOrder"), [0], "increasing y");
        assert_eq!(typed("pixelAspectRatio", "float"), 1f32.to_le_bytes());
        assert_eq!(typed("screenWindowCenter", "v2f"), [0; 8]);
        assert_eq!(typed("screenWindowWidth", "float"), 1f32.to_le_bytes());
        for y in 0..2 {
            for x in 0..3 {
                let c = img.get(x, y);
                let row = &p.rows[y as usize];
                let got = [row[2][x as usize], row[1][x as usize], row[0][x as usize]];
                for (g, want) in got.iter().zip([c.x, c.y, c.z]) {
                    assert!(
                        g.to_bits() == want.to_bits() || (g.is_nan() && want.is_nan()),
                        "({x}, {y}): {got:?} vs {c:?}"
                    );
                }
            }
        }
        // Header, offsets, then 2 rows of (y, count, 3 channels x 3 pixels).
        let header = b.len() - 2 * 8 - 2 * (8 + 36);
        assert_eq!(
            u64::from_le_bytes(b[header..header + 8].try_into().unwrap()) as usize,
            header + 16
        );
    }

    #[test]
    fn the_crate_reads_it_back() {
        use exr::prelude::*; // the reader's builder traits
        let b = sample().to_exr().unwrap();
        let read = exr::prelude::read()
            .no_deep_data()
            .largest_resolution_level()
            .rgb_channels(
                |size, _| (size.width(), vec![[0f32; 3]; size.area()]),
                |(w, px): &mut (usize, Vec<[f32; 3]>),
                 p: Vec2<usize>,
                 (r, g, b): (f32, f32, f32)| { px[p.y() * *w + p.x()] = [r, g, b] },
            )
            .first_valid_layer()
            .all_attributes()
            .from_buffered(Cursor::new(b))
            .unwrap();
        let (w, px) = read.layer_data.channel_data.pixels;
        assert_eq!((w, px.len()), (3, 6));
        assert_eq!(px[0], [4.5, 0.25, 1e-6]);
        assert_eq!(px[4], [1.0, 2.0, 3.0]);
    }

    #[test]
    fn written_atomically_and_bad_images_are_errors() {
        let dir = std::env::temp_dir().join(format!("penumbra-exr-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("out.exr");
        let out = OutputFile::create(&target).unwrap();
        assert!(!target.exists());
        out.write_exr(&sample()).unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), sample().to_exr().unwrap());
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            1,
            "no temporary file"
        );

        let empty = Image::new(0, 4);
        let err = OutputFile::create(&dir.join("e.exr"))
            .unwrap()
            .write_exr(&empty)
            .unwrap_err()
            .to_string();
        assert!(err.contains("e.exr") && err.contains("0x4"), "{err}");
        let mut short = sample();
        short.pixels.pop();
        assert!(short.to_exr().is_err());
        assert!(!dir.join("e.exr").exists());
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            1,
            "failed writes leave nothing"
        );
        assert!(OutputFile::create(Path::new("/nonexistent-dir/x.exr")).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
