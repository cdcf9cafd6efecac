#!/usr/bin/env bash
# deploy/study on a small set: every figure is a valid PNG, each baseline gets its own report, and the
# numbers of index.md's rho and baseline tables are those of the runs' own files (summary.csv,
# analysis.txt); a bad --only exits 2.
#
#   bash study_test.sh <path-to-mrlc_inprocess> <project-source-dir>
#
# Runs deploy/lib/report/study.py with the Debian interpreter (/usr/bin/python3, with python3-matplotlib
# from deploy/test's packages). All files live in a temporary directory removed on exit.
set -u
set -o pipefail

source "$(dirname "${BASH_SOURCE[0]}")/frame.sh"
report_test_frame study_test "$@"
study="$src/deploy/lib/report/study.py"

out="$tmp/study"
"$py" "$study" --bin "$bin" --src "$src" --out "$out" --only eps_d,rho,baselines --scales 0,1 --rho 0.5,2.25 \
  --seeds 1 --trials 4 --last 2 >"$tmp/study.log" 2>&1 || { cat "$tmp/study.log" >&2; fail "study.py failed"; }
pass "study.py --only eps_d,rho,baselines (4 trials)"

"$py" "$here/png_check.py" "$out/eps_d.png" "$out/rho.png" "$out/baselines.png" \
  "$out"/baseline_{mrlc,trajectory-ilc,pd-only}/{impedance_error,tracking_error,contact_force,convergence}.png ||
  fail "figures"
pass "study figures and one report per baseline, all valid PNGs"

"$py" - "$out" <<'PY' || fail "index.md against the runs' files"
import csv, os, re, sys
out = sys.argv[1]
index = open(os.path.join(out, "index.md")).read()
errors = []

def rows_of(run):
    with open(os.path.join(out, "runs", run, "summary.csv"), newline="") as f:
        return list(csv.DictReader(f))

def table_after(heading):
    lines = index.split("\n")
    start = next(i for i, l in enumerate(lines) if l.startswith(heading))
    table = []
    for line in lines[start + 1:]:
        if line.startswith("## "):
            break
        if line.startswith("|") and not re.fullmatch(r"\|(-+\|)+", line.strip()):
            table.append([c.strip() for c in line.strip().strip("|").split("|")])
    return table[1:]  # without the header

# rho: p_bar is analysis.txt's, the run's ratio is summary.csv's, and the verdicts are the expected ones.
rho_rows = {r[0]: r for r in table_after("## Learning gain rho")}
for rho, ok16, converges in (("0.5", "holds", "yes"), ("2.25", "violated", "no")):
    row = rho_rows.get(rho)
    if row is None:
        errors.append(f"rho table: no row for rho = {rho}")
        continue
    analysis = open(os.path.join(out, "runs", f"rho_{rho}", "analysis.txt")).read()
    p_bar = float(re.search(r"p_bar, left side[^:]*:\s*(\S+)", analysis).group(1))
    if row[1] != f"{p_bar:.3g}":
        errors.append(f"rho {rho}: p_bar {row[1]} != analysis.txt {p_bar:.3g}")
    summary = rows_of(f"rho_{rho}")
    ratio = max(float(summary[-1][f"w_inf_{i}"]) / float(summary[0][f"w_inf_{i}"]) for i in (1, 2, 3))
    if row[6] != f"x{ratio:.3g}":
        errors.append(f"rho {rho}: last/first {row[6]} != summary.csv x{ratio:.3g}")
    if row[2] != ok16 or row[7] != converges:
        errors.append(f"rho {rho}: (16) {row[2]}, converges {row[7]}; expected {ok16}, {converges}")

# baselines: every "first -> last" cell is summary.csv's first and last trial.
keys = ["w_inf_1", "w_inf_2", "w_inf_3", "e_inf_1", "e_inf_2", "e_inf_3", "f_max"]
names = {"MRLC": "mrlc", "trajectory ILC": "trajectory-ilc", "no learning": "pd-only"}
table = table_after("## Baselines")
if len(table) != 6:
    errors.append(f"baseline table: {len(table)} rows, expected 6")
for row in table:
    name = next(v for k, v in names.items() if row[1].startswith(k))
    summary = rows_of(f"baseline_{name}_{row[0]}")
    for key, cell in zip(keys, row[2:]):
        expected = f"{float(summary[0][key]):.3g} -> {float(summary[-1][key]):.3g}"
        if cell != expected:
            errors.append(f"baseline {row[0]} {name} {key}: '{cell}' != summary.csv '{expected}'")
pd = rows_of("baseline_pd-only_default")
if pd[0]["w_inf_1"] != pd[-1]["w_inf_1"]:
    errors.append("pd-only: the last trial differs from trial 0")
if errors:
    print("\n".join(errors), file=sys.stderr)
    sys.exit(1)
print(f"  rho table: {len(rho_rows)} rows; baseline table: {len(table)} rows, each equal to the runs' files")
PY
pass "index.md numbers equal the runs' summary.csv and analysis.txt"

"$py" "$study" --bin "$bin" --src "$src" --out "$tmp/bad" --only nonsense >"$tmp/bad.log" 2>&1
status=$?
[[ $status -eq 2 ]] && grep -q "nonsense" "$tmp/bad.log" || { cat "$tmp/bad.log" >&2; fail "--only nonsense: exit $status"; }
pass "--only nonsense: exit 2 naming it"
echo "PASS"
