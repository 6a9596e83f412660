#!/usr/bin/env bash
# `make python` (run by `make test` after the Rust tests): the `ilnn` wheel built with maturin into
# .deps/wheels-built/ with a manylinux tag (maturin's compliance check must pass), then installed and tested
# (`pytest python/tests`) on every CPython from 3.10 to 3.13 that the machine has, each in its own venv
# (.deps/venv for 3.11, which also holds maturin and mypy; .deps/venv-3.X for the others) with numpy, mujoco
# 3.17.0 and pytest, every wheel pinned by version and sha256 (python/requirements-dev.txt for 3.11,
# python/requirements-test-py3X.txt for the others) and cached in .deps/wheels/. The other versions' venvs
# are made while the extension compiles, and their tests run side by side with 3.11's (without the long
# tests marked `once`, which 3.11 runs).
#
# PY: the CPython 3.11 that builds (default python3). ILNN_PYTHONS: the versions to test (default all four);
# a version the machine lacks is reported and skipped, 3.11 never is.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-python3}
versions=${ILNN_PYTHONS:-3.10 3.11 3.12 3.13}
mkdir -p .deps/wheels .deps/wheels-built

# A venv made by interpreter $1 at $2 with the pinned wheels of $3; downloads only what the cache lacks (pip
# reuses a file already in the folder once its hash matches).
make_venv() {
    local interpreter=$1 venv=$2 pins=$3
    "$interpreter" -m pip download -q --no-deps --require-hashes -r "$pins" -d .deps/wheels
    [ -x "$venv/bin/python" ] || "$interpreter" -m venv "$venv"
    "$venv/bin/python" -m pip install -q --no-index --find-links .deps/wheels --no-deps --require-hashes -r "$pins"
}

make_venv "$PY" .deps/venv python/requirements-dev.txt

# CPython $1 (e.g. 3.10): on the PATH, or one that pyenv keeps but has not activated; empty if neither.
find_python() {
    local candidate
    for candidate in "$(command -v "python$1" || true)" \
        $(ls -d "$(pyenv root 2>/dev/null || echo /nonexistent)"/versions/"$1".*/bin/"python$1" 2>/dev/null); do
        if [ -n "$candidate" ] && "$candidate" -c pass 2>/dev/null; then echo "$candidate"; return; fi
    done
}

# The other CPythons' venvs are made (their wheels downloaded) while the extension compiles: one job, one
# version after the other (they share pure-Python wheels in .deps/wheels).
others=()
for v in $versions; do
    [ "$v" = 3.11 ] && continue
    interpreter=$(find_python "$v")
    if [ -z "$interpreter" ]; then
        echo "python_check.sh: no CPython $v on this machine; the wheel is not tested on it"
    else
        others+=("$v:$interpreter")
    fi
done
(
    for entry in ${others[@]+"${others[@]}"}; do
        v=${entry%%:*}
        make_venv "${entry#*:}" ".deps/venv-$v" "python/requirements-test-py${v/./}.txt"
    done
) > .deps/venvs.log 2>&1 &
venvs=$!
trap 'kill "$venvs" 2>/dev/null || true' EXIT

# The extension uses MuJoCo's C functions from the libmujoco.so.3.17.0 of the `mujoco` package, which
# `ilnn/__init__.py` loads (RTLD_GLOBAL) before the extension: one copy of the library in the process. It is
# linked against an empty linker script named libmujoco.so, so it records no dependency on a library outside
# the manylinux set (the functions stay undefined until that load), and maturin's compliance check can pass.
link_dir="$PWD/.deps/mujoco-python-link"
mkdir -p "$link_dir"
echo '/* empty: the MuJoCo functions come from the mujoco package at run time (see python_check.sh) */' \
    > "$link_dir/libmujoco.so"
rm -f .deps/wheels-built/ilnn-*.whl
(cd python && MUJOCO_DYNAMIC_LINK_DIR="$link_dir" "../.deps/venv/bin/maturin" build --release --quiet \
    --auditwheel check --interpreter "../.deps/venv/bin/python" -o ../.deps/wheels-built)
wheel=$(ls .deps/wheels-built/ilnn-*.whl)
case "$wheel" in
    *-cp310-abi3-manylinux_2_*_x86_64.whl) ;;
    *) echo "python_check.sh: $wheel has no manylinux tag" >&2; exit 1 ;;
esac

# Install the wheel into venv $1 and run the tests there with pytest arguments $2... (each run in a
# temporary folder of its own, .deps/pytest-tmp-<venv>: runs side by side must not clean up each other's).
test_in() {
    local venv=$1
    shift
    "$venv/bin/python" -m pip install -q --no-deps --force-reinstall "$wheel"
    echo "python_check.sh: CPython $("$venv/bin/python" -c 'import platform; print(platform.python_version())')"
    "$venv/bin/python" -m pytest -q python/tests --basetemp "$PWD/.deps/pytest-tmp-${venv##*/}" "$@"
}

if ! wait "$venvs"; then
    cat .deps/venvs.log >&2
    echo "python_check.sh: making the venvs of the other CPythons failed" >&2
    exit 1
fi

# The building CPython runs every test; the others at once, side by side, skipping the long tests of the Rust
# side that are the same on every CPython (marked `once`).
pids=()
for entry in ${others[@]+"${others[@]}"}; do
    v=${entry%%:*}
    test_in ".deps/venv-$v" -m "not once" > ".deps/pytest-$v.log" 2>&1 &
    pids+=("$v:$!")
done
status=0
case " $versions " in *" 3.11 "*) test_in .deps/venv || status=1 ;; esac
for entry in ${pids[@]+"${pids[@]}"}; do
    v=${entry%%:*}
    wait "${entry#*:}" || status=1
    cat ".deps/pytest-$v.log"
done
exit $status
