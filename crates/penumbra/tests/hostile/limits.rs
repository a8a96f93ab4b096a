//! The library's own guard on image buffers: `render` and `Progressive::new` refuse an image
//! over `RenderOptions::max_memory` at once, for every front end (the command line's message
//! adds the `size` line and its flag, the Python module's its `max_memory` keyword).

use super::*;
use penumbra::render::limits::{self, DEFAULT_MAX_MEMORY};
use penumbra::Error;

fn render_with(scene: &Scene, max_memory: u64) -> penumbra::Result<penumbra::Image> {
    let options = RenderOptions {
        spp: Some(1),
        max_memory,
        ..Default::default()
    };
    penumbra::render(scene, &options, &|_, _| {}, None).map(|(image, _)| image)
}

#[test]
fn huge_images_are_refused_before_allocating() {
    let scene = build("size 100000 100000\ncamera 0 0 5 0 0 0 0 1 0 45\nsphere 0 0 0 1\n");
    let start = Instant::now();
    let (e, peak) = peak_during(|| render_with(&scene, DEFAULT_MAX_MEMORY).unwrap_err());
    assert!(start.elapsed().as_secs() < 5, "{:?}", start.elapsed());
    assert!(peak < 1 << 20, "refused without allocating: {peak} bytes");
    let Error::ImageTooLarge(over) = &e else {
        panic!("expected ImageTooLarge, got {e:?}");
    };
    assert_eq!(
        (over.need, over.max),
        (
            limits::image_bytes(100_000, 100_000, false),
            DEFAULT_MAX_MEMORY
        )
    );
    assert_eq!(
        e.to_string(),
        "a 100000x100000 image needs about 447.0 GiB for its render buffers (48 bytes per \
         pixel), more than the 4.0 GiB allowed: render a smaller size"
    );
}

#[test]
fn the_limit_is_an_option() {
    let scene = build(&format!("{HEADER}sphere 0 0 0 1\n"));
    let need = limits::image_bytes(8, 6, false);
    assert!(matches!(
        render_with(&scene, need - 1),
        Err(Error::ImageTooLarge(_))
    ));
    assert_eq!(render_with(&scene, need).unwrap().pixels.len(), 8 * 6);
    assert_eq!(RenderOptions::default().max_memory, DEFAULT_MAX_MEMORY);
}

#[test]
fn progressive_renders_obey_the_limit_too() {
    use penumbra::render::Progressive;
    let scene = build("size 100000 100000\ncamera 0 0 5 0 0 0 0 1 0 45\nsphere 0 0 0 1\n");
    let (e, peak) =
        peak_during(|| Progressive::new(&scene, &RenderOptions::default()).unwrap_err());
    assert!(peak < 1 << 20, "refused without allocating: {peak} bytes");
    assert!(matches!(e, Error::ImageTooLarge(_)), "{e:?}");
    let small = build(&format!("{HEADER}sphere 0 0 0 1\n"));
    let need = limits::image_bytes(8, 6, false);
    let options = |max_memory| RenderOptions {
        max_memory,
        ..Default::default()
    };
    assert!(Progressive::new(&small, &options(need - 1)).is_err());
    assert!(Progressive::new(&small, &options(need)).is_ok());
}
