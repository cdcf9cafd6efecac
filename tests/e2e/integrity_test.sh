#!/usr/bin/env bash
# No bad value gets in: samples with NaN from a participant that passes the peer check (it announces this
# launch's run token, read from launch.yaml: a forged identity, which only DDS Security stops) are rejected
# by every role's value checks (components/core/include/mrlc/sample_checks.h), and the run is the one it
# would have been.
#
#   integrity_test.sh BIN_DIR SOURCE_DIR CASE DOMAIN
#
# CASE: nan   during a 40-trial run, four forgers with the run's token, each as a role, write NaN on
#             servo_command (as the servo), joint_state and plant_trace (as the plant), feedforward (as the
#             learner) and force_trace (as the force sensor), every 10 ms: the run exits 0, steps.csv and
#             summary.csv equal the in-process run and hold no nan or inf, and the plant, the servo, the
#             learner and the logger logged the non-finite samples they rejected.
#       conflict  a forger with the run's token, as the force sensor, writes an in-range force_trace chunk of
#             1 mN forces for trial 25 every 5 ms: the learner and the logger each receive two different chunks for
#             the same steps, an integrity error: the run stops with exit 1 naming force_trace, the trials
#             before are recorded whole, and nothing of trial 25 is.
#       plant     a forger with the run's token, as the plant, writes an in-range plant_trace chunk for trial 25,
#             step 0, every 5 ms: the force sensor sees a trial begin while another is under way (whichever
#             came first), an integrity error: the run stops with exit 1 naming plant_trace, the trials
#             recorded are whole and the in-process run's. (Before, the sensor took the chunk as the start of
#             a trial and the run stalled to the learner's silence limit.) Only DDS Security stops a forged
#             identity; without it a forger can stop a run, never enter it.
# Everything it starts is stopped by pid, and its scratch directory removed, on exit, pass or fail.
set -euo pipefail

bin=$1 src=$2 case=$3 domain=$4
source "$(dirname "${BASH_SOURCE[0]}")/frame.sh"

case "$case" in nan) trials=40 ;; conflict | plant) trials=30 ;; *) echo "integrity_test.sh: unknown case '$case'" >&2; exit 2 ;; esac
robot="$src/config/seiko_tt3000.yaml"
"$bin/mrlc_inprocess" --robot "$robot" --trials "$trials" --out "$tmp/reference" >"$tmp/inprocess.log" 2>&1 ||
  fail "the in-process reference run failed"

# The forgers read nothing (--no-read): as extra reliable readers that fall behind, they once made Fast DDS
# 2.9.1 spin in StatefulWriter::add_gaps_for_holes_in_history_ while the plant deleted its writers (gdb),
# a teardown that never ended. --stop-timeout-s 10: teardowns under the flood are slow on 2 cores.
"$bin/mrlc_launch" --deployment "$src/deploy/local.yaml" --config "$robot" --domain "$domain" --trials "$trials" \
  --stop-timeout-s 10 --out "$tmp/run" >"$tmp/launch.log" 2>&1 &
launcher=$!
pids+=("$launcher")
# The forgers start as soon as the run's token is known, so that they are on the domain for the whole run.
token=$(run_token_of "$tmp/run" "$launcher") || exit 1
forge() {  # forge NAME ROLE [intruder options...] TOPIC...
  local name=$1 role=$2 args=() a; shift 2
  for a in "$@"; do case "$a" in --*) args+=("$a") ;; *) args+=(--forge "$a") ;; esac; done
  "$bin/mrlc_intruder" --domain "$domain" --announce "$role" --token "$token" --no-read "${args[@]}" --duration 200 \
    >"$tmp/$name.out" 2>"$tmp/$name.log" &
  pids+=("$!")
}
# Waits (at most 200 s) for the run to end; status: mrlc_launch's exit status.
wait_for_run() {
  status=0
  timeout 200 tail --pid="$launcher" -f /dev/null || fail "the run did not end within 200 s"
  wait "$launcher" || status=$?
}
# check_first_trials K: the run's steps.csv is the in-process run's trials 0 .. K-1, nothing more.
check_first_trials() {
  cmp <(head -$((1 + $1 * 720)) "$tmp/reference/steps.csv") "$tmp/run/steps.csv" ||
    fail "steps.csv is not the in-process run's first $1 trials"
}
if [ "$case" = conflict ]; then
  check "a forger with the run's token writes a force_trace chunk of 1 mN forces for trial 25 every 5 ms"
  forge as_sensor force_sensor --value=1e-3 --trial=25 --period-ms=5 force_trace
  wait_for_run
  check "the run stopped with exit 1 and an integrity error naming force_trace; trials 0-24 whole, no trial 25"
  [ "$status" -eq 1 ] || fail "mrlc_launch exited $status"
  grep -q "integrity error: force_trace: trial 25" "$tmp/launch.log" || fail "no integrity error naming force_trace trial 25"
  [ "$(($(wc -l <"$tmp/run/summary.csv") - 1))" -eq 25 ] || fail "summary.csv does not hold trials 0-24"
  grep -q '^status: "failed: integrity error: force_trace: trial 25' "$tmp/run/metadata.yaml" ||
    fail "metadata.yaml: the logger's status is not its integrity error"
  check_first_trials 25
  echo "PASS [$case]"
  exit 0
fi
if [ "$case" = plant ]; then
  check "a forger with the run's token writes a plant_trace chunk for trial 25, step 0, every 5 ms"
  forge as_plant plant --value=1e-3 --trial=25 --period-ms=5 plant_trace
  wait_for_run
  check "the run stopped with exit 1 and the force sensor's integrity error naming plant_trace; the trials recorded whole"
  [ "$status" -eq 1 ] || fail "mrlc_launch exited $status"
  grep -q "integrity error: plant_trace: trial .* begins while trial .* is at step" "$tmp/launch.log" ||
    fail "no integrity error naming plant_trace"
  grep -q "silence" "$tmp/launch.log" && fail "the run stopped on a silence limit"
  recorded=$(($(wc -l <"$tmp/run/summary.csv") - 1))
  check_first_trials "$recorded"
  echo "  $recorded trials recorded before the stop: $(grep -o "integrity error: plant_trace: [^(]*" "$tmp/launch.log" | head -1)"
  echo "PASS [$case]"
  exit 0
fi
check "four forgers with the run's token write NaN all through the run"
forge as_servo servo --nan --period-ms=10 servo_command
forge as_plant plant --nan --period-ms=10 joint_state plant_trace
forge as_learner learner --nan --period-ms=10 feedforward
forge as_sensor force_sensor --nan --period-ms=10 force_trace
wait_for_run
check "the run completed, equal to the in-process run, no nan or inf in its files"
[ "$status" -eq 0 ] || fail "mrlc_launch exited $status"
cmp "$tmp/reference/steps.csv" "$tmp/run/steps.csv" || fail "steps.csv differs from the in-process run"
cols=$(head -1 "$tmp/reference/summary.csv" | awk -F, '{print NF}')
cmp <(cut -d, -f1-"$cols" "$tmp/reference/summary.csv") <(cut -d, -f1-"$cols" "$tmp/run/summary.csv") ||
  fail "summary.csv differs from the in-process run"
! grep -qiE '(^|,)[-+]?(nan|inf)(,|$)' "$tmp/run/steps.csv" "$tmp/run/summary.csv" || fail "nan or inf in the run's files"
check "every role logged the non-finite samples it rejected"
for role in plant servo learner logger force_sensor; do
  grep -q "^\[$role\] .*rejected.*a non-finite value" "$tmp/launch.log" || fail "the $role logged no non-finite sample"
done
echo "PASS [$case]: $(grep -c 'a non-finite value' "$tmp/launch.log") rejections logged"
