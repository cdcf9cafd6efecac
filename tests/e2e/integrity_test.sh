#!/usr/bin/env bash
# No bad value gets in: samples with NaN from a participant that passes the peer check (it announces this
# launch's run token, read from launch.yaml: a forged identity, which only DDS Security stops) are rejected
# by every role's value checks (components/core/include/mrlc/sample_checks.h), and the run is the one it
# would have been.
#
#   integrity_test.sh BIN_DIR SOURCE_DIR CASE DOMAIN
#
# CASE: nan   during a 40-trial run, four forgers with the run's token, one a role, write NaN on
#             servo_command (as the servo), joint_state and plant_trace (as the plant), feedforward (as the
#             learner) and force_trace (as the force sensor), every 10 ms: the run exits 0, steps.csv and
#             summary.csv equal the in-process run and hold no nan or inf, and the plant, the servo, the
#             learner and the logger logged the non-finite samples they rejected.
# Everything it starts is stopped by pid, and its scratch directory removed, on exit, pass or fail.
set -euo pipefail

bin=$1 src=$2 case=$3 domain=$4
tmp=$(mktemp -d)
pids=()
stop_pid() {
  local pid=$1 i
  [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null || return 0
  kill -TERM "$pid" 2>/dev/null || true
  for i in $(seq 30); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.1; done
  kill -KILL "$pid" 2>/dev/null || true
}
cleanup() {
  local pid
  for pid in "${pids[@]}"; do stop_pid "$pid"; done
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() {
  echo "FAIL [$case]: $*" >&2
  for f in "$tmp"/*.log "$tmp"/*.out; do [ -f "$f" ] && { echo "--- $f (last 20 lines)" >&2; tail -20 "$f" >&2; }; done
  exit 1
}
check() { echo "check [$case]: $*"; }

[ "$case" = nan ] || { echo "integrity_test.sh: unknown case '$case'" >&2; exit 2; }
robot="$src/config/seiko_tt3000.yaml"
trials=40
"$bin/mrlc_inprocess" --robot "$robot" --trials "$trials" --out "$tmp/reference" >"$tmp/inprocess.log" 2>&1 ||
  fail "the in-process reference run failed"

# --stop-timeout-s 10: with four forgers flooding a 2-core machine, a role's teardown once took more than
# the default 2 s between SIGTERM and SIGKILL (1 of 7 runs; never without the flood).
"$bin/mrlc_launch" --deployment "$src/deploy/local.yaml" --config "$robot" --domain "$domain" --trials "$trials" \
  --stop-timeout-s 10 --out "$tmp/run" >"$tmp/launch.log" 2>&1 &
launcher=$!
pids+=("$launcher")
for _ in $(seq 300); do
  [ "$( { [ -f "$tmp/run/summary.csv" ] && wc -l <"$tmp/run/summary.csv"; } || echo 0)" -ge 3 ] && break
  kill -0 "$launcher" 2>/dev/null || break
  sleep 0.1
done
token=$(grep -o 'MRLC_RUN_TOKEN=[0-9a-f]*' "$tmp/run/launch.yaml" | head -1 | cut -d= -f2)
[ -n "$token" ] || fail "no run token in launch.yaml"
check "four forgers with the run's token write NaN from trial 2 on"
forge() {  # forge NAME ROLE TOPIC...
  local name=$1 role=$2 topics=() t; shift 2
  for t in "$@"; do topics+=(--forge "$t"); done
  "$bin/mrlc_intruder" --domain "$domain" --announce "$role" --token "$token" --nan "${topics[@]}" --duration 200 --period-ms 10 \
    >"$tmp/$name.out" 2>"$tmp/$name.log" &
  pids+=("$!")
}
forge as_servo servo servo_command
forge as_plant plant joint_state plant_trace
forge as_learner learner feedforward
forge as_sensor force_sensor force_trace
status=0
timeout 200 tail --pid="$launcher" -f /dev/null || fail "the run did not end within 200 s"
wait "$launcher" || status=$?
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
