#!/usr/bin/env python3
"""Interactivity of `penumbra view`, measured through a real browser: Debian's headless
Chromium (scripts/install-browser.sh) driven by Selenium, the renderer and the browser sharing
the machine. Two figures, for the viewer as built and for the naive restart (`--no-preview`:
every camera change starts over with a full-size 16-sample pass):

- latency: from the input event of one camera change (a drag step dispatched to the page's
  own pointer handlers, while the render is accumulating passes) to the first frame of the new
  camera drawn on the canvas; the median and worst of `--changes` changes;
- frames per second while dragging: frames drawn during a `--drag`-second drag (a pointer
  move every 16 ms, as a 60 Hz mouse), with the smallest frame size and spp among them.

    cargo build --release -p penumbra-cli
    .venv/bin/python bench/viewer_latency.py [--scene ../shared/scenes/course/hw4/cornellMIS.test]
        [--size 640x480] [--changes 20] [--drag 4] [--device cpu|gpu|auto] [--no-naive]

Targets (issue 30): first new frame within 50 ms, at least 20 frames per second while moving,
frames of at least 160x120 and 1 spp.
"""

import argparse
import os
import re
import shutil
import statistics
import subprocess
import tempfile
import time

from selenium import webdriver
from selenium.webdriver.chrome.service import Service

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CLI = os.path.join(ROOT, "target", "release", "penumbra")
SCENE = os.path.join(ROOT, "..", "shared", "scenes", "course", "hw4", "cornellMIS.test")

# Dispatches pointer events to the canvas: a press, `steps` moves of (dx, dy) every `every`
# ms, a release; resolves when done.
DRAG_JS = """
const [steps, dx, dy, every, done] = arguments;
const c = document.getElementById('view');
const r = c.getBoundingClientRect();
let x = r.left + r.width / 2, y = r.top + r.height / 2;
const ev = (type) => c.dispatchEvent(new PointerEvent(type, {
  clientX: x, clientY: y, pointerId: 1, button: 0, buttons: 1, bubbles: true }));
ev('pointerdown');
let i = 0;
const t = setInterval(() => {
  if (i++ >= steps) { clearInterval(t); ev('pointerup'); done(); return; }
  x += dx; y += dy; ev('pointermove');
}, every);
"""


def browser():
    profile = tempfile.mkdtemp(prefix="penumbra-bench-chromium-")
    options = webdriver.ChromeOptions()
    options.binary_location = "/usr/bin/chromium"
    for flag in (
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--disable-dev-shm-usage",
        "--window-size=1200,800",
        f"--user-data-dir={profile}",
    ):
        options.add_argument(flag)
    driver = webdriver.Chrome(options=options, service=Service(executable_path="/usr/bin/chromedriver"))
    driver.set_script_timeout(120)
    return driver, profile


def wait_for(driver, script, timeout=60.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = driver.execute_script(f"return {script};")
        if value:
            return value
        time.sleep(0.02)
    raise RuntimeError(f"timed out waiting for {script}")


def measure(scene, size, changes, drag, naive, device):
    args = [CLI, "view", scene, "--port", "0", "--size", size, "--device", device]
    if naive:
        args.append("--no-preview")
    server = subprocess.Popen(args, stdout=subprocess.PIPE, text=True)
    driver, profile = browser()
    try:
        url = re.search(r"http://\S+", server.stdout.readline()).group(0)
        driver.get(url)
        wait_for(driver, "window.penumbraViewer && window.penumbraViewer.frames >= 1")
        latencies = []
        for i in range(changes):
            # Let the render reach its passes, then move the camera by one step.
            wait_for(driver, "window.penumbraViewer.status.saved_spp >= 16", timeout=120)
            before = driver.execute_script("return window.penumbraViewer.latencies.length;")
            step = 3 if i % 2 == 0 else -3
            driver.execute_async_script(DRAG_JS, 1, step, 0, 1)
            wait_for(driver, f"window.penumbraViewer.latencies.length > {before}", timeout=120)
            latencies.append(driver.execute_script("return window.penumbraViewer.latencies.at(-1);"))
        wait_for(driver, "window.penumbraViewer.status.saved_spp >= 16", timeout=120)
        start = driver.execute_script("return performance.now();")
        steps = int(drag * 1000 / 16)
        driver.execute_async_script(DRAG_JS, steps, 2, 0, 16)
        end = driver.execute_script("return performance.now();")
        log = driver.execute_script("return window.penumbraViewer.frameLog;")
        during = [f for f in log if start <= f[0] <= end]
        fps = len(during) / ((end - start) / 1000)
        smallest = min(during, key=lambda f: f[2] * f[3]) if during else None
        return latencies, fps, smallest, len(during), (end - start) / 1000
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)
        server.terminate()
        server.wait(timeout=30)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene", default=SCENE)
    ap.add_argument("--size", default="640x480")
    ap.add_argument("--changes", type=int, default=20)
    ap.add_argument("--drag", type=float, default=4.0)
    ap.add_argument("--device", default="cpu", choices=["cpu", "gpu", "auto"])
    ap.add_argument(
        "--no-naive", action="store_true", help="measure the viewer only (a slow adapter's naive restart takes minutes)"
    )
    a = ap.parse_args()
    load = f"{os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f}"
    print(f"{a.scene} at {a.size} on the {a.device}; load: {load}")
    for naive in (False,) if a.no_naive else (False, True):
        lat, fps, smallest, frames, seconds = measure(a.scene, a.size, a.changes, a.drag, naive, a.device)
        name = "naive full-size restart" if naive else "penumbra view"
        size = f"{smallest[2]}x{smallest[3]} at {smallest[4]} spp" if smallest else "none"
        print(
            f"{name:>24}: first new frame median {statistics.median(lat):.1f} ms, worst {max(lat):.1f} ms "
            f"({len(lat)} changes); dragging {fps:.1f} frames/s ({frames} frames in {seconds:.1f} s, "
            f"smallest {size})"
        )


if __name__ == "__main__":
    main()
