//! The fuzz targets: each parser with the invariants its successful results must keep.

use super::*;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Target {
    Scene,
    Obj,
    Mtl,
    Ply,
}

impl Target {
    pub(super) fn seeds(self) -> &'static [Vec<u8>] {
        let c = corpus();
        match self {
            Target::Scene => &c.scenes,
            Target::Obj => &c.obj,
            Target::Mtl => &c.mtl,
            Target::Ply => &c.ply,
        }
    }

    pub(super) fn words(self) -> &'static [&'static str] {
        match self {
            Target::Scene => SCENE_WORDS,
            Target::Obj => OBJ_WORDS,
            Target::Mtl => MTL_WORDS,
            Target::Ply => PLY_WORDS,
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
                r.map_or(Ok(false), |m| mesh(&m).map(|()| true))
            }
            Target::Mtl => {
                let text = String::from_utf8_lossy(input);
                let mut warnings = Vec::new();
                let (r, peak) = peak_during(|| obj::parse_mtl("f.mtl", &text, &mut warnings));
                alloc_bound(peak, input.len())?;
                for m in r.iter().flatten() {
                    let colours = [m.diffuse, m.specular, m.emission];
                    if colours.iter().flatten().any(|c| !c.is_finite())
                        || m.shininess.is_some_and(|s| !s.is_finite())
                    {
                        return Err(format!("non-finite material {m:?}"));
                    }
                }
                Ok(r.is_ok())
            }
            Target::Ply => {
                let (r, peak) = peak_during(|| ply::parse("f.ply", input));
                alloc_bound(peak, input.len())?;
                r.map_or(Ok(false), |m| mesh(&m).map(|()| true))
            }
        }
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
    let Ok(mut parsed) = r else { return Ok(false) };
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
