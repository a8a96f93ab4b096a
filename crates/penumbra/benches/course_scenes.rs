//! Load + BVH build + render of the course's largest hw1 scenes, end to end, all threads:
//! scene5 (1000 spheres) and scene7 (100,000 triangles). Run with
//! `cargo bench -p penumbra --bench course_scenes`; figures are in docs/benchmarks.md.

use criterion::{criterion_group, criterion_main, Criterion};
use penumbra::format::test_scene::{load, ParseOptions};
use penumbra::test_support::shared_path;
use penumbra::{render, RenderOptions};
use std::path::PathBuf;

fn course(name: &str) -> Option<PathBuf> {
    shared_path(
        env!("CARGO_MANIFEST_DIR"),
        &format!("scenes/course/hw1/{name}"),
    )
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("hw1");
    g.sample_size(20);
    for name in ["scene5.test", "scene7.test"] {
        let Some(path) = course(name) else { continue };
        g.bench_function(format!("{name} load+build+render"), |b| {
            b.iter(|| {
                let scene = load(&path, ParseOptions::default()).unwrap().scene;
                render(&scene, &RenderOptions::default(), &|_, _| {}, None).unwrap()
            })
        });
        let scene = load(&path, ParseOptions::default()).unwrap().scene;
        g.bench_function(format!("{name} render only"), |b| {
            b.iter(|| render(&scene, &RenderOptions::default(), &|_, _| {}, None).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
