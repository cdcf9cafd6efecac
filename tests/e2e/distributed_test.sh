#!/usr/bin/env bash
# End-to-end tests of the distributed system: the five real processes over real Fast DDS, launched by
# mrlc_launch on a private domain, compared with the in-process runner.
#
#   distributed_test.sh BIN_DIR SOURCE_DIR CASE DOMAIN
#
# CASE: equals     5 trials of `ideal`: steps.csv equals the in-process one byte for byte
#       swap       the replay noise component: f = f_true + trace, and only what depends on f changes
#       shutdown   SIGINT to the launcher: every process gone within 2 s, exit 0, files complete
#       dead       SIGKILL to the servo mid-run: non-zero exit, a clear message, completed trials kept
#       resume     SIGKILL to the learner, then mrlc_launch --resume: the same result as an uninterrupted run
#       model_based  the model-based law (learning.law: model_based) on stiff-surface: the learner's update
#                  gives the in-process steps.csv, byte for byte
#       mujoco     the MuJoCo engine (plant.engine: mujoco), each contact mode: the plant process over DDS gives
#                  the in-process steps.csv and plant.xml, byte for byte
#       realtime   the wall-clock mode, too fast to keep up: late commands held, counted and logged; then at
#                  1 kHz with the servo stopped for 200 ms: the gap is held and reported by the DDS deadline QoS
# Everything it starts is stopped and its temporary directory removed on exit, pass or fail.
set -euo pipefail

bin=$1 src=$2 case=$3 domain=$4
tmp=$(mktemp -d)
launcher_pid=""

cleanup() {
  if [ -n "$launcher_pid" ] && kill -0 "$launcher_pid" 2>/dev/null; then
    kill -TERM "$launcher_pid" 2>/dev/null || true
    sleep 2
    kill -KILL "$launcher_pid" 2>/dev/null || true
  fi
  # Roles die with the launcher (PR_SET_PDEATHSIG): ending it by its pid ends them.
  rm -rf "$tmp"
}
trap cleanup EXIT

fail() {
  echo "FAIL [$case]: $*" >&2
  for f in "$tmp"/*.log; do [ -f "$f" ] && { echo "--- $f (last 30 lines)" >&2; tail -30 "$f" >&2; }; done
  exit 1
}
check() { echo "check [$case]: $*"; }

robot="$src/config/seiko_tt3000.yaml"
ideal="$src/config/scenarios/ideal.yaml"

# Runs the distributed system in the background; sets launcher_pid.
launch_background() {
  local out=$1; shift
  "$bin/mrlc_launch" --deployment "${deployment:-$src/deploy/local.yaml}" --config "$robot" --config "$ideal" \
    --domain "$domain" --out "$out" "$@" >"$tmp/launch.log" 2>&1 &
  launcher_pid=$!
}


source "$(dirname "${BASH_SOURCE[0]}")/run_checks.sh"  # wait_lines, check_csv_complete

# After two trials, SIGKILLs the process of a role; the launcher must then stop the run with a failure.
# Sets killed_pid.
killed_pid=""
kill_role_mid_run() {
  local role=$1 pid status=0
  wait_lines "$tmp/run/summary.csv" 3 60 || fail "the run did not get through two trials"
  pid=$(pgrep -P "$launcher_pid" -f -- "mrlc_$role( |$)" | head -1)  # a role of the launcher this test started
  [ -n "$pid" ] || fail "no $role process found"
  check "SIGKILL to the $role (pid $pid) mid-trial: the run stops"
  killed_pid=$pid
  kill -KILL "$pid"
  wait "$launcher_pid" || status=$?
  launcher_pid=""
  [ "$status" -ne 0 ] || fail "the launcher exited 0 after the $role died"
}

in_process() {
  "$bin/mrlc_inprocess" --robot "$robot" --config "$ideal" --quiet --out "$1" "${@:2}" >"$tmp/inprocess.log" 2>&1 ||
    fail "the in-process reference run failed"
}

case "$case" in
  equals)
    in_process "$tmp/reference" --trials 5
    check "5 trials of ideal over DDS"
    launch_background "$tmp/run" --trials 5
    wait "$launcher_pid" || fail "mrlc_launch exited $?"
    launcher_pid=""
    check "steps.csv equals the in-process run's, byte for byte"
    cmp "$tmp/reference/steps.csv" "$tmp/run/steps.csv" || fail "steps.csv differs from the in-process run"
    check "summary.csv: the in-process columns are equal; deadline_misses is 0"
    cols=$(head -1 "$tmp/reference/summary.csv" | awk -F, '{print NF}')
    cmp <(cut -d, -f1-"$cols" "$tmp/reference/summary.csv") <(cut -d, -f1-"$cols" "$tmp/run/summary.csv") ||
      fail "summary.csv differs from the in-process run"
    [ "$(head -1 "$tmp/run/summary.csv" | awk -F, '{print $NF}')" = deadline_misses ] || fail "no deadline_misses column"
    awk -F, 'NR > 1 && $NF != 0 { exit 1 }' "$tmp/run/summary.csv" || fail "deadline misses in lockstep"
    check "the run directory has its metadata"
    for f in config.yaml metadata.yaml launch.yaml learner_state.csv; do [ -s "$tmp/run/$f" ] || fail "no $f"; done
    grep -q "outcome: complete" "$tmp/run/launch.yaml" || fail "launch.yaml does not say complete"
    grep -qx 'status: "completed"' "$tmp/run/metadata.yaml" || fail "metadata.yaml: the logger's status is not completed"
    ;;

  swap)
    in_process "$tmp/reference" --trials 2
    check "the force_sensor role filled by mrlc_force_replay"
    deployment="$src/deploy/examples/replay-noise.yaml" launch_background "$tmp/run" --trials 2
    wait "$launcher_pid" || fail "mrlc_launch exited $?"
    launcher_pid=""
    grep -q "mrlc_force_replay" "$tmp/run/launch.yaml" || fail "launch.yaml does not name the replay executable"
    check "measured force = true force + the replayed trace, every step of every trial"
    # steps.csv columns: trial,step, then per joint: theta_d 3-5, theta_dot_d 6-8, theta 9-11, theta_dot 12-14,
    # f 15-17, f_true 18-20, u 21-23, m 24-26, w 27-29. The trace row of (k, j) is k (N + 1) + j mod 721.
    awk -F, -v trace="$src/deploy/examples/noise-trace.csv" '
      BEGIN { while ((getline line < trace) > 0) { if (n++ == 0) continue; split(line, v, ","); t1[n-2] = v[1]; t2[n-2] = v[2]; t3[n-2] = v[3] }; rows = n - 1 }
      NR == 1 { next }
      { i = ($1 * 721 + $2) % rows
        d1 = $15 - ($18 + t1[i]); d2 = $16 - ($19 + t2[i]); d3 = $17 - ($20 + t3[i])
        if (d1 < -1e-12 || d1 > 1e-12 || d2 < -1e-12 || d2 > 1e-12 || d3 < -1e-12 || d3 > 1e-12) {
          print "row " NR ": f - f_true - trace = " d1 ", " d2 ", " d3; exit 1 } }' "$tmp/run/steps.csv" ||
      fail "the measured force is not the true force plus the trace"
    check "trial 0: the motion and the commands are unchanged (the servo does not read f), f and w are not"
    # The configured scenario has no noise: f differs (trace added), w differs through f, the rest is equal.
    for cols in 1-14 18-26; do
      cmp <(awk -F, '$1 == 0' "$tmp/reference/steps.csv" | cut -d, -f"$cols") \
          <(awk -F, '$1 == 0' "$tmp/run/steps.csv" | cut -d, -f"$cols") || fail "trial 0 columns $cols changed"
    done
    ! cmp -s <(cut -d, -f15 "$tmp/reference/steps.csv") <(cut -d, -f15 "$tmp/run/steps.csv") || fail "f did not change"
    ! cmp -s <(cut -d, -f27 "$tmp/reference/steps.csv") <(cut -d, -f27 "$tmp/run/steps.csv") || fail "w did not change"
    check "trial 1 learned from the noisy force: its motion differs"
    ! cmp -s <(awk -F, '$1 == 1' "$tmp/reference/steps.csv" | cut -d, -f9) \
             <(awk -F, '$1 == 1' "$tmp/run/steps.csv" | cut -d, -f9) || fail "trial 1 did not change"
    ;;

  shutdown)
    launch_background "$tmp/run" --trials 200
    wait_lines "$tmp/run/summary.csv" 3 60 || fail "the run did not get through two trials"
    check "SIGINT to the launcher mid-run"
    start=$(date +%s%N)
    kill -INT "$launcher_pid"
    status=0
    wait "$launcher_pid" || status=$?
    launcher_pid=""
    elapsed_ms=$((($(date +%s%N) - start) / 1000000))
    [ "$status" -eq 0 ] || fail "the launcher exited $status after SIGINT"
    check "ended in $elapsed_ms ms, every process gone"
    [ "$elapsed_ms" -le 2500 ] || fail "shutdown took $elapsed_ms ms (limit 2000 + 500 of scheduling slack)"
    ! pgrep -f -- "--domain $domain --robot-id" >/dev/null || fail "processes left behind"
    grep -q "outcome: interrupted" "$tmp/run/launch.yaml" || fail "launch.yaml does not say interrupted"
    check "summary.csv and steps.csv are complete and parse"
    check_csv_complete "$tmp/run/summary.csv" || fail "summary.csv is not complete"
    check_csv_complete "$tmp/run/steps.csv" || fail "steps.csv is not complete"
    trials=$(($(wc -l <"$tmp/run/summary.csv") - 1))
    steps=$(($(wc -l <"$tmp/run/steps.csv") - 1))
    [ "$steps" -eq $((trials * 720)) ] || fail "$steps step rows for $trials trials"
    ;;

  dead)
    launch_background "$tmp/run" --trials 200
    kill_role_mid_run servo
    grep -q "role servo .*died: killed by signal 9" "$tmp/launch.log" || fail "no clear message naming the servo"
    grep -q "outcome: failed" "$tmp/run/launch.yaml" || fail "launch.yaml does not say failed"
    # Every run's launch.yaml lists the servo among its roles: what must hold is that the record says the
    # servo is what ended the run, and that its entry has the pid that was killed, signal 9 and no exit status.
    check "launch.yaml: the servo (pid $killed_pid) died of SIGKILL by itself, and that is the run's reason"
    grep -Eq '^reason: "?role servo died: killed by signal 9' "$tmp/run/launch.yaml" ||
      fail "launch.yaml's reason does not name the servo's death: $(grep '^reason:' "$tmp/run/launch.yaml")"
    servo_record=$(awk '/^  servo:$/ { in_servo = 1; next } /^  [a-z_]+:$/ { in_servo = 0 }
                        in_servo && /^    (pid|status|exit_status|signal|stopped_by):/ { sub(/^    /, ""); print }' \
                     "$tmp/run/launch.yaml")
    expected_record="pid: $killed_pid
status: killed by signal 9 (SIGKILL)
exit_status: ~
signal: 9
stopped_by: self"
    [ "$servo_record" = "$expected_record" ] ||
      fail "launch.yaml's servo entry is not the killed servo's: $(echo "$servo_record" | tr '\n' ';')"
    check "summary.csv holds every completed trial"
    check_csv_complete "$tmp/run/summary.csv" || fail "summary.csv is not complete"
    trials=$(($(wc -l <"$tmp/run/summary.csv") - 1))
    [ "$trials" -ge 2 ] || fail "only $trials trials in summary.csv"
    [ -s "$tmp/run/learner_state.csv" ] || fail "no learner state to resume from"
    # The committed state says how many trials the learner knows recorded; one more may be recorded and its
    # state still pending (learner_state.next.csv), if the run stopped before the logger's report reached
    # the learner: --resume commits it then (run_files.h, prepare_resume).
    completed=$(head -1 "$tmp/run/learner_state.csv" | cut -d, -f2)
    pending=""
    if [ -s "$tmp/run/learner_state.next.csv" ]; then pending=$(head -1 "$tmp/run/learner_state.next.csv" | cut -d, -f2); fi
    [ "$trials" -eq "$completed" ] || { [ -n "$pending" ] && [ "$trials" -eq "$pending" ]; } ||
      fail "summary.csv has $trials trials, the learner completed $completed (pending: ${pending:-none})"
    ;;

  resume)
    in_process "$tmp/reference" --trials 6
    launch_background "$tmp/run" --trials 6
    kill_role_mid_run learner
    # The next trial is the first the logger has not recorded: learner_state.csv says the trial before it when
    # the learner was killed between the logger's record and its own commit (the launcher then commits
    # learner_state.next.csv, run_files README).
    done_trials=$(($(wc -l <"$tmp/run/summary.csv") - 1))
    check "mrlc_launch --resume continues from trial $done_trials"
    "$bin/mrlc_launch" --resume --deployment "$src/deploy/local.yaml" --config "$robot" --config "$ideal" \
      --domain "$domain" --out "$tmp/run" --trials 6 >"$tmp/resume.log" 2>&1 || fail "the resumed run failed"
    grep -q "resuming from .*trial $done_trials is next" "$tmp/run/logs/learner.log" || fail "the learner did not resume"
    check "the resumed run's steps.csv equals the uninterrupted in-process run's, byte for byte"
    cmp "$tmp/reference/steps.csv" "$tmp/run/steps.csv" || fail "steps.csv differs"
    cols=$(head -1 "$tmp/reference/summary.csv" | awk -F, '{print NF}')
    cmp <(cut -d, -f1-"$cols" "$tmp/reference/summary.csv") <(cut -d, -f1-"$cols" "$tmp/run/summary.csv") ||
      fail "summary.csv differs"
    [ -f "$tmp/run/launch.until-trial-$done_trials.yaml" ] || fail "the first launch's record was not kept"
    ;;

  model_based)
    stiff="$src/config/scenarios/stiff-surface.yaml"
    "$bin/mrlc_inprocess" --robot "$robot" --config "$stiff" --set learning.law=model_based --trials 4 --quiet \
      --out "$tmp/reference" >"$tmp/inprocess.log" 2>&1 || fail "the in-process reference run failed"
    check "4 trials of stiff-surface with learning.law=model_based over DDS"
    "$bin/mrlc_launch" --deployment "$src/deploy/local.yaml" --config "$robot" --config "$stiff" \
      --set learning.law=model_based --trials 4 --domain "$domain" --out "$tmp/run" >"$tmp/launch.log" 2>&1 ||
      fail "mrlc_launch exited $?"
    check "steps.csv equals the in-process run's, byte for byte"
    cmp "$tmp/reference/steps.csv" "$tmp/run/steps.csv" || fail "steps.csv differs from the in-process run"
    ;;

  mujoco)
    for contact in hertz native; do
      engine=(--set plant.engine=mujoco --set plant.mujoco.contact=$contact)
      in_process "$tmp/reference-$contact" --trials 3 "${engine[@]}"
      check "3 trials of ideal over DDS with the MuJoCo plant, contact $contact"
      launch_background "$tmp/run-$contact" --trials 3 "${engine[@]}"
      wait "$launcher_pid" || fail "mrlc_launch exited $?"
      launcher_pid=""
      check "steps.csv and plant.xml equal the in-process run's, byte for byte ($contact)"
      cmp "$tmp/reference-$contact/steps.csv" "$tmp/run-$contact/steps.csv" || fail "steps.csv differs ($contact)"
      cmp "$tmp/reference-$contact/plant.xml" "$tmp/run-$contact/plant.xml" || fail "plant.xml differs ($contact)"
    done
    cmp -s "$tmp/run-hertz/steps.csv" "$tmp/run-native/steps.csv" && fail "the contact modes gave the same run"
    check "a model MuJoCo refuses: exit 2 before anything starts, naming the key and MuJoCo's message"
    status=0
    "$bin/mrlc_launch" --deployment "$src/deploy/local.yaml" --config "$robot" --config "$ideal" --domain "$domain" \
      --out "$tmp/refused" --set plant.engine=mujoco --set plant.mujoco.contact=native \
      --set "plant.link_mass_kg=[6,4,1e-20]" >"$tmp/refused.log" 2>&1 || status=$?
    [ "$status" -eq 2 ] || fail "a model MuJoCo refuses: exit $status, not 2 ($(tail -2 "$tmp/refused.log"))"
    grep -q "MuJoCo .* refuses the model: .*mjMINVAL.*plant.link_mass_kg\[3\]" "$tmp/refused.log" ||
      fail "the refusal does not give MuJoCo's message and the key: $(tail -2 "$tmp/refused.log")"
    [ ! -e "$tmp/refused" ] || fail "the refused launch left $tmp/refused behind"
    ;;

  realtime)
    check "realtime mode at 20 kHz: faster than a DDS round trip, so commands come late"
    launch_background "$tmp/run" --trials 2 --set timing.mode=realtime --set timing.realtime_rate_Hz=20000
    wait "$launcher_pid" || fail "mrlc_launch exited $?"
    launcher_pid=""
    check "late commands are counted per trial in summary.csv, and the run is complete"
    awk -F, 'NR > 1 && $NF + 0 < 1 { exit 1 }' "$tmp/run/summary.csv" || fail "no deadline misses counted"
    [ "$(($(wc -l <"$tmp/run/summary.csv") - 1))" -eq 2 ] || fail "summary.csv does not have 2 trials"
    [ "$(($(wc -l <"$tmp/run/steps.csv") - 1))" -eq 1440 ] || fail "steps.csv does not have 2 x 720 rows"
    grep -q "command late, holding the last one" "$tmp/launch.log" || fail "late commands are not logged"
    check "a servo stalled for 200 ms at 1 kHz: its commands are held and the DDS deadline QoS reports the gap"
    # 20 kHz is no use here: Fast DDS times reader deadlines in whole milliseconds (dds::command_deadline),
    # and at 20 kHz late commands still arrive every 50 us. A stall leaves a real gap.
    # Over UDP only: once in CI over shared memory the plant itself woke 206 ms late, at the servo's SIGCONT
    # (44 commands held); likely Fast DDS's shared-memory port lock, in the shared segment, held by the
    # stopped servo's listener (components/dds/README.md). That is the transport, not the plant under test.
    { echo "transport: udp"; grep -v '^ *#' "$src/deploy/local.yaml"; } >"$tmp/udp.yaml"
    deployment="$tmp/udp.yaml" launch_background "$tmp/stall" --trials 3 --set timing.mode=realtime \
      --set timing.realtime_rate_Hz=1000
    wait_lines "$tmp/stall/summary.csv" 2 60 || fail "trial 0 did not complete"
    servo_pid=$(pgrep -P "$launcher_pid" -x mrlc_servo | head -1)
    [ -n "$servo_pid" ] || fail "no servo process found"
    kill -STOP "$servo_pid"
    sleep 0.2
    kill -CONT "$servo_pid"
    wait "$launcher_pid" || fail "mrlc_launch exited $?"
    launcher_pid=""
    late=$(awk -F, 'NR > 1 { n += $NF } END { print n + 0 }' "$tmp/stall/summary.csv")
    [ "$late" -ge 100 ] || fail "only $late commands counted late for a 200 ms stall at 1 kHz"
    dds=$(awk '$1 == "dds_deadline_misses:" { print $2 }' "$tmp/stall/plant_timing.yaml")
    [ "${dds:-0}" -ge 10 ] || fail "the DDS deadline QoS reported ${dds:-no} misses for a 200 ms gap (deadline 2 ms)"
    grep -Eq "trial [12]: [0-9]+ commands late \(held\); DDS deadline QoS: [1-9][0-9]* requested-deadline misses" \
      "$tmp/launch.log" || fail "the plant log does not report the DDS misses of the stalled trial"
    echo "  $late commands held, $dds DDS requested-deadline misses"
    ;;

  *) echo "unknown case $case" >&2; exit 2 ;;
esac
echo "ok [$case]"
