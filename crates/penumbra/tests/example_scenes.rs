//! Every example scene in `scenes/` reads without a warning in strict mode and renders (small,
//! few samples) to finite, non-negative, not all-black pixels. Scenes that use models from
//! `../shared/` are skipped (loudly) where it is absent; the degenerate triangles that those
//! files hold are the one warning allowed.

use penumbra::format::test_scene::{load_with, ParseOptions};
use penumbra::{render, RenderOptions};
use std::path::PathBuf;

#[test]
fn example_scenes_load_strictly_and_render() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "test"))
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 9, "{scenes:?}");
    for path in scenes {
        let text = std::fs::read_to_string(&path).unwrap();
        if text.contains("../../shared/") && !dir.join("../../shared").is_dir() {
            penumbra::test_support::skip(
                penumbra::test_support::SkipReason::SharedDataMissing,
                &format!("{} needs ../shared", path.display()),
            );
            continue;
        }
        let loaded = load_with(&path, ParseOptions { strict: true }, |s| {
            // Keep the aspect ratio roughly; a small image is enough to exercise every path.
            let (w, h) = (s.width.max(1), s.height.max(1));
            s.width = 32;
            s.height = (32 * h / w).max(1);
            s.spp = s.spp.min(4);
        })
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let ours = |w: &&penumbra::format::Warning| {
            !(w.message.contains("/shared/models/") && w.message.contains("degenerate triangles"))
        };
        assert!(
            loaded.warnings.iter().filter(ours).count() == 0,
            "{}: {:?}",
            path.display(),
            loaded.warnings
        );
        let (image, _) = render(&loaded.scene, &RenderOptions::default(), &|_, _| {}, None)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut lit = 0;
        for p in &image.pixels {
            assert!(
                p.is_finite() && p.min_element() >= 0.0,
                "{}: pixel {p}",
                path.display()
            );
            lit += (p.max_element() > 0.0) as usize;
        }
        assert!(
            lit > image.pixels.len() / 10,
            "{}: nearly black",
            path.display()
        );
    }
}
