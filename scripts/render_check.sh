#!/usr/bin/env bash
# `make render` (run by `make test`): the `render` feature built and `ilnn render` run headless (EGL on Mesa's
# software renderer) on the two-link demo arm and on dm_control's meshed Kinova Jaco, with checks of the PNG
# frames and the GIF (crates/ilnn-cli/tests/render.rs). Installs the distribution's EGL and Mesa packages
# first when they are missing (needs root, as on CI; otherwise says what to install).
set -euo pipefail
cd "$(dirname "$0")/.."
pkgs=(libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1)
missing=()
for p in "${pkgs[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
    if [ "$(id -u)" -ne 0 ] || ! command -v apt-get >/dev/null 2>&1; then
        echo "error: offscreen rendering needs ${missing[*]}; install them (Debian: sudo apt-get install ${missing[*]})" >&2
        exit 2
    fi
    echo "installing ${missing[*]} for offscreen rendering"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
export MUJOCO_GL=egl
${CARGO:-cargo} test --release -p ilnn-cli --features render --test render
