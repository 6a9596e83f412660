#!/usr/bin/env bash
# `make python` (run by `make test` after the Rust tests): the `ilnn` wheel built with maturin into
# .deps/wheels-built/ with a manylinux tag and its own copy of MuJoCo (maturin's repair step), then installed
# and tested (`pytest python/tests`) on every CPython from 3.10 to 3.13 that the machine has, each in its own
# venv (.deps/venv for 3.11, which also holds maturin and mypy; .deps/venv-3.X for the others) with numpy,
# mujoco 3.17.0 and pytest, and beside mujoco 4.2.0 on 3.11 (.deps/venv-mujoco4), every wheel pinned by
# version and sha256 (python/requirements-dev.txt for 3.11, python/requirements-test-py3X.txt for the
# others, python/requirements-test-mujoco4.txt) and cached in .deps/wheels/. The other venvs are made while
# the extension compiles, and their tests run side by side with 3.11's (without the long tests marked
# `once`, which 3.11 runs).
#
# PY: the CPython 3.11 that builds (default python3). ILNN_PYTHONS: the versions to test (default all four);
# a version the machine lacks is reported and skipped, 3.11 never is.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/debian_packages.sh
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
    make_venv "$PY" .deps/venv-mujoco4 python/requirements-test-mujoco4.txt
) > .deps/venvs.log 2>&1 &
venvs=$!
trap 'kill "$venvs" 2>/dev/null || true' EXIT

# The extension is linked against the provisioned libmujoco.so.3.17.0 (`make mujoco`), and maturin's repair
# step (`--auditwheel repair`, patchelf) copies that library into the wheel under a name of its own
# (`ilnn.libs/libmujoco-<hash>.so.3.17.0`, its soname changed to match) and points the extension's run path
# at it: the wheel needs no `mujoco` package, and the user's `mujoco` (any version) loads its own library
# beside it without a clash. maturin finds the library through LD_LIBRARY_PATH.
ensure_debian_packages "the wheel's repair step" patchelf
mujoco_lib="$PWD/.deps/mujoco-3.17.0/lib"
rm -f .deps/wheels-built/ilnn-*.whl
# The repair step patches the built extension in place, and cargo's copy of it (a hard link) with it: removed
# first, cargo links it again (the link step only), so a second build repairs an unpatched extension.
rm -f target/maturin/lib_ilnn.so target/release/deps/lib_ilnn.so
(cd python && MUJOCO_DYNAMIC_LINK_DIR="$mujoco_lib" LD_LIBRARY_PATH="$mujoco_lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" \
    "../.deps/venv/bin/maturin" build --release --quiet --auditwheel repair \
    --interpreter "../.deps/venv/bin/python" -o ../.deps/wheels-built)
wheel=$(ls .deps/wheels-built/ilnn-*.whl)
case "$wheel" in
    *-cp310-abi3-manylinux_2_*_x86_64.whl) ;;
    *) echo "python_check.sh: $wheel has no manylinux tag" >&2; exit 1 ;;
esac

# Install the wheel into venv $1 and run pytest there with arguments $2... (each run in a
# temporary folder of its own, .deps/pytest-tmp-<venv>: runs side by side must not clean up each other's).
test_in() {
    local venv=$1
    shift
    "$venv/bin/python" -m pip install -q --no-deps --force-reinstall "$wheel"
    echo "python_check.sh: CPython $("$venv/bin/python" -c 'import platform; print(platform.python_version())')"
    "$venv/bin/python" -m pytest -q --basetemp "$PWD/.deps/pytest-tmp-${venv##*/}" "$@"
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
    test_in ".deps/venv-$v" -m "not once" python/tests > ".deps/pytest-$v.log" 2>&1 &
    pids+=("$v:$!")
done
# Today's MuJoCo beside the wheel (CPython 3.11, mujoco 4.2.0, pandas): the tests that use the `mujoco`
# package and the one that uses pandas, and pip's resolver, which must accept the wheel with `mujoco>=4`
# (from the cache only).
(
    .deps/venv-mujoco4/bin/python -m pip install -q --no-index --find-links .deps/wheels --find-links .deps/wheels-built \
        --dry-run ilnn "mujoco>=4"
    test_in .deps/venv-mujoco4 -m "not once" python/tests/test_mujoco_loop.py python/tests/test_motors.py \
        python/tests/test_import_order.py python/tests/test_wheel.py \
        "python/tests/test_experiment.py::test_the_trials_are_a_structured_array_and_a_dataframe_where_pandas_is"
) > .deps/pytest-mujoco4.log 2>&1 &
pids+=("mujoco4:$!")
status=0
case " $versions " in *" 3.11 "*) test_in .deps/venv python/tests || status=1 ;; esac
for entry in ${pids[@]+"${pids[@]}"}; do
    v=${entry%%:*}
    wait "${entry#*:}" || status=1
    cat ".deps/pytest-$v.log"
done
exit $status
