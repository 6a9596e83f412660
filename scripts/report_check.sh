#!/usr/bin/env bash
# `make report-check` (run by `make test`): the report.html pages that `ilnn run`, `compare`, `suite` and
# `compare --tune` write,
# opened in a real headless browser (Debian's chromium-headless-shell, installed when missing): each page
# loads with no console message (no script error), every plot is drawn (an inline SVG with drawn lines in
# each figure of the page as the browser built it), and a screenshot is not blank. --self-test first shows
# that a page with a script error, a page with an empty plot and a blank page are each refused.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/debian_packages.sh
built=${ILNN:-target/release/ilnn}
[ -x "$built" ] || { echo "error: $built is missing; build it first (cargo build --release -p ilnn-cli)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# A copy, taken first: `make test` builds the `render` feature beside this check, which links the binary again.
ILNN="$work/ilnn"
cp "$built" "$ILNN"
ensure_debian_packages "the report check's headless browser" chromium-headless-shell

# Open page $1 in the browser: its DOM after load in $1.dom, its console in $1.console, a screenshot $1.png.
browse() {
    chromium-headless-shell --no-sandbox --headless --disable-gpu --hide-scrollbars --window-size=1200,2400 \
        --enable-logging=stderr --v=0 --screenshot="$1.png" "file://$1" 2> "$1.log" > /dev/null
    grep ':CONSOLE' "$1.log" > "$1.console" || true
    chromium-headless-shell --no-sandbox --headless --disable-gpu --dump-dom "file://$1" 2> /dev/null > "$1.dom"
}

# Check page $1 (expecting at least $2 plots); prints why it fails, status 1.
check() {
    browse "$1"
    python3 - "$1" "$2" <<'PY'
import re, struct, sys, zlib
page, least = sys.argv[1], int(sys.argv[2])
console = open(page + ".console").read().strip()
if console:
    sys.exit(f"{page}: the page logged to the console: {console.splitlines()[0]}")
dom = open(page + ".dom").read()
figures = re.findall(r'<figure class="plot"(.*?)</figure>', dom, re.S)
if len(figures) < least:
    sys.exit(f"{page}: {len(figures)} plots in the page, expected at least {least}")
for f in figures:
    if "<svg" not in f or not re.search(r"<(path|polyline|line)\b[^>]*\b(d|points|x2)=", f):
        sys.exit(f"{page}: a plot with nothing drawn: {f[:120]}")
png = open(page + ".png", "rb").read()
assert png[:8] == b"\x89PNG\r\n\x1a\n", "the screenshot is not a PNG"
at, data = 8, b""
while at < len(png):
    n, kind = struct.unpack(">I4s", png[at:at + 8])
    if kind == b"IDAT":
        data += png[at + 8:at + 8 + n]
    at += 12 + n
if len(set(zlib.decompress(data))) < 20:
    sys.exit(f"{page}: the screenshot is blank")
print(f"{page}: {len(figures)} plots drawn, no console message, screenshot not blank")
PY
}

if [ "${1:-}" = --self-test ] || [ "${1:-}" = "" ]; then
    printf '<html><body><figure class="plot"><svg><path d="M0 0L9 9"/></svg></figure><script>nope();</script></body></html>' > "$work/error.html"
    printf '<html><body><figure class="plot"><svg></svg></figure></body></html>' > "$work/empty.html"
    printf '<html><body style="background:#fff"><figure class="plot"><svg width="1" height="1"><line x1="0" x2="0" y1="0" y2="0"/></svg></figure></body></html>' > "$work/blank.html"
    for planted in error empty blank; do
        if check "$work/$planted.html" 1 > /dev/null 2>&1; then
            echo "report_check.sh: the planted $planted page was not refused" >&2
            exit 1
        fi
    done
    echo "self-test: a page with a script error, an empty plot and a blank page are each refused"
fi

"$ILNN" run examples/two_link.toml --out "$work/run" --set trials=5 --quiet > /dev/null
"$ILNN" compare examples/two_link.toml --controllers ilnn,pd --trials 3 --out "$work/compare" > /dev/null
printf 'trials = 3\nexperiments = ["%s"]\ncontrollers = ["ilnn", "pd"]\n' "$PWD/examples/two_link.toml" > "$work/suite.toml"
"$ILNN" suite "$work/suite.toml" --out "$work/suite" > /dev/null
"$ILNN" compare examples/two_link.toml --controllers pd --trials 2 --tune --out "$work/tuned" > /dev/null
check "$work/run/report.html" 4
check "$work/compare/report.html" 9
check "$work/suite/report.html" 1
check "$work/tuned/report.html" 1
grep -q "Every point of every tuning grid" "$work/tuned/report.html.dom" || {
    echo "report_check.sh: the tuned comparison's page does not show its grid (tune.csv)" >&2
    exit 1
}
echo "report_check.sh: every report loads in a headless browser with every plot drawn"
