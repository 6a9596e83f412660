#!/usr/bin/env bash
# ilnn-experiment without its `mujoco` feature: no MuJoCo crate in its dependency tree, and its tests (the
# analytic backend, a plant of the user's own, checkpoints, the registry) pass (docs/library.md).
set -euo pipefail
cd "$(dirname "$0")/.."
CARGO=${CARGO:-cargo}
if $CARGO tree -p ilnn-experiment --no-default-features -e normal | grep -q "mujoco-rs"; then
    echo "error: ilnn-experiment --no-default-features still depends on mujoco-rs" >&2
    exit 1
fi
$CARGO test -p ilnn-experiment --no-default-features --release
# In the dev profile, as .ci/run's clippy, so that the dependencies are checked once.
$CARGO clippy -p ilnn-experiment --no-default-features --all-targets -- -D warnings
echo "ilnn-experiment builds and passes its tests without MuJoCo"
