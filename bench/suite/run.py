"""One scene of the suite: its description written out, converted to Mitsuba (or the reason it
cannot be), the references (cached) and their agreement, then the timed rounds at each thread
count, alternating which renderer goes first."""

import os
import re
import subprocess
import sys

import numpy as np
from mitsuba_cornell import CLI

from . import metrics, reference
from .render import VARIANT, MitsubaScene, penumbra_render, penumbra_version
from .scenes import SceneSpec
from .testfile import ConversionError, parse
from .to_mitsuba import convert, primitive_counts


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def primitives(test_path):
    """(triangles drawn (instances counted), spheres) from `penumbra info`."""
    r = subprocess.run([CLI, "info", test_path], capture_output=True, text=True)
    m = re.search(r"(\d+) triangles stored \((\d+) drawn.*?(\d+) spheres", r.stdout)
    if not m:
        raise RuntimeError(f"penumbra info {test_path}: no primitive counts in:\n{r.stdout}{r.stderr}")
    return int(m.group(2)), int(m.group(3))


def uses_appearance(d):
    """Whether a Mitsuba scene dict has a bitmap texture or an environment map."""
    if isinstance(d, dict):
        return d.get("type") in ("bitmap", "envmap") or any(uses_appearance(v) for v in d.values())
    return False


def prepare(spec: SceneSpec, width, cache):
    """(text, .test path, Mitsuba dict or None, the converter's reason when None)."""
    work = os.path.join(cache, "scenes", spec.name)
    os.makedirs(work, exist_ok=True)
    text = spec.text(width, os.path.join(cache, "derived"))
    path = os.path.join(work, f"{spec.name}_w{width}.test")
    with open(path, "w") as f:
        f.write(text)
    try:
        import mitsuba as mi

        from .render import mitsuba_module

        mitsuba_module(VARIANT)
        scene_dict = convert(
            mi, parse(text, path), 1, os.path.join(work, "mitsuba"), flatten_instances=spec.flatten_instances
        )
        reason = None
    except ConversionError as e:
        scene_dict, reason = None, str(e)
    if scene_dict is not None and uses_appearance(scene_dict):
        from .checks import run_all

        run_all(cache)  # AssertionError if uv or envmap conventions differ (cached once passed)
    if scene_dict is not None and primitive_counts(scene_dict) != primitives(path):
        raise RuntimeError(
            f"{spec.name}: Mitsuba's (triangles, spheres) {primitive_counts(scene_dict)} are not penumbra's "
            f"{primitives(path)}"
        )
    if spec.mitsuba and scene_dict is None:
        raise ConversionError(f"{spec.name}: expected to convert to Mitsuba, but: {reason}")
    if not spec.mitsuba and scene_dict is not None:
        raise RuntimeError(f"{spec.name}: marked penumbra-only, yet the converter expressed it; mark it mitsuba=True")
    return text, path, scene_dict, reason


def references(spec, text, path, mits, ref_spp, threads, cache, refresh):
    """The reference for error, its name, and the agreement summary (None: penumbra only)."""
    pv = penumbra_version()
    key = reference.scene_key(text, pv, ref_spp, cache)
    p_halves, p_file, p_hit = reference.cached(
        cache, spec.name, "penumbra", key, lambda s: penumbra_render(path, ref_spp // 2, s, threads)[0], refresh
    )
    log(f"  penumbra reference: {p_file}{' (cached)' if p_hit else ''}")
    info = {"penumbra_file": p_file, "spp": ref_spp}
    if mits is None:
        return p_halves.mean(axis=0), "penumbra", None, info
    import mitsuba as mi

    flat = " flatten_instances" if spec.flatten_instances else ""
    mkey = reference.scene_key(text, f"mitsuba {mi.__version__} {VARIANT}{flat}", ref_spp, cache)
    m_halves, m_file, m_hit = reference.cached(
        cache, spec.name, "mitsuba", mkey, lambda s: mits.render_many(ref_spp // 2, s, threads), refresh
    )
    log(f"  Mitsuba reference: {m_file}{' (cached)' if m_hit else ''}")
    info["mitsuba_file"] = m_file
    agree = reference.agreement(p_halves, m_halves)
    flag = "" if agree["agree"] else "  <-- DISAGREE beyond the noise floor"
    log(
        f"  agreement: mean rel diff {agree['mean_rel_diff_8x8']:.4f}, noise floor {agree['noise_floor_8x8']:.4f}, "
        f"ratio {agree['ratio_to_floor']:.2f}{flag}"
    )
    ref = (p_halves.mean(axis=0) + m_halves.mean(axis=0)) / 2
    return ref, "mean of both" if agree["agree"] else "mean of both (DISAGREE)", agree, info


def timed_rounds(spec, path, mits, ref, spp, threads, rounds):
    """Per renderer: render seconds, load seconds (penumbra), relMSE and efficiency per round."""
    res = {"penumbra": {"render_s": [], "load_s": [], "rel_mse": [], "efficiency": []}}
    if mits is not None:
        res["mitsuba"] = {"render_s": [], "rel_mse": [], "efficiency": []}
    for r in range(rounds):
        order = ["penumbra", "mitsuba"] if r % 2 == 0 else ["mitsuba", "penumbra"]
        for who in order:
            if who == "penumbra":
                img, t, load = penumbra_render(path, spp, 1 + r, threads)
                res[who]["load_s"].append(load)
            elif mits is not None:
                img, t = mits.render(spp, 1 + r, threads)
            else:
                continue
            e = metrics.rel_mse(img, ref)
            res[who]["render_s"].append(t)
            res[who]["rel_mse"].append(e)
            res[who]["efficiency"].append(metrics.efficiency(e, t))
            log(f"  {spec.name} t{threads} round {r} {who}: {t:.3f} s, relMSE {e:.4g}")
    for who in res.values():
        who["render_s_median"] = metrics.median(who["render_s"])
        who["render_s_best"] = float(min(who["render_s"]))
        who["rel_mse_median"] = metrics.median(who["rel_mse"])
        who["samples_per_s_median"] = ref.shape[0] * ref.shape[1] * spp / who["render_s_median"]
    return res


def run_scene(spec, args, cache):
    log(f"scene {spec.name}: {spec.kind}")
    width = args.width
    text, path, scene_dict, reason = prepare(spec, width, cache)
    if reason:
        log(f"  Mitsuba: not converted ({reason}); measured against penumbra's own reference")
    threads_list = args.threads
    mits = MitsubaScene(scene_dict, threads_list[0]) if scene_dict is not None else None
    spp = args.spp if args.spp else spec.spp
    ref_spp = args.ref_spp * (2 if spec.spp > 32 else 1) * spec.ref_scale
    ref, ref_name, agree, ref_info = references(
        spec, text, path, mits, ref_spp, threads_list[0], cache, args.refresh_references
    )
    rows = []
    if args.references_only:
        return rows
    for threads in threads_list:
        res = timed_rounds(spec, path, mits, ref, spp, threads, args.rounds)
        row = {
            "scene": spec.name,
            "kind": spec.kind,
            "triangles": primitives(path)[0],
            "threads": threads,
            "spp": spp,
            "size": list(ref.shape[1::-1]),
            "reference": ref_name,
            "reference_info": ref_info,
            "agreement": agree,
            "mitsuba_not_converted": reason,
            "note": spec.note,
            "penumbra": res["penumbra"],
            "mitsuba": res.get("mitsuba"),
        }
        if mits is not None:
            mitsuba_load = mits.load_s
            row["mitsuba"]["load_s"] = mitsuba_load
            ep, em = np.array(res["penumbra"]["efficiency"]), np.array(res["mitsuba"]["efficiency"])
            row["efficiency_ratio_median"] = float(np.median(ep) / np.median(em))
            row["efficiency_ratio_best"] = float(ep.max() / em.max())
        rows.append(row)
    return rows
