#!/usr/bin/env python3
"""penumbra vs Embree 4 (through embreex) on identical meshes and rays.

Makes the issue's procedural meshes (a cube-sphere displaced by random sine waves, 100k and 1M
triangles), 1M primary rays of a 1000x1000 pinhole camera and 1M incoherent rays (uniform
origins inside the bounds, uniform directions), runs `penumbra trace` (single thread for
traversal, all threads for the build) and embreex's `run()` (rtcIntersect1 per ray, one
thread), checks that the hits agree and prints the throughput ratios.

    python3 -m venv .venv-bench && .venv-bench/bin/pip install -r bench/requirements.txt
    cargo build --release
    .venv-bench/bin/python bench/compare_embree.py [--sizes 100000,1000000] [--rays 1000000]

Hits agree when the primitive is the same, or another one at the same t (a tie: coplanar
faces, as the Cornell box's cubes standing on its floor, or a shared edge), and t agrees
within 1e-4 relative (1e-6 of the scene's size for hits next to the origin).

`--scene FILE.test` takes the triangles of a scene file instead (world-space `vertex`/`tri`
lines, as `bench/mitsuba_cornell.py --convert-only` writes for Mitsuba's Cornell box), with the
same two ray sets over its bounds. `--repeat N` runs each measurement N times, alternating the
two tracers, and reports the best and median rates (this VM's timings vary by 10-20 %).
`--traversal` chooses how penumbra walks the batch: `auto` (its default: coherent rays in
packets of eight, incoherent rays through a tree larger than the caches interleaved to hide
memory latency), `single` (one ray after another, like-for-like with rtcIntersect1),
`interleaved` or `packets`.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def displaced_sphere(n, seed=7):
    """6 * 2 * n * n triangles of a unit cube-sphere, radius displaced by eight sine waves."""
    rng = np.random.default_rng(seed)
    dirs = rng.uniform(-1, 1, (8, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    freq = rng.uniform(2, 12, 8)
    phase = rng.uniform(0, 2 * np.pi, 8)
    amp = 0.06 / (1.0 + np.arange(8))
    faces = [
        ((1, 0, 0), (0, 1, 0), (0, 0, 1)),
        ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
        ((0, 1, 0), (0, 0, 1), (1, 0, 0)),
        ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
        ((0, 0, 1), (1, 0, 0), (0, 1, 0)),
        ((0, 0, -1), (0, 1, 0), (1, 0, 0)),
    ]
    g = np.linspace(-1, 1, n + 1)
    a, b = np.meshgrid(g, g)
    verts, tris = [], []
    for k, (nrm, du, dv) in enumerate(faces):
        p = np.array(nrm) + a[..., None] * np.array(du) + b[..., None] * np.array(dv)
        verts.append(p.reshape(-1, 3))
        base = k * (n + 1) ** 2
        j, i = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
        v00 = (base + j * (n + 1) + i).ravel()
        v10, v01, v11 = v00 + 1, v00 + n + 1, v00 + n + 2
        tris.append(np.stack([v00, v10, v11], 1))
        tris.append(np.stack([v00, v11, v01], 1))
    v = np.concatenate(verts)
    s = v / np.linalg.norm(v, axis=1, keepdims=True)
    r = 1.0 + (amp * np.sin(s @ dirs.T * freq + phase)).sum(1)
    return (s * r[:, None]).astype(np.float32), np.concatenate(tris).astype(np.int32)


def write_ply(path, v, f):
    with open(path, "wb") as out:
        out.write(
            (
                f"ply\nformat binary_little_endian 1.0\nelement vertex {len(v)}\nproperty float x\n"
                f"property float y\nproperty float z\nelement face {len(f)}\n"
                "property list uchar int vertex_indices\nend_header\n"
            ).encode()
        )
        out.write(v.astype("<f4").tobytes())
        rec = np.zeros(len(f), dtype=[("n", "u1"), ("i", "<i4", 3)])
        rec["n"] = 3
        rec["i"] = f
        out.write(rec.tobytes())


def primary_rays(lo, hi, side):
    c = (lo + hi) / 2
    h = ((hi - lo) / 2).max()
    eye = c + np.array([0, 0, 2.5 * h])
    t = np.tan(np.radians(22.5))
    x = (np.arange(side) + 0.5) / side * 2 - 1
    xx, yy = np.meshgrid(x, -x)
    d = np.stack([t * xx, t * yy, -np.ones_like(xx)], -1).reshape(-1, 3)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return np.broadcast_to(eye, d.shape).astype(np.float32), d.astype(np.float32)


def incoherent_rays(lo, hi, n, seed=1):
    rng = np.random.default_rng(seed)
    o = lo + (hi - lo) * rng.random((n, 3))
    z = 1 - 2 * rng.random(n)
    phi = 2 * np.pi * rng.random(n)
    r = np.sqrt(np.maximum(0, 1 - z * z))
    d = np.stack([r * np.cos(phi), r * np.sin(phi), z], 1)
    return o.astype(np.float32), d.astype(np.float32)


def scene_triangles(path):
    """Vertices and faces of a `.test` file's `vertex`/`tri` lines (no transforms)."""
    v, f = [], []
    for n, line in enumerate(open(path), 1):
        w = line.split()
        if not w or w[0].startswith("#"):
            continue
        if w[0] == "vertex":
            v.append([float(x) for x in w[1:4]])
        elif w[0] == "tri":
            f.append([int(x) for x in w[1:4]])
        elif w[0] in (
            "pushTransform",
            "translate",
            "rotate",
            "scale",
            "trinormal",
            "sphere",
            "vertexnormal",
            "mesh",
            "maxverts",
            "maxvertnorms",
        ):
            raise SystemExit(f"{path}:{n}: {w[0]} is not supported here (world-space tri only)")
    if not f:
        raise SystemExit(f"{path}: no triangles")
    return np.array(v, np.float32), np.array(f, np.int32)


def penumbra_trace(binary, mesh, o, d, tmp, threads, traversal="auto"):
    rays = np.zeros((len(o), 8), dtype="<f4")
    rays[:, :3], rays[:, 3:6], rays[:, 7] = o, d, np.inf
    rpath, hpath = os.path.join(tmp, "rays.bin"), os.path.join(tmp, "hits.bin")
    rays.tofile(rpath)
    out = subprocess.run(
        [
            binary,
            "trace",
            mesh,
            "--rays",
            rpath,
            "--out",
            hpath,
            "--json",
            "--threads",
            str(threads),
            "--traversal",
            traversal,
        ],
        check=True,
        capture_output=True,
        text=True,
    )
    info = json.loads(out.stdout)
    hits = np.fromfile(hpath, dtype=[("t", "<f4"), ("prim", "<i4"), ("u", "<f4"), ("v", "<f4")])
    return info, hits


def embree_trace(v, f, o, d):
    from embreex import rtcore_scene as rtcs
    from embreex.mesh_construction import TriangleMesh

    tris = np.ascontiguousarray(v[f])  # the vertex layout embreex takes; not part of the build
    t0 = time.perf_counter()
    scene = rtcs.EmbreeScene()
    TriangleMesh(scene, tris)
    scene.run(o[:1].copy(), d[:1].copy())  # commits: the BVH build
    build = time.perf_counter() - t0
    t0 = time.perf_counter()
    res = scene.run(o, d, output=1)
    trace = time.perf_counter() - t0
    prim = np.where(res["geomID"].astype(np.int64) == 0xFFFFFFFF, -1, res["primID"].astype(np.int64))
    prim = np.where(res["geomID"].astype(np.int64) < 0, -1, prim)
    return build, trace, prim, res["tfar"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="100000,1000000")
    ap.add_argument("--rays", type=int, default=1_000_000)
    ap.add_argument("--binary", default=os.path.join(ROOT, "target", "release", "penumbra"))
    ap.add_argument("--scene", help="a .test file's world-space triangles instead of the meshes")
    ap.add_argument("--repeat", type=int, default=1, help="runs per measurement (best, median)")
    ap.add_argument(
        "--traversal",
        default="auto",
        choices=["auto", "single", "interleaved", "packets", "exact"],
        help="penumbra's batch traversal (single: one ray after another, as rtcIntersect1 runs)",
    )
    args = ap.parse_args()
    side = int(round(np.sqrt(args.rays)))
    rows = []
    if args.scene:
        meshes = [lambda: scene_triangles(args.scene)]
    else:
        meshes = [lambda size=int(s): displaced_sphere(int(np.ceil(np.sqrt(size / 12)))) for s in args.sizes.split(",")]
    with tempfile.TemporaryDirectory() as tmp:
        for make in meshes:
            v, f = make()
            mesh = os.path.join(tmp, "mesh.ply")
            write_ply(mesh, v, f)
            lo, hi = v.min(0), v.max(0)
            for name, (o, d) in [
                ("primary", primary_rays(lo, hi, side)),
                ("incoherent", incoherent_rays(lo, hi, side * side)),
            ]:
                o, d = np.ascontiguousarray(o), np.ascontiguousarray(d)
                p_rates, e_rates = [], []
                for _ in range(args.repeat):
                    info, hits = penumbra_trace(args.binary, mesh, o, d, tmp, 1, args.traversal)
                    e_build, e_trace, e_prim, e_t = embree_trace(v, f, o, d)
                    p_rates.append(len(o) / info["trace_s"] * 1e-6)
                    e_rates.append(len(o) / e_trace * 1e-6)
                build_info, _ = penumbra_trace(args.binary, mesh, o[:1], d[:1], tmp, os.cpu_count())
                p_rate, e_rate = max(p_rates), max(e_rates)
                if args.repeat > 1:
                    print(
                        f"{len(f):>8} tris {name:<10} median penumbra {np.median(p_rates):6.2f} "
                        f"embree {np.median(e_rates):6.2f} Mrays/s, ratio of medians "
                        f"{np.median(p_rates) / np.median(e_rates):5.2f}; best of {args.repeat}:",
                        flush=True,
                    )
                same = hits["prim"] == e_prim
                both = (hits["prim"] >= 0) & (e_prim >= 0)
                # t agrees within 1e-4 relative, or within 1e-6 of the scene's size for hits
                # next to the origin (there both tests' rounding of the vertices, about an ulp
                # of the coordinates, is more than 1e-4 of t).
                dt = np.abs(hits["t"] - e_t)
                close = (dt <= 1e-4 * np.abs(e_t)) | (dt <= 1e-6 * float((hi - lo).max()))
                t_ok = np.mean(close[both]) if both.any() else 1.0
                # A different triangle at the same t is a tie (coplanar faces, a shared edge):
                # either answer is right.
                ties = np.mean(~same & both & close)
                same_prim = np.mean(same)
                rows.append((len(f), name, p_rate, e_rate, build_info["build_s"], e_build, same_prim + ties, t_ok))
                tie_note = f" (+{100 * ties:.4f}% ties)" if ties > 0 else ""
                print(
                    f"{len(f):>8} tris {name:<10} penumbra {p_rate:6.2f} Mrays/s  embree {e_rate:6.2f} Mrays/s  "
                    f"ratio {p_rate / e_rate:5.2f}  | build penumbra {build_info['build_s']:.3f} s  "
                    f"embree {e_build:.3f} s  | same prim {100 * same_prim:.4f}%{tie_note}  "
                    f"t within 1e-4 {100 * t_ok:.4f}%",
                    flush=True,
                )
    ok = all(r[6] >= 0.9999 and r[7] >= 0.9999 for r in rows)
    print("hits agree" if ok else "HITS DISAGREE")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
