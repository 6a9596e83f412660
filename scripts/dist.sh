#!/usr/bin/env bash
# `make dist`: a relocatable tarball, target/dist/ilnn-<version>-linux-x86_64.tar.gz, holding bin/ilnn with the
# run path `$ORIGIN/../lib` only and lib/libmujoco.so.3.17.0 beside it, plus the models, examples and docs.
# bin/ilnn is the workspace's own release binary (built by `make test` already, so nothing is compiled again)
# with its run path set by Debian's patchelf (installed when missing): the checkout's MuJoCo folder dropped.
# Unpacked anywhere on a Linux x86_64 machine, `bin/ilnn` runs without LD_LIBRARY_PATH and without this
# checkout. `scripts/dist.sh --check` also unpacks it into a temporary folder and runs it from there.
set -euo pipefail
cd "$(dirname "$0")/.."
version=$(sed -n 's/^version = "\(.*\)"/\1/p' Cargo.toml | head -1)
name="ilnn-${version}-linux-x86_64"
lib=".deps/mujoco-3.17.0/lib/libmujoco.so.3.17.0"
[ -f "$lib" ] || { echo "error: $lib is missing; run \`make mujoco\` first" >&2; exit 2; }
. scripts/debian_packages.sh
ensure_debian_packages "the relocatable tarball's run path" patchelf
${CARGO:-cargo} build --release -p ilnn-cli --quiet
stage="target/dist/$name"
rm -rf "$stage" && mkdir -p "$stage/bin" "$stage/lib"
cp target/release/ilnn "$stage/bin/"
patchelf --set-rpath '$ORIGIN/../lib' "$stage/bin/ilnn"
cp "$lib" "$stage/lib/"
cp -r models examples docs README.md LICENSE-MIT LICENSE-APACHE "$stage/"
tar czf "target/dist/$name.tar.gz" -C target/dist "$name"
echo "wrote target/dist/$name.tar.gz"
if [ "${1:-}" = "--check" ]; then
    runpath=$(readelf -d "$stage/bin/ilnn" | sed -n 's/.*(RUNPATH).*\[\(.*\)\]/\1/p')
    [ "$runpath" = '$ORIGIN/../lib' ] || { echo "error: bin/ilnn has run path '$runpath', not \$ORIGIN/../lib" >&2; exit 1; }
    tmp=$(mktemp -d)
    trap 'rm -rf "$tmp"' EXIT
    tar xzf "target/dist/$name.tar.gz" -C "$tmp"
    (cd "$tmp/$name" && env -u MUJOCO_DYNAMIC_LINK_DIR -u LD_LIBRARY_PATH ./bin/ilnn run examples/two_link.toml \
        --trials 2 --out runs/demo -q >/dev/null)
    # The run folder holds only relative paths: moved with its experiment, it resumes from the new place.
    mv "$tmp/$name" "$tmp/moved"
    (cd "$tmp" && env -u MUJOCO_DYNAMIC_LINK_DIR -u LD_LIBRARY_PATH ./moved/bin/ilnn resume moved/runs/demo \
        --trials 3 -q >/dev/null)
    echo "dist check: ran from $tmp, moved and resumed (run path \$ORIGIN/../lib)"
fi
