#!/usr/bin/env bash
# Installs a Vulkan loader and Mesa's lavapipe (Vulkan on the CPU), so that the GPU backend's
# tests (crates/penumbra-gpu) run on machines without a GPU. Debian and Ubuntu (apt-get, as
# root or through sudo); elsewhere it says what to install. Idempotent and quick: it does
# nothing when libvulkan.so.1 and the lavapipe driver are already there.
set -euo pipefail

has_loader() {
    ldconfig -p 2>/dev/null | grep -q 'libvulkan\.so\.1 ' ||
        [ -e /usr/lib/x86_64-linux-gnu/libvulkan.so.1 ] || [ -e /usr/lib/libvulkan.so.1 ]
}
has_lavapipe() {
    ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1
}

if has_loader && has_lavapipe; then
    exit 0
fi
if ! command -v apt-get >/dev/null; then
    echo "install-vulkan.sh: no apt-get here: install a Vulkan loader and Mesa's lavapipe" \
        "(Debian: libvulkan1 mesa-vulkan-drivers) by hand" >&2
    exit 1
fi
sudo=()
if [ "$(id -u)" -ne 0 ]; then
    sudo=(sudo)
fi
echo "== installing the Vulkan loader and lavapipe (libvulkan1 mesa-vulkan-drivers) =="
export DEBIAN_FRONTEND=noninteractive
if ! "${sudo[@]}" apt-get install -y --no-install-recommends libvulkan1 mesa-vulkan-drivers; then
    "${sudo[@]}" apt-get update
    "${sudo[@]}" apt-get install -y --no-install-recommends libvulkan1 mesa-vulkan-drivers
fi
