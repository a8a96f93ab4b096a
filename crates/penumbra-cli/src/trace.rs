//! `penumbra trace`: batch ray queries against a mesh file, for pipelines and benchmarks.

use crate::Failure;
use clap::Args;
use penumbra::accel::AccelKind;
use penumbra::film::OutputFile;
use penumbra::format::mesh;
use penumbra::geometry::{BatchTraversal, MeshAccel, TriangleMesh};
use penumbra::query::{self, HitRecord};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `penumbra trace`.
#[derive(Args)]
pub struct TraceArgs {
    /// The mesh (.obj or .ply); triangles are numbered in file order, polygons fan-triangulated.
    mesh: PathBuf,
    /// Rays: little-endian f32 records of 8 values (origin xyz, direction xyz, tmin, tmax).
    #[arg(long)]
    rays: PathBuf,
    /// Output: one 16-byte record per ray (t f32, +inf on a miss; primitive i32, -1 on a
    /// miss; barycentrics u, v f32), or with --any-hit one byte per ray (1 occluded, 0 not).
    #[arg(long)]
    out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Acceleration structure: bvh, bvh-hq, kdtree, bsp, bsp-random, grid, octree, none.
    #[arg(long, default_value = "bvh")]
    accel: String,
    /// Answer occlusion only.
    #[arg(long)]
    any_hit: bool,
    /// How the BVH walks the batch: auto (coherent rays in packets of eight, incoherent ones
    /// interleaved where the tree is larger than the caches), single (one ray after another),
    /// interleaved, packets, or exact (the path tracer's: small meshes in 16-ray packets, the
    /// rest one by one). The same hits whichever is chosen (packets: up to near ties, another
    /// triangle within a few ulps of the same t).
    #[arg(long, default_value = "auto")]
    traversal: String,
    /// Print one JSON object with counts and timings on stdout (`trace_s`: the queries;
    /// `encode_s`: making the output's bytes; Mrays/s from `trace_s`).
    #[arg(long)]
    json: bool,
}

/// Loads a mesh file into a [`TriangleMesh`].
pub fn load_mesh(path: &std::path::Path) -> Result<TriangleMesh, Failure> {
    let data = mesh::load(path)?;
    crate::print_warnings(&data.warnings);
    // Kept, so triangle numbers stay those of the file, but they can never be hit.
    let degenerate = (0..data.triangle_count())
        .filter(|&i| {
            penumbra::geometry::Triangle {
                p: data.triangle(i),
            }
            .is_degenerate()
        })
        .count();
    if degenerate > 0 {
        eprintln!(
            "{}: warning: {degenerate} degenerate triangles (zero area) never hit",
            path.display()
        );
    }
    TriangleMesh::new(data.positions, data.triangles)
        .ok_or_else(|| Failure::input(format!("{}: vertex index out of range", path.display())))
}

/// Parses an `--accel` value.
pub fn parse_accel(s: &str) -> Result<AccelKind, Failure> {
    AccelKind::parse(s).ok_or_else(|| {
        let names = AccelKind::ALL.map(AccelKind::name).join(", ");
        Failure::input(format!("unknown accelerator `{s}` (use one of {names})"))
    })
}

/// A rayon pool of `threads` (all cores when `None`).
pub fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool, Failure> {
    if threads == Some(0) {
        return Err(Failure::input("--threads must be at least 1"));
    }
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        b = b.num_threads(n);
    }
    b.build().map_err(Failure::render)
}

/// Runs `penumbra trace`.
pub fn run(args: TraceArgs) -> Result<(), Failure> {
    let kind = parse_accel(&args.accel)?;
    let traversal = BatchTraversal::parse(&args.traversal).ok_or_else(|| {
        Failure::input(format!(
            "unknown traversal `{}` (use auto, single, interleaved, packets or exact)",
            args.traversal
        ))
    })?;
    let pool = pool(args.threads)?;
    // The output replaces its target when written: never let it be one of the inputs.
    for (input, what) in [(&args.mesh, "mesh"), (&args.rays, "rays file")] {
        let same =
            matches!((input.canonicalize(), args.out.canonicalize()), (Ok(a), Ok(b)) if a == b);
        if same || *input == args.out {
            return Err(Failure::input(format!(
                "{}: refusing to write the hits over the input {what}",
                args.out.display()
            )));
        }
    }
    if args.out.is_dir() {
        return Err(Failure::input(format!(
            "{}: is a directory (give a file name for --out)",
            args.out.display()
        )));
    }
    let output = OutputFile::create(&args.out)?;
    let name = args.rays.display().to_string();
    let bytes = std::fs::read(&args.rays)
        .map_err(|e| Failure::input(format!("{name}: cannot read: {e}")))?;
    let rays = query::decode_rays(&name, &bytes)?;
    drop(bytes);
    let mesh = load_mesh(&args.mesh)?;
    let t0 = Instant::now();
    let accel = pool.install(|| MeshAccel::build(&mesh, kind));
    let build_s = t0.elapsed().as_secs_f64();
    // `trace_s` times the queries alone; making the output file's bytes is `encode_s`.
    let t1 = Instant::now();
    let (encoded, hits, trace_s) = if args.any_hit {
        let mut occ = vec![false; rays.len()];
        pool.install(|| query::occluded_all(&mesh, &accel, &rays, traversal, &mut occ));
        let trace_s = t1.elapsed().as_secs_f64();
        let n = occ.iter().filter(|&&o| o).count();
        (
            occ.into_iter().map(u8::from).collect::<Vec<u8>>(),
            n,
            trace_s,
        )
    } else {
        let mut out = vec![HitRecord::MISS; rays.len()];
        pool.install(|| query::intersect_all(&mesh, &accel, &rays, traversal, &mut out));
        let trace_s = t1.elapsed().as_secs_f64();
        let n = out.iter().filter(|h| h.prim >= 0).count();
        (query::encode_hits(&out), n, trace_s)
    };
    let encode_s = t1.elapsed().as_secs_f64() - trace_s;
    output.write_bytes(&encoded)?;
    if args.json {
        println!(
            "{{\"rays\": {}, \"triangles\": {}, \"hits\": {hits}, \"build_s\": {build_s:.6}, \"trace_s\": {trace_s:.6}, \"encode_s\": {encode_s:.6}, \
             \"mrays_per_s\": {:.4}, \"accel\": \"{}\", \"threads\": {}, \"any_hit\": {}, \"simd\": \"{}\", \"accel_bytes\": {}, \"traversal\": \"{}\"}}",
            rays.len(),
            mesh.len(),
            rays.len() as f64 / trace_s.max(1e-12) * 1e-6,
            kind.name(),
            pool.current_num_threads(),
            args.any_hit,
            penumbra::simd::level().name(),
            accel.memory_bytes(),
            traversal.name()
        );
    }
    Ok(())
}
