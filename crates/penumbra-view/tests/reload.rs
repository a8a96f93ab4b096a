//! Reloading: saving any file the scene reads (the scene file, a texture, an included file)
//! reloads it; a bad edit is shown with its file and line and the last good scene renders on.

mod support;

use support::*;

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
                .map(|l| (l.scene, vec![path.clone()]))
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

/// A viewer of the scene file `file`, watching the files its load records.
fn watching(file: &std::path::Path) -> Viewer {
    let load = {
        let file = file.to_path_buf();
        move || {
            penumbra::format::scene_file::load(
                &file,
                ParseOptions::default(),
                &Default::default(),
                |_| {},
            )
            .map(|l| (l.scene, l.files))
            .map_err(|e| e.to_string())
        }
    };
    let first = load.clone();
    let (scene, files) = first().unwrap();
    let reload = penumbra_view::watch::Reload {
        files,
        load: Box::new(load),
    };
    let options = ViewerOptions {
        render: RenderOptions {
            threads: Some(2),
            spp: Some(16),
            ..Default::default()
        },
        ..Default::default()
    };
    Viewer::start_watching(scene, options, Some(reload)).unwrap()
}

fn write_grey_png(path: &std::path::Path, side: u32, value: f32) {
    let image = penumbra::film::Image {
        width: side,
        height: side,
        pixels: vec![penumbra::math::Vec3::splat(value); (side * side) as usize],
    };
    penumbra::film::OutputFile::create(path)
        .unwrap()
        .write_png(&image, 2.2)
        .unwrap();
}

#[test]
fn editing_a_texture_or_a_mesh_the_scene_reads_reloads_it() {
    let dir = temp_dir("deps");
    write_grey_png(&dir.join("t.png"), 2, 0.2);
    std::fs::write(
        dir.join("tri.obj"),
        "v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    let file = dir.join("s.test");
    std::fs::write(
        &file,
        format!("{SCENE}texture t t.png\ndiffusemap t\nsphere 0 -1 0 0.5\nmesh tri.obj\n"),
    )
    .unwrap();
    let viewer = watching(&file);
    let mut page = page_ws(&viewer);
    let status = until(&mut page, |v| {
        is_status(v) && v["saved_spp"].as_u64() >= Some(16)
    });
    assert_eq!(status["watched"], 3, "{status}");
    // Another texture (another size, so that the change shows whatever the clock's grain).
    write_grey_png(&dir.join("t.png"), 4, 0.9);
    let n = until(&mut page, |v| v["type"] == "notice");
    assert_eq!(n["message"], "scene reloaded", "{n}");
    // A broken mesh: the error names it; the scene renders on.
    std::fs::write(dir.join("tri.obj"), "v 0 0 0\nf 1 2 9\n").unwrap();
    let n = until(&mut page, |v| v["type"] == "notice");
    assert_eq!(n["level"], "error", "{n}");
    assert!(n["message"].as_str().unwrap().contains("tri.obj"), "{n}");
    // Mended: reloaded again.
    std::fs::write(
        dir.join("tri.obj"),
        "v -1 -1 0\nv 1 -1 0\nv 0 2 0\nf 1 2 3\n",
    )
    .unwrap();
    let n = until(&mut page, |v| v["type"] == "notice");
    assert_eq!(n["message"], "scene reloaded", "{n}");
    viewer.stop();
    std::fs::remove_dir_all(&dir).unwrap();
}
