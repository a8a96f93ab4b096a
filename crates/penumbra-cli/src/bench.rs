//! `penumbra bench`: build time, memory and ray throughput of every accelerator on one mesh.

use crate::trace::{load_mesh, parse_accel, pool};
use crate::Failure;
use clap::Args;
use penumbra::accel::AccelKind;
use penumbra::geometry::procedural::{
    displaced_sphere, grid_for_triangles, incoherent_rays, primary_rays,
};
use penumbra::geometry::{BatchTraversal, MeshAccel, TriangleMesh};
use penumbra::math::Ray;
use penumbra::query::{self, HitRecord};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `penumbra bench`.
#[derive(Args)]
pub struct BenchArgs {
    /// A mesh file (.obj, .ply); without it, a procedural displaced sphere.
    #[arg(long)]
    mesh: Option<PathBuf>,
    /// Triangles of the procedural mesh.
    #[arg(long, default_value_t = 100_000)]
    triangles: u64,
    /// Accelerators: a comma-separated list of bvh, bvh-hq, kdtree, bsp, bsp-random, grid,
    /// octree, none; or `all`.
    #[arg(long, default_value = "all")]
    accel: String,
    /// Rays per measurement (primary rays come from a square camera of about this many
    /// pixels). Brute force uses at most 1/100 of them.
    #[arg(long, default_value_t = 1_000_000)]
    rays: usize,
    /// Thread count of the multi-threaded runs (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Print one JSON array on stdout instead of a table.
    #[arg(long)]
    json: bool,
    /// Memory the mesh, structures and rays may take (as for `render`); larger runs are
    /// refused before any work.
    #[arg(long, value_name = "SIZE", default_value = crate::limits::DEFAULT_MAX_MEMORY,
          value_parser = crate::limits::parse_size)]
    max_memory: u64,
    /// `gpu`: the GPU backend's nearest-hit queries (its own binary BVH, docs/gpu.md) on the
    /// adapter `render --device gpu` takes, instead of the CPU accelerators.
    #[arg(long, value_enum, default_value_t = crate::device::Device::Cpu)]
    device: crate::device::Device,
}

struct Row {
    accel: AccelKind,
    build_s: f64,
    bytes_per_tri: f64,
    /// (query, rays, threads, Mrays/s)
    runs: Vec<(String, usize, usize, f64)>,
}

fn measure(
    pool: &rayon::ThreadPool,
    mesh: &TriangleMesh,
    accel: &MeshAccel,
    rays: &[Ray],
    any: bool,
) -> f64 {
    let t = Instant::now();
    if any {
        let mut out = vec![false; rays.len()];
        pool.install(|| query::occluded_all(mesh, accel, rays, BatchTraversal::Auto, &mut out));
    } else {
        let mut out = vec![HitRecord::MISS; rays.len()];
        pool.install(|| query::intersect_all(mesh, accel, rays, BatchTraversal::Auto, &mut out));
    }
    rays.len() as f64 / t.elapsed().as_secs_f64().max(1e-12) * 1e-6
}

/// Runs `penumbra bench`.
pub fn run(args: BenchArgs) -> Result<(), Failure> {
    let kinds: Vec<AccelKind> = if args.accel == "all" {
        AccelKind::ALL.to_vec()
    } else {
        args.accel
            .split(',')
            .map(parse_accel)
            .collect::<Result<_, _>>()?
    };
    // A mesh file is as large as it is; the procedural mesh and the rays are what the flags
    // ask for, and are checked before anything is made.
    let asked_triangles = if args.mesh.is_some() {
        0
    } else {
        args.triangles
    };
    crate::limits::check_bench(asked_triangles, args.rays as u64, args.max_memory)?;
    let (mesh, name) = match &args.mesh {
        Some(p) => (load_mesh(p)?, p.display().to_string()),
        None => (
            displaced_sphere(grid_for_triangles(args.triangles), 7),
            "procedural displaced sphere".to_string(),
        ),
    };
    let single = pool(Some(1))?;
    let all = pool(args.threads)?;
    let side = (args.rays as f64).sqrt().round().max(1.0) as u32;
    let bounds = mesh.bounds();
    let primary = primary_rays(&bounds, side, side);
    let incoherent = incoherent_rays(&bounds, args.rays, 1);
    if args.device != crate::device::Device::Cpu {
        return crate::device::bench(
            mesh,
            &name,
            &[("primary", &primary), ("incoherent", &incoherent)],
        );
    }
    let mut rows = Vec::new();
    for kind in kinds {
        let t = Instant::now();
        let accel = all.install(|| MeshAccel::build(&mesh, kind));
        let build_s = t.elapsed().as_secs_f64();
        let limit = if kind == AccelKind::BruteForce {
            (args.rays / 100).max(1)
        } else {
            args.rays
        };
        let mut runs = Vec::new();
        for (set, rays) in [("primary", &primary), ("incoherent", &incoherent)] {
            let rays = &rays[..limit.min(rays.len())];
            for (q, any) in [("closest", false), ("any", true)] {
                for p in [&single, &all] {
                    let mrays = measure(p, &mesh, &accel, rays, any);
                    runs.push((
                        format!("{q} {set}"),
                        rays.len(),
                        p.current_num_threads(),
                        mrays,
                    ));
                }
            }
        }
        rows.push(Row {
            accel: kind,
            build_s,
            bytes_per_tri: accel.memory_bytes() as f64 / mesh.len().max(1) as f64,
            runs,
        });
    }
    if args.json {
        let (name, mesh) = (&name, &mesh);
        let items: Vec<String> = rows
            .iter()
            .flat_map(|r| {
                r.runs.iter().map(move |(q, n, th, m)| {
                    format!(
                        "{{\"mesh\": \"{}\", \"triangles\": {}, \"accel\": \"{}\", \"build_s\": {:.6}, \"bytes_per_triangle\": {:.1}, \
                         \"query\": \"{q}\", \"rays\": {n}, \"threads\": {th}, \"mrays_per_s\": {m:.4}, \"simd\": \"{}\"}}",
                        name.replace('"', "'"),
                        mesh.len(),
                        r.accel.name(),
                        r.build_s,
                        r.bytes_per_tri,
                        penumbra::simd::level().name()
                    )
                })
            })
            .collect();
        println!("[{}]", items.join(",\n "));
        return Ok(());
    }
    println!(
        "{name}: {} triangles; kernels: {}; Mrays/s (1 thread / {} threads)",
        mesh.len(),
        penumbra::simd::level().name(),
        all.current_num_threads()
    );
    println!(
        "{:<10} {:>9} {:>8}  {:>17} {:>17} {:>17} {:>17}",
        "accel",
        "build s",
        "B/tri",
        "closest primary",
        "any primary",
        "closest incoh.",
        "any incoh."
    );
    for r in &rows {
        // Three significant digits, so brute force's small rates still show.
        let num = |x: f64| {
            if x >= 0.1 {
                format!("{x:.2}")
            } else {
                format!("{x:.2e}")
            }
        };
        let cell = |i: usize| format!("{} / {}", num(r.runs[2 * i].3), num(r.runs[2 * i + 1].3));
        println!(
            "{:<10} {:>9.3} {:>8.1}  {:>17} {:>17} {:>17} {:>17}{}",
            r.accel.name(),
            r.build_s,
            r.bytes_per_tri,
            cell(0),
            cell(1),
            cell(2),
            cell(3),
            if r.accel == AccelKind::BruteForce {
                format!("  ({} rays)", r.runs[0].1)
            } else {
                String::new()
            }
        );
    }
    Ok(())
}
