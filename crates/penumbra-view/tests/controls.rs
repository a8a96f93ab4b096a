//! The page's render controls over a real socket: integrator, spp, output channel and
//! denoising. Values outside their closed sets and ranges are refused with a notice and the
//! render goes on untouched; valid ones restart it; a save is what `penumbra render` writes
//! with the same `--integrator`, `--spp`, `--aov` and `--denoise`.

mod support;

use penumbra::aov::files::side_path;
use penumbra::aov::{Aov, AovSet};
use penumbra::render::render_aovs;
use penumbra::scene::IntegratorKind;
use support::*;

fn send(ws: &mut WebSocket<TcpStream>, json: &str) {
    ws.send(Message::text(json)).unwrap();
}

/// The status accepted by `want` and the frame published with it.
fn frame_of(
    ws: &mut WebSocket<TcpStream>,
    mut want: impl FnMut(&Value) -> bool,
) -> (Value, Vec<u8>) {
    let end = Instant::now() + Duration::from_secs(30);
    let mut status = None;
    while Instant::now() < end {
        match ws.read().unwrap() {
            Message::Text(t) => {
                let v: Value = serde_json::from_str(t.as_str()).unwrap();
                if is_status(&v) {
                    status = want(&v).then_some(v);
                }
            }
            Message::Binary(b) => {
                if let Some(s) = status.take() {
                    return (s, b.to_vec());
                }
            }
            _ => {}
        }
    }
    panic!("no such frame within 30 s");
}

fn generation(v: &Value) -> u64 {
    v["generation"].as_u64().unwrap()
}

#[test]
fn bad_values_are_refused_and_the_render_goes_on() {
    // Still rendering when the commands arrive: a finished render sends no more statuses.
    let viewer = start_spp(None, Some(1 << 16));
    let mut page = page_ws(&viewer);
    let first = until(&mut page, |v| {
        is_status(v) && v["saved_spp"].as_u64() >= Some(16)
    });
    let names: Vec<&str> = first["integrators"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        ["raytracer", "analyticdirect", "direct", "pathtracer"]
    );
    assert_eq!(first["integrator"], "raytracer");
    assert_eq!(first["channel"], "beauty");
    for bad in [
        r#"{"type":"integrator","name":"bdpt"}"#,
        r#"{"type":"integrator","name":"/etc/passwd"}"#,
        r#"{"type":"spp","spp":0}"#,
        r#"{"type":"spp","spp":1000000000}"#,
        r#"{"type":"spp","spp":-3}"#,
        r#"{"type":"channel","channel":"position"}"#,
        r#"{"type":"channel","channel":"../x"}"#,
        r#"{"type":"denoise","on":"yes"}"#,
        r#"{"type":"save","format":"tiff"}"#,
    ] {
        send(&mut page, bad);
        let n = until(&mut page, |v| v["type"] == "notice");
        assert_eq!(n["level"], "error", "{bad}: {n}");
    }
    // The render was not restarted: the same generation, still accumulating.
    let later = until(&mut page, |v| {
        is_status(v) && v["saved_spp"].as_u64() >= Some(32)
    });
    assert_eq!(generation(&later), generation(&first), "{later}");
    // A value that changes nothing (the integrator already used) restarts nothing either.
    send(&mut page, r#"{"type":"integrator","name":"raytracer"}"#);
    send(&mut page, r#"{"type":"channel","channel":"beauty"}"#);
    let after = until(&mut page, |v| {
        is_status(v) && v["saved_spp"].as_u64() >= Some(48)
    });
    assert_eq!(generation(&after), generation(&first), "{after}");
    // Valid values restart it with them.
    send(&mut page, r#"{"type":"integrator","name":"direct"}"#);
    send(&mut page, r#"{"type":"spp","spp":32}"#);
    let changed = until(&mut page, |v| {
        is_status(v) && v["integrator"] == "direct" && v["target_spp"] == 32
    });
    assert!(generation(&changed) > generation(&first), "{changed}");
    viewer.stop();
}

#[test]
fn focusing_an_orthographic_view_restarts_nothing() {
    // Still rendering when the commands arrive: a finished render sends no more statuses.
    let viewer = start_spp(None, Some(1 << 16));
    let mut page = page_ws(&viewer);
    let first = until(&mut page, is_status);
    let mut cam = first["camera"].clone();
    cam["projection"] = serde_json::json!({"kind": "orthographic", "height": 3.0});
    send(&mut page, &format!(r#"{{"type":"camera","camera":{cam}}}"#));
    let ortho = until(&mut page, |v| {
        is_status(v)
            && v["camera"]["projection"]["kind"] == "orthographic"
            && v["saved_spp"].as_u64() >= Some(16)
    });
    send(&mut page, r#"{"type":"focus","x":0.5,"y":0.5}"#);
    let later = until(&mut page, |v| {
        is_status(v) && v["saved_spp"].as_u64() >= Some(32)
    });
    assert_eq!(generation(&later), generation(&ortho), "{later}");
    viewer.stop();
}

/// The scene of [`SCENE`] as `penumbra render --integrator KIND` reads it: the override
/// put in before the build, not the viewer's switch of a built scene's setting.
fn scene_with(kind: IntegratorKind) -> penumbra::scene::Scene {
    let overrides = penumbra::format::overrides::Overrides {
        integrator: Some(kind),
        ..Default::default()
    };
    penumbra::format::scene_file::parse_text("s", SCENE, ParseOptions::default(), &overrides)
        .unwrap()
        .build("s")
        .unwrap()
        .scene
}

fn png_bytes_of(image: &penumbra::film::Image, dir: &std::path::Path, gamma: f32) -> Vec<u8> {
    let path = dir.join("want.png");
    penumbra::film::OutputFile::create(&path)
        .unwrap()
        .write_png(image, gamma)
        .unwrap();
    std::fs::read(&path).unwrap()
}

#[test]
fn a_depth_channel_shows_the_depth_and_saves_what_render_aov_depth_writes() {
    let dir = temp_dir("channel");
    let out = dir.join("saved.png");
    let viewer = start(Some(out.clone()));
    let mut page = page_ws(&viewer);
    until(&mut page, is_status);
    send(&mut page, r#"{"type":"integrator","name":"pathtracer"}"#);
    send(&mut page, r#"{"type":"spp","spp":16}"#);
    send(&mut page, r#"{"type":"channel","channel":"depth"}"#);
    let (status, frame) = frame_of(&mut page, |v| {
        v["channel"] == "depth" && v["integrator"] == "pathtracer" && v["stage"] == "complete"
    });
    assert_eq!(status["home"], true);
    send(&mut page, r#"{"type":"save","format":"png"}"#);
    let (spp, path) = saved(&until(&mut page, |v| v["type"] == "notice"));
    assert_eq!((spp, &path), (16, &out));
    viewer.stop();
    // `penumbra render --integrator pathtracer --spp 16 --aov depth -o saved.png`.
    let s = scene_with(IntegratorKind::PathTracer);
    let options = RenderOptions {
        spp: Some(16),
        aovs: AovSet::of(&[Aov::Depth]),
        ..Default::default()
    };
    let (want, _) = render_aovs(&s, &options, &|_, _| {}, None).unwrap();
    let gamma = s.settings.gamma;
    assert_eq!(
        std::fs::read(&out).unwrap(),
        png_bytes_of(&want.beauty, &dir, gamma)
    );
    let depth = want.plane(Aov::Depth).unwrap();
    let (w, h) = (want.beauty.width, want.beauty.height);
    let depth_png = dir.join("want.depth.png");
    penumbra::film::OutputFile::create(&depth_png)
        .unwrap()
        .write_rgb8(&depth.to_rgb8(w, h, gamma), w, h)
        .unwrap();
    assert_eq!(
        std::fs::read(side_path(&out, "depth")).unwrap(),
        std::fs::read(&depth_png).unwrap()
    );
    // The frame shown is that depth image, as its PNG maps it.
    let rgb: Vec<u8> = frame[16..]
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    assert_eq!(rgb, depth.to_rgb8(w, h, gamma));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn denoising_saves_what_render_denoise_writes_or_is_refused_with_the_reason() {
    let denoiser = penumbra::denoise::Denoiser::load();
    let dir = temp_dir("denoise");
    let out = dir.join("saved.png");
    let viewer = start_spp(Some(out.clone()), Some(16));
    let mut page = page_ws(&viewer);
    let first = until(&mut page, |v| {
        is_status(v) && v["saved_spp"].as_u64() >= Some(16)
    });
    send(&mut page, r#"{"type":"denoise","on":true}"#);
    let Ok(denoiser) = denoiser else {
        // The page is told why, the toggle is refused, and the render goes on untouched.
        let why = first["denoise_unavailable"]
            .as_str()
            .unwrap_or_default()
            .to_string();
        assert!(!why.is_empty(), "{first}");
        let n = until(&mut page, |v| v["type"] == "notice");
        assert_eq!(n["level"], "error");
        let message = n["message"].as_str().unwrap();
        assert!(
            message.contains("denoising is unavailable") && message.contains(&why),
            "{n}"
        );
        send(&mut page, r#"{"type":"pause","paused":false}"#);
        let later = until(&mut page, |v| is_status(v) && v["denoise"] == false);
        assert_eq!(generation(&later), generation(&first));
        viewer.stop();
        penumbra::test_support::skip(
            penumbra::test_support::SkipReason::ToolMissing,
            "Open Image Denoise is not installed: the denoised save is not checked",
        );
        std::fs::remove_dir_all(&dir).unwrap();
        return;
    };
    until(&mut page, |v| {
        is_status(v) && v["denoise"] == true && v["stage"] == "complete"
    });
    send(&mut page, r#"{"type":"save","format":"png"}"#);
    let (_, path) = saved(&until(&mut page, |v| v["type"] == "notice"));
    viewer.stop();
    // `penumbra render --spp 16 --denoise -o saved.png`.
    let options = RenderOptions {
        spp: Some(16),
        aovs: AovSet::of(&[Aov::Albedo, Aov::Normal]),
        ..Default::default()
    };
    let s = scene();
    let (want, _) = render_aovs(&s, &options, &|_, _| {}, None).unwrap();
    let clean = denoiser
        .denoise_render(&want, &penumbra::denoise::DenoiseOptions::default())
        .unwrap();
    assert_eq!(
        std::fs::read(&path).unwrap(),
        png_bytes_of(&clean, &dir, s.settings.gamma)
    );
    assert!(side_path(&out, "albedo").exists() && side_path(&out, "normal").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
