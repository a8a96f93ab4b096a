#!/usr/bin/env bash
# Installs Debian's headless-capable Chromium and its WebDriver (chromium, chromium-driver)
# for the viewer's browser tests (crates/penumbra-py/tests/test_viewer_browser.py), when they
# are absent. scripts/test.sh runs it; without apt-get or root it says so and exits 0, and the
# browser tests then log their skip ("missing optional tool").
set -euo pipefail

if command -v chromium >/dev/null && command -v chromedriver >/dev/null; then
    exit 0
fi
if ! command -v apt-get >/dev/null; then
    echo "install-browser.sh: no apt-get here: Chromium not installed, the browser tests will skip" >&2
    exit 0
fi
sudo=""
if [ "$(id -u)" != 0 ]; then
    if ! command -v sudo >/dev/null; then
        echo "install-browser.sh: not root and no sudo: Chromium not installed, the browser tests will skip" >&2
        exit 0
    fi
    sudo="sudo -n"
fi
export DEBIAN_FRONTEND=noninteractive
if ! { $sudo apt-get update -qq && $sudo apt-get install -y -qq --no-install-recommends chromium chromium-driver; }; then
    echo "install-browser.sh: apt-get could not install chromium and chromium-driver: the browser tests will skip" >&2
fi
exit 0
