#!/usr/bin/env bash
# Re-run the tuning grids of docs/baselines.md: final max error (trial 59) of the adaptive RBF network and of
# the PD-type ILC on examples/two_link.toml for each setting. Needs `make mujoco`; takes about a minute.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build -q --release -p ilnn-cli
B=target/release/ilnn
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
final() { python3 -c "import json,sys; print('%.2e' % json.load(open(sys.argv[1]))['final_max_abs_error'])" "$1"; }
echo "| rbf gamma | kv | lambda | final max error (rad) |"; echo "|---|---|---|---|"
for g in 15 1000 5000 20000 50000 70000 100000 150000; do for kv in 20 300 500 650 800 1000; do for lam in 5 20; do
  $B compare examples/two_link.toml --controllers rbf --out "$tmp/r" --force -q \
     --set baselines.rbf.gamma=$g --set "baselines.rbf.kv=[$kv]" --set "baselines.rbf.lambda=[$lam]" >/dev/null 2>&1 || true
  echo "| $g | $kv | $lam | $(final "$tmp/r/rbf/summary.json") |"
done; done; done
echo; echo "| pd-ilc learn_p | learn_d | q_cutoff (Hz) | final max error (rad) |"; echo "|---|---|---|---|"
for lp in 20 50 100 400; do for ld in 10 40 100; do for q in none 20; do
  qs=(); [ "$q" != none ] && qs=(--set "baselines.pd_ilc.q_cutoff=$q")
  $B compare examples/two_link.toml --controllers pd-ilc --out "$tmp/p" --force -q \
     --set "baselines.pd_ilc.learn_p=[$lp]" --set "baselines.pd_ilc.learn_d=[$ld]" "${qs[@]}" >/dev/null 2>&1 || true
  echo "| $lp | $ld | $q | $(final "$tmp/p/pd-ilc/summary.json") |"
done; done; done
