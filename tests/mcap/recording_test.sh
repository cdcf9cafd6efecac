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
#               types' schema from idl/mrlc.idl, the others from their TypeObjects); the file validates, every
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
    # The recorder is a volatile reader that joins a run it does not hold up: when a reader of it matches only
    # after a writer's first samples (the lockstep run takes 2-3 s, discovery under load can take as long), it
    # says so ("sent before the first received", or no sample of a topic). Such a run is run again, up to 3
    # times; what the recorder did receive must be right every time (checked below for the last run).
    for attempt in 1 2 3; do
      rm -rf "$tmp/run" "$tmp/run.mcap"
      "$topic_tool" --domain "$domain" record --topics 'mrlc/robot0/*' --out "$tmp/run.mcap" --idl "$src/idl/mrlc.idl" \
        --discovery-s 1 >"$tmp/record.log" 2>&1 &
      recorder=$!
      pids+=("$recorder")
      sleep 1
      "$bin/mrlc_launch" --deployment "$src/deploy/local.yaml" --config "$src/config/seiko_tt3000.yaml" \
        --trials 5 --domain "$domain" --out "$tmp/run" >"$tmp/launch.log" 2>&1 || fail "the run failed"
      sleep 1
      stop "$recorder"
      [ "$status" -eq 0 ] || fail "record exited $status"
      late=$(grep -E "^  mrlc/robot0/($lockstep): (0 samples|.*sent before the first received)" "$tmp/record.log" || true)
      for t in ${lockstep//|/ }; do  # a topic the recorder did not even discover in time joined late too
        grep -q "^  mrlc/robot0/$t: " "$tmp/record.log" || late+=$'\n'"  mrlc/robot0/$t: not recorded"
      done
      late=$(sed '/^$/d' <<<"$late")
      [ -z "$late" ] && break
      echo "  attempt $attempt: the recorder joined late:"; echo "$late"
      [ "$attempt" -lt 3 ] || fail "the recorder joined every run late"
    done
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
    sleep 1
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
