"""The host line and the markdown table of a suite run."""

import re
import subprocess


def host():
    """lscpu's model name, family, model and the AVX2/AVX-512 flags."""
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
    except OSError:
        return {"lscpu": "unavailable"}
    fields = {}
    for line in out.splitlines():
        k, _, v = line.partition(":")
        fields[k.strip()] = v.strip()
    flags = fields.get("Flags", "").split()
    return {
        "model_name": fields.get("Model name", "?"),
        "family": fields.get("CPU family", "?"),
        "model": fields.get("Model", "?"),
        "cpus": fields.get("CPU(s)", "?"),
        "simd_flags": sorted(f for f in flags if f == "avx2" or re.match(r"avx512", f)),
    }


def fmt(x, spec=".3g"):
    return "-" if x is None else format(x, spec)


def table(rows):
    """Markdown: one line per scene and thread count; times, rates (Msamples/s) and errors are
    medians over the rounds."""
    head = (
        "| scene | kind | triangles | threads | spp | penumbra s | Mitsuba s | penumbra Ms/s | Mitsuba Ms/s "
        "| penumbra relMSE | Mitsuba relMSE | efficiency ratio p/M median (best) | reference |\n"
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n"
    )
    lines = []
    for r in rows:
        m = r.get("mitsuba")
        p = r["penumbra"]
        ratio = "-" if m is None else f"{r['efficiency_ratio_median']:.2f} ({r['efficiency_ratio_best']:.2f})"
        lines.append(
            f"| {r['scene']} | {r['kind']} | {r['triangles']} | {r['threads']} | {r['spp']} "
            f"| {fmt(p['render_s_median'])} | {fmt(m and m['render_s_median'])} "
            f"| {fmt(p['samples_per_s_median'] / 1e6)} | {fmt(m and m['samples_per_s_median'] / 1e6)} "
            f"| {fmt(p['rel_mse_median'])} | {fmt(m and m['rel_mse_median'])} | {ratio} | {r['reference']} |"
        )
    return head + "\n".join(lines) + "\n"


def host_line(h):
    return (
        f"Host: {h.get('model_name')} (family {h.get('family')}, model {h.get('model')}, "
        f"{h.get('cpus')} CPUs; {' '.join(h.get('simd_flags', [])) or 'no avx2/avx512'})"
    )


def scaling(rows):
    """Markdown: penumbra's render time at one thread over that at each higher thread count,
    per scene (the issue's thread-scaling figure; medians over the rounds)."""
    by_scene = {}
    for r in rows:
        by_scene.setdefault(r["scene"], {})[r["threads"]] = r["penumbra"]["render_s_median"]
    lines = []
    for scene, times in by_scene.items():
        if 1 not in times:
            continue
        for n in sorted(t for t in times if t > 1):
            lines.append(f"| {scene} | {n} | {times[1] / times[n]:.2f} |")
    if not lines:
        return ""
    return "| scene | threads | penumbra speed-up over 1 thread |\n|---|---:|---:|\n" + "\n".join(lines) + "\n"
