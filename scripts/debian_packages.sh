#!/usr/bin/env bash
# Sourced by the scripts that need Debian packages the fresh machine may lack (render_check.sh, dist.sh, python_check.sh):
# `ensure_debian_packages WHY PACKAGE...` installs those of PACKAGE... that are missing (as root with
# apt-get, as on CI), or else exits 2 saying what to install and why.
ensure_debian_packages() {
    local why=$1 p
    shift
    local missing=()
    for p in "$@"; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
    done
    [ ${#missing[@]} -eq 0 ] && return 0
    if [ "$(id -u)" -ne 0 ] || ! command -v apt-get >/dev/null 2>&1; then
        echo "error: $why needs ${missing[*]}; install them (Debian: sudo apt-get install ${missing[*]})" >&2
        exit 2
    fi
    echo "installing ${missing[*]} for $why"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}
