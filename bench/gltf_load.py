#!/usr/bin/env python3
"""Load speed of a glTF file of about a million triangles: penumbra's parse and acceleration
build against Mitsuba 3 `scalar_rgb` loading the same mesh (docs/benchmarks.md, "glTF load").

    bash bench/install_peers.sh                      # bench/.venv: mitsuba, drjit, numpy
    cargo build --release -p penumbra-cli            # or --penumbra PATH / $PENUMBRA_CLI
    bench/.venv/bin/python bench/gltf_load.py                    # 7 rounds, 2 threads
    bench/.venv/bin/python bench/gltf_load.py --rounds 3 --json /tmp/load.json

The mesh: the Stanford armadillo (../shared/models/armadillo/armadillo.ply, 345,944 triangles;
the largest single scan there, none has a million) subdivided once at its edge midpoints (each
triangle into four: 1,383,776 triangles, 519k + 173k vertices, the same surface), with
area-weighted vertex normals, written once under bench/.cache/gltf/load/ with numpy from the
same float32 arrays as

* `armadillo_x4.gltf` + `.bin` (POSITION, NORMAL, uint32 indices; one node, one material) for
  penumbra, and
* `armadillo_x4.ply` (binary little-endian: float positions and normals, int triangles) for
  Mitsuba, which has no glTF reader: a binary PLY is the format its `ply` plugin reads
  without parsing text (an OBJ would add Mitsuba's text parsing, a cost penumbra's glTF reader
  does not have).

Each round, in fresh processes, the order alternating:

* penumbra: the wall time of `penumbra info FILE.gltf` (the whole process: parse, build, the
  report), with RAYON_NUM_THREADS=2 (`info` has no --threads: the load runs on rayon's global
  pool, whose size that variable sets; `render --threads` sets only the render's). `info`
  builds every mesh's BVH before it prints (the scene's `lazybuild` is off by default, and
  the "accel ... bytes" line counts the built structures, which the script requires to be
  tens of bytes per triangle). Also, as a second figure, the load seconds in the closing
  line of `penumbra render FILE --spp 1 --size 8x6 --threads 2` (the same load, timed
  inside the process) and, once, the same with `--lazy-build on` (what the load costs
  without the build, to show that the build is in the first figures).
* Mitsuba: a fresh Python that imports mitsuba, `mi.set_variant('scalar_rgb')`,
  `dr.set_thread_count(2)` (Dr.Jit's pool; Mitsuba sizes Embree's device from it: threads
  and user_threads = the pool size, scene_embree.inl), then times `mi.load_dict` of a scene
  holding the PLY. Mitsuba's Scene constructor builds the Embree BVH (rtcJoinCommitScene on
  the pool's threads, build quality high) before load_dict returns; the first
  `scene.ray_intersect` after it is timed too and added (it would show a deferred build).
  The process's whole wall time (Python and Mitsuba's import included) is reported apart.

Reported: medians over the rounds, and the ratio penumbra / Mitsuba of the medians (the
issue's target: no slower than Mitsuba, a ratio at most 1).
"""

import argparse
import json
import os
import re
import resource
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import mitsuba_cornell  # noqa: E402
from gltf_convert import write_gltf  # noqa: E402
from suite.meshes import read_ply, write_ply  # noqa: E402
from suite.report import host, host_line  # noqa: E402
from suite.scenes import MODELS, ROOT  # noqa: E402

SOURCE = os.path.join(MODELS, "armadillo", "armadillo.ply")
CACHE = os.path.join(ROOT, "bench", ".cache", "gltf", "load")
STEM = "armadillo_x4"

MITSUBA_CHILD = r"""
import json, sys, time
t_start = time.perf_counter()
import drjit as dr
import mitsuba as mi
mi.set_variant("scalar_rgb")
dr.set_thread_count(int(sys.argv[2]))
t0, c0 = time.perf_counter(), time.process_time()
scene = mi.load_dict({"type": "scene", "mesh": {"type": "ply", "filename": sys.argv[1]}})
t1, c1 = time.perf_counter(), time.process_time()
bbox = scene.bbox()
c = (bbox.min + bbox.max) * 0.5
ray = mi.Ray3f(mi.Point3f(c[0], c[1], bbox.max[2] + 1.0), mi.Vector3f(0, 0, -1))
si = scene.ray_intersect(ray)
t2 = time.perf_counter()
faces = sum(s.face_count() for s in scene.shapes())
print(json.dumps({"load_s": t1 - t0, "load_cpu_s": c1 - c0, "first_ray_s": t2 - t1, "import_s": t0 - t_start,
                  "faces": faces, "hit": bool(si.is_valid()), "threads": dr.thread_count()}))
"""


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def subdivide(positions, faces):
    """Each triangle into four at its edge midpoints (shared edges: one new vertex)."""
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    key = np.sort(edges, axis=1)
    unique, inverse = np.unique(key, axis=0, return_inverse=True)
    mids = (positions[unique[:, 0]] + positions[unique[:, 1]]) / 2
    m = inverse.reshape(3, -1).T + len(positions)  # midpoints of edges 01, 12, 20
    a, b, c = faces.T
    ab, bc, ca = m.T
    new = np.stack(
        [np.stack([a, ab, ca], 1), np.stack([ab, b, bc], 1), np.stack([ca, bc, c], 1), np.stack([ab, bc, ca], 1)],
        axis=1,
    ).reshape(-1, 3)
    return np.concatenate([positions, mids]), new


def vertex_normals(positions, faces):
    """Area-weighted vertex normals (unit; a vertex of degenerate triangles only: +Z)."""
    tri = positions[faces]
    fn = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n = np.zeros_like(positions)
    for k in range(3):
        np.add.at(n, faces[:, k], fn)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return np.where(length > 0, n / np.where(length > 0, length, 1), np.array([0.0, 0.0, 1.0]))


def make_mesh(cache):
    """(glTF path, PLY path, triangles), written once from the same float32 arrays."""
    gltf, ply = os.path.join(cache, STEM + ".gltf"), os.path.join(cache, STEM + ".ply")
    meta = os.path.join(cache, STEM + ".json")
    if all(os.path.exists(p) for p in (gltf, ply, meta)):
        with open(meta) as f:
            return gltf, ply, json.load(f)["triangles"]
    if not os.path.exists(SOURCE):
        sys.exit(f"{SOURCE} missing: the benchmark needs ../shared/models/armadillo")
    os.makedirs(cache, exist_ok=True)
    part = read_ply(SOURCE)[0]
    pos, faces = subdivide(part.positions, part.faces)
    pos = pos.astype(np.float32)
    nrm = vertex_normals(pos.astype(np.float64), faces).astype(np.float32)
    write_gltf(gltf, pos, faces, normals=nrm)
    write_ply(ply, pos, faces, nrm)
    with open(meta, "w") as f:
        json.dump({"source": SOURCE, "triangles": len(faces), "vertices": len(pos)}, f)
    log(f"wrote {gltf} and {ply}: {len(faces)} triangles, {len(pos)} vertices")
    return gltf, ply, len(faces)


def penumbra_env(threads):
    return dict(os.environ, RAYON_NUM_THREADS=str(threads))


def children_cpu():
    u = resource.getrusage(resource.RUSAGE_CHILDREN)
    return u.ru_utime + u.ru_stime


def penumbra_info(cli, gltf, threads):
    """(wall seconds, stdout, CPU seconds: user + system of all its threads) of `penumbra info`."""
    c0, t0 = children_cpu(), time.perf_counter()
    r = subprocess.run([cli, "info", gltf], capture_output=True, text=True, env=penumbra_env(threads))
    wall, cpu = time.perf_counter() - t0, children_cpu() - c0
    if r.returncode != 0:
        raise RuntimeError(f"penumbra info failed:\n{r.stderr}")
    return wall, r.stdout, cpu


def penumbra_render_load(cli, gltf, threads, out_dir, lazy=None):
    """The load seconds of the closing line of a tiny render."""
    exr = os.path.join(out_dir, "load_probe.exr")
    cmd = [cli, "render", gltf, "-o", exr, "--spp", "1", "--size", "8x6", "--threads", str(threads)]
    if lazy is not None:
        cmd += ["--lazy-build", lazy]
    r = subprocess.run(cmd, capture_output=True, text=True, env=penumbra_env(threads))
    if r.returncode != 0:
        raise RuntimeError(f"penumbra render failed ({' '.join(cmd)}):\n{r.stderr}")
    lines = [x for x in r.stderr.replace("\r", "\n").splitlines() if x.strip()]
    t = mitsuba_cornell.parse_seconds(lines[-1] if lines else "")
    if not t:
        raise RuntimeError(f"no times in penumbra's closing line: {lines[-1:]!r}")
    return t["load"]


def mitsuba_load(ply, threads):
    """The child's figures, and the wall seconds of its whole process."""
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-c", MITSUBA_CHILD, ply, str(threads)], capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise RuntimeError(f"Mitsuba child failed:\n{r.stderr}")
    out = json.loads(r.stdout.strip().splitlines()[-1])
    out["process_s"] = wall
    return out


def accel_bytes(info):
    m = re.search(r"^accel\s+\S+ \(top level (\d+) bytes\)", info, re.M)
    t = re.search(r"(\d+) triangles stored \((\d+) drawn", info)
    if not m or not t:
        raise RuntimeError(f"no accel or primitives line in penumbra info:\n{info}")
    return int(m.group(1)), int(t.group(2))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rounds", type=int, default=7, help="rounds, each renderer once per round (default 7)")
    ap.add_argument("--threads", type=int, default=2, help="threads of both (default 2)")
    ap.add_argument("--cache", default=CACHE, help="the generated mesh files (default bench/.cache/gltf/load)")
    default_cli = os.environ.get("PENUMBRA_CLI", mitsuba_cornell.CLI)
    ap.add_argument("--penumbra", default=default_cli, help=f"penumbra CLI (default $PENUMBRA_CLI or {default_cli})")
    ap.add_argument("--json", help="write every number here")
    args = ap.parse_args(argv)
    cli = os.path.abspath(args.penumbra)
    if not os.access(cli, os.X_OK):
        sys.exit(f"penumbra CLI {cli} not found: cargo build --release -p penumbra-cli, or pass --penumbra")
    cache = os.path.abspath(args.cache)
    gltf, ply, triangles = make_mesh(cache)
    h = host()
    log(host_line(h))
    version = subprocess.run([cli, "--version"], capture_output=True, text=True).stdout.strip()

    # The build is in `info`: its structure bytes, and the load without the build.
    _, info, _ = penumbra_info(cli, gltf, args.threads)
    nbytes, drawn = accel_bytes(info)
    if drawn != triangles:
        raise RuntimeError(f"penumbra draws {drawn} triangles, the file has {triangles}")
    if nbytes < 16 * triangles:
        raise RuntimeError(f"penumbra info's accel line says {nbytes} bytes: the mesh BVH was not built")
    lazy = penumbra_render_load(cli, gltf, args.threads, cache, "on")
    log(
        f"penumbra info: {drawn} triangles, accel {nbytes / 2**20:.1f} MiB; "
        f"render load with --lazy-build on {lazy:.3f} s"
    )

    rounds, loads = [], [os.getloadavg()[0]]
    for r in range(args.rounds):
        row = {}
        for who in ("penumbra", "mitsuba") if r % 2 == 0 else ("mitsuba", "penumbra"):
            if who == "penumbra":
                row["penumbra_info_s"], _, row["penumbra_info_cpu_s"] = penumbra_info(cli, gltf, args.threads)
                row["penumbra_render_load_s"] = penumbra_render_load(cli, gltf, args.threads, cache)
            else:
                m = mitsuba_load(ply, args.threads)
                if m["faces"] != triangles or not m["hit"] or m["threads"] != args.threads:
                    raise RuntimeError(f"Mitsuba child: {m}")
                row["mitsuba"] = m
                row["mitsuba_load_s"] = m["load_s"] + m["first_ray_s"]
        loads.append(os.getloadavg()[0])
        row["ratio"] = row["penumbra_info_s"] / row["mitsuba_load_s"]
        rounds.append(row)
        log(
            f"round {r}: penumbra info {row['penumbra_info_s']:.3f} s (in-process load "
            f"{row['penumbra_render_load_s']:.3f} s); Mitsuba load_dict + first ray {row['mitsuba_load_s']:.3f} s "
            f"(load_dict {row['mitsuba']['load_s']:.3f}, process {row['mitsuba']['process_s']:.3f})"
        )

    def med(key, sub=None):
        return float(np.median([x[sub][key] if sub else x[key] for x in rounds]))

    summary = {
        "penumbra_info_s": med("penumbra_info_s"),
        "penumbra_render_load_s": med("penumbra_render_load_s"),
        "penumbra_lazy_load_s": lazy,
        "penumbra_info_cpu_s": med("penumbra_info_cpu_s"),
        "mitsuba_load_cpu_s": med("load_cpu_s", "mitsuba"),
        "median_round_ratio": med("ratio"),
        "mitsuba_load_s": med("mitsuba_load_s"),
        "mitsuba_load_dict_s": med("load_s", "mitsuba"),
        "mitsuba_first_ray_s": med("first_ray_s", "mitsuba"),
        "mitsuba_process_s": med("process_s", "mitsuba"),
        "mitsuba_import_s": med("import_s", "mitsuba"),
    }
    summary["ratio_info_over_mitsuba"] = summary["penumbra_info_s"] / summary["mitsuba_load_s"]
    summary["ratio_inprocess_over_mitsuba"] = summary["penumbra_render_load_s"] / summary["mitsuba_load_s"]
    md = (
        f"{host_line(h)}; load average {min(loads):.2f}-{max(loads):.2f} during the run\n\n"
        f"{STEM}: {triangles} triangles ({os.path.getsize(gltf) + os.path.getsize(os.path.splitext(gltf)[0] + '.bin')} "
        f"bytes of glTF + bin, {os.path.getsize(ply)} bytes of PLY), {args.threads} threads, {args.rounds} rounds, "
        f"medians; {version}\n\n"
        "| | seconds |\n|---|---:|\n"
        f"| penumbra `info` process (parse + BVH build + report) | {summary['penumbra_info_s']:.3f} |\n"
        f"| penumbra load inside `render` (closing line) | {summary['penumbra_render_load_s']:.3f} |\n"
        f"| penumbra load with `--lazy-build on` (no mesh BVH, once) | {lazy:.3f} |\n"
        f"| Mitsuba scalar_rgb `load_dict` (PLY + Embree build) | {summary['mitsuba_load_dict_s']:.3f} |\n"
        f"| Mitsuba first ray after it | {summary['mitsuba_first_ray_s']:.4f} |\n"
        f"| Mitsuba process (Python, import, load) | {summary['mitsuba_process_s']:.3f} |\n"
        f"| CPU seconds (user + system, all threads): penumbra `info` | {summary['penumbra_info_cpu_s']:.3f} |\n"
        f"| CPU seconds: Mitsuba `load_dict` | {summary['mitsuba_load_cpu_s']:.3f} |\n\n"
        f"Ratio penumbra / Mitsuba (load_dict + first ray): `info` process {summary['ratio_info_over_mitsuba']:.2f}, "
        f"in-process load {summary['ratio_inprocess_over_mitsuba']:.2f}; median of the rounds' `info` ratios "
        f"{summary['median_round_ratio']:.2f} (target: at most 1)\n"
    )
    print(md)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(
                {
                    "host": h,
                    "args": vars(args),
                    "penumbra": version,
                    "triangles": triangles,
                    "accel_bytes": nbytes,
                    "loadavg": loads,
                    "rounds": rounds,
                    "summary": summary,
                },
                f,
                indent=1,
            )


if __name__ == "__main__":
    main()
