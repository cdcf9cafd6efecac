#!/usr/bin/env bash
# No trial is lost: the distributed run survives, or resumes from, what stops its processes or its disk.
#   recovery_test.sh BIN_DIR SOURCE_DIR CASE DOMAIN [RUNS]
#     kill    RUNS (default 20) runs of 4 trials, each with one role (plant, servo, force_sensor, learner,
#             logger in turn) SIGKILLed at a random moment (fixed seed; the first at once): every
#             `mrlc_launch --resume` completes the run, and its steps.csv and summary.csv equal the in-process
#             run's byte for byte; a resume of a complete run exits 0 and changes nothing
#     pause   each role SIGSTOPped for 10 s in the middle of trial 1, then SIGCONT: the run completes, exit 0,
#             with the in-process steps.csv
#     disk    a 1 MiB tmpfs as the run directory, full in trial 3: exit 1 naming the full device, files that
#             agree (whole rows, a summary row for every whole trial of steps.csv and none without); after
#             the filesystem grows, --resume completes it byte-equal; the in-process runner likewise
# Each run is on the private DOMAIN; every process started is ended by its pid (frame.sh).
set -euo pipefail

bin=$1 src=$2 case=$3 domain=$4 runs=${5:-20}
source "$(dirname "${BASH_SOURCE[0]}")/frame.sh"
source "$(dirname "${BASH_SOURCE[0]}")/run_checks.sh"  # wait_lines, check_csv_complete
robot="$src/config/seiko_tt3000.yaml"
ideal="$src/config/scenarios/ideal.yaml"
trials=4
launcher_pid=""

in_process() {
  "$bin/mrlc_inprocess" --robot "$robot" --config "$ideal" --quiet --trials "$trials" --out "$1" >"$tmp/inprocess.log" 2>&1
}
launch() {  # launch OUT [mrlc_launch options...]: in the background; sets launcher_pid
  local out=$1; shift
  "$bin/mrlc_launch" --deployment "$src/deploy/local.yaml" --config "$robot" --config "$ideal" --trials "$trials" --domain "$domain" --out "$out" "$@" \
    >>"$tmp/launch.log" 2>&1 &
  launcher_pid=$!
  pids+=("$launcher_pid")
}
wait_launcher() {  # sets status to the launcher's exit status (not in a subshell: wait needs this shell)
  status=0
  wait "$launcher_pid" || status=$?
  launcher_pid=""
}
role_pid() { pgrep -P "$launcher_pid" -f "mrlc_$1 " | head -1; }  # a role of the launcher this test started
same_as_reference() {  # DIR: steps.csv byte-equal, summary.csv's in-process columns byte-equal
  cmp -s "$tmp/reference/steps.csv" "$1/steps.csv" || return 1
  local cols
  cols=$(head -1 "$tmp/reference/summary.csv" | awk -F, '{print NF}')
  cmp -s <(cut -d, -f1-"$cols" "$tmp/reference/summary.csv") <(cut -d, -f1-"$cols" "$1/summary.csv")
}
# Whole rows only, and a summary row for every whole trial of steps.csv (720 rows each) and no other.
files_agree() {
  local dir=$1 summary_rows steps_rows
  check_csv_complete "$dir/summary.csv" && check_csv_complete "$dir/steps.csv" || return 1
  [ -z "$(tail -c 1 "$dir/steps.csv")" ] && [ -z "$(tail -c 1 "$dir/summary.csv")" ] || return 1  # ends with \n
  summary_rows=$(($(wc -l <"$dir/summary.csv") - 1))
  steps_rows=$(($(wc -l <"$dir/steps.csv") - 1))
  [ "$steps_rows" -eq $((summary_rows * 720)) ] || { echo "$summary_rows summary rows, $steps_rows steps rows" >&2; return 1; }
}

in_process "$tmp/reference" || fail "the in-process reference run failed"
roles=(plant servo force_sensor learner logger)

case "$case" in
  kill)
    check "one uninterrupted run for its duration"
    start=$(date +%s%N)
    launch "$tmp/plain"
    wait_launcher
    [ "$status" -eq 0 ] || fail "the uninterrupted run failed"
    duration_ms=$((($(date +%s%N) - start) / 1000000))
    same_as_reference "$tmp/plain" || fail "the uninterrupted distributed run differs from the in-process one"
    RANDOM=11  # a fixed seed: the same moments every time
    hits=0
    for i in $(seq 0 $((runs - 1))); do
      role=${roles[$((i % 5))]}
      delay_ms=$((i == 0 ? 0 : RANDOM % duration_ms))
      run="$tmp/run$i"
      launch "$run"
      pid=""
      for _ in $(seq 100); do pid=$(role_pid "$role") && [ -n "$pid" ] && break; sleep 0.05; done
      [ -n "$pid" ] || fail "run $i: no $role process"
      sleep "$((delay_ms / 1000)).$(printf '%03d' $((delay_ms % 1000)))"
      if kill -KILL "$pid" 2>/dev/null; then hits=$((hits + 1)); fi
      wait_launcher
      first=$status
      recorded=$(($( { [ -f "$run/summary.csv" ] && wc -l <"$run/summary.csv"; } || echo 1) - 1))
      check "run $i: SIGKILL to the $role after $delay_ms ms: launcher exit $first, $recorded trials recorded; resume"
      launch "$run" --resume
      wait_launcher
      [ "$status" -eq 0 ] || fail "run $i: the resume exited $status"
      same_as_reference "$run" || fail "run $i: the resumed run differs from the uninterrupted one"
      files_agree "$run" || fail "run $i: the files disagree"
      [ ! -e "$run/learner_state.next.csv" ] || fail "run $i: a pending learner state is left"
      rm -rf "$run"
    done
    [ "$hits" -ge $((runs / 2)) ] || fail "only $hits of $runs kills hit a live role: the delays miss the run"
    check "$hits of $runs kills hit a running role; every resume completed byte-equal"
    check "resuming a complete run: exit 0, it says so, nothing changes"
    before=$(cat "$tmp/plain/steps.csv" "$tmp/plain/summary.csv" "$tmp/plain/learner_state.csv" | md5sum)
    launch "$tmp/plain" --resume
    wait_launcher
    [ "$status" -eq 0 ] || fail "resuming a complete run did not exit 0"
    grep -q "is complete: all $trials trials were run" "$tmp/launch.log" || fail "the launcher did not say the run is complete"
    [ "$(cat "$tmp/plain/steps.csv" "$tmp/plain/summary.csv" "$tmp/plain/learner_state.csv" | md5sum)" = "$before" ] ||
      fail "resuming a complete run changed its files"
    ;;

  pause)
    for role in "${roles[@]}"; do
      run="$tmp/$role"
      launch "$run"
      wait_lines "$run/summary.csv" 2 60 || fail "$role: trial 0 was not recorded"
      pid=$(role_pid "$role")
      [ -n "$pid" ] || fail "no $role process"
      check "SIGSTOP to the $role (pid $pid) for 10 s in trial 1, then SIGCONT"
      kill -STOP "$pid"
      sleep 10
      kill -CONT "$pid"
      wait_launcher
      [ "$status" -eq 0 ] || fail "$role paused 10 s: the launcher exited $status"
      same_as_reference "$run" || fail "$role paused 10 s: the run differs from the in-process one"
    done
    check "every role paused for 10 s: each run completed byte-equal (pause tolerance 20 s, the DDS lease)"
    ;;

  disk)
    [ "$(id -u)" -eq 0 ] || skip "needs root to mount a tmpfs"
    mkdir "$tmp/small"
    mount -t tmpfs -o size=1M mrlc-test "$tmp/small" 2>/dev/null || skip "cannot mount a tmpfs here"
    unmount() { umount "$tmp/small" 2>/dev/null || true; }
    trap 'unmount; frame_cleanup' EXIT
    check "the in-process runner on a 1 MiB filesystem: exit 1, the reason, files that agree"
    status=0
    "$bin/mrlc_inprocess" --robot "$robot" --config "$ideal" --quiet --trials "$trials" --out "$tmp/small/inproc" \
      >"$tmp/inprocess-full.log" 2>&1 || status=$?
    [ "$status" -eq 1 ] || fail "mrlc_inprocess on a full disk exited $status"
    grep -q "No space left on device" "$tmp/inprocess-full.log" || fail "mrlc_inprocess did not name the full disk"
    files_agree "$tmp/small/inproc" || fail "mrlc_inprocess left files that disagree"
    rm -rf "$tmp/small/inproc"
    check "the distributed run on a 1 MiB filesystem: exit 1, the reason, files that agree"
    run="$tmp/small/run"
    launch "$run"
    wait_launcher
    [ "$status" -eq 1 ] || fail "the run on a full disk exited $status"
    grep -q "No space left on device" "$tmp/launch.log" || fail "no role named the full disk"
    files_agree "$run" || fail "the files disagree after the disk filled"
    recorded=$(($(wc -l <"$run/summary.csv") - 1))
    [ "$recorded" -ge 1 ] && [ "$recorded" -lt "$trials" ] || fail "$recorded trials recorded: the disk did not fill mid-run"
    check "$recorded trials recorded whole; the filesystem grows to 8 MiB and --resume completes the run"
    mount -o remount,size=8M "$tmp/small" || fail "cannot grow the tmpfs"
    launch "$run" --resume
    wait_launcher
    [ "$status" -eq 0 ] || fail "the resume after freeing space exited $status"
    same_as_reference "$run" || fail "the resumed run differs from the in-process one"
    ;;

  *) fail "unknown case $case" ;;
esac
echo "PASS [$case]"
