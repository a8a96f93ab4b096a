//! The fuzz targets: each parser with the invariants its successful results must keep.

use super::*;
use penumbra::format::mesh::{MapRef, MeshMaterial, NO_UV};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Target {
    Scene,
    Obj,
    Mtl,
    Ply,
    Gltf,
    Pbrt,
}

impl Target {
    pub(super) fn seeds(self) -> &'static [Vec<u8>] {
        let c = corpus();
        match self {
            Target::Scene => &c.scenes,
            Target::Obj => &c.obj,
            Target::Mtl => &c.mtl,
            Target::Ply => &c.ply,
            Target::Gltf => &c.gltf,
            Target::Pbrt => &c.pbrt,
        }
    }

    pub(super) fn words(self) -> &'static [&'static str] {
        match self {
            Target::Scene => SCENE_WORDS,
            Target::Obj => OBJ_WORDS,
            Target::Mtl => MTL_WORDS,
            Target::Ply => PLY_WORDS,
            Target::Gltf => super::gltf_corpus::GLTF_WORDS,
            Target::Pbrt => super::pbrt_corpus::PBRT_WORDS,
        }
    }

    /// Ok(true) when the input was accepted, Ok(false) when it was refused with an error.
    pub(super) fn run(self, input: &[u8]) -> Result<bool, String> {
        match self {
            Target::Scene => scene(input),
            Target::Obj => {
                let text = String::from_utf8_lossy(input);
                let dir = corpus().dir.clone();
                let (r, peak) = peak_during(|| obj::parse("f.obj", &text, Some(&dir)));
                alloc_bound(peak, input.len())?;
                let Ok(m) = r else { return Ok(false) };
                m.materials.iter().try_for_each(material)?;
                mesh(&m).map(|()| true)
            }
            Target::Mtl => {
                let text = String::from_utf8_lossy(input);
                let mut warnings = Vec::new();
                let dir = &corpus().dir;
                let (r, peak) =
                    peak_during(|| obj::parse_mtl_in("f.mtl", &text, dir, &mut warnings));
                alloc_bound(peak, input.len())?;
                for m in r.iter().flatten() {
                    material(m)?;
                    for map in maps(m) {
                        if map.file != "f.mtl" || map.line == 0 || map.line > input.len() + 1 {
                            return Err(format!("map placed at {}:{}", map.file, map.line));
                        }
                    }
                }
                Ok(r.is_ok())
            }
            Target::Ply => {
                let (r, peak) = peak_during(|| ply::parse("f.ply", input));
                alloc_bound(peak, input.len())?;
                r.map_or(Ok(false), |m| mesh(&m).map(|()| true))
            }
            Target::Gltf => {
                let dir = &corpus().dir;
                let options = penumbra::format::gltf::GltfOptions::default();
                let (r, peak) = peak_during(|| {
                    penumbra::format::gltf::parse_bytes("fuzz.gltf", input, dir, &options)
                });
                alloc_bound(peak, input.len())?;
                r.map_or(Ok(false), render_tiny)
            }
            Target::Pbrt => {
                let text = String::from_utf8_lossy(input);
                let dir = &corpus().dir;
                let (r, peak) =
                    peak_during(|| penumbra::format::pbrt::parse_str("fuzz.pbrt", &text, dir));
                alloc_bound(peak, input.len())?;
                r.map_or(Ok(false), render_tiny)
            }
        }
    }
}

/// The maps a material names.
fn maps(m: &MeshMaterial) -> impl Iterator<Item = &MapRef> {
    let t = &m.maps;
    [
        &t.diffuse,
        &t.specular,
        &t.shininess,
        &t.emission,
        &t.alpha,
        &t.bump,
        &t.normal,
        &t.roughness,
        &t.metallic,
    ]
    .into_iter()
    .flatten()
}

/// A material read from MTL keeps the reader's ranges: colours finite and non-negative,
/// opacity in [0, 1], a positive index of refraction, an illumination model up to 10, and
/// maps of existing files with finite options.
pub(super) fn material(m: &MeshMaterial) -> Result<(), String> {
    let colours = [m.diffuse, m.specular, m.emission, m.transmission_filter];
    let colours_ok = colours
        .iter()
        .flatten()
        .all(|c| c.is_finite() && c.min_element() >= 0.0);
    let non_negative = [m.shininess, m.roughness, m.metallic];
    let scalars_ok = non_negative
        .iter()
        .flatten()
        .all(|s| s.is_finite() && *s >= 0.0)
        && m.dissolve.is_none_or(|d| (0.0..=1.0).contains(&d))
        && m.ior.is_none_or(|n| n.is_finite() && n > 0.0)
        && m.illum.is_none_or(|i| i <= 10);
    let maps_ok = maps(m).all(|t| {
        t.path.is_file()
            && t.scale.iter().chain(&t.offset).all(|x| x.is_finite())
            && t.bump_multiplier.is_finite()
    });
    if colours_ok && scalars_ok && maps_ok {
        Ok(())
    } else {
        Err(format!("material out of range: {m:?}"))
    }
}

pub(super) fn alloc_bound(peak: usize, len: usize) -> Result<(), String> {
    let bound = ALLOC_PER_BYTE * len + ALLOC_SLACK;
    if peak > bound {
        return Err(format!(
            "the parse held {peak} bytes for {len} bytes of input (bound {bound})"
        ));
    }
    Ok(())
}

/// A parsed mesh keeps the readers' invariants and survives a structure build and a few rays.
pub(super) fn mesh(m: &MeshData) -> Result<(), String> {
    m.validate()?;
    let tm = TriangleMesh::new(m.positions.clone(), m.triangles.clone())
        .ok_or("TriangleMesh::new refused a validated mesh")?;
    let accel = MeshAccel::build(&tm, penumbra::accel::AccelKind::Bvh);
    let b = m.bounds();
    let c = if b.is_empty() { Vec3::ZERO } else { b.center() };
    for d in [Vec3::X, Vec3::Y, Vec3::Z, Vec3::new(-1.0, 0.5, 0.25)] {
        let ray = Ray::new(c - d * 10.0, d);
        if let Some(h) = accel.intersect(&tm, &ray) {
            if h.prim as usize >= tm.len() || h.t.is_nan() {
                return Err(format!("bad hit {h:?}"));
            }
        }
        accel.occluded(&tm, &ray);
    }
    Ok(())
}

/// A scene: parse (decoding included), then build and render it at a tiny size.
pub(super) fn scene(input: &[u8]) -> Result<bool, String> {
    let c = corpus();
    let file = c.dir.join("fuzz.test").display().to_string();
    let (r, peak) = peak_during(|| test_scene::parse_bytes(&file, input, ParseOptions::default()));
    alloc_bound(peak, input.len())?;
    r.map_or(Ok(false), render_tiny)
}

/// Builds a parsed scene and renders it at a tiny size: Ok(false) where the build refuses it.
pub(super) fn render_tiny(mut parsed: test_scene::Parsed) -> Result<bool, String> {
    let st = &mut parsed.builder.settings;
    let (w, h) = (st.width.clamp(1, 6), st.height.clamp(1, 4));
    // Tiny, shallow and few samples: the cost of a huge `spp` or `lightsamples` is time the
    // user asked for (and can stop), not a parser's hang.
    st.max_depth = st.max_depth.min(4);
    st.light_samples = st.light_samples.min(4);
    parsed.builder.size(w, h);
    let Ok(scene) = parsed.builder.build() else {
        return Ok(false);
    };
    let _ = (scene.counts(), scene.bounds(), scene.accel_bytes());
    let options = RenderOptions {
        spp: Some(1),
        ..Default::default()
    };
    match penumbra::render(&scene, &options, &|_, _| {}, None) {
        Ok((image, _)) if image.pixels.len() != (w * h) as usize => {
            Err(format!("{} pixels for {w}x{h}", image.pixels.len()))
        }
        Ok(_) => Ok(true),
        Err(penumbra::Error::Unsupported(_)) => Ok(false),
        Err(e) => Err(format!("render failed: {e}")),
    }
}

/// The seeds reach what they are there for: the maps of the MTL seed are found in the corpus
/// folder (in another case and with backslashes too), and OBJ and PLY seeds carry texture
/// coordinates.
#[test]
fn seeds_reach_maps_and_texture_coordinates() {
    let c = corpus();
    let mut w = Vec::new();
    let m = obj::parse_mtl_in("f.mtl", BUILTIN_MTL_MAPS, &c.dir, &mut w).unwrap();
    let t = &m[0].maps;
    let found = [
        &t.diffuse,
        &t.specular,
        &t.shininess,
        &t.emission,
        &t.alpha,
        &t.bump,
        &t.normal,
        &t.roughness,
    ];
    assert!(found.iter().all(|t| t.is_some()), "{t:?}");
    assert_eq!(t.metallic, None, "an absolute path that is not there");
    assert_eq!(t.bump.as_ref().unwrap().path, c.dir.join("tex/Sub/A.png"));
    let missing = w.iter().filter(|w| w.message.contains("not found")).count();
    assert_eq!(missing, 3, "{w:?}");
    let uv_faces = |m: &MeshData| m.triangle_uvs.iter().filter(|t| t[0] != NO_UV).count();
    let obj_seeds = c.obj.iter().filter(|o| {
        let text = String::from_utf8_lossy(o);
        obj::parse("f.obj", &text, Some(&c.dir)).is_ok_and(|m| uv_faces(&m) > 0)
    });
    assert!(obj_seeds.count() >= 2);
    let ply_seeds = c
        .ply
        .iter()
        .filter(|p| ply::parse("f.ply", p).is_ok_and(|m| uv_faces(&m) > 0));
    assert!(ply_seeds.count() >= 2);
}
