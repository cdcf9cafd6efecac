#!/usr/bin/env bash
# deploy/report on a small run: every expected PNG exists and is a valid PNG of sensible size, every
# number of index.md's per-trial table is the string of summary.csv, and missing inputs exit 2 naming
# the file.
#
#   bash report_test.sh <path-to-mrlc_inprocess> <project-source-dir>
#
# Runs deploy/lib/report/report.py with the Debian interpreter (/usr/bin/python3, where deploy/test's
# packages put python3-matplotlib); installs nothing. All files live in a temporary directory removed
# on exit.
set -u
set -o pipefail

source "$(dirname "${BASH_SOURCE[0]}")/frame.sh"
report_test_frame report_test "$@"
report="$src/deploy/lib/report/report.py"

run="$tmp/run"
"$bin" --robot "$src/config/seiko_tt3000.yaml" --config "$src/config/scenarios/ideal.yaml" --trials 4 \
  --out "$run" --quiet >"$tmp/run.log" 2>&1 || { cat "$tmp/run.log" >&2; fail "mrlc_inprocess failed"; }
pass "a 4-trial run of the ideal scenario"

"$py" "$report" "$run" >"$tmp/report.log" 2>&1 || { cat "$tmp/report.log" >&2; fail "report.py $run failed"; }
pass "report.py RUN_DIR exits 0"

# PNG files: signature, size, IHDR dimensions; index.md: the images are linked, relatively, and exist;
# the per-trial table is summary.csv, string for string.
check() {
  PNG_CHECK_DIR="$here" "$py" - "$@" <<'PY'
import csv, os, re, sys

sys.path.insert(0, os.environ["PNG_CHECK_DIR"])
from png_check import png_errors

out_dir, run_dir, expected = sys.argv[1], sys.argv[2], sys.argv[3].split(",")
errors = []
for name in expected:
    found, description = png_errors(os.path.join(out_dir, name), name)
    errors += found
    if description:
        print(f"  {description}")

index = open(os.path.join(out_dir, "index.md")).read()
links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", index)
if sorted(links) != sorted(expected):
    errors.append(f"index.md links {links}, expected {expected}")
for link in links:
    if os.path.isabs(link) or not os.path.isfile(os.path.join(out_dir, link)):
        errors.append(f"index.md: link {link} is not a relative link to an existing file")

with open(os.path.join(run_dir, "summary.csv"), newline="") as f:
    csv_rows = [row for row in csv.reader(f) if row]
lines = index.split("\n")
try:
    start = next(i for i, l in enumerate(lines) if l.startswith("## Per-trial"))
except StopIteration:
    errors.append("index.md: no per-trial table section")
    start = len(lines)
table = []
for line in lines[start + 1:]:
    if line.startswith("## "):
        break
    if line.startswith("|"):
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if all(re.fullmatch(r"-+", c) for c in cells):
            continue
        table.append(cells)
if table != csv_rows:
    if len(table) != len(csv_rows):
        errors.append(f"index.md table: {len(table)} rows (header included), summary.csv {len(csv_rows)}")
    for r, (a, b) in enumerate(zip(table, csv_rows)):
        if a != b:
            errors.append(f"index.md table row {r}: {a} != summary.csv {b}")
            break
else:
    numbers = sum(len(r) for r in table[1:])
    print(f"  index.md table: {len(table) - 1} trials, {numbers} values, each the string of summary.csv")
if errors:
    print("\n".join(errors), file=sys.stderr)
    sys.exit(1)
PY
}
all_png="impedance_error.png,tracking_error.png,contact_force.png,convergence.png"
check "$run/report" "$run" "$all_png" || fail "report of $run"
pass "four valid PNGs, index.md links them, its table equals summary.csv"
# The configuration table: config.yaml's values as written there (scalars, flow sequences, nested keys).
for row in '| `task.sample_rate_Hz` | f_s [Hz] | `244.0` |' '| `servo.kp` | K_p | `[240.0, 30.0, 7.0]` |' \
  '| `surface.stiffness` | surface stiffness k | `1.0e4` |' '| `surface.enabled` | surface | `true` |' \
  '| `timing.mode` | timing | `lockstep` |' '| `experiment.trials` | trials | `4` |' \
  '| Delta | control period = control_period_samples / sample_rate_Hz | 0.0204918 s |'; do
  grep -qxF -- "$row" "$run/report/index.md" || fail "index.md lacks the configuration row: $row"
done
PYTHONPATH="$src/deploy/lib/report" "$py" - "$run/config.yaml" <<'PY' || fail "parse_config of config.yaml"
import sys
from report import parse_config
c = parse_config(sys.argv[1])
assert c["learning.model_based.update"] == "norm_optimal", c.get("learning.model_based.update")
assert c["force_noise"] == "[]", c["force_noise"]
assert c["plant.effort_limit"] == "[400.0, 80.0, 40.0]", c["plant.effort_limit"]
PY
pass "index.md's configuration table holds config.yaml's values as written"
grep -q '^```$' "$run/report/index.md" && grep -qF "$(head -1 "$run/analysis.txt")" "$run/report/index.md" ||
  fail "index.md does not hold analysis.txt in a code block"
pass "index.md holds analysis.txt"

"$py" "$report" "$run" --trials 0,3 --out "$tmp/chosen" >"$tmp/report.log" 2>&1 ||
  { cat "$tmp/report.log" >&2; fail "report.py --trials 0,3 --out failed"; }
check "$tmp/chosen" "$run" "$all_png" || fail "report with --trials 0,3 --out"
grep -q "trials 0, 3\$" "$tmp/chosen/index.md" || fail "index.md does not name the chosen trials 0, 3"
pass "--trials 0,3 --out DIR"

# Without steps.csv: only the convergence figure, and a note.
nosteps="$tmp/nosteps"
"$bin" --robot "$src/config/seiko_tt3000.yaml" --config "$src/config/scenarios/ideal.yaml" --trials 4 \
  --out "$nosteps" --quiet --no-steps >"$tmp/run.log" 2>&1 || { cat "$tmp/run.log" >&2; fail "mrlc_inprocess --no-steps failed"; }
"$py" "$report" "$nosteps" >"$tmp/report.log" 2>&1 || { cat "$tmp/report.log" >&2; fail "report.py on a --no-steps run failed"; }
check "$nosteps/report" "$nosteps" "convergence.png" || fail "report of a --no-steps run"
pass "a run without steps.csv: convergence.png only"

# Missing inputs: exit 2, naming the file.
expect_2() {
  local what=$1 name=$2; shift 2
  "$py" "$report" "$@" >"$tmp/out.log" 2>&1
  local status=$?
  [[ $status -eq 2 ]] || { cat "$tmp/out.log" >&2; fail "$what: exit status $status, expected 2"; }
  grep -qF "$name" "$tmp/out.log" || { cat "$tmp/out.log" >&2; fail "$what: the message does not name $name"; }
  pass "$what: exit 2 naming $name"
}
expect_2 "missing run directory" "$tmp/absent" "$tmp/absent"
mkdir -p "$tmp/empty"
expect_2 "missing summary.csv" "$tmp/empty/summary.csv" "$tmp/empty"
expect_2 "a trial not in the run" "trial 7" "$run" --trials 7
mkdir -p "$tmp/badconfig"
cp "$run/summary.csv" "$tmp/badconfig/"
printf 'task: {sample_rate_Hz: 244.0\n' >"$tmp/badconfig/config.yaml"
expect_2 "a config.yaml that is no YAML" "$tmp/badconfig/config.yaml: not YAML" "$tmp/badconfig"
echo "PASS"
