//! Writes the procedural displaced sphere (`geometry::procedural::displaced_sphere`) as a
//! binary little-endian PLY file, for benchmarks of large non-instanced scenes
//! (`bench/memory.sh`):
//!
//! ```sh
//! cargo run --release -p penumbra --example procedural_ply -- 10000000 /tmp/big.ply
//! ```
//!
//! The first argument is the least number of triangles (the mesh has `12 n^2`, the smallest
//! such count at or above it).

use penumbra::geometry::procedural::{displaced_sphere, grid_for_triangles};
use std::io::{BufWriter, Write};

fn main() -> std::io::Result<()> {
    let mut args = std::env::args().skip(1);
    let usage = "usage: procedural_ply TRIANGLES OUT.ply";
    let triangles: u64 = args.next().and_then(|a| a.parse().ok()).expect(usage);
    let out = args.next().expect(usage);
    let mesh = displaced_sphere(grid_for_triangles(triangles), 7);
    let mut w = BufWriter::new(std::fs::File::create(&out)?);
    write!(
        w,
        "ply\nformat binary_little_endian 1.0\ncomment penumbra displaced sphere\n\
         element vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
         element face {}\nproperty list uchar uint vertex_indices\nend_header\n",
        mesh.positions.len(),
        mesh.indices.len()
    )?;
    for p in &mesh.positions {
        for c in p.to_array() {
            w.write_all(&c.to_le_bytes())?;
        }
    }
    for t in &mesh.indices {
        w.write_all(&[3])?;
        for i in t {
            w.write_all(&i.to_le_bytes())?;
        }
    }
    w.flush()?;
    println!(
        "{out}: {} vertices, {} triangles",
        mesh.positions.len(),
        mesh.indices.len()
    );
    Ok(())
}
