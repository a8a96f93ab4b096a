use super::*;
use exr::prelude::{Blocks, Compression, LineOrder, Text, Vec2};

/// A 3x2 image: the beauty, an albedo layer, a normal layer, a depth channel and an id
/// channel whose values no f32 holds exactly.
fn sample() -> ChannelImage {
    let mut img = ChannelImage::new(3, 2);
    let beauty = [
        4.5,
        0.25,
        1e-6,
        -0.5,
        0.0,
        1.0,
        7.0,
        8.0,
        9.0, //
        1.0,
        2.0,
        3.0,
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        1e30,
        -1e-30,
        0.5,
    ];
    img.push_layer("", RGB, &beauty).unwrap();
    let albedo: Vec<f32> = (0..18).map(|i| i as f32 / 17.0).collect();
    img.push_layer("albedo", RGB, &albedo).unwrap();
    let normal: Vec<f32> = (0..18).map(|i| (i as f32 - 9.0) / 9.0).collect();
    img.push_layer("normal", XYZ, &normal).unwrap();
    img.push(
        "depth.Z",
        ChannelSamples::F32(vec![1.0, 2.0, f32::INFINITY, 4.0, 5.0, 6.0]),
    )
    .unwrap();
    let ids = vec![0, 1, 16_777_217, u32::MAX, u32::MAX - 1, 123_456_789];
    img.push("object.id", ChannelSamples::U32(ids)).unwrap();
    img
}

/// Whether two sample planes hold the same bits (NaN included).
fn same_bits(a: &ChannelSamples, b: &ChannelSamples) -> bool {
    match (a, b) {
        (ChannelSamples::F32(a), ChannelSamples::F32(b)) => {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
        }
        (ChannelSamples::U32(a), ChannelSamples::U32(b)) => a == b,
        _ => false,
    }
}

#[test]
fn round_trip_keeps_every_channel_bit_for_bit() {
    let img = sample();
    let back = ChannelImage::from_exr(&img.to_exr().unwrap()).unwrap();
    assert_eq!((back.width, back.height), (3, 2));
    assert_eq!(back.channels.len(), img.channels.len());
    for c in &img.channels {
        let got = back
            .channel(&c.name)
            .unwrap_or_else(|| panic!("{} lost", c.name));
        assert!(same_bits(&got.samples, &c.samples), "{}: {got:?}", c.name);
    }
    // u32 samples stay integers, exact where an f32 could not hold them.
    let ChannelSamples::U32(ids) = &back.channel("object.id").unwrap().samples else {
        panic!("ids came back as floats");
    };
    assert_eq!(ids[2], 16_777_217);
    assert_eq!(ids[3], u32::MAX);
}

#[test]
fn channels_are_sorted_in_the_file_and_found_by_name() {
    let img = sample();
    let bytes = img.to_exr().unwrap();
    // The chlist attribute's names, in file order, read from the bytes: each name is
    // followed by its NUL and a 4-byte pixel type (2 FLOAT, 0 UINT).
    let at = |name: &str, kind: u8| {
        let mut pat = name.as_bytes().to_vec();
        pat.extend_from_slice(&[0, kind, 0, 0, 0]);
        bytes
            .windows(pat.len())
            .position(|w| w == pat.as_slice())
            .unwrap_or_else(|| panic!("{name} not in the channel list"))
    };
    let order = [
        ("B", 2),
        ("G", 2),
        ("R", 2),
        ("albedo.B", 2),
        ("albedo.G", 2),
        ("albedo.R", 2),
        ("depth.Z", 2),
        ("normal.X", 2),
        ("normal.Y", 2),
        ("normal.Z", 2),
        ("object.id", 0),
    ];
    let positions: Vec<usize> = order.iter().map(|&(n, k)| at(n, k)).collect();
    assert!(positions.windows(2).all(|p| p[0] < p[1]), "{positions:?}");
    let back = ChannelImage::from_exr(&bytes).unwrap();
    let names: Vec<&str> = back.channels.iter().map(|c| c.name.as_str()).collect();
    let want: Vec<&str> = order.iter().map(|&(n, _)| n).collect();
    assert_eq!(names, want);
    // Interleaving by name undoes the sort: pixel 1 of the beauty is (-0.5, 0, 1).
    let beauty = back.layer_interleaved("").unwrap();
    assert_eq!(&beauty[3..6], &[-0.5, 0.0, 1.0]);
    let normal = back.layer_interleaved("normal").unwrap();
    assert_eq!(&normal[0..3], &[-1.0, -8.0 / 9.0, -7.0 / 9.0]);
}

#[test]
fn layers_are_looked_up_under_either_letter_set() {
    let img = sample();
    assert!(img.has_layer("") && img.has_layer("albedo") && img.has_layer("normal"));
    assert!(!img.has_layer("raw"));
    let err = img.layer_interleaved("raw").unwrap_err();
    assert!(
        err.contains("raw.R, raw.G, raw.B")
            && err.contains("albedo.R")
            && err.contains("object.id"),
        "{err}"
    );
    // Two of three channels is no layer.
    let mut partial = ChannelImage::new(1, 1);
    partial.push("n.X", ChannelSamples::F32(vec![1.0])).unwrap();
    partial.push("n.Y", ChannelSamples::F32(vec![1.0])).unwrap();
    assert!(partial.layer_interleaved("n").is_err());
    let mut ints = ChannelImage::new(1, 1);
    for n in ["id.R", "id.G", "id.B"] {
        ints.push(n, ChannelSamples::U32(vec![1])).unwrap();
    }
    assert!(ints
        .layer_interleaved("id")
        .unwrap_err()
        .contains("integers"));
}

#[test]
fn bad_channels_are_refused() {
    let mut img = ChannelImage::new(2, 2);
    assert!(img.push("R", ChannelSamples::F32(vec![0.0; 3])).is_err());
    img.push("R", ChannelSamples::F32(vec![0.0; 4])).unwrap();
    assert!(img
        .push("R", ChannelSamples::U32(vec![0; 4]))
        .unwrap_err()
        .contains("twice"));
    assert!(img.push("", ChannelSamples::F32(vec![0.0; 4])).is_err());
    assert!(img.push("a b", ChannelSamples::F32(vec![0.0; 4])).is_err());
    assert!(img.push("é", ChannelSamples::F32(vec![0.0; 4])).is_err());
    assert!(img.push_layer("x", RGB, &[0.0; 11]).is_err());
    assert!(ChannelImage::new(2, 2)
        .to_exr()
        .unwrap_err()
        .contains("no channels"));
    let mut empty = ChannelImage::new(0, 3);
    empty.push("R", ChannelSamples::F32(vec![])).unwrap();
    assert!(empty.to_exr().unwrap_err().contains("0x3"));
    let mut short = ChannelImage::new(2, 2);
    short.push("R", ChannelSamples::F32(vec![0.0; 4])).unwrap();
    short.channels[0].samples = ChannelSamples::F32(vec![0.0; 3]);
    assert!(short.to_exr().unwrap_err().contains("3 samples"));
}

/// An EXR file written by the crate directly: `layers` single-channel parts named `Y`, HALF
/// samples `0.5 * i` over `w x h`, ZIP-compressed in 16x16 tiles (unlike penumbra's writer).
fn crate_file(layers: usize, w: usize, h: usize) -> Vec<u8> {
    use exr::prelude::WritableImage as _;
    let encoding = Encoding {
        compression: Compression::ZIP16,
        blocks: Blocks::Tiles(Vec2(16, 16)),
        line_order: LineOrder::Increasing,
    };
    let half: Vec<exr::prelude::f16> = (0..w * h)
        .map(|i| exr::prelude::f16::from_f32(0.5 * i as f32))
        .collect();
    let parts: exr::prelude::Layers<AnyChannels<FlatSamples>> = (0..layers)
        .map(|i| {
            let channel = AnyChannel::new("Y", FlatSamples::F16(half.clone()));
            let attrs = LayerAttributes::named(Text::from(format!("part{i}").as_str()));
            Layer::new(
                (w, h),
                attrs,
                encoding,
                AnyChannels::sort(vec![channel].into()),
            )
        })
        .collect();
    let image = exr::prelude::Image::from_layers(
        exr::meta::header::ImageAttributes::new(
            exr::meta::attribute::IntegerBounds::from_dimensions((w, h)),
        ),
        parts,
    );
    let mut bytes = Cursor::new(Vec::new());
    image
        .write()
        .non_parallel()
        .to_buffered(&mut bytes)
        .unwrap();
    bytes.into_inner()
}

#[test]
fn half_tiled_compressed_files_are_read_and_widened_exactly() {
    let img = ChannelImage::from_exr(&crate_file(1, 20, 18)).unwrap();
    assert_eq!((img.width, img.height), (20, 18));
    let ChannelSamples::F32(y) = &img.channel("Y").unwrap().samples else {
        panic!("HALF must widen to FLOAT");
    };
    // 0.5 * i is exact in f16 up to 1024 (i up to 2048 > 360).
    assert!(y.iter().enumerate().all(|(i, &v)| v == 0.5 * i as f32));
}

#[test]
fn multi_part_truncated_and_foreign_files_are_errors() {
    let err = ChannelImage::from_exr(&crate_file(2, 4, 4)).unwrap_err();
    assert!(
        err.contains("2 parts") && err.contains("single-part"),
        "{err}"
    );
    assert!(ChannelImage::from_exr(b"").is_err());
    let err = ChannelImage::from_exr(b"P6\n1 1\n255\n\0\0\0").unwrap_err();
    assert!(err.contains("not a readable OpenEXR"), "{err}");
    // Cut anywhere, in the header, the offset table or the pixels: never blank pixels.
    let whole = sample().to_exr().unwrap();
    for cut in [8, 100, whole.len() / 2, whole.len() - 40, whole.len() - 1] {
        assert!(
            ChannelImage::from_exr(&whole[..cut]).is_err(),
            "a file cut to {cut} of {} bytes was read",
            whole.len()
        );
    }
    let tiled = crate_file(1, 40, 40);
    assert!(ChannelImage::from_exr(&tiled[..tiled.len() - 10]).is_err());
    // A flat file marked deep: the version field's "non-image" bit, and its `type` attribute
    // `deepscanline` (the header is read first, so the pixels need not be deep).
    let attr = |value: &[u8]| {
        let mut a = b"type\0string\0".to_vec();
        a.extend_from_slice(&(value.len() as u32).to_le_bytes());
        a.extend_from_slice(value);
        a
    };
    let (flat, marked) = (attr(b"scanlineimage"), attr(b"deepscanline"));
    let at = whole
        .windows(flat.len())
        .position(|w| w == flat.as_slice())
        .expect("the writer names its block type");
    let mut deep = whole[..at].to_vec();
    deep[5] |= 0x08;
    deep.extend_from_slice(&marked);
    deep.extend_from_slice(&whole[at + flat.len()..]);
    let err = ChannelImage::from_exr(&deep).unwrap_err();
    assert!(err.contains("deep"), "{err}");
}

#[test]
fn files_are_written_atomically_and_read_errors_name_the_file() {
    let dir = std::env::temp_dir().join(format!("penumbra-exrch-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let target = dir.join("aov.exr");
    let out = OutputFile::create(&target).unwrap();
    assert!(!target.exists());
    out.write_channel_exr(&sample()).unwrap();
    let back = ChannelImage::read_exr(&target).unwrap();
    assert_eq!(back.channels.len(), 11);
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        1,
        "no temporary file"
    );

    let bad = dir.join("bad.exr");
    std::fs::write(&bad, b"not an exr").unwrap();
    let err = ChannelImage::read_exr(&bad).unwrap_err().to_string();
    assert!(
        err.contains("bad.exr") && err.contains("cannot read image"),
        "{err}"
    );
    let err = ChannelImage::read_exr(&dir.join("absent.exr"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("absent.exr"), "{err}");
    let err = OutputFile::create(&dir.join("none.exr"))
        .unwrap()
        .write_channel_exr(&ChannelImage::new(1, 1))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("none.exr") && err.contains("no channels"),
        "{err}"
    );
    assert!(!dir.join("none.exr").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
