//! The viewer on the GPU (`backend.rs`): the scene uploaded once and rendered for each
//! camera the page sends, a complete save bit for bit `penumbra render --device gpu` of that
//! camera, another integrator uploaded when chosen, and what the GPU cannot render shown as
//! an error the page recovers from. On lavapipe where there is no GPU (a logged skip without
//! an adapter, a failure under `PENUMBRA_REQUIRE_GPU=1`).

mod support;

use penumbra_gpu::test_support::device as gpu;
use penumbra_gpu::Gpu;
use penumbra_view::ViewDevice;
use std::sync::Arc;
use support::*;

/// Seconds a status may take: the first render of a kernel compiles it (tens of seconds on
/// lavapipe with two cores, the tests compiling theirs side by side).
const KERNEL_WAIT: u64 = 180;

fn start_gpu(gpu: &Arc<Gpu>, scene: penumbra::scene::Scene, output: PathBuf, spp: u32) -> Viewer {
    let options = ViewerOptions {
        output: Some(output),
        render: RenderOptions {
            spp: Some(spp),
            ..Default::default()
        },
        device: ViewDevice::Gpu(gpu.clone()),
        ..Default::default()
    };
    Viewer::start(scene, options).unwrap()
}

fn send(page: &mut WebSocket<TcpStream>, json: String) {
    page.send(Message::text(json)).unwrap();
}

/// Saves the page's render as `format`: its samples per pixel and path.
fn save(page: &mut WebSocket<TcpStream>, format: &str) -> (u32, PathBuf) {
    send(
        page,
        format!("{{\"type\":\"save\",\"format\":\"{format}\"}}"),
    );
    let notice = until_within(page, KERNEL_WAIT, |v| v["type"] == "notice");
    assert_eq!(notice["level"], "saved", "{notice}");
    saved(&notice)
}

/// The GPU render of `text` at `spp` (seed 0, as the viewer's).
fn gpu_render(gpu: &Arc<Gpu>, text: &str, spp: u32) -> penumbra::film::Image {
    let scene = scene_of(text);
    let data = penumbra_gpu::prepare(&scene).unwrap();
    let options = RenderOptions {
        spp: Some(spp),
        ..Default::default()
    };
    penumbra_gpu::render(gpu, &scene, data, &options, &|_, _| {})
        .unwrap()
        .0
        .beauty
}

fn read_exr(path: &std::path::Path) -> penumbra::film::Image {
    penumbra::film::Image::from_channel_image(&ChannelImage::read_exr(path).unwrap()).unwrap()
}

#[test]
fn a_moved_camera_renders_on_the_gpu_and_saves_its_gpu_render() {
    let Some(gpu) = gpu() else { return };
    let dir = temp_dir("gpu-camera");
    // The path tracer, as the other test starts: each kernel compiles once in this binary.
    let text = format!("{SCENE}integrator pathtracer\n");
    let viewer = start_gpu(&gpu, scene_of(&text), dir.join("moved.exr"), 8);
    let mut page = page_ws(&viewer);
    let first = until_within(&mut page, KERNEL_WAIT, is_status);
    let device = first["device"].as_str().unwrap().to_string();
    assert!(device.starts_with("GPU ("), "{first}");
    let mut cam = first["camera"].clone();
    cam["from"] = serde_json::json!([0.7, 0.9, 4.2]);
    send(
        &mut page,
        format!("{{\"type\":\"camera\",\"camera\":{cam}}}"),
    );
    let done = until_within(&mut page, KERNEL_WAIT, |v| {
        is_status(v) && v["home"] == false && v["stage"] == "complete"
    });
    assert_eq!(done["device"], device);
    assert_eq!(done["mrays"], 0.0, "the GPU counts no rays");
    assert!(done["msamples"].as_f64().unwrap() > 0.0, "{done}");
    let (spp, path) = save(&mut page, "exr");
    assert_eq!(spp, 8);
    viewer.stop();
    let text = format!("{text}{}", done["camera_text"].as_str().unwrap());
    assert_eq!(bits(&read_exr(&path)), bits(&gpu_render(&gpu, &text, 8)));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn another_integrator_is_uploaded_when_chosen_and_a_refusal_is_recovered_from() {
    let Some(gpu) = gpu() else { return };
    let dir = temp_dir("gpu-integrators");
    // Textures are the path tracer's and `direct`'s alone on the GPU.
    let text = format!(
        "{}integrator pathtracer\ncheckerboard c 0.9 0.9 0.9 0.1 0.1 0.1 8 8\n\
         diffusemap c\nsphere -1.2 -0.3 0.5 0.4\n",
        SCENE.replace("point 1 2 3 1 1 1", "quadLight -1 3 -1 2 0 0 0 0 2 3 3 3")
    );
    let viewer = start_gpu(&gpu, scene_of(&text), dir.join("chosen.exr"), 4);
    let mut page = page_ws(&viewer);
    until_within(&mut page, KERNEL_WAIT, |v| {
        is_status(v) && v["stage"] == "complete"
    });
    send(
        &mut page,
        r#"{"type":"integrator","name":"raytracer"}"#.into(),
    );
    let refused = until_within(&mut page, KERNEL_WAIT, |v| v["type"] == "notice");
    assert_eq!(refused["level"], "error", "{refused}");
    let message = refused["message"].as_str().unwrap();
    assert!(message.contains("raytracer integrator"), "{message}");
    // The page goes on: `direct` takes textures and sees the light as the path tracer does.
    send(&mut page, r#"{"type":"integrator","name":"direct"}"#.into());
    let done = until_within(&mut page, KERNEL_WAIT, |v| {
        is_status(v) && v["integrator"] == "direct" && v["stage"] == "complete"
    });
    let (spp, path) = save(&mut page, "exr");
    assert_eq!(spp, 4);
    viewer.stop();
    let direct = format!(
        "{}\n{}",
        text.replace("integrator pathtracer\n", "integrator direct\n"),
        done["camera_text"].as_str().unwrap()
    );
    assert_eq!(bits(&read_exr(&path)), bits(&gpu_render(&gpu, &direct, 4)));
    std::fs::remove_dir_all(&dir).unwrap();
}
