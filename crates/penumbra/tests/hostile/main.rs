//! Hostile inputs, each with its expected outcome: truncated files, binary garbage, huge and
//! non-finite numbers, deep transform nesting, million-line files, mixed line endings, byte
//! order marks, non-UTF-8 bytes, out-of-range indices, singular transforms, degenerate
//! triangles, bad radii and lights, empty scenes, images over the memory limit. See
//! `docs/robustness.md`.

#[path = "../common/mod.rs"]
mod common;
mod limits;
mod meshes;
mod scenes;

use common::peak_during;
use penumbra::format::mesh::MeshData;
use penumbra::format::test_scene::{self, ParseOptions, Parsed, MAX_DEPTH, MAX_TRANSFORM_DEPTH};
use penumbra::format::{obj, ply, MAX_WARNINGS};
use penumbra::geometry::{MeshAccel, TriangleMesh};
use penumbra::math::{Ray, Vec3};
use penumbra::sampling::Pcg32;
use penumbra::{RenderOptions, Scene};
use std::fmt::Write;
use std::time::Instant;

const HEADER: &str = "size 8 6\ncamera 0 0 5 0 0 0 0 1 0 45\n";

pub(crate) fn parse(text: &str) -> penumbra::Result<Parsed> {
    test_scene::parse("t.test", text, ParseOptions::default())
}

pub(crate) fn parse_ok(text: &str) -> Parsed {
    parse(text).unwrap_or_else(|e| panic!("{e}"))
}

pub(crate) fn err(text: &str) -> String {
    match parse(text) {
        Ok(_) => panic!("expected an error for {text:?}"),
        Err(e) => e.to_string(),
    }
}

pub(crate) fn build(text: &str) -> Scene {
    parse_ok(text)
        .builder
        .build()
        .unwrap_or_else(|e| panic!("{e}"))
}

pub(crate) fn warnings(p: &Parsed) -> Vec<String> {
    p.warnings.iter().map(|w| w.to_string()).collect()
}

pub(crate) fn render(scene: &Scene) -> penumbra::Image {
    let options = RenderOptions {
        spp: Some(1),
        ..Default::default()
    };
    penumbra::render(scene, &options, &|_, _| {}, None)
        .unwrap()
        .0
}

/// A complete scene used for truncation and line-ending cases.
const SCENE: &str = "# hostile\nsize 8 6\ncamera 0 0 5 0 0 0 0 1 0 45\npoint 1 1 3 1 1 1\n\
                     diffuse 1 0 0\npushTransform\ntranslate 0.5 0 0\nsphere 0 0 0 1\npopTransform\n\
                     vertex -1 -1 0\nvertex 1 -1 0\nvertex 0 1 0\ntri 0 1 2\n";
