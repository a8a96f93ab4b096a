"""``python -m penumbra render SCENE [-o OUT] [--scheduler tcp://HOST:8786] ...``

Renders a scene (``.test``, ``.gltf``/``.glb``, ``.pbrt``, or a bare ``.obj``/``.ply``) locally, or
on a Dask cluster when ``--scheduler`` is given (same image, bit for bit). Writes PNG (8-bit, the
scene's gamma) or, for a ``.exr`` name, float EXR. Exit codes as the ``penumbra`` CLI: 0
success, 1 bad input, 2 bad command line, 3 rendering or writing failed, 130 interrupted.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import warnings

BAD_INPUT, USAGE, RENDER_FAILED, INTERRUPTED = 1, 2, 3, 130


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m penumbra", description="penumbra: render scenes, locally or on Dask")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("render", help="render a scene to an image")
    r.add_argument("scene", help="the scene file (.test, .gltf, .glb, .pbrt, or a bare .obj or .ply)")
    r.add_argument("-o", "--output", help="output image (.png or .exr); default: the scene's output name")
    r.add_argument("--scheduler", help="Dask scheduler address (tcp://HOST:8786); without it, render locally")
    r.add_argument("--spp", type=int, help="samples per pixel, overriding the scene's")
    r.add_argument("--seed", type=int, default=0, help="seed of the sample pattern (default 0)")
    r.add_argument("--tile", type=int, default=64, help="tile edge in pixels of distributed tasks (default 64)")
    r.add_argument(
        "--passes", type=int, default=4, help="canonical passes (16 samples) per distributed task (default 4)"
    )
    r.add_argument("--threads", type=int, help="threads (locally) or threads per task (distributed)")
    r.add_argument(
        "--max-memory",
        default="4G",
        metavar="SIZE",
        help="most memory the image buffers may take: bytes or K, M, G, T, or none (default 4G)",
    )
    r.add_argument(
        "--noise-target",
        type=float,
        metavar="E",
        help="adaptive sampling: a pixel stops once its neighbourhood's relative error is below E (0 < E < 1)",
    )
    r.add_argument("--min-spp", type=int, metavar="N", help="with --noise-target: samples before a pixel may stop")
    r.add_argument("--max-spp", type=int, metavar="N", help="with --noise-target: the most samples of a pixel")
    r.add_argument(
        "--aov",
        metavar="LIST",
        help="AOVs beside the beauty (albedo,normal,depth,...): EXR layers, or OUT.NAME.png beside a PNG",
    )
    r.add_argument(
        "--denoise",
        action="store_true",
        help="denoise the beauty with Open Image Denoise 2, with albedo and normal (EXR keeps raw.R/G/B)",
    )
    r.add_argument("--size", metavar="WxH", help="image size, replacing the scene's (such as 640x480)")
    r.add_argument("--integrator", metavar="NAME", help="integrator, replacing the scene's (such as pathtracer)")
    r.add_argument("--maxdepth", type=int, metavar="N", help="bounces, replacing the scene's (-1: unlimited)")
    r.add_argument("--envmap", metavar="FILE", help="equirectangular .hdr or .exr replacing the environment")
    r.add_argument("--camera", metavar="NAME|INDEX", help="a glTF file's camera, by index (from 0) or name")
    r.add_argument("--gltf-scene", type=int, metavar="N", help="a glTF file's scene, by index (from 0)")
    r.add_argument("--strict", action="store_true", help="treat unknown scene commands as errors")
    r.add_argument("-q", "--quiet", action="store_true", help="no progress bar or closing line")
    return p


def _render(args: argparse.Namespace) -> int:
    import penumbra
    from penumbra._denoise import check_denoiser, denoise_render

    if args.spp is not None and args.spp < 1:
        print("penumbra: error: --spp must be at least 1", file=sys.stderr)
        return BAD_INPUT
    if args.threads is not None and args.threads < 1:
        print("penumbra: error: --threads must be at least 1", file=sys.stderr)
        return BAD_INPUT
    if args.noise_target is None and (args.min_spp is not None or args.max_spp is not None):
        print("penumbra: error: --min-spp and --max-spp need --noise-target", file=sys.stderr)
        return BAD_INPUT
    if args.noise_target is not None and args.spp is not None and args.max_spp is not None:
        print("penumbra: error: --spp and --max-spp are one setting: give --max-spp alone", file=sys.stderr)
        return BAD_INPUT
    try:
        max_memory = penumbra._penumbra.parse_size(args.max_memory)
    except ValueError as e:
        print(f"penumbra: error: --max-memory: {e}", file=sys.stderr)
        return BAD_INPUT
    aovs = None
    if args.aov is not None:
        try:
            aovs = penumbra._penumbra.aov_list([a.strip() for a in args.aov.split(",")], False)
        except ValueError as e:
            print(f"penumbra: error: --aov: {e}", file=sys.stderr)
            return BAD_INPUT
    size = None
    if args.size is not None:
        try:
            width, height = (int(v) for v in args.size.lower().replace(",", "x").split("x"))
        except ValueError:
            print(f"penumbra: error: --size {args.size!r}: give it as WIDTHxHEIGHT, such as 640x480", file=sys.stderr)
            return BAD_INPUT
        size = (width, height)
    # As the penumbra CLI reads --camera: a number is an index, anything else a name.
    camera = int(args.camera) if args.camera is not None and args.camera.strip().isdigit() else args.camera
    t0 = time.monotonic()
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", penumbra.SceneWarning)
            scene = penumbra.load(
                args.scene,
                strict=args.strict,
                size=size,
                integrator=args.integrator,
                maxdepth=args.maxdepth,
                envmap=args.envmap,
                camera=camera,
                gltf_scene=args.gltf_scene,
            )
        for w in caught:
            print(w.message, file=sys.stderr)
    except (OSError, ValueError) as e:
        print(f"penumbra: error: {e}", file=sys.stderr)
        return BAD_INPUT
    out = args.output or scene.output
    ext = os.path.splitext(out)[1].lower()
    if ext not in (".png", ".exr"):
        print(f"penumbra: error: {out}: unsupported output format (use a .png or .exr file name)", file=sys.stderr)
        return BAD_INPUT
    if os.path.exists(out) and os.path.samefile(out, args.scene):
        print(f"penumbra: error: {out}: refusing to write the image over the input scene", file=sys.stderr)
        return BAD_INPUT
    load_s = time.monotonic() - t0
    spp = args.spp or scene.spp
    adaptive = {}
    if args.noise_target is not None:
        adaptive = dict(noise_target=args.noise_target, min_spp=args.min_spp, max_spp=args.max_spp or spp)
    if args.denoise:
        # Loaded before the render, so that a missing library fails first (bad input, as the CLI).
        try:
            check_denoiser()
        except RuntimeError as e:
            print(f"penumbra: error: {e}", file=sys.stderr)
            return BAD_INPUT
    t1 = time.monotonic()
    stats: dict = {}
    try:
        if args.scheduler:
            from dask.distributed import Client

            import penumbra.distributed as pd

            with Client(args.scheduler, timeout="30s") as client:
                image = pd.render(
                    scene,
                    client,
                    spp=None if adaptive else spp,
                    seed=args.seed,
                    tile=args.tile,
                    passes=args.passes,
                    progress=not args.quiet,
                    threads=args.threads,
                    stats=stats,
                    max_memory=max_memory,
                    aovs=penumbra._penumbra.aov_list(aovs or [], True) if args.denoise else aovs,
                    **adaptive,
                )
            if args.denoise:
                image = denoise_render(image)
            where = f"on {args.scheduler}, {stats['tasks']} tasks"
        else:
            image = penumbra.render(
                scene,
                spp=None if adaptive else spp,
                seed=args.seed,
                threads=args.threads,
                progress=not args.quiet,
                max_memory=max_memory,
                # Denoised, a dict even without --aov: the file holds albedo, normal and raw too.
                aovs=[] if args.denoise and aovs is None else aovs,
                denoise=args.denoise,
                **adaptive,
            )
            where = "locally"
    except KeyboardInterrupt:
        print("penumbra: interrupted", file=sys.stderr)
        return INTERRUPTED
    except (OSError, TimeoutError, RuntimeError) as e:
        print(f"penumbra: error: {e}", file=sys.stderr)
        return RENDER_FAILED
    except ValueError as e:
        print(f"penumbra: error: {e}", file=sys.stderr)
        return BAD_INPUT
    seconds = time.monotonic() - t1
    try:
        # With AOVs (or denoising) a dict: one EXR of layers, or a PNG per AOV beside the beauty's.
        if ext == ".exr":
            penumbra.save_exr(image, out)
        else:
            penumbra.save_png(image, out, gamma=scene.gamma)
    except OSError as e:
        print(f"penumbra: error: {e}", file=sys.stderr)
        return RENDER_FAILED
    if not args.quiet:
        rays = f", {stats['rays'] * 1e-6:.2f} M rays" if "rays" in stats else ""
        samples = scene.width * scene.height * spp
        rate = f", {samples / seconds * 1e-6:.2f} Msamples/s" if seconds > 0 else ""
        print(
            f"rendered {scene.width}x{scene.height} {where} in {seconds:.3f} s (load {load_s:.3f} s)"
            f"{rays}{rate}, {spp} spp -> {out}",
            file=sys.stderr,
        )
    return 0


def main(argv: list[str] | None = None) -> int:
    try:
        args = _parser().parse_args(argv)
    except SystemExit as e:
        return USAGE if e.code not in (0, None) else 0
    if args.command == "render":
        return _render(args)
    return USAGE


if __name__ == "__main__":
    sys.exit(main())
