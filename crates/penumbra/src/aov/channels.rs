//! A render's beauty and AOVs as one image of named channels, for one EXR file
//! ([`crate::film::exr_channels`]).

use super::image::{AovImage, PlaneData};
use crate::film::exr_channels::{ChannelImage, ChannelSamples, RGB};

impl AovImage {
    /// The beauty (`R`, `G`, `B`) and every AOV's channels ([`AovPlane::channel_names`]) as
    /// one image of named channels, for one EXR file.
    pub fn to_channel_image(&self) -> ChannelImage {
        let (w, h) = (self.beauty.width, self.beauty.height);
        let mut out = ChannelImage::new(w, h);
        out.push_layer("", RGB, &self.beauty.interleaved())
            .expect("the beauty has the image's size");
        for plane in &self.planes {
            let k = plane.channels();
            for (c, name) in plane.channel_names().iter().enumerate() {
                let samples = match &plane.data {
                    PlaneData::F32(d) => {
                        ChannelSamples::F32(d.iter().skip(c).step_by(k).copied().collect())
                    }
                    PlaneData::U32(d) => {
                        ChannelSamples::U32(d.iter().skip(c).step_by(k).copied().collect())
                    }
                };
                out.push(name, samples)
                    .expect("AOV channel names are distinct and planes have the image's size");
            }
        }
        out
    }
}
