#!/usr/bin/env bash
# End to end: the measured forces of one run played into another as its force sensor, the third way to swap
# the sensor-noise component (mrlc_force_replay --recording RUN.mcap, deploy/examples/replay-recording.yaml).
#
#   sensor_swap_test.sh BIN_DIR SOURCE_DIR DOMAIN
#
# A  5 trials with a gaussian noise chain on the measured force, recording.mcap: true (the logger's run.mcap).
# B  the same configuration without noise (force_noise: [], the robot file's), its force_sensor role
#    mrlc_force_replay --recording A/run.mcap: steps.csv and summary.csv byte-equal to A's (the servo law does
#    not read the measured force, so the same readings give the same learning); the sensor logs that the true
#    force was A's at every step.
# C  B's configuration with the normal sensor: steps.csv and summary.csv differ from A's (the test can tell).
# D  1 trial of B on a stiffer surface (another motion): the sensor logs the steps whose true force is not A's.
# Refusals: B with 6 trials against the 5-trial recording: mrlc_force_replay exits 2 with a message naming the
#    file and what is missing, alone and as the launcher's role (the run then fails: the launcher exits 1);
#    --trace with --recording, or neither: exit 2.
# Every run is on DOMAIN, one at a time. What it starts is ended by pid, and its directory removed, on exit,
# pass or fail.
set -euo pipefail

bin=$(cd "$1" && pwd) src=$(cd "$2" && pwd) domain=$3  # absolute: the runs start in the temporary directory
tmp=$(mktemp -d)
launcher=""

cleanup() {
  if [ -n "$launcher" ] && kill -0 "$launcher" 2>/dev/null; then
    kill -TERM "$launcher" 2>/dev/null || true  # the roles die with the launcher (PR_SET_PDEATHSIG)
    for _ in $(seq 50); do kill -0 "$launcher" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$launcher" 2>/dev/null || true
  fi
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  for f in "$tmp"/*.log "$tmp"/runs/*/logs/force_sensor.log; do
    [ -f "$f" ] && { echo "--- $f (last 15 lines)" >&2; tail -15 "$f" >&2; }
  done
  exit 1
}
check() { echo "check: $*"; }

robot="$src/config/seiko_tt3000.yaml"
replay="$src/deploy/examples/replay-recording.yaml"  # --recording runs/noisy/run.mcap, relative to the cwd
noise='force_noise=[{model: gaussian, sigma_N: 0.1}]'
steps=$(awk '$1 == "steps:" { print $2; exit }' "$robot")

# launch NAME DEPLOYMENT TRIALS [ARGS...]: a lockstep run into runs/NAME, from $tmp; its exit status in $status.
launch() {
  local name=$1 deployment=$2 trials=$3
  shift 3
  (cd "$tmp" && exec "$bin/mrlc_launch" --deployment "$deployment" --config "$robot" --trials "$trials" \
    --domain "$domain" --out "runs/$name" "$@") >"$tmp/$name.log" 2>&1 &
  launcher=$!
  status=0
  wait "$launcher" || status=$?
  launcher=""
}
run=$tmp/runs

check "A: 5 trials with gaussian force noise, recorded by the logger (run.mcap)"
start=$(date +%s.%N)
launch noisy "$src/deploy/local.yaml" 5 --set "$noise" --set recording.mcap=true
[ "$status" -eq 0 ] || fail "run A exited $status"
[ -s "$run/noisy/run.mcap" ] || fail "run A wrote no run.mcap"
grep -q "model: gaussian" "$run/noisy/config.yaml" || fail "run A's configuration has no gaussian noise"
[ "$(($(wc -l <"$run/noisy/steps.csv") - 1))" -eq $((5 * steps)) ] || fail "run A's steps.csv has not 5 x $steps rows"

check "B: no noise configured, the force_sensor role mrlc_force_replay --recording runs/noisy/run.mcap"
launch replayed "$replay" 5
[ "$status" -eq 0 ] || fail "run B exited $status"
grep -q "mrlc_force_replay" "$run/replayed/launch.yaml" || fail "launch.yaml does not name mrlc_force_replay"
grep -q "^force_noise: \[\]" "$run/replayed/config.yaml" || fail "run B's configuration has force noise"
check "B's steps.csv and summary.csv are byte-equal to A's"
cmp "$run/noisy/steps.csv" "$run/replayed/steps.csv" || fail "B's steps.csv differs from A's"
cmp "$run/noisy/summary.csv" "$run/replayed/summary.csv" || fail "B's summary.csv differs from A's"
check "B's sensor: the true force was A's at every step"
grep -q "the true force differed from the recording's at 0 of $((5 * (steps + 1))) steps compared: the same motion" \
  "$run/replayed/logs/force_sensor.log" || fail "B's force sensor does not say the motion was A's"

check "C: B's configuration with the normal sensor differs from A (the comparison can fail)"
launch exact "$src/deploy/local.yaml" 5
[ "$status" -eq 0 ] || fail "run C exited $status"
! cmp -s "$run/noisy/steps.csv" "$run/exact/steps.csv" || fail "C's steps.csv equals A's: the noise changed nothing"
! cmp -s "$run/noisy/summary.csv" "$run/exact/summary.csv" || fail "C's summary.csv equals A's"
# f (columns 15-17) differs from trial 0 on; the motion (theta, 9-14) from trial 1 on, learnt from other readings
! cmp -s <(awk -F, '$1 == 1' "$run/noisy/steps.csv" | cut -d, -f9-14) \
         <(awk -F, '$1 == 1' "$run/exact/steps.csv" | cut -d, -f9-14) || fail "C's trial 1 moved as A's"

check "D: 1 trial on a stiffer surface replaying A: the sensor counts the steps of another motion"
launch stiffer "$replay" 1 --set surface.stiffness=2e5
[ "$status" -eq 0 ] || fail "run D exited $status"
line=$(grep "the true force differed from the recording's" "$run/stiffer/logs/force_sensor.log") ||
  fail "D's force sensor logs no comparison"
differing=$(sed -n "s/.*differed from the recording's at \([0-9]*\) of $((steps + 1)) steps.*/\1/p" <<<"$line")
[ -n "$differing" ] && [ "$differing" -gt 0 ] || fail "D's force sensor: $line"
grep -q "another motion" <<<"$line" || fail "D's force sensor does not say the readings are of another motion"
echo "  ${line#*] }"
awk -F, -v a="$run/noisy/steps.csv" 'BEGIN { while ((getline l < a) > 0) { split(l, v, ","); if (v[1] == 0) f[v[2]] = v[15] } }
  NR > 1 && $15 != f[$2] { print "step " $2 ": f_1 " $15 ", in A " f[$2]; exit 1 }' "$run/stiffer/steps.csv" ||
  fail "D's measured force is not A's trial 0"

check "refused: 6 trials against the 5-trial recording, exit 2 with the file and what is missing"
message="runs/noisy/run.mcap holds trials 0-4 of $((steps + 1)) steps; this run needs 6 trials of $((steps + 1)) steps (N = $steps)"
status=0
(cd "$tmp" && exec "$bin/mrlc_force_replay" --recording runs/noisy/run.mcap --config "$robot" --set experiment.trials=6 \
  --domain "$domain") >"$tmp/refused-alone.log" 2>&1 || status=$?
[ "$status" -eq 2 ] || fail "mrlc_force_replay exited $status, not 2"
grep -qF "recording refused: $message" "$tmp/refused-alone.log" || fail "no message '$message'"
launch refused "$replay" 6
[ "$status" -eq 1 ] || fail "the launcher exited $status for a refused recording, not 1"
grep -qF "$message" "$tmp/refused.log" || fail "the launcher's terminal does not show the refusal"
python3 - "$run/refused/launch.yaml" <<'EOF' || fail "launch.yaml does not record the force sensor's exit status 2"
import sys, yaml
roles = yaml.safe_load(open(sys.argv[1]))["roles"]
role = roles["force_sensor"] if isinstance(roles, dict) else next(r for r in roles if r.get("role", r.get("name")) == "force_sensor")
assert role["exit_status"] == 2, role
EOF

check "refused: --trace with --recording, or neither (exit 2)"
for args in "--trace $src/deploy/examples/noise-trace.csv --recording $run/noisy/run.mcap" ""; do
  status=0
  # shellcheck disable=SC2086
  "$bin/mrlc_force_replay" $args --config "$robot" --domain "$domain" >"$tmp/cli.log" 2>&1 || status=$?
  [ "$status" -eq 2 ] || fail "mrlc_force_replay $args exited $status, not 2"
  grep -q -- "--trace\|--recording\|readings" "$tmp/cli.log" || fail "mrlc_force_replay $args: $(cat "$tmp/cli.log")"
  echo "  ${args:-(neither)}: $(head -1 "$tmp/cli.log")"
done

echo "  wall time $(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.0f", b - a }') s," \
     "load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "PASS"
