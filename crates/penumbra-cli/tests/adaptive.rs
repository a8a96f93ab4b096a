//! `render --noise-target`: bad settings refused before anything is written, each pixel's own
//! count in the `samples` AOV, the closing line's converged fraction.

mod common;

use common::{bin, TempDir};
use penumbra::film::exr_channels::{ChannelImage, ChannelSamples};

/// A diffuse floor lit by a small bright sphere, over a black sky: noise of every level.
const UNEVEN: &str = "size 24 18\ncamera 0 1 4 0 0 0 0 1 0 45\nintegrator pathtracer\n\
                      nexteventestimation mis\nmaxdepth 3\nspp 96\ndiffuse 0.7 0.7 0.7\n\
                      vertex -3 -1 -3\nvertex 3 -1 -3\nvertex 3 -1 3\nvertex -3 -1 3\n\
                      tri 0 1 2\ntri 0 2 3\ndiffuse 0 0 0\nemission 30 30 30\n\
                      sphere -0.5 1.2 0 0.1\n";

fn render(dir: &TempDir, out: &str, args: &[&str]) -> std::process::Output {
    let scene = dir.file("s.test", UNEVEN);
    bin()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(dir.path(out))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn bad_settings_are_refused_before_anything_is_written() {
    let dir = TempDir::new("adaptive-bad");
    for (args, want) in [
        (
            &["--noise-target", "0"][..],
            "--noise-target must be a relative error above 0 and below 1",
        ),
        (&["--noise-target", "1.5"][..], "above 0 and below 1"),
        (&["--noise-target", "NaN"][..], "above 0 and below 1"),
        (
            &["--noise-target", "0.1", "--min-spp", "0"][..],
            "--min-spp must be at least 1",
        ),
        (
            &[
                "--noise-target",
                "0.1",
                "--min-spp",
                "64",
                "--max-spp",
                "32",
            ][..],
            "--min-spp (64) is more than the maximum (32, --max-spp)",
        ),
        (
            &["--noise-target", "0.1", "--min-spp", "128"][..],
            "--min-spp (128) is more than the maximum (96, the scene's spp)",
        ),
    ] {
        let out = render(&dir, "o.png", args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
    // Flags that need --noise-target, or that name one setting twice: usage errors.
    for args in [
        &["--min-spp", "16"][..],
        &["--noise-target", "0.1", "--spp", "64", "--max-spp", "32"][..],
    ] {
        let out = render(&dir, "o.png", args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
    }
    assert_eq!(dir.entries(), ["s.test"], "nothing written");
}

#[test]
fn the_samples_aov_holds_each_pixels_own_count() {
    let dir = TempDir::new("adaptive-samples");
    let out = render(
        &dir,
        "o.exr",
        &[
            "--noise-target",
            "0.003",
            "--aov",
            "samples",
            "--threads",
            "2",
        ],
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("% of pixels converged"), "{err}");
    let img = ChannelImage::read_exr(&dir.path("o.exr")).unwrap();
    let ChannelSamples::U32(counts) = &img.channel("samples.N").unwrap().samples else {
        panic!("samples.N is UINT");
    };
    // Black sky stops at the first decision, the lit floor takes more, up to the maximum.
    assert!(counts.contains(&32) && counts.contains(&96), "{counts:?}");
    assert!(counts.iter().all(|&n| n == 32 || n == 64 || n == 96));
}
