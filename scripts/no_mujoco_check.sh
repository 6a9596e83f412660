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
# In a target folder of its own: without the feature its dependencies are built with other features than the
# workspace's, so they share no artifact with it, and `make test` runs this beside the `render` build.
export CARGO_TARGET_DIR=${NO_MUJOCO_TARGET_DIR:-target/no-mujoco}
$CARGO test -p ilnn-experiment --no-default-features --release
$CARGO clippy -p ilnn-experiment --no-default-features --all-targets --release -- -D warnings
echo "ilnn-experiment builds and passes its tests without MuJoCo"
