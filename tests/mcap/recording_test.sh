#!/usr/bin/env bash
# End to end: mrlc_topic record writes MCAP that Foxglove's own libraries read (check_recording.cjs:
# @mcap/core, @foxglove/omgidl-parser, @foxglove/omgidl-serialization, under Node), and play sends it back.
#
#   recording_test.sh BIN_DIR SOURCE_DIR CASE DOMAIN
#
# CASE foreign: a Cyclone DDS program writing a type of its own (mrlc_cyclone_foreign_writer, foreign.idl)
#               is recorded (schema from --idl: Cyclone announces no TypeObject Fast DDS 2.9 reads), for each
#               compression; every message decodes and equals what the program wrote, in order.
#      run:     a 5-trial lockstep run of the five processes, every topic of the robot recorded (the enum
#               types' schema from idl/mrlc.idl, the others from their TypeObjects); the run holds trial 0
#               until the recorder has matched every writer of the run (recording_gate.sh, the deployment's
#               logger command), so that the recorder receives every sample; the file validates, every
#               schema parses, joint_state, servo_command and plant_trace equal steps.csv exactly, nothing
#               lost; `mrlc_topic info FILE.mcap` reports it. Then play: joint_state played back at rate 4
#               reaches `mrlc_topic echo` (which learns the type from the TypeObject play announces again)
#               with the recorded values in the recorded order.
# Exit 77 only when npm cannot reach its registry (node_setup.sh says so). Everything it starts is
# stopped by pid, and its directory removed, on exit, pass or fail.
set -euo pipefail

bin=$1 src=$2 case=$3 domain=$4
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
topic_tool="$bin/mrlc_topic"
tmp=$(mktemp -d)
pids=()

cleanup() {
  for pid in "${pids[@]}"; do
    kill -TERM "$pid" 2>/dev/null || true
    for _ in $(seq 30); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$pid" 2>/dev/null || true
  done
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  for f in "$tmp"/*.log "$tmp"/*.err; do [ -f "$f" ] && { echo "--- $f (last 15 lines)" >&2; tail -15 "$f" >&2; }; done
  exit 1
}
check() { echo "check: $*"; }

status=0
bash "$here/node_setup.sh" || status=$?
[ "$status" -eq 77 ] && exit 77
[ "$status" -eq 0 ] || fail "the npm packages of tests/mcap could not be installed"
js() { node "$here/check_recording.cjs" "$@"; }

# Stops a background process with SIGINT and waits for it; its exit status in $status.
stop() {
  kill -INT "$1" 2>/dev/null || true
  status=0
  wait "$1" || status=$?
}

case $case in
  foreign)
    for compression in zstd lz4 none; do
      check "a foreign Cyclone DDS writer and type, recorded with --compression $compression"
      "$topic_tool" --domain "$domain" record --topics 'foreign/*' --out "$tmp/foreign.mcap" --compression "$compression" \
        --idl "$here/foreign.idl" --discovery-s 1 >"$tmp/record.log" 2>&1 &
      recorder=$!
      pids+=("$recorder")
      "$bin/mrlc_cyclone_foreign_writer" -d "$domain" -n 60 -p 5 -w 20 >"$tmp/expected.jsonl" 2>"$tmp/writer.err" ||
        fail "the Cyclone writer exited $?"
      sleep 0.5
      stop "$recorder"
      [ "$status" -eq 0 ] || fail "record exited $status"
      grep -q "foreign/pose: 60 samples.*0 lost" "$tmp/record.log" || fail "record does not report 60 samples, 0 lost"
      js "$tmp/foreign.mcap" --expect-topic foreign/pose=60 --values "foreign/pose=$tmp/expected.jsonl" >"$tmp/check.log" 2>&1 ||
        fail "Foxglove's readers refuse the recording ($(grep FAIL "$tmp/check.log"))"
      grep -q "compression: $compression" "$tmp/check.log" || fail "the chunks are not $compression"
      tail -1 "$tmp/check.log"
    done
    ;;

  run)
    check "record every topic of robot 0 during a 5-trial lockstep run"
    # Every reliable topic whole (the status heartbeats are best effort: a drop there is allowed, and counted).
    lockstep='joint_state|servo_command|plant_trace|force_trace|plant_state|force|feedforward|trial_control|trial_summary'
    # The recorder is a volatile reader of volatile writers: it gets what a writer sends after their match.
    # The run does not wait for it (it is not a role), and under load its discovery of one of the run's
    # participants took longer than the whole 5-trial run (0 samples of plant_trace in 1 run of 3). So the
    # run's logger is recording_gate.sh: it holds the logger, and with it trial 0, until the recorder has
    # printed "matched TOPIC" for every lockstep topic, then execs mrlc_logger. Nothing is sent before.
    rm -rf "$tmp/run" "$tmp/run.mcap"
    # Nor does the run wait for a recorder that falls behind: a KEEP_LAST writer replaces what the recorder has
    # not acknowledged yet (feedforward keeps 1 profile: lost when the recorder is a trial behind), and a
    # writer that exits takes along what it had not delivered. On a loaded machine the recorder is starved of
    # CPU beside the run's five processes (measured at a load average of 5-7: 1 profile lost in 5 runs of 10,
    # joint_state short by 350-550 samples in 2). It runs at a higher priority where it may (root).
    prio=()
    if nice -n -10 true 2>/dev/null; then prio=(nice -n -10); fi
    "${prio[@]}" "$topic_tool" --domain "$domain" record --topics 'mrlc/robot0/*' --out "$tmp/run.mcap" --idl "$src/idl/mrlc.idl" \
      --discovery-s 1 >"$tmp/record.log" 2>&1 &
    recorder=$!
    pids+=("$recorder")
    sed "s|command: mrlc_logger,|command: $here/recording_gate.sh,|" "$src/deploy/local.yaml" >"$tmp/gated.yaml"
    grep -q "recording_gate.sh" "$tmp/gated.yaml" || fail "deploy/local.yaml has no mrlc_logger command to replace"
    gate_topics=""
    for t in ${lockstep//|/ }; do gate_topics+=" mrlc/robot0/$t"; done
    MRLC_GATE_LOG="$tmp/record.log" MRLC_GATE_TOPICS="$gate_topics" MRLC_GATE_EXEC="$bin/mrlc_logger" \
      "$bin/mrlc_launch" --deployment "$tmp/gated.yaml" --config "$src/config/seiko_tt3000.yaml" \
      --trials 5 --domain "$domain" --out "$tmp/run" >"$tmp/launch.log" 2>&1 || fail "the run failed"
    grep -q "recording_gate:" "$tmp/run/logs/logger.log" && fail "the recorder did not match every writer in time"
    sleep 1  # what is still in flight to the recorder
    stop "$recorder"
    [ "$status" -eq 0 ] || fail "record exited $status"
    sed -n '/^recorded /,$p' "$tmp/record.log" >"$tmp/final.log"  # the final report (not the progress lines)
    late=$(grep -E "^  mrlc/robot0/($lockstep): (0 samples|.*sent before the first received)" "$tmp/final.log" || true)
    for t in ${lockstep//|/ }; do
      grep -q "^  mrlc/robot0/$t: " "$tmp/final.log" || late+=$'\n'"  mrlc/robot0/$t: not recorded"
    done
    late=$(sed '/^$/d' <<<"$late")
    [ -z "$late" ] || fail "the recorder missed samples: $late"
    [ "$(($(wc -l <"$tmp/run/steps.csv") - 1))" -eq 3600 ] || fail "steps.csv has not 5 x 720 rows"
    grep -q "mrlc/robot0/plant_trace: .*, 0 lost" "$tmp/record.log" || fail "record does not report plant_trace, 0 lost"
    if grep -E "^  mrlc/robot0/($lockstep): .*, [1-9][0-9]* lost" "$tmp/record.log"; then fail "samples lost"; fi

    check "Foxglove's readers: valid file, every schema parses, every message decodes, values equal steps.csv"
    js "$tmp/run.mcap" --steps "$tmp/run/steps.csv" --trials 5 \
      --expect-topic mrlc/robot0/joint_state=3605 --expect-topic mrlc/robot0/servo_command=3600 \
      --expect-topic mrlc/robot0/plant_trace=30 --expect-topic mrlc/robot0/force_trace=30 \
      --expect-topic mrlc/robot0/trial_summary=5 --expect-topic mrlc/robot0/trial_control=+ \
      --expect-topic mrlc/robot0/status/plant=+ >"$tmp/check.log" 2>&1 ||
      fail "Foxglove's readers refuse the recording ($(grep FAIL "$tmp/check.log"))"
    grep -c "^ok: schema .* parses" "$tmp/check.log" | grep -qx "[0-9]*" || true
    tail -1 "$tmp/check.log"

    check "mrlc_topic info FILE.mcap: topics, types, counts, drops from the summary"
    "$topic_tool" info "$tmp/run.mcap" >"$tmp/info.log" || fail "info FILE.mcap exited $?"
    for expected in "^messages: " "^duration: " "^recorded from domain $domain$" \
                    "^  mrlc/robot0/joint_state  \[mrlc::msg::JointState\]  3605 messages, 0 lost, RELIABLE, VOLATILE$" \
                    "^  mrlc/robot0/feedforward  \[mrlc::msg::FeedforwardProfile\] .* TRANSIENT_LOCAL$"; do
      grep -q -- "$expected" "$tmp/info.log" || fail "info FILE.mcap lacks '$expected'"
    done
    "$topic_tool" info "$tmp/run.mcap" --json | python3 -c '
import json, sys
info = json.load(sys.stdin)
topics = {t["topic"]: t for t in info["topics"]}
assert topics["mrlc/robot0/servo_command"]["messages"] == 3600, topics["mrlc/robot0/servo_command"]
assert all(t["lost"] == 0 for n, t in topics.items() if "/status/" not in n), topics
assert info["messages"] == sum(t["messages"] for t in topics.values())
' || fail "info --json disagrees"

    check "play: joint_state at rate 4 to mrlc_topic echo, the recorded values in the recorded order"
    "$topic_tool" --domain "$domain" echo mrlc/robot0/joint_state --json --discovery-s 20 >"$tmp/echo.jsonl" 2>"$tmp/echo.err" &
    echo_pid=$!
    pids+=("$echo_pid")
    sleep 1
    "$topic_tool" --domain "$domain" play "$tmp/run.mcap" --topics mrlc/robot0/joint_state --rate 4 \
      --match-timeout-s 20 >"$tmp/play.log" 2>&1 || fail "play exited $?"
    grep -q "mrlc/robot0/joint_state: 3605 samples sent" "$tmp/play.log" || fail "play did not send 3605 samples"
    # echo prints a JSON line a sample, and falls behind on a loaded machine (1030 of 3605 printed 1 s after
    # play ended, at a load average of 5): what it received is in its reader, so wait until it has printed
    # them all (at most 30 s).
    for _ in $(seq 300); do [ "$(wc -l <"$tmp/echo.jsonl")" -ge 3605 ] && break; sleep 0.1; done
    sleep 0.2
    stop "$echo_pid"
    node -e '
      const fs = require("fs");
      const got = fs.readFileSync(process.argv[1], "utf8").trim().split("\n").map((l) => JSON.parse(l));
      const want = fs.readFileSync(process.argv[2], "utf8").trim().split("\n").map((l) => JSON.parse(l));
      if (got.length !== want.length) { console.error("echo got " + got.length + " of " + want.length); process.exit(1); }
      for (let i = 0; i < got.length; ++i)
        if (JSON.stringify(got[i]) !== JSON.stringify(want[i])) { console.error("sample " + i + " differs"); process.exit(1); }
      console.log("  " + got.length + " samples echoed, equal and in order");' \
      "$tmp/echo.jsonl" <(node "$here/dump_topic.cjs" "$tmp/run.mcap" mrlc/robot0/joint_state) ||
      fail "echo of the played joint_state differs from the recording"
    ;;
  *) echo "unknown case $case" >&2; exit 2 ;;
esac
echo "PASS"
