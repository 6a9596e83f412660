"""`python -m ilnn run|validate|compare|inspect|resume|sweep|suite|plot ...`: the `ilnn` command over the
same library as the package (the extension's own copy of the command), with its exit codes: 0 success, 2 bad
input, 3 divergence, 130 / 143 stopped by SIGINT / SIGTERM after saving. `ilnn.examples.path(...)` gives the
shipped experiment files: `python -m ilnn run "$(python -c 'import ilnn.examples as e; print(e.path("two_link.toml"))')" --out out`.
"""

import importlib
import sys

#: The extension (its `_cli` is not part of the typed API).
_ilnn = importlib.import_module("ilnn._ilnn")


def main(argv: list[str]) -> int:
    """Run the command line `argv` (without the program's name); its exit code."""
    if argv[:1] in (["bench"], ["bench-child"], ["bench-sweep-child"]):
        print("error: `bench` starts copies of the `ilnn` binary; run it from the source tree "
              "(cargo run --release -p ilnn-cli -- bench)", file=sys.stderr)
        return 2
    return int(_ilnn._cli(["python -m ilnn", *argv]))


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
