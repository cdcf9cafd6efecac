#!/usr/bin/env bash
# Without DDS Security, the loop still trusts only its own peers: a stranger on the domain that writes forged
# samples on every lockstep topic (servo_command, joint_state, the traces, trial_control, feedforward,
# trial_summary, a READY heartbeat) never drives the run. tests/intruder/intruder.cc is the stranger; case
# cyclone uses one of another vendor's DDS, tests/interop/cyclone_forger.c (FORGER, default
# BIN_DIR/mrlc_cyclone_forger).
#
#   intrusion_test.sh BIN_DIR SOURCE_DIR CASE DOMAIN [FORGER]
#
# CASE: before    the stranger starts before the launch (present while the roles match), 10 trials
#       during    it starts once trial 2 is recorded, 40 trials (so that it has matched well before the end)
#       announce  it announces itself as the servo, with a run token of its own, before the launch
#       role      it announces this launch's token (read from launch.yaml) but the role logger, which owns
#                 none of the topics it forges: only the role compare of the peer check stands in its way
#       cyclone   the Cyclone DDS forger (servo_command only, no USER_DATA) starts before the launch, 10 trials
#       leaver    a stranger that only reads, trial_summary (a reliable reader), is SIGKILLed once trial 2
#                 is recorded: it stays matched until its lease ends, and the learner must not wait for its
#                 acknowledgements at the end (it waited 5 s): its log says so
# The Fast DDS stranger also races the run (mrlc_intruder --race): it answers each joint state, command and
# trace chunk at once with a forgery of the next one, far from the real values, so that a role that used a
# single forged sample would change the run: the data check below then fails (with forgeries stamped
# trial 0, step 0 alone it could pass with a check missing).
# Each case: the run exits 0; steps.csv and summary.csv equal the in-process run's (nothing forged was used);
# the stranger wrote thousands of samples; the roles that read the forged topics logged the intrusion with
# the writer's GUID (cyclone: the plant, with Cyclone's vendor id 01.10); metadata.yaml counts the rejected
# samples. Everything it starts is stopped by pid, and its scratch directory removed, on exit, pass or fail.
set -euo pipefail

bin=$1 src=$2 case=$3 domain=$4 forger=${5:-$1/mrlc_cyclone_forger}
source "$(dirname "${BASH_SOURCE[0]}")/frame.sh"
launcher_pid="" intruder_pid=""

robot="$src/config/seiko_tt3000.yaml"
trials=10
[ "$case" = during ] && trials=40
all_topics=(--forge servo_command --forge joint_state --forge plant_trace --forge force_trace --forge feedforward
            --forge trial_control --forge trial_summary --forge status_learner)

"$bin/mrlc_inprocess" --robot "$robot" --trials "$trials" --out "$tmp/reference" >"$tmp/inprocess.log" 2>&1 ||
  fail "the in-process reference run failed"

start_intruder() {
  # --no-read: a stranger that also reads every topic as a reliable reader that lags can make Fast DDS 2.9.1
  # spin in StatefulWriter::add_gaps_for_holes_in_history_ while a role deletes its writers at the end (seen
  # with gdb), so that the launcher has to SIGKILL the role; what is tested here is what the run takes in.
  "$bin/mrlc_intruder" --domain "$domain" "${all_topics[@]}" --no-read --race --duration 60 "$@" \
    >"$tmp/intruder.out" 2>"$tmp/intruder.log" &
  intruder_pid=$!
  pids+=("$intruder_pid")
}

# Cyclone's default configuration (every interface, multicast discovery) finds the Fast DDS participants of
# a one-host run, which bind UDP to 127.0.0.1: no CYCLONEDDS_URI needed.
start_cyclone_forger() {
  "$forger" -d "$domain" -t 60 >"$tmp/intruder.out" 2>"$tmp/intruder.log" &
  intruder_pid=$!
  pids+=("$intruder_pid")
}

case "$case" in
  leaver)
    # trial_summary only: a dead reliable reader of the plant's topics can make Fast DDS 2.9.1 spin when the
    # plant deletes its writers (see start_intruder), which is not what this case is about.
    "$bin/mrlc_intruder" --domain "$domain" --read trial_summary --duration 100 >"$tmp/intruder.out" \
      2>"$tmp/intruder.log" &
    intruder_pid=$!
    pids+=("$intruder_pid")
    sleep 1
    ;;
  before) start_intruder; sleep 1 ;;
  announce) start_intruder --announce servo; sleep 1 ;;
  cyclone) start_cyclone_forger; sleep 1 ;;
  during | role) ;;
  *) echo "intrusion_test.sh: unknown case '$case'" >&2; exit 2 ;;
esac

"$bin/mrlc_launch" --deployment "$src/deploy/local.yaml" --config "$robot" --domain "$domain" --trials "$trials" --out "$tmp/run" >"$tmp/launch.log" 2>&1 &
launcher_pid=$!
pids+=("$launcher_pid")
if [ "$case" = during ] || [ "$case" = leaver ]; then
  for _ in $(seq 300); do
    [ "$( { [ -f "$tmp/run/summary.csv" ] && wc -l <"$tmp/run/summary.csv"; } || echo 0)" -ge 3 ] && break
    kill -0 "$launcher_pid" 2>/dev/null || break
    sleep 0.1
  done
  if [ "$case" = leaver ]; then
    # Killed once it really reads the summaries (matched and received one), so that it leaves a dead reader.
    for _ in $(seq 300); do
      grep -q "first sample on mrlc/robot0/trial_summary" "$tmp/intruder.log" && break
      sleep 0.1
    done
    grep -q "first sample on mrlc/robot0/trial_summary" "$tmp/intruder.log" ||
      fail "the stranger read no trial_summary in 30 s"
    kill -KILL "$intruder_pid"
  else
    start_intruder
  fi
fi
if [ "$case" = role ]; then
  token=$(run_token_of "$tmp/run" "$launcher_pid") || exit 1
  start_intruder --announce logger --token "$token"
fi
status=0
timeout 120 tail --pid="$launcher_pid" -f /dev/null || fail "the run did not end within 120 s"
wait "$launcher_pid" || status=$?
launcher_pid=""
kill -INT "$intruder_pid" 2>/dev/null || true
stop_pid "$intruder_pid"
intruder_status=0
wait "$intruder_pid" 2>/dev/null || intruder_status=$?
intruder_pid=""

check "the run completed (exit 0) with the stranger on the domain"
[ "$status" -eq 0 ] || fail "mrlc_launch exited $status"
check "steps.csv and summary.csv equal the in-process run's: nothing forged was used"
cmp "$tmp/reference/steps.csv" "$tmp/run/steps.csv" || fail "steps.csv differs from the in-process run"
cols=$(head -1 "$tmp/reference/summary.csv" | awk -F, '{print NF}')
cmp <(cut -d, -f1-"$cols" "$tmp/reference/summary.csv") <(cut -d, -f1-"$cols" "$tmp/run/summary.csv") ||
  fail "summary.csv differs from the in-process run"

meta="$tmp/run/metadata.yaml"
if [ "$case" = leaver ]; then
  check "the learner did not wait for the acknowledgements of the stranger that left"
  grep -q "trial_summary: 1 reader(s) not of this run have not acknowledged the last samples; not waited for" \
    "$tmp/run/logs/learner.log" || fail "the learner's log does not say it left the stranger's reader out"
  echo "PASS [$case]: a reader that left mid-run did not hold up the end"
  exit 0
fi
if [ "$case" = cyclone ]; then
  check "the Cyclone forger exited 0, wrote forged servo commands and read the run's joint states"
  [ "$intruder_status" -eq 0 ] || fail "mrlc_cyclone_forger exited $intruder_status"
  n=$(awk '$1 == "forged" && $2 == "servo_command" { print $3 }' "$tmp/intruder.out")
  [ -n "$n" ] && [ "$n" -ge 100 ] || fail "the Cyclone forger forged ${n:-no} servo commands"
  r=$(awk '$1 == "received" { print $2 }' "$tmp/intruder.out")
  [ -n "$r" ] && [ "$r" -gt 0 ] || fail "the Cyclone forger received ${r:-no} joint states"
  check "the plant logged the intrusion, with the Cyclone writer's GUID (vendor id 01.10)"
  grep -q "^\[plant\] .*intrusion: a writer on mrlc/robot0/servo_command that is not this run's own.*GUID prefix 01\.10\..*(vendor id 01\.10)" \
    "$tmp/launch.log" || fail "the plant did not log the forged servo commands of the Cyclone writer"
  check "metadata.yaml counts the samples the plant rejected"
  p=$(awk '/^rejected_by_role:/ { r = 1; next } /^[^ ]/ { r = 0 } r && $1 == "plant:" { print $2 }' "$meta")
  [ -n "$p" ] && [ "$p" -gt 0 ] || fail "metadata.yaml: rejected_by_role.plant is '${p:-missing}'"
  echo "PASS [$case]: forged $n servo commands, received $r joint states, $p samples rejected by the plant"
  exit 0
fi

check "the stranger wrote forged samples on every topic, all through the run"
for leaf in servo_command joint_state plant_trace force_trace feedforward trial_control trial_summary status/learner; do
  n=$(awk -v t="mrlc/robot0/$leaf" '$1 == "forged" && $2 == t { print $3 }' "$tmp/intruder.out")
  [ -n "$n" ] && [ "$n" -ge 100 ] || fail "the stranger forged ${n:-no} samples on $leaf"
done
check "it raced the run: thousands of next commands and states, and next trace chunks, forged the moment it saw the run's"
for leaf_min in servo_command:1000 joint_state:1000 plant_trace:10 force_trace:10; do
  leaf=${leaf_min%:*} min=${leaf_min#*:}
  n=$(awk -v t="$leaf" '$1 == "raced" && $2 == t { print $3 }' "$tmp/intruder.out")
  [ -n "$n" ] && [ "$n" -ge "$min" ] || fail "the stranger raced ${n:-no} samples on $leaf (at least $min expected)"
done
check "the plant and the logger logged the intrusion, with the writer's GUID"
grep -q "^\[plant\] .*intrusion: a writer on mrlc/robot0/servo_command that is not this run's own.*GUID prefix 01\.0f\." \
  "$tmp/launch.log" || fail "the plant did not log the forged servo commands"
grep -q "^\[plant\] .*intrusion: a writer on mrlc/robot0/trial_control" "$tmp/launch.log" ||
  fail "the plant did not log the forged trial control"
grep -q "^\[servo\] .*intrusion: a writer on mrlc/robot0/joint_state" "$tmp/launch.log" ||
  fail "the servo did not log the forged joint states"
grep -q "^\[learner\] .*intrusion: a writer on mrlc/robot0/plant_trace" "$tmp/launch.log" ||
  fail "the learner did not log the forged plant trace"
grep -q "^\[logger\] .*intrusion: a writer on mrlc/robot0/trial_summary" "$tmp/launch.log" ||
  fail "the logger did not log the forged summaries"
check "metadata.yaml counts the rejected samples"
n=$(awk '$1 == "intruder_samples:" { print $2 }' "$meta")
[ -n "$n" ] && [ "$n" -gt 0 ] || fail "metadata.yaml: intruder_samples is '${n:-missing}'"
for role in plant servo learner force_sensor; do
  n=$(awk -v r="$role:" '$1 == r { print $2 }' "$meta")
  [ -n "$n" ] && [ "$n" -gt 0 ] || fail "metadata.yaml: rejected_by_role.$role is '${n:-missing}'"
done
echo "PASS [$case]: $(grep -c 'intrusion:' "$tmp/launch.log") intrusions logged, $(awk '$1 == "intruder_samples:" { print $2 }' "$meta") samples rejected by the logger"
