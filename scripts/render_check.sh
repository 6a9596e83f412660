#!/usr/bin/env bash
# `make render` (run by `make test`): the `render` feature built and `ilnn render` run headless (EGL on Mesa's
# software renderer) on the two-link demo arm and on dm_control's meshed Kinova Jaco, with checks of the PNG
# frames and the GIF (crates/ilnn-cli/tests/render.rs). Installs the distribution's EGL and Mesa packages
# first when they are missing (needs root, as on CI; otherwise says what to install).
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/debian_packages.sh
ensure_debian_packages "offscreen rendering" libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1
export MUJOCO_GL=egl
${CARGO:-cargo} test --release -p ilnn-cli --features render --test render
