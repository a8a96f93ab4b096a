//! The documented memory bounds (`docs/benchmarks.md`, "Memory under load"), checked by
//! counting bytes, not by timing: the acceleration structure stays within
//! [`STRUCTURE_BYTES_PER_TRIANGLE`], reading and building a large mesh scene holds at most
//! [`PEAK_BYTES_PER_TRIANGLE`] at once, and an instance costs a few hundred bytes however
//! large its mesh. `bench/memory.sh` measures the same at 10 million triangles.
//!
//! One test only: the process-wide peak is meaningful while nothing else runs.

mod common;

use common::global_peak_during;
use penumbra::accel::AccelKind;
use penumbra::format::test_scene::{self, ParseOptions};
use penumbra::geometry::procedural::{displaced_sphere, grid_for_triangles};
use penumbra::geometry::{MeshAccel, TriangleMesh};
use penumbra::test_support::shared_path;
use std::io::Write;
use std::path::Path;

/// Bytes of the mesh BVH (nodes and triangle packets) per triangle.
const STRUCTURE_BYTES_PER_TRIANGLE: f64 = 64.0;
/// Peak heap bytes per triangle of loading a binary PLY scene and building its structures:
/// file bytes, the parsed mesh, the structure and its build's scratch.
const PEAK_BYTES_PER_TRIANGLE: f64 = 320.0;
/// Bytes an extra instance of a mesh may add (object, transform, top-level entry).
const BYTES_PER_INSTANCE: usize = 1024;

fn write_ply(mesh: &TriangleMesh, path: &Path) {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    write!(
        w,
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty float x\n\
         property float y\nproperty float z\nelement face {}\n\
         property list uchar uint vertex_indices\nend_header\n",
        mesh.positions.len(),
        mesh.indices.len()
    )
    .unwrap();
    for p in &mesh.positions {
        for c in p.to_array() {
            w.write_all(&c.to_le_bytes()).unwrap();
        }
    }
    for t in &mesh.indices {
        w.write_all(&[3]).unwrap();
        for i in t {
            w.write_all(&i.to_le_bytes()).unwrap();
        }
    }
}

fn structure_bytes_per_triangle(mesh: &TriangleMesh) -> f64 {
    MeshAccel::build(mesh, AccelKind::Bvh).memory_bytes() as f64 / mesh.len() as f64
}

#[test]
fn memory_per_triangle_stays_within_the_documented_bounds() {
    // The structure alone, on procedural and real meshes.
    let sphere = displaced_sphere(grid_for_triangles(300_000), 7);
    let per = structure_bytes_per_triangle(&sphere);
    println!(
        "procedural, {} triangles: {per:.1} structure bytes per triangle",
        sphere.len()
    );
    assert!(per <= STRUCTURE_BYTES_PER_TRIANGLE, "{per}");
    for rel in ["bunny/bunny.obj", "armadillo/armadillo.ply"] {
        let Some(path) = shared_path(env!("CARGO_MANIFEST_DIR"), &format!("models/{rel}")) else {
            continue;
        };
        let m = penumbra::format::mesh::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let mesh = TriangleMesh::new(m.positions, m.triangles).unwrap();
        let per = structure_bytes_per_triangle(&mesh);
        println!(
            "{rel}, {} triangles: {per:.1} structure bytes per triangle",
            mesh.len()
        );
        assert!(per <= STRUCTURE_BYTES_PER_TRIANGLE, "{rel}: {per}");
    }

    // The whole load of a scene naming a large binary PLY, structures built up front.
    let dir = std::env::temp_dir().join(format!("penumbra-memory-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    write_ply(&sphere, &dir.join("big.ply"));
    let triangles = sphere.len();
    drop(sphere);
    let header = "size 64 48\ncamera 0 0 4 0 0 0 0 1 0 45\nlazybuild off\npoint 0 2 4 1 1 1\n";
    std::fs::write(dir.join("one.test"), format!("{header}mesh big.ply\n")).unwrap();
    let load = |name: &str| test_scene::load(&dir.join(name), ParseOptions::default()).unwrap();
    let (one, peak) = global_peak_during(|| load("one.test"));
    let per = peak as f64 / triangles as f64;
    println!("load + build of {triangles} triangles: peak {peak} bytes, {per:.1} per triangle");
    assert!(per <= PEAK_BYTES_PER_TRIANGLE, "{per}");
    let c = one.scene.counts();
    assert_eq!(c.triangles, triangles);

    // Instancing: 100 placements of the same file store it once.
    let mut many = String::from(header);
    for i in 0..100 {
        many += &format!(
            "pushTransform\ntranslate {} 0 0\nmesh big.ply\npopTransform\n",
            i * 3
        );
    }
    std::fs::write(dir.join("many.test"), many).unwrap();
    let many = load("many.test");
    let c = many.scene.counts();
    assert_eq!(
        (c.triangles, c.instanced_triangles, c.instances),
        (triangles, 100 * triangles, 100)
    );
    let extra = many.scene.accel_bytes() - one.scene.accel_bytes();
    println!("99 more instances: {extra} more structure bytes");
    assert!(extra <= 99 * BYTES_PER_INSTANCE, "{extra}");
    std::fs::remove_dir_all(&dir).unwrap();
}
