"""Shared helpers of the tests: generated scenes, the repository's paths, the CLI binary."""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
SHARED = ROOT.parent / "shared"


def spheres_text(width: int = 48, height: int = 32, spp: int = 32, count: int = 12, seed: int = 1) -> str:
    """A scene of `count` random coloured, partly mirrored spheres with a point and a
    directional light: cheap to parse, as slow to render as its size and spp make it."""
    rng = random.Random(seed)
    lines = [
        f"size {width} {height}",
        f"spp {spp}",
        "camera 0 0 8 0 0 0 0 1 0 45",
        "point 3 3 6 1 1 1",
        "directional 0 1 1 0.3 0.3 0.3",
        "maxdepth 4",
        "specular 0.4 0.4 0.4",
        "shininess 30",
    ]
    for _ in range(count):
        lines.append(f"diffuse {rng.random():.3f} {rng.random():.3f} {rng.random():.3f}")
        x, y, z, radius = rng.uniform(-3, 3), rng.uniform(-2, 2), rng.uniform(-3, 0), rng.uniform(0.2, 0.8)
        lines.append(f"sphere {x:.3f} {y:.3f} {z:.3f} {radius:.3f}")
    return "\n".join(lines) + "\n"


def cli_binary() -> Path | None:
    """The `penumbra` binary built by cargo, if any (PENUMBRA_BIN overrides)."""
    env = os.environ.get("PENUMBRA_BIN")
    if env:
        return Path(env)
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    for profile in ("debug", "release"):
        p = target / profile / "penumbra"
        if p.is_file():
            return p
    return None


def interrupted_run(code: str, after: float) -> tuple[int | None, str, float]:
    """Runs ``code`` in a Python process, sends it SIGINT ``after`` seconds past the line
    ``START`` it prints, and returns its exit code, the rest of its output and how long it
    took to end after the signal (within 60 s)."""
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "START"
        time.sleep(after)
        sent = time.monotonic()
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=60)
        reaction = time.monotonic() - sent
    finally:
        proc.kill()
    return proc.returncode, out, reaction
