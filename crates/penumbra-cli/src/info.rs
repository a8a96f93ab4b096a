use crate::{print_warnings, Failure};
use penumbra::format::overrides::Overrides;
use penumbra::format::scene_file;
use penumbra::format::test_scene::ParseOptions;
use penumbra::scene::IntegratorKind;
use std::path::Path;

/// `penumbra info SCENE`: counts, bounds and settings; the scene loaded and built by
/// `threads` threads (all cores when `None`).
pub fn run(
    path: &Path,
    strict: bool,
    threads: Option<usize>,
    overrides: &Overrides,
) -> Result<(), Failure> {
    let pool = crate::trace::pool(threads)?;
    let start = std::time::Instant::now();
    let loaded =
        pool.install(|| scene_file::load(path, ParseOptions { strict }, overrides, |_| {}))?;
    let load_seconds = start.elapsed().as_secs_f64();
    print_warnings(&loaded.warnings);
    let s = &loaded.scene;
    let c = s.counts();
    let b = s.bounds();
    let st = &s.settings;
    println!("scene       {}", path.display());
    println!(
        "load        {load_seconds:.3} s to read and build, threads {}",
        pool.current_num_threads()
    );
    println!("image       {} x {}", st.width, st.height);
    println!("camera      {}", s.camera);
    let bytes = crate::limits::image_bytes(st.width, st.height, false);
    println!(
        "memory      about {} of image buffers to render ({} bytes per pixel)",
        crate::limits::human(bytes),
        crate::limits::RENDER_BYTES_PER_PIXEL
    );
    println!("output      {}", st.output);
    println!("integrator  {}", st.integrator.name());
    match st.integrator {
        IntegratorKind::PathTracer => {
            let roulette = if st.russian_roulette {
                format!("on from bounce {}", st.rr_depth)
            } else {
                "off".to_string()
            };
            println!(
                "pathtracer  nexteventestimation {}, importancesampling {}, russianroulette {roulette}",
                st.nee.name(),
                st.importance_sampling.name()
            );
        }
        IntegratorKind::Direct => println!(
            "direct      lightsamples {}, lightstratify {}",
            st.light_samples,
            if st.light_stratify { "on" } else { "off" }
        ),
        IntegratorKind::Raytracer | IntegratorKind::AnalyticDirect => {}
    }
    println!("maxdepth    {}", st.max_depth);
    println!("spp         {}", st.spp);
    println!(
        "sampling    {} sampler, {} filter of radius {}",
        st.sampler.name(),
        st.filter.name(),
        st.filter.radius()
    );
    if let Some(lens) = st.lens {
        println!(
            "lens        aperture radius {}, focus distance {}",
            lens.aperture_radius, lens.focus_distance
        );
    }
    if st.shutter[1] > st.shutter[0] || !s.motions.is_empty() {
        println!(
            "motion      shutter {} to {}, {} moving objects",
            st.shutter[0],
            st.shutter[1],
            s.objects
                .iter()
                .filter(|o| o.motion != penumbra::scene::Object::STATIC)
                .count()
        );
    }
    println!(
        "primitives  {} triangles stored ({} drawn, {} with vertex normals), {} spheres, {} ellipsoids",
        c.triangles, c.instanced_triangles, c.smooth_triangles, c.spheres, c.ellipsoids
    );
    if c.cylinders + c.cones + c.boxes + c.disks + c.polygons + c.partial_spheres > 0 {
        println!(
            "            {} cylinders, {} cones, {} boxes, {} disks, {} polygons, {} partial spheres",
            c.cylinders, c.cones, c.boxes, c.disks, c.polygons, c.partial_spheres
        );
    }
    println!(
        "objects     {} ({} mesh instances, {} meshes; {} meshes placed once merged into world space)",
        s.objects.len(),
        c.instances,
        s.meshes.len(),
        c.merged
    );
    if !s.meshes.is_empty() {
        println!(
            "mesh data   {} of vertex data and indices (positions, normals, texture \
             coordinates, colours, tangents)",
            crate::limits::human(s.mesh_bytes() as u64)
        );
    }
    let mut kinds: Vec<(&str, usize)> = Vec::new();
    for l in &s.lights {
        match kinds.iter_mut().find(|(k, _)| *k == l.kind_name()) {
            Some((_, n)) => *n += 1,
            None => kinds.push((l.kind_name(), 1)),
        }
    }
    let kinds: Vec<String> = kinds.iter().map(|(k, n)| format!("{n} {k}")).collect();
    println!("lights      {} ({})", s.lights.len(), kinds.join(", "));
    println!(
        "emitters    {} (area lights sampled by the Monte Carlo integrators)",
        s.emitters.len()
    );
    if s.has_punctual_lights() || !s.emitters.is_empty() || s.environment.is_some() {
        let split = s.light_split();
        println!(
            "light split {:.1} % environment, {:.1} % point, spot and directional lights \
             ({} of them), {:.1} % emitters (the path tracer's light samples)",
            100.0 * split.environment(),
            100.0 * split.punctual(),
            s.punctual_lights().count(),
            100.0 * split.emitters()
        );
    }
    println!("materials   {}", s.materials.len());
    if !s.textures.is_empty() {
        println!(
            "textures    {} ({} of decoded images, MIP levels included; mipmap {})",
            s.textures.len(),
            crate::limits::human(s.texture_bytes() as u64),
            if st.mipmap { "on" } else { "off" }
        );
    }
    if let Some(env) = &s.environment {
        println!(
            "environment {} ({}seen by camera rays; chosen for {:.1} % of light samples)",
            if env.is_constant() {
                "constant colour"
            } else {
                "image"
            },
            if s.environment_visible { "" } else { "not " },
            100.0 * s.environment_probability()
        );
    }
    if b.is_empty() {
        println!("bounds      (empty)");
    } else {
        println!(
            "bounds      [{:.4}, {:.4}, {:.4}] - [{:.4}, {:.4}, {:.4}]",
            b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z
        );
    }
    println!(
        "accel       {} (top level {} bytes)",
        st.accel.name(),
        s.accel_bytes()
    );
    if !loaded.warnings.is_empty() {
        println!("warnings    {}", loaded.warnings.len());
    }
    Ok(())
}
