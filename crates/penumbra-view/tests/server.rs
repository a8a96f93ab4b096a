//! The viewer's server against real sockets: every request is checked (token, Host,
//! Origin), bad input of every kind is refused without stopping the server or the render,
//! and a save is bit for bit `penumbra render`'s image for the same camera and spp.

use penumbra::film::exr_channels::ChannelImage;
use penumbra::format::test_scene::{load_str, ParseOptions};
use penumbra::render::{render, RenderOptions};
use penumbra_view::{Viewer, ViewerOptions, MAX_MESSAGE_BYTES};
use serde_json::Value;
use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::PathBuf;
use std::time::{Duration, Instant};
use tungstenite::client::IntoClientRequest;
use tungstenite::{Message, WebSocket};

const SCENE: &str = "size 48 36\nspp 64\ncamera 0 0.2 5 0 0 0 0 1 0 40\n\
                     point 1 2 3 1 1 1\ndiffuse 0.8 0.3 0.2\nsphere 0 0 0 1\n\
                     diffuse 0.3 0.8 0.3\nsphere 1.3 0.4 -1 0.6\n";

fn scene() -> penumbra::scene::Scene {
    load_str("s", SCENE, ParseOptions::default()).unwrap().scene
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("penumbra-view-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn start(output: Option<PathBuf>) -> Viewer {
    start_spp(output, None)
}

/// A viewer of [`SCENE`] rendering `spp` samples per pixel (`None`: the scene's 64).
fn start_spp(output: Option<PathBuf>, spp: Option<u32>) -> Viewer {
    let options = ViewerOptions {
        output,
        render: RenderOptions {
            threads: Some(2),
            spp,
            ..Default::default()
        },
        ..Default::default()
    };
    Viewer::start(scene(), options).unwrap()
}

/// The status line and body of a raw HTTP exchange.
fn http(viewer: &Viewer, request: &str) -> (String, String) {
    let mut s = TcpStream::connect(viewer.addr()).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    s.write_all(request.as_bytes()).unwrap();
    let mut out = Vec::new();
    let _ = s.read_to_end(&mut out);
    let text = String::from_utf8_lossy(&out).into_owned();
    let status = text.lines().next().unwrap_or_default().to_string();
    let body = text
        .split_once("\r\n\r\n")
        .map_or("", |(_, b)| b)
        .to_string();
    (status, body)
}

fn get(viewer: &Viewer, path: &str, host: &str, extra: &str) -> String {
    http(
        viewer,
        &format!("GET {path} HTTP/1.1\r\nHost: {host}\r\n{extra}\r\n"),
    )
    .0
}

fn host(viewer: &Viewer) -> String {
    format!("127.0.0.1:{}", viewer.addr().port())
}

/// A WebSocket to the viewer with this token and Origin (`None`: no header).
fn ws(
    viewer: &Viewer,
    token: &str,
    origin: Option<&str>,
) -> tungstenite::Result<WebSocket<TcpStream>> {
    let url = format!("ws://{}/ws?token={token}", host(viewer));
    let mut request = url.into_client_request()?;
    if let Some(o) = origin {
        request.headers_mut().insert("Origin", o.parse().unwrap());
    }
    let stream = TcpStream::connect(viewer.addr()).unwrap();
    stream
        .set_read_timeout(Some(Duration::from_secs(20)))
        .unwrap();
    match tungstenite::client(request, stream) {
        Ok((ws, _)) => Ok(ws),
        Err(tungstenite::HandshakeError::Failure(e)) => Err(e),
        Err(tungstenite::HandshakeError::Interrupted(_)) => {
            panic!("blocking handshake interrupted")
        }
    }
}

fn page_ws(viewer: &Viewer) -> WebSocket<TcpStream> {
    let origin = format!("http://{}", host(viewer));
    ws(viewer, viewer.token(), Some(&origin)).unwrap()
}

/// Reads until `want` accepts a text message (statuses and notices), within 30 s.
fn until(ws: &mut WebSocket<TcpStream>, mut want: impl FnMut(&Value) -> bool) -> Value {
    let end = Instant::now() + Duration::from_secs(30);
    while Instant::now() < end {
        match ws.read().unwrap() {
            Message::Text(t) => {
                let v: Value = serde_json::from_str(t.as_str()).unwrap();
                if want(&v) {
                    return v;
                }
            }
            _ => continue,
        }
    }
    panic!("no such message within 30 s");
}

fn is_status(v: &Value) -> bool {
    v["type"] == "status"
}

#[test]
fn every_http_request_needs_token_host_and_origin() {
    let viewer = start(None);
    let (h, t) = (host(&viewer), viewer.token().to_string());
    let page = format!("/?token={t}");
    assert_eq!(get(&viewer, &page, &h, ""), "HTTP/1.1 200 OK");
    let (status, body) = http(
        &viewer,
        &format!("GET {page} HTTP/1.1\r\nHost: {h}\r\n\r\n"),
    );
    assert!(
        status.ends_with("200 OK") && body.contains(&format!("viewer.js?token={t}")),
        "{body}"
    );
    assert_eq!(
        get(&viewer, &format!("/viewer.js?token={t}"), &h, ""),
        "HTTP/1.1 200 OK"
    );
    let localhost = format!("localhost:{}", viewer.addr().port());
    assert_eq!(get(&viewer, &page, &localhost, ""), "HTTP/1.1 200 OK");
    let forbidden = "HTTP/1.1 403 Forbidden";
    assert_eq!(get(&viewer, "/", &h, ""), forbidden, "no token");
    assert_eq!(
        get(&viewer, "/?token=0123", &h, ""),
        forbidden,
        "wrong token"
    );
    let rebound = format!("attacker.example:{}", viewer.addr().port());
    assert_eq!(get(&viewer, &page, &rebound, ""), forbidden, "foreign Host");
    let origin = "Origin: http://attacker.example\r\n";
    assert_eq!(get(&viewer, &page, &h, origin), forbidden, "foreign Origin");
    let no_host = http(&viewer, &format!("GET {page} HTTP/1.1\r\n\r\n")).0;
    assert_eq!(no_host, forbidden, "no Host");
    let post = http(
        &viewer,
        &format!("POST {page} HTTP/1.1\r\nHost: {h}\r\nContent-Length: 0\r\n\r\n"),
    );
    assert_eq!(post.0, "HTTP/1.1 405 Method Not Allowed");
    assert_eq!(
        get(&viewer, &format!("/etc/passwd?token={t}"), &h, ""),
        "HTTP/1.1 404 Not Found"
    );
    assert_eq!(
        http(&viewer, "GARBAGE\0\r\n\r\n").0,
        "HTTP/1.1 400 Bad Request"
    );
    let huge = format!(
        "GET / HTTP/1.1\r\nHost: {h}\r\nX: {}\r\n\r\n",
        "a".repeat(20_000)
    );
    assert_eq!(
        http(&viewer, &huge).0,
        "HTTP/1.1 431 Request Header Fields Too Large"
    );
    let many: String = (0..100).map(|i| format!("X-{i}: y\r\n")).collect();
    assert_eq!(
        get(&viewer, &page, &h, &many),
        "HTTP/1.1 431 Request Header Fields Too Large"
    );
    // After all that, the page is still served.
    assert_eq!(get(&viewer, &page, &h, ""), "HTTP/1.1 200 OK");
    viewer.stop();
}

#[test]
fn websockets_need_token_and_origin() {
    let viewer = start(None);
    let origin = format!("http://{}", host(&viewer));
    let refused = |r: tungstenite::Result<WebSocket<TcpStream>>| match r {
        Err(tungstenite::Error::Http(resp)) => resp.status().as_u16(),
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("accepted"),
    };
    assert_eq!(refused(ws(&viewer, "", Some(&origin))), 403);
    assert_eq!(refused(ws(&viewer, "nottoken", Some(&origin))), 403);
    assert_eq!(refused(ws(&viewer, viewer.token(), None)), 403, "no Origin");
    let foreign = Some("http://attacker.example");
    assert_eq!(refused(ws(&viewer, viewer.token(), foreign)), 403);
    let mut ok = page_ws(&viewer);
    let status = until(&mut ok, is_status);
    assert_eq!(status["full_width"], 48);
    viewer.stop();
}

#[test]
fn bad_messages_and_abrupt_disconnects_stop_nothing() {
    let viewer = start(None);
    let mut page = page_ws(&viewer);
    until(&mut page, is_status);
    // Malformed and unknown commands, and binary messages, are answered with a notice.
    for bad in [
        "{",
        "{\"type\":\"save\",\"path\":\"/etc/passwd\"}",
        "{\"type\":\"nope\"}",
    ] {
        page.send(Message::text(bad)).unwrap();
        let n = until(&mut page, |v| v["type"] == "notice");
        assert_eq!(n["level"], "error", "{bad}: {n}");
    }
    page.send(Message::binary(vec![1, 2, 3])).unwrap();
    assert_eq!(
        until(&mut page, |v| v["type"] == "notice")["level"],
        "error"
    );
    // An oversized message closes that page's connection only.
    let mut big = page_ws(&viewer);
    let _ = big.send(Message::text("x".repeat(MAX_MESSAGE_BYTES + 1)));
    let closed = (0..1000).any(|_| match big.read() {
        Ok(Message::Close(_)) | Err(_) => true,
        Ok(_) => false,
    });
    assert!(closed, "the oversized sender is dropped");
    // A flood of messages closes the flooding page.
    let mut flood = page_ws(&viewer);
    let mut dropped = false;
    for _ in 0..2000 {
        if flood
            .send(Message::text("{\"type\":\"pause\",\"paused\":false}"))
            .is_err()
        {
            dropped = true;
            break;
        }
    }
    dropped = dropped || (0..5000).any(|_| matches!(flood.read(), Ok(Message::Close(_)) | Err(_)));
    assert!(dropped, "the flooding page is dropped");
    // Pages that vanish mid-handshake, mid-frame or after a camera move.
    for i in 0..20 {
        let mut s = TcpStream::connect(viewer.addr()).unwrap();
        let _ = s.write_all(b"GET /ws?token=");
        if i % 2 == 0 {
            let mut w = page_ws(&viewer);
            let cam = until(&mut w, is_status)["camera"].clone();
            let _ = w.send(Message::text(format!(
                "{{\"type\":\"camera\",\"camera\":{cam}}}"
            )));
        }
        drop(s);
    }
    // The first page still gets frames, and the render still advances.
    let status = until(&mut page, |v| {
        is_status(v) && v["saved_spp"].as_u64() >= Some(16)
    });
    assert_eq!(status["target_spp"], 64);
    viewer.stop();
}

#[test]
fn a_camera_change_restarts_small_and_a_second_page_sees_the_same_render() {
    let viewer = start(None);
    let mut a = page_ws(&viewer);
    let first = until(&mut a, is_status);
    let mut cam = first["camera"].clone();
    cam["from"][0] = serde_json::json!(1.5);
    a.send(Message::text(format!(
        "{{\"type\":\"camera\",\"camera\":{cam}}}"
    )))
    .unwrap();
    let generation = first["generation"].as_u64().unwrap();
    let moved = until(&mut a, |v| {
        is_status(v) && v["generation"].as_u64() > Some(generation)
    });
    // The count restarted: a one-sample preview (quarter or full size: a page is sent the
    // latest status, and the quarter-size one may be gone by then), nothing saved yet.
    let got = (
        &moved["stage"],
        moved["spp"].as_u64(),
        moved["saved_spp"].as_u64(),
    );
    assert_eq!(
        got,
        (&serde_json::json!("preview"), Some(1), Some(0)),
        "{moved}"
    );
    assert_eq!(moved["home"], false);
    let mut b = page_ws(&viewer);
    let seen = until(&mut b, |v| {
        is_status(v) && v["saved_spp"].as_u64() >= Some(16)
    });
    assert_eq!(seen["camera"]["from"][0], 1.5);
    // A camera that makes no image is refused; the render goes on.
    let mut bad = cam.clone();
    bad["at"] = bad["from"].clone();
    a.send(Message::text(format!(
        "{{\"type\":\"camera\",\"camera\":{bad}}}"
    )))
    .unwrap();
    assert_eq!(until(&mut a, |v| v["type"] == "notice")["level"], "error");
    a.send(Message::text("{\"type\":\"reset\"}")).unwrap();
    until(&mut a, |v| is_status(v) && v["home"] == true);
    viewer.stop();
}

/// The samples per pixel and path of a save notice.
fn saved(notice: &Value) -> (u32, PathBuf) {
    let m = notice["message"].as_str().unwrap();
    let rest = m.strip_prefix("saved ").unwrap();
    let (spp, path) = rest.split_once(" spp to ").unwrap();
    (spp.parse().unwrap(), PathBuf::from(path))
}

fn bits(i: &penumbra::film::Image) -> Vec<u32> {
    i.pixels
        .iter()
        .flat_map(|p| p.to_array())
        .map(f32::to_bits)
        .collect()
}

#[test]
fn a_save_is_the_render_of_that_camera_stopped_after_those_passes() {
    let dir = temp_dir("save");
    let viewer = start(Some(dir.join("saved.exr")));
    let mut page = page_ws(&viewer);
    let first = until(&mut page, is_status);
    let mut cam = first["camera"].clone();
    cam["from"] = serde_json::json!([0.7, 0.9, 4.2]);
    cam["projection"]["fovy"] = serde_json::json!(33.3);
    page.send(Message::text(format!(
        "{{\"type\":\"camera\",\"camera\":{cam}}}"
    )))
    .unwrap();
    let status = until(&mut page, |v| {
        is_status(v) && v["home"] == false && v["saved_spp"].as_u64() >= Some(16)
    });
    page.send(Message::text("{\"type\":\"save\",\"format\":\"png\"}"))
        .unwrap();
    let notice = until(&mut page, |v| v["type"] == "notice");
    assert_eq!(notice["level"], "saved", "{notice}");
    let (spp, path) = saved(&notice);
    assert_eq!(
        path,
        dir.join("saved.exr"),
        "-o decides the path and the format"
    );
    assert!(spp >= 16 && spp % 16 == 0, "{spp}");
    viewer.stop();
    // The scene written with the printed camera lines, rendered pass by pass to that spp
    // (samples depend on the render's spp, 64 here: this is `penumbra render` stopped there).
    let text = format!("{SCENE}{}", status["camera_text"].as_str().unwrap());
    let s = load_str("s", &text, ParseOptions::default()).unwrap().scene;
    let mut p = penumbra::render::Progressive::new(&s, &RenderOptions::default()).unwrap();
    while p.samples_done() < spp {
        assert!(p.run_next_pass(None).unwrap());
    }
    let got = ChannelImage::read_exr(&path).unwrap();
    let got = penumbra::film::Image::from_channel_image(&got).unwrap();
    assert_eq!(bits(&got), bits(&p.image()));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_complete_save_is_penumbra_renders_png() {
    let dir = temp_dir("home");
    let viewer = start_spp(Some(dir.join("home.png")), Some(32));
    let mut page = page_ws(&viewer);
    let first = until(&mut page, is_status);
    let mut cam = first["camera"].clone();
    cam["up"] = serde_json::json!([0.1, 1.0, 0.0]);
    page.send(Message::text(format!(
        "{{\"type\":\"camera\",\"camera\":{cam}}}"
    )))
    .unwrap();
    let status = until(&mut page, |v| {
        is_status(v) && v["home"] == false && v["stage"] == "complete"
    });
    page.send(Message::text("{\"type\":\"save\",\"format\":\"exr\"}"))
        .unwrap();
    let (spp, path) = saved(&until(&mut page, |v| v["type"] == "notice"));
    assert_eq!(spp, 32);
    viewer.stop();
    let text = format!("{SCENE}{}", status["camera_text"].as_str().unwrap());
    let s = load_str("s", &text, ParseOptions::default()).unwrap().scene;
    let opts = RenderOptions {
        spp: Some(32),
        ..Default::default()
    };
    let (want, _) = render(&s, &opts, &|_, _| {}, None).unwrap();
    let png = dir.join("want.png");
    penumbra::film::OutputFile::create(&png)
        .unwrap()
        .write_png(&want, s.settings.gamma)
        .unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), std::fs::read(&png).unwrap());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_file_camera_saves_the_files_own_render() {
    let dir = temp_dir("file");
    let viewer = start_spp(Some(dir.join("file.exr")), Some(16));
    let mut page = page_ws(&viewer);
    until(&mut page, |v| {
        is_status(v) && v["stage"] == "complete" && v["home"] == true
    });
    page.send(Message::text("{\"type\":\"save\",\"format\":\"png\"}"))
        .unwrap();
    let (_, path) = saved(&until(&mut page, |v| v["type"] == "notice"));
    viewer.stop();
    let opts = RenderOptions {
        spp: Some(16),
        ..Default::default()
    };
    let (want, _) = render(&scene(), &opts, &|_, _| {}, None).unwrap();
    let got = ChannelImage::read_exr(&path).unwrap();
    assert_eq!(
        bits(&penumbra::film::Image::from_channel_image(&got).unwrap()),
        bits(&want)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn saving_the_scene_reloads_it_and_a_bad_edit_keeps_the_last_good_one() {
    let dir = temp_dir("reload");
    let file = dir.join("s.test");
    std::fs::write(&file, SCENE).unwrap();
    let path = file.clone();
    let reload = penumbra_view::watch::Reload {
        files: vec![file.clone()],
        load: Box::new(move || {
            let text = std::fs::read_to_string(&path).map_err(|e| e.to_string())?;
            let name = path.display().to_string();
            load_str(&name, &text, ParseOptions::default())
                .map(|l| l.scene)
                .map_err(|e| e.to_string())
        }),
    };
    let options = ViewerOptions {
        render: RenderOptions {
            threads: Some(2),
            ..Default::default()
        },
        ..Default::default()
    };
    let viewer = Viewer::start_watching(scene(), options, Some(reload)).unwrap();
    let mut page = page_ws(&viewer);
    let before = until(&mut page, |v| {
        is_status(v) && v["saved_spp"].as_u64() >= Some(16)
    });
    // A bad edit: the error names the file and line; the render goes on with the old scene.
    std::fs::write(&file, format!("{SCENE}sphere 1 2\n")).unwrap();
    let n = until(&mut page, |v| v["type"] == "notice");
    assert_eq!(n["level"], "error");
    let message = n["message"].as_str().unwrap();
    assert!(message.contains("s.test:9"), "{message}");
    // The display change re-sends the frame shown: the same render, not restarted.
    let display = "{\"type\":\"display\",\"exposure\":1,\"gamma\":2.2}";
    page.send(Message::text(display)).unwrap();
    let kept = until(&mut page, |v| is_status(v) && v["exposure"] == 1.0);
    assert_eq!(kept["full_width"], 48);
    assert_eq!(kept["generation"], before["generation"], "{kept}");
    // A good edit (another size) is taken.
    std::fs::write(&file, SCENE.replace("size 48 36", "size 40 20")).unwrap();
    let n = until(&mut page, |v| v["type"] == "notice");
    assert_eq!(n["message"], "scene reloaded", "{n}");
    until(&mut page, |v| {
        is_status(v) && v["full_width"] == 40 && v["full_height"] == 20
    });
    viewer.stop();
    std::fs::remove_dir_all(&dir).unwrap();
}
