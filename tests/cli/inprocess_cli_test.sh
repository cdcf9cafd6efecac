#!/usr/bin/env bash
# The command line of mrlc_inprocess: exit statuses, messages and the contents of a run directory.
#
#   bash inprocess_cli_test.sh <path-to-mrlc_inprocess> <project-source-dir>
#
# Exit statuses under test (components/inprocess/main.cc): 0 success (or convergence predicted, with
# --check), 1 failure at run time (or convergence not predicted, with --check), 2 bad command line or
# configuration (nothing was run). Every check prints what it checks; the first failure stops the test with
# a message and the program's output. All files live in a temporary directory removed on exit.
set -u
set -o pipefail

if [[ $# -ne 2 ]]; then
  echo "usage: bash $0 <path-to-mrlc_inprocess> <project-source-dir>" >&2
  exit 2
fi
bin=$1
src=$2
robot="$src/config/seiko_tt3000.yaml"
stiff="$src/config/scenarios/stiff-surface.yaml"
steps_per_trial=720  # task.steps of the default robot configuration

tmp=$(mktemp -d "${TMPDIR:-/tmp}/mrlc_cli_test.XXXXXX") || { echo "FAIL: cannot create a temporary directory" >&2; exit 1; }
trap 'rm -rf -- "$tmp"' EXIT
trap 'exit 130' INT TERM  # the EXIT trap still cleans up

last_output=""
runs=0

fail() {
  echo "FAIL: $*" >&2
  if [[ -n $last_output && -f $last_output ]]; then
    echo "--- output of the last command ($last_command):" >&2
    sed -e 's/^/  | /' "$last_output" | tail -n 60 >&2
  fi
  exit 1
}
check() { echo "check: $*"; }
ok() { echo "  ok: $*"; }

[[ -x $bin ]] || fail "the program $bin does not exist or is not executable"
[[ -f $robot ]] || fail "the robot configuration $robot does not exist"
[[ -f $stiff ]] || fail "the scenario $stiff does not exist"

# The program runs in a directory of its own, so a default run directory (runs/<timestamp>, relative to the
# current directory) would show up there.
work="$tmp/cwd"
mkdir "$work" || fail "cannot create $work"
cd "$work" || fail "cannot enter $work"

# run ARGS...: runs the program, output (stdout and stderr) into a file, exit status into $status.
run() {
  runs=$((runs + 1))
  last_output="$tmp/output.$runs"
  last_command="mrlc_inprocess $*"
  "$bin" "$@" >"$last_output" 2>&1
  status=$?
}
expect_status() {  # expected, what
  [[ $status -eq $1 ]] || fail "$2: expected exit status $1, got $status"
}
expect_output() {  # text, what
  grep -qF -- "$1" "$last_output" || fail "$2: the output does not contain \"$1\""
}
expect_no_default_run_directory() {  # what
  [[ ! -e $work/runs ]] || fail "$1: a default run directory was created: $(ls -A "$work/runs")"
}
line_count() { wc -l <"$1" | tr -d ' '; }
# The recorded files (run.lock names whoever took the directory last: a refused second run too).
checksums() { (cd "$1" && sha256sum -- $(ls | grep -vx run.lock)); }

# ---------------------------------------------------------------------------------------------------------
check "--help exits 0 and documents --config, --set, --trials, --out, --check"
run --help
expect_status 0 "--help"
for option in --config --set --trials --out --check; do expect_output "$option" "--help"; done
ok "--help"

check "an unknown option exits 2 and names the option"
run --robot "$robot" --no-such-option
expect_status 2 "unknown option"
expect_output "--no-such-option" "unknown option"
expect_no_default_run_directory "unknown option"
ok "unknown option"

# ---------------------------------------------------------------------------------------------------------
check "a configuration with an unknown key exits 2, names the file and the key, and runs nothing"
overlay="$tmp/typo-overlay.yaml"
printf 'plant: {viscous_frictoin: [1,2,3]}\n' >"$overlay"
run --robot "$robot" --config "$overlay" --trials 1
expect_status 2 "unknown key"
expect_output "typo-overlay.yaml" "unknown key"
expect_output "plant.viscous_frictoin" "unknown key"
expect_no_default_run_directory "unknown key"
run --robot "$robot" --config "$overlay" --trials 1 --out "$tmp/typo-run"
expect_status 2 "unknown key, with --out"
[[ ! -e $tmp/typo-run ]] || fail "unknown key: the run directory $tmp/typo-run was created"
ok "unknown key"

check "--set learning.forgetting_factor_psi=1.5 (out of [0, 1)) exits 2 and names the key"
run --robot "$robot" --set learning.forgetting_factor_psi=1.5 --trials 1
expect_status 2 "psi out of range"
expect_output "learning.forgetting_factor_psi" "psi out of range"
expect_no_default_run_directory "psi out of range"
ok "psi out of range"

check "a YAML syntax error exits 2 and names the file and the line"
syntax="$tmp/syntax-error.yaml"
# Line 4 holds a second ': ' in a plain scalar, which YAML forbids.
printf '# an overlay with a syntax error\nsurface:\n  stiffness: 1.0e6\n  exponent: 1.5: 2\n' >"$syntax"
run --robot "$robot" --config "$syntax" --trials 1
expect_status 2 "YAML syntax error"
expect_output "syntax-error.yaml:4:" "YAML syntax error"
expect_output "YAML syntax error" "YAML syntax error"
expect_no_default_run_directory "YAML syntax error"
ok "YAML syntax error"

# ---------------------------------------------------------------------------------------------------------
check "--check exits 0 for the default robot and predicts convergence"
run --robot "$robot" --check
expect_status 0 "--check, default"
expect_output "verdict: convergence predicted" "--check, default"
expect_no_default_run_directory "--check, default"
ok "--check, default"

check "--check exits 1 for the stiff-surface scenario with a verdict of non-convergence"
run --robot "$robot" --config "$stiff" --check
expect_status 1 "--check, stiff-surface"
expect_output "verdict:" "--check, stiff-surface"
verdict=$(grep -F "verdict:" "$last_output")
grep -qE "verdict: (transient growth|lifted map unstable|condition \(16\) violated|no decrease within)" <<<"$verdict" ||
  fail "--check, stiff-surface: the verdict does not report non-convergence: $verdict"
grep -qF "convergence predicted" <<<"$verdict" && fail "--check, stiff-surface: the verdict predicts convergence: $verdict"
echo "  ($verdict)"
expect_no_default_run_directory "--check, stiff-surface"
ok "--check, stiff-surface"

# ---------------------------------------------------------------------------------------------------------
check "a 3-trial run exits 0 and writes summary.csv, steps.csv, config.yaml and analysis.txt"
out="$tmp/run"
run --robot "$robot" --trials 3 --out "$out"
expect_status 0 "3-trial run"
for file in summary.csv steps.csv config.yaml analysis.txt; do
  [[ -s $out/$file ]] || fail "3-trial run: $out/$file is missing or empty"
done
summary_header="trial,w_inf_1,w_inf_2,w_inf_3,e_inf_1,e_inf_2,e_inf_3,f_max,contact_first_step,contact_last_step,p_bar,w_true_inf_1,w_true_inf_2,w_true_inf_3"
[[ $(head -n 1 "$out/summary.csv") == "$summary_header" ]] ||
  fail "3-trial run: summary.csv header is \"$(head -n 1 "$out/summary.csv")\", expected \"$summary_header\""
[[ $(line_count "$out/summary.csv") -eq 4 ]] ||
  fail "3-trial run: summary.csv has $(line_count "$out/summary.csv") lines, expected a header and 3 rows"
[[ $(tail -n +2 "$out/summary.csv" | cut -d, -f1 | tr '\n' ' ') == "0 1 2 " ]] ||
  fail "3-trial run: summary.csv trials are \"$(tail -n +2 "$out/summary.csv" | cut -d, -f1 | tr '\n' ' ')\", expected 0 1 2"
expected_steps_lines=$((1 + 3 * steps_per_trial))
[[ $(line_count "$out/steps.csv") -eq $expected_steps_lines ]] ||
  fail "3-trial run: steps.csv has $(line_count "$out/steps.csv") lines, expected $expected_steps_lines (a header and 3 x $steps_per_trial rows)"
[[ $(head -n 1 "$out/steps.csv" | cut -d, -f1-5) == "trial,step,theta_d_1,theta_d_2,theta_d_3" ]] ||
  fail "3-trial run: steps.csv header starts \"$(head -n 1 "$out/steps.csv" | cut -d, -f1-5)\""
bad_rows=$(awk -F, 'NR == 1 { n = NF } NF != n { bad++ } END { print bad + 0 }' "$out/steps.csv")
[[ $bad_rows -eq 0 ]] || fail "3-trial run: $bad_rows rows of steps.csv do not have as many fields as the header"
bad_rows=$(awk -F, 'NR == 1 { n = NF } NF != n { bad++ } END { print bad + 0 }' "$out/summary.csv")
[[ $bad_rows -eq 0 ]] || fail "3-trial run: $bad_rows rows of summary.csv do not have as many fields as the header"
grep -qE '^[[:space:]]+trials: 3([[:space:]]|$)' "$out/config.yaml" ||
  fail "3-trial run: config.yaml does not record experiment.trials = 3"
grep -qF "verdict:" "$out/analysis.txt" || fail "3-trial run: analysis.txt has no verdict"
expect_no_default_run_directory "3-trial run"
ok "3-trial run: summary.csv 1 + 3 lines, steps.csv 1 + 3 x $steps_per_trial lines, config.yaml, analysis.txt"

check "running again into the same --out fails and leaves the recorded run untouched"
before=$(checksums "$out")
run --robot "$robot" --trials 3 --out "$out"
[[ $status -ne 0 ]] || fail "second run into $out: exit status 0, expected a refusal"
expect_output "$out" "second run into the same directory"
after=$(checksums "$out")
[[ $before == "$after" ]] || fail "second run into $out changed the recorded files:
before:
$before
after:
$after"
ok "second run refused with status $status; summary.csv, steps.csv, config.yaml, analysis.txt unchanged"

check "--no-steps omits steps.csv"
out="$tmp/run-no-steps"
run --robot "$robot" --trials 1 --no-steps --out "$out"
expect_status 0 "--no-steps"
[[ ! -e $out/steps.csv ]] || fail "--no-steps: $out/steps.csv was written"
[[ $(line_count "$out/summary.csv") -eq 2 ]] ||
  fail "--no-steps: summary.csv has $(line_count "$out/summary.csv") lines, expected a header and 1 row"
for file in config.yaml analysis.txt; do [[ -s $out/$file ]] || fail "--no-steps: $out/$file is missing or empty"; done
ok "--no-steps"

check "a run directory another process holds (flock on its run.lock) is refused, exit 2, nothing written"
out="$tmp/run-held"
mkdir "$out"
(exec 9>"$out/run.lock" && flock -x 9 && exec sleep 30) &  # the sleep holds the lock: one pid to end
holder=$!
for _ in $(seq 100); do [[ $(readlink "/proc/$holder/exe" 2>/dev/null) == */sleep ]] && break; sleep 0.05; done
run --robot "$robot" --trials 1 --out "$out"
kill "$holder" 2>/dev/null
wait "$holder" 2>/dev/null
expect_status 2 "a held run directory"
expect_output "run directory $out is in use by another process" "a held run directory"
[[ $(ls "$out") == run.lock ]] || fail "a held run directory: files were written: $(ls "$out")"
run --robot "$robot" --trials 1 --out "$out"
expect_status 0 "the same directory once its holder is gone"
ok "a held run directory refused; taken once its holder is gone"

echo "PASS: all command-line checks of mrlc_inprocess"
