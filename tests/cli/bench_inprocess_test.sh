#!/usr/bin/env bash
# mrlc_bench_inprocess --out DIR: bench_inprocess.json (what deploy/bench writes beside bench.json), with one
# trial and one repeat: valid JSON, its members in order, integers as integers, and figures that read back
# to the doubles computed (a realtime factor equals simulated_s / wall_s exactly, which a 6-digit text does not).
#
#   bash bench_inprocess_test.sh <path-to-mrlc_bench_inprocess> <project-source-dir>
set -euo pipefail

if [[ $# -ne 2 ]]; then
  echo "usage: bash $0 <path-to-mrlc_bench_inprocess> <project-source-dir>" >&2
  exit 2
fi
bench=$1
src=$2
tmp=$(mktemp -d "${TMPDIR:-/tmp}/mrlc_bench_test.XXXXXX")
trap 'rm -rf -- "$tmp"' EXIT

echo "check: --trials 1 --repeats 1 --out DIR writes DIR/bench_inprocess.json"
"$bench" --robot "$src/config/seiko_tt3000.yaml" --trials 1 --repeats 1 --out "$tmp/out" >"$tmp/bench.log" 2>&1 ||
  { cat "$tmp/bench.log" >&2; echo "FAIL: mrlc_bench_inprocess failed" >&2; exit 1; }
python3 - "$tmp/out/bench_inprocess.json" <<'PY' || { echo "FAIL: bench_inprocess.json is not what it should be" >&2; exit 1; }
import json, sys
figures = json.load(open(sys.argv[1]))
assert figures["engine"] == "analytic", figures
assert list(figures) == ["engine", "trials", "simulated_s", "compute_wall_s", "compute_realtime_factor", "with_files_wall_s",
                         "with_files_realtime_factor", "check_wall_s", "repeats"], list(figures)
assert figures["trials"] == 1 and type(figures["trials"]) is int, figures
assert figures["repeats"] == 1 and type(figures["repeats"]) is int, figures
assert all(type(figures[k]) is float and figures[k] > 0 for k in list(figures)[2:-1]), figures
# Exact: the same division of the same doubles (IEEE), if every figure was written so that it reads back.
assert figures["compute_realtime_factor"] == figures["simulated_s"] / figures["compute_wall_s"], figures
assert figures["with_files_realtime_factor"] == figures["simulated_s"] / figures["with_files_wall_s"], figures
PY
echo "  ok"

echo "check: a bench_inprocess.json that cannot be written: exit 1, naming it"
mkdir -p "$tmp/taken/bench_inprocess.json"
status=0
"$bench" --robot "$src/config/seiko_tt3000.yaml" --trials 1 --repeats 1 --out "$tmp/taken" >"$tmp/bad.log" 2>&1 || status=$?
[ "$status" -eq 1 ] || { cat "$tmp/bad.log" >&2; echo "FAIL: exit $status, not 1" >&2; exit 1; }
grep -q "cannot write .*taken/bench_inprocess.json" "$tmp/bad.log" || { cat "$tmp/bad.log" >&2; echo "FAIL: no message" >&2; exit 1; }
echo "  ok"
echo "PASS"
