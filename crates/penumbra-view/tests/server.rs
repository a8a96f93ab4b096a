//! The viewer's server against real sockets: every request is checked (token, Host,
//! Origin), bad input of every kind is refused without stopping the server or the render,
//! and a save is bit for bit `penumbra render`'s image for the same camera and spp.

mod support;

use support::*;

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
    // Large enough that the preview is still the latest status when the page reads it: at
    // 48x36 a fast machine is past its first pass by then.
    let viewer = start_scene(
        scene_of(&SCENE.replace("size 48 36", "size 320 240")),
        None,
        None,
    );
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
