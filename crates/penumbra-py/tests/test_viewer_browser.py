"""`penumbra view` in a real browser: Debian's headless Chromium (scripts/install-browser.sh)
driven by Selenium against the real server. The first frame appears, a drag changes the
picture and restarts the sample count, a second page sees the same render, the save button
writes the PNG that `penumbra render` writes for that camera, and a bad edit of the scene shows
its error and keeps the picture."""

from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from helpers import cli_binary, spheres_text

webdriver = pytest.importorskip("selenium.webdriver")

CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"


@pytest.fixture
def viewer(missing_tool: Callable[[str], None], tmp_path: Path) -> Iterator[tuple[str, Path, Path]]:
    """A running `penumbra view` of a small scene saving to tmp_path/saved.png: (URL, scene
    file, save path)."""
    binary = cli_binary()
    if binary is None:
        missing_tool("the penumbra binary (cargo build -p penumbra-cli)")
    scene = tmp_path / "spheres.test"
    scene.write_text(spheres_text(width=96, height=64, spp=64))
    saved = tmp_path / "saved.png"
    proc = subprocess.Popen(
        [str(binary), "view", str(scene), "--port", "0", "--threads", "1", "-o", str(saved)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        line = proc.stdout.readline() if proc.stdout else ""
        match = re.search(r"http://\S+", line)
        assert match, f"no URL printed: {line!r} {proc.stderr.read() if proc.stderr else ''}"
        yield match.group(0), scene, saved
    finally:
        proc.terminate()
        proc.wait(timeout=20)


@pytest.fixture
def browser(missing_tool: Callable[[str], None]) -> Iterator[webdriver.Chrome]:
    """Headless Chromium with a fresh profile, nothing fetched from the network."""
    if not (Path(CHROMIUM).exists() and Path(CHROMEDRIVER).exists()):
        missing_tool(f"{CHROMIUM} and {CHROMEDRIVER} (scripts/install-browser.sh)")
    from selenium.webdriver.chrome.service import Service

    profile = tempfile.mkdtemp(prefix="penumbra-chromium-")
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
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
        "--window-size=1000,700",
        f"--user-data-dir={profile}",
    ):
        options.add_argument(flag)
    driver = webdriver.Chrome(options=options, service=Service(executable_path=CHROMEDRIVER))
    try:
        yield driver
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


def wait_for(driver: webdriver.Chrome, script: str, timeout: float = 20.0) -> object:
    """Polls the page until `script` (a JavaScript expression) is truthy; returns it."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = driver.execute_script(f"return {script};")
        if value:
            return value
        time.sleep(0.05)
    state = driver.execute_script("return JSON.stringify(window.penumbraViewer && window.penumbraViewer.status);")
    raise AssertionError(f"timed out waiting for {script}; status {state}")


def canvas_pixels(driver: webdriver.Chrome) -> str:
    return driver.execute_script("return document.getElementById('view').toDataURL();")


def test_viewer_in_chromium(viewer: tuple[str, Path, Path], browser: webdriver.Chrome, tmp_path: Path) -> None:
    from selenium.webdriver.common.action_chains import ActionChains

    url, scene, saved = viewer
    browser.get(url)
    # The first frame: a reduced-size preview at 1 spp, then whole passes.
    wait_for(browser, "window.penumbraViewer && window.penumbraViewer.frames >= 1")
    first = browser.execute_script("return window.penumbraViewer.status;")
    assert first["stage"] == "preview" or first["saved_spp"] > 0
    wait_for(browser, "window.penumbraViewer.status.saved_spp >= 16")
    before = canvas_pixels(browser)
    generation = browser.execute_script("return window.penumbraViewer.generation;")

    # A drag orbits the camera: a new generation, the count restarted, another picture.
    canvas = browser.find_element("id", "view")
    ActionChains(browser).move_to_element(canvas).click_and_hold().move_by_offset(40, 0).move_by_offset(
        40, 10
    ).release().perform()
    wait_for(browser, f"window.penumbraViewer.generation > {generation}")
    moved = browser.execute_script("return window.penumbraViewer.restarts.at(-1);")
    assert moved["home"] is False
    # The count restarted: a preview of one sample (quarter or full size), nothing saved yet.
    assert (moved["stage"], moved["spp"], moved["saved_spp"]) == ("preview", 1, 0), moved
    wait_for(browser, "window.penumbraViewer.status.saved_spp >= 16")
    assert canvas_pixels(browser) != before

    # A second page sees the same render (the moved camera).
    first_window = browser.current_window_handle
    camera = browser.execute_script("return window.penumbraViewer.status.camera;")
    browser.switch_to.new_window("tab")
    browser.get(url)
    wait_for(browser, "window.penumbraViewer && window.penumbraViewer.frames >= 1")
    other = browser.execute_script("return window.penumbraViewer.status;")
    assert other["camera"] == camera
    assert other["home"] is False
    browser.close()
    browser.switch_to.window(first_window)

    # Save: once complete, the file is `penumbra render`'s image of that camera, byte for byte.
    status = wait_for(
        browser, "window.penumbraViewer.status.stage === 'complete' && window.penumbraViewer.status", timeout=40
    )
    notices = browser.execute_script("return window.penumbraViewer.notices.length;")
    browser.find_element("id", "save-png").click()
    notice = wait_for(
        browser, f"window.penumbraViewer.notices.length > {notices} && window.penumbraViewer.notices.at(-1)"
    )
    assert notice["level"] == "saved", notice
    spp = int(re.match(r"saved (\d+) spp", notice["message"]).group(1))
    assert spp == 64
    with_camera = tmp_path / "with_camera.test"
    with_camera.write_text(scene.read_text() + status["camera_text"])
    want = tmp_path / "want.png"
    binary = cli_binary()
    assert binary is not None
    subprocess.run(
        [str(binary), "render", str(with_camera), "--spp", str(spp), "-o", str(want), "--quiet"],
        check=True,
        timeout=120,
    )
    assert saved.read_bytes() == want.read_bytes()

    # A bad edit of the scene: its error, with file and line, on the page; the picture stays.
    picture = canvas_pixels(browser)
    notices = browser.execute_script("return window.penumbraViewer.notices.length;")
    scene.write_text(scene.read_text() + "sphere 1 2\n")
    error = wait_for(
        browser, f"window.penumbraViewer.notices.length > {notices} && window.penumbraViewer.notices.at(-1)"
    )
    assert error["level"] == "error" and re.search(r"spheres\.test:\d+", error["message"]), error
    assert "spheres.test" in browser.find_element("id", "notices").text
    assert canvas_pixels(browser) == picture
