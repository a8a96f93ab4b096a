//! `penumbra denoise IN.exr -o OUT`: denoises an EXR file's beauty with Open Image Denoise 2,
//! using its albedo and normal layers.
//!
//! Everything the user gave is checked before the library is loaded: the input is read, its
//! beauty (`R, G, B`) and the named (or default, where present) albedo and normal layers
//! found, the output reserved. EXR output holds the denoised beauty as `R, G, B`, the input
//! beauty as `raw.R/G/B` and every other channel of the input; PNG output the denoised beauty
//! alone, encoded with `--gamma`.

use crate::Failure;
use clap::{Args, ValueEnum};
use penumbra::denoise::channels::{AuxLayers, LayerChoice, PreparedImage};
use penumbra::denoise::{DenoiseOptions, Denoiser, Quality};
use penumbra::film::exr_channels::ChannelImage;
use penumbra::film::{Image, ImageFormat, OutputFile};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `penumbra denoise`.
#[derive(Args)]
pub struct DenoiseArgs {
    /// The EXR file to denoise: its beauty is the channels R, G, B.
    input: PathBuf,
    /// Output image: .exr (denoised R, G, B, the input's beauty as raw.R/G/B, its other
    /// channels kept) or .png (the denoised beauty, 8-bit, gamma-encoded).
    #[arg(short, long)]
    output: PathBuf,
    /// The layer holding the albedo (L.R/G/B or L.X/Y/Z); default: `albedo`, where present.
    #[arg(long, value_name = "L")]
    albedo_layer: Option<String>,
    /// The layer holding the shading normal (L.X/Y/Z or L.R/G/B); default: `normal`, where
    /// present beside an albedo.
    #[arg(long, value_name = "L")]
    normal_layer: Option<String>,
    /// Denoise the beauty alone, ignoring any albedo and normal layers.
    #[arg(long, conflicts_with_all = ["albedo_layer", "normal_layer"])]
    no_aux: bool,
    /// Use the albedo and normal as they are, without denoising them first (for noise-free
    /// auxiliary layers; the default prefilters them, as OIDN recommends for final frames).
    #[arg(long)]
    no_prefilter: bool,
    /// OIDN's filter quality.
    #[arg(long, value_enum, default_value_t = QualityArg::High)]
    quality: QualityArg,
    /// PNG output's encoding exponent (stored value = c^(1/gamma)), as a scene's `gamma`.
    #[arg(long, default_value_t = 1.0)]
    gamma: f32,
    /// No closing line.
    #[arg(short, long)]
    quiet: bool,
}

/// `--quality` values.
#[derive(Clone, Copy, ValueEnum)]
enum QualityArg {
    High,
    Balanced,
    Fast,
}

impl From<QualityArg> for Quality {
    fn from(q: QualityArg) -> Quality {
        match q {
            QualityArg::High => Quality::High,
            QualityArg::Balanced => Quality::Balanced,
            QualityArg::Fast => Quality::Fast,
        }
    }
}

/// `penumbra denoise`: check everything, load OIDN, denoise, write atomically.
pub fn run(args: DenoiseArgs) -> Result<(), Failure> {
    let start = Instant::now();
    let format = crate::output::checked_format(&args.output, &args.input, "image")?;
    if !(args.gamma > 0.0 && args.gamma.is_finite()) {
        return Err(Failure::input("--gamma must be a positive number"));
    }
    let image = ChannelImage::read_exr(&args.input)?;
    let choice = |named: &Option<String>| match (args.no_aux, named) {
        (true, _) => LayerChoice::Off,
        (false, Some(layer)) => LayerChoice::Named(layer.clone()),
        (false, None) => LayerChoice::Default,
    };
    let layers = AuxLayers {
        albedo: choice(&args.albedo_layer),
        normal: choice(&args.normal_layer),
    };
    let prepared = PreparedImage::new(image, &layers)
        .map_err(|e| Failure::input(format!("{}: {e}", args.input.display())))?;
    let output = OutputFile::create(&args.output)?;
    let denoiser = Denoiser::load().map_err(Failure::input)?;
    let options = DenoiseOptions {
        quality: args.quality.into(),
        prefilter: !args.no_prefilter,
    };
    let (albedo, normal) = prepared.has_aux();
    let denoised = prepared.denoise(&denoiser, &options)?;
    match format {
        ImageFormat::Exr => output.write_channel_exr(&denoised)?,
        ImageFormat::Png => {
            let beauty = Image::from_channel_image(&denoised).map_err(Failure::render)?;
            output.write_png(&beauty, args.gamma)?
        }
    }
    if !args.quiet {
        let with = match (albedo, normal) {
            (true, true) => "albedo and normal",
            (true, false) => "albedo",
            _ => "the beauty alone",
        };
        eprintln!(
            "denoised {}x{} with {with} in {:.2} s on OIDN's {} device ({})",
            denoised.width,
            denoised.height,
            start.elapsed().as_secs_f64(),
            denoiser.device_type(),
            denoiser.location()
        );
    }
    Ok(())
}
