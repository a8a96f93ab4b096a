"""Path-tracing benchmark suite: penumbra against Mitsuba 3 (llvm_ad_rgb) on scenes written once
as `.test` text and converted to Mitsuba (docs/benchmarks.md, "Path-tracing suite").

    bench/.venv/bin/python bench/run_suite.py --quick            # smoke test, about a minute
    bench/.venv/bin/python bench/run_suite.py --rounds 3 --out /tmp/suite.md --json /tmp/suite.json
"""

import argparse
import json
import os
import sys
import time

from .report import host, host_line, scaling, table
from .run import log, run_scene
from .scenes import ROOT, SCENES

CACHE = os.path.join(ROOT, "bench", ".cache")


def parse_args(argv=None):
    names = ",".join(s.name for s in SCENES)
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenes", default=names, help=f"comma-separated, from: {names}")
    ap.add_argument("--threads", default="2,1", help="thread counts, comma-separated (default 2,1)")
    ap.add_argument("--rounds", type=int, default=3, help="timed rounds per renderer, alternating (default 3)")
    ap.add_argument("--quick", action="store_true", help="smoke test: width 32, 4 spp, 64-spp references, 1 round")
    ap.add_argument("--width", type=int, default=128, help="image width (heights follow each scene's aspect)")
    ap.add_argument("--spp", type=int, default=0, help="samples per pixel of the timed renders (0: each scene's)")
    ap.add_argument(
        "--ref-spp",
        type=int,
        default=1024,
        help="reference spp per renderer (doubled for scenes timed above 32 spp, times a scene's ref_scale)",
    )
    ap.add_argument("--cache", default=CACHE, help="references and converted scenes (default bench/.cache)")
    ap.add_argument("--references-only", action="store_true", help="only render (and cache) the references")
    ap.add_argument("--refresh-references", action="store_true", help="render the references again")
    ap.add_argument("--checks", action="store_true", help="run the uv and envmap orientation checks (suite/checks.py)")
    ap.add_argument("--out", help="also write the markdown table here")
    ap.add_argument("--json", help="write every number here")
    args = ap.parse_args(argv)
    args.threads = [int(x) for x in args.threads.split(",")]
    args.cache = os.path.abspath(args.cache)  # scene texts name derived files by absolute path
    if args.quick:
        args.width, args.spp, args.ref_spp, args.rounds = 32, 4, 64, 1
    return args


def main(argv=None):
    args = parse_args(argv)
    wanted = args.scenes.split(",")
    unknown = [w for w in wanted if w not in {s.name for s in SCENES}]
    if unknown:
        sys.exit(f"unknown scene(s): {', '.join(unknown)}")
    t0 = time.perf_counter()
    if args.checks:
        from .checks import run_all

        print(json.dumps(run_all(args.cache, force=True), indent=1))
        return
    h = host()
    log(host_line(h))
    rows, skipped, failed = [], [], []
    for spec in SCENES:
        if spec.name not in wanted:
            continue
        missing = [p for p in spec.needs if not os.path.exists(p)]
        if missing:
            msg = f"SKIPPED {spec.name}: missing {', '.join(missing)}"
            log("*" * len(msg) + "\n" + msg + "\n" + "*" * len(msg))
            skipped.append({"scene": spec.name, "missing": missing})
            continue
        try:
            rows += run_scene(spec, args, args.cache)
        except Exception as e:  # one scene's failure is reported; the others still run
            msg = f"FAILED {spec.name}: {type(e).__name__}: {e}"
            log("*" * 72 + "\n" + msg + "\n" + "*" * 72)
            failed.append({"scene": spec.name, "error": f"{type(e).__name__}: {e}"})
    md = host_line(h) + f"; load average {os.getloadavg()[0]:.2f} at the end\n\n" + table(rows)
    if scaling(rows):
        md += "\n" + scaling(rows)
    notes = [
        f"- {r['scene']}: Mitsuba not converted: {r['mitsuba_not_converted']}"
        for r in rows
        if r["threads"] == args.threads[0] and r["mitsuba_not_converted"]
    ]
    agree = [
        f"- {r['scene']}: converged images differ by {r['agreement']['mean_rel_diff_8x8']:.4f} (8x8 blocks), "
        f"noise floor {r['agreement']['noise_floor_8x8']:.4f}, ratio {r['agreement']['ratio_to_floor']:.2f}"
        + ("" if r["agreement"]["agree"] else " DISAGREE")
        for r in rows
        if r["threads"] == args.threads[0] and r["agreement"]
    ]
    md += "\nReference agreement (penumbra vs Mitsuba):\n" + "\n".join(agree) + "\n"
    first = [r for r in rows if r["threads"] == args.threads[0]]
    loads = [f"{r['scene']} {min(r['penumbra']['load_s']):.3f}" for r in first]
    loads_m = [f"{r['scene']} {r['mitsuba']['load_s']:.2f}" for r in first if r["mitsuba"]]
    md += "\nLoad seconds (not in the render times): penumbra (CLI, parse + BVH, best) " + ", ".join(loads)
    md += "; Mitsuba (load_dict) " + ", ".join(loads_m) + "\n"
    if notes:
        md += "\nPenumbra-only scenes (error against penumbra's own reference):\n" + "\n".join(notes) + "\n"
    if skipped:
        md += "\nSkipped: " + ", ".join(s["scene"] for s in skipped) + "\n"
    if failed:
        md += "\nFAILED: " + "; ".join(f"{f['scene']}: {f['error']}" for f in failed) + "\n"
    md += f"\nSuite time {time.perf_counter() - t0:.0f} s.\n"
    print(md)
    if args.out:
        with open(args.out, "w") as f:
            f.write(md)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"host": h, "args": vars(args), "rows": rows, "skipped": skipped, "failed": failed}, f, indent=1)
    if failed:
        sys.exit(1)


if __name__ == "__main__":
    main()
