//! `penumbra trace` and `penumbra bench` end to end: the ray-query records and JSON they
//! write, and the refusals of bad rays and options.

mod common;
use common::{bin, run, stderr, TempDir};

fn ray_bytes(rays: &[[f32; 8]]) -> Vec<u8> {
    rays.iter()
        .flat_map(|r| r.iter().flat_map(|v| v.to_le_bytes()))
        .collect()
}

#[test]
fn trace_writes_hit_records_and_json() {
    let d = TempDir::new("cli-trace");
    // Two triangles (a quad fan) at z = 0 in file order 0, 1.
    d.file(
        "quad.obj",
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n",
    );
    let rays = [
        [0.75, 0.25, 2.0, 0.0, 0.0, -1.0, 0.0, f32::INFINITY], // triangle 0 at t = 2
        [0.25, 0.75, 1.0, 0.0, 0.0, -0.5, 0.0, f32::INFINITY], // triangle 1 at t = 2 (dir not unit)
        [5.0, 5.0, 1.0, 0.0, 0.0, -1.0, 0.0, f32::INFINITY],   // miss
        [0.5, 0.4, 1.0, 0.0, 0.0, -1.0, 0.0, 0.5],             // beyond tmax
    ];
    std::fs::write(d.0.join("rays.bin"), ray_bytes(&rays)).unwrap();
    for accel in [
        "bvh",
        "kdtree",
        "bsp",
        "bsp-random",
        "grid",
        "octree",
        "none",
    ] {
        let o = run(
            bin().args([
                "trace",
                "quad.obj",
                "--rays",
                "rays.bin",
                "--out",
                "hits.bin",
                "--json",
                "--threads",
                "1",
                "--accel",
                accel,
            ]),
            &d.0,
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let json = String::from_utf8_lossy(&o.stdout);
        for key in [
            "\"rays\": 4",
            "\"triangles\": 2",
            "\"build_s\"",
            "\"trace_s\"",
            "\"encode_s\"",
            "\"hits\": 2",
        ] {
            assert!(json.contains(key), "{accel}: {key} missing in {json}");
        }
        let h = std::fs::read(d.0.join("hits.bin")).unwrap();
        assert_eq!(h.len(), 64);
        let f = |i: usize| f32::from_le_bytes(h[i..i + 4].try_into().unwrap());
        let p = |i: usize| i32::from_le_bytes(h[i..i + 4].try_into().unwrap());
        assert_eq!((f(0), p(4)), (2.0, 0), "{accel}");
        // Barycentrics of (0.75, 0.25) in (v0, v1, v2) = ((0,0), (1,0), (1,1)): u = 0.5, v = 0.25.
        assert!((f(8) - 0.5).abs() < 1e-6 && (f(12) - 0.25).abs() < 1e-6);
        assert_eq!((f(16), p(20)), (2.0, 1), "{accel}");
        assert_eq!((f(32), p(36)), (f32::INFINITY, -1));
        assert_eq!((f(48), p(52)), (f32::INFINITY, -1));
    }
    let o = run(
        bin().args([
            "trace",
            "quad.obj",
            "--rays",
            "rays.bin",
            "--out",
            "occ.bin",
            "--any-hit",
        ]),
        &d.0,
    );
    assert!(o.status.success());
    assert_eq!(std::fs::read(d.0.join("occ.bin")).unwrap(), [1, 1, 0, 0]);
    // Every batch traversal gives the same bytes, for both queries.
    for any in [false, true] {
        let mut outputs = Vec::new();
        for traversal in ["auto", "single", "interleaved", "packets"] {
            let mut c = bin();
            c.args(["trace", "quad.obj", "--rays", "rays.bin", "--out", "t.bin"])
                .args(["--traversal", traversal, "--json"]);
            if any {
                c.arg("--any-hit");
            }
            let o = run(&mut c, &d.0);
            assert!(o.status.success(), "{}", stderr(&o));
            let json = String::from_utf8_lossy(&o.stdout);
            assert!(
                json.contains(&format!("\"traversal\": \"{traversal}\"")),
                "{json}"
            );
            outputs.push(std::fs::read(d.0.join("t.bin")).unwrap());
        }
        assert!(outputs.windows(2).all(|w| w[0] == w[1]));
    }
    let o = run(
        bin()
            .args(["trace", "quad.obj", "--rays", "rays.bin", "--out", "t.bin"])
            .args(["--traversal", "sideways"]),
        &d.0,
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("unknown traversal `sideways`"),
        "{}",
        stderr(&o)
    );
    // A ray file that is not whole records is refused.
    std::fs::write(d.0.join("bad.bin"), [0u8; 31]).unwrap();
    let o = run(
        bin().args(["trace", "quad.obj", "--rays", "bad.bin", "--out", "x.bin"]),
        &d.0,
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("not a whole number of 32-byte ray records"));
}

#[test]
fn bench_prints_a_table_and_json() {
    let d = TempDir::new("cli-bench");
    let o = run(
        bin().args([
            "bench",
            "--triangles",
            "2000",
            "--rays",
            "400",
            "--accel",
            "bvh,grid",
        ]),
        &d.0,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("bvh") && out.contains("grid") && out.contains("closest primary"),
        "{out}"
    );
    let o = run(
        bin().args([
            "bench",
            "--triangles",
            "2000",
            "--rays",
            "400",
            "--accel",
            "octree",
            "--json",
        ]),
        &d.0,
    );
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.starts_with('[')
            && out.contains("\"mrays_per_s\"")
            && out.contains("\"bytes_per_triangle\""),
        "{out}"
    );
}
