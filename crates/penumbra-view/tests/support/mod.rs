//! What the viewer's tests share: a small scene, viewers of it, raw HTTP and WebSocket
//! clients, and readers of the messages a page gets.
#![allow(dead_code, unused_imports)] // each test file uses its own part

pub use penumbra::film::exr_channels::ChannelImage;
pub use penumbra::format::test_scene::{load_str, ParseOptions};
pub use penumbra::render::{render, RenderOptions};
pub use penumbra_view::{Viewer, ViewerOptions, MAX_MESSAGE_BYTES};
pub use serde_json::Value;
pub use std::io::{Read, Write};
pub use std::net::TcpStream;
pub use std::path::PathBuf;
pub use std::time::{Duration, Instant};
pub use tungstenite::client::IntoClientRequest;
pub use tungstenite::{Message, WebSocket};

pub const SCENE: &str = "size 48 36\nspp 64\ncamera 0 0.2 5 0 0 0 0 1 0 40\n\
                     point 1 2 3 1 1 1\ndiffuse 0.8 0.3 0.2\nsphere 0 0 0 1\n\
                     diffuse 0.3 0.8 0.3\nsphere 1.3 0.4 -1 0.6\n";

pub fn scene() -> penumbra::scene::Scene {
    scene_of(SCENE)
}

/// The scene of `.test` text.
pub fn scene_of(text: &str) -> penumbra::scene::Scene {
    load_str("s", text, ParseOptions::default()).unwrap().scene
}

pub fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("penumbra-view-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

pub fn start(output: Option<PathBuf>) -> Viewer {
    start_spp(output, None)
}

/// A viewer of [`SCENE`] rendering `spp` samples per pixel (`None`: the scene's 64).
pub fn start_spp(output: Option<PathBuf>, spp: Option<u32>) -> Viewer {
    start_scene(scene(), output, spp)
}

/// A viewer of `scene` rendering `spp` samples per pixel (`None`: the scene's).
pub fn start_scene(
    scene: penumbra::scene::Scene,
    output: Option<PathBuf>,
    spp: Option<u32>,
) -> Viewer {
    let options = ViewerOptions {
        output,
        render: RenderOptions {
            threads: Some(2),
            spp,
            ..Default::default()
        },
        ..Default::default()
    };
    Viewer::start(scene, options).unwrap()
}

/// The status line and body of a raw HTTP exchange.
pub fn http(viewer: &Viewer, request: &str) -> (String, String) {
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

pub fn get(viewer: &Viewer, path: &str, host: &str, extra: &str) -> String {
    http(
        viewer,
        &format!("GET {path} HTTP/1.1\r\nHost: {host}\r\n{extra}\r\n"),
    )
    .0
}

pub fn host(viewer: &Viewer) -> String {
    format!("127.0.0.1:{}", viewer.addr().port())
}

/// A WebSocket to the viewer with this token and Origin (`None`: no header).
pub fn ws(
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

pub fn page_ws(viewer: &Viewer) -> WebSocket<TcpStream> {
    let origin = format!("http://{}", host(viewer));
    ws(viewer, viewer.token(), Some(&origin)).unwrap()
}

/// Reads until `want` accepts a text message (statuses and notices), within 30 s.
pub fn until(ws: &mut WebSocket<TcpStream>, want: impl FnMut(&Value) -> bool) -> Value {
    until_within(ws, 30, want)
}

/// [`until`] within `seconds` (a GPU kernel compiles for some seconds on a CPU driver).
pub fn until_within(
    ws: &mut WebSocket<TcpStream>,
    seconds: u64,
    mut want: impl FnMut(&Value) -> bool,
) -> Value {
    let within = Duration::from_secs(seconds);
    ws.get_ref().set_read_timeout(Some(within)).unwrap();
    let end = Instant::now() + within;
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
    panic!("no such message within {seconds} s");
}

pub fn is_status(v: &Value) -> bool {
    v["type"] == "status"
}

/// The samples per pixel and path of a save notice.
pub fn saved(notice: &Value) -> (u32, PathBuf) {
    let m = notice["message"].as_str().unwrap();
    let rest = m.strip_prefix("saved ").unwrap();
    let (spp, path) = rest.split_once(" spp to ").unwrap();
    (spp.parse().unwrap(), PathBuf::from(path))
}

pub fn bits(i: &penumbra::film::Image) -> Vec<u32> {
    i.pixels
        .iter()
        .flat_map(|p| p.to_array())
        .map(f32::to_bits)
        .collect()
}
