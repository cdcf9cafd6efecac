#!/usr/bin/env bash
# End to end: the logger's run.mcap (recording.mcap: true) read by Foxglove's own libraries
# (check_recording.cjs: @mcap/core, @foxglove/omgidl-parser, @foxglove/omgidl-serialization, under Node).
#
#   logger_recording_test.sh BIN_DIR SOURCE_DIR DOMAIN [CASE...]   CASE: run compression kill resume cost (default: all)
#
# run:  a 5-trial lockstep run with --set recording.mcap=true. run.mcap passes the stream and the indexed
#       reader's validation, every schema parses, every message decodes; plant_trace (measured and true state,
#       true force, command, feedforward) and force_trace (measured force) equal steps.csv exactly, every
#       step; each topic has exactly what its writer sent (30 chunks of each trace, 5 profiles and summaries,
#       10 trial controls; sequence numbers 1..n, none missing), the Metadata record and metadata.yaml's mcap
#       block count the same, and that equals what the logger received (metadata.yaml's samples block);
#       both count 0 samples lost on every topic, the gaps the file's sequence numbers show.
# compression: 2-trial runs with recording.mcap_compression lz4 and none: the chunks are so compressed,
#       metadata.yaml says so, and Foxglove's readers read them and find steps.csv in them.
# kill: the logger killed by SIGKILL mid-run: run.mcap has no summary, yet the stream reader reads it, and its
#       chunks hold every step of every trial that steps.csv holds; mrlc_topic info reads it from its start
#       (it says so) and counts the same messages as @mcap/core's stream reader.
# resume: the same killed run, then mrlc_launch --resume: the new run.mcap starts with the earlier part's
#       messages of the trials before the resume (carried over from run.until-trial-K.mcap, which stays) and
#       holds the whole run: Foxglove's readers find all of steps.csv in it, each trace chunk once;
#       metadata.yaml says what was carried over, from the file cut short.
# cost: a 20-trial run's run.mcap is under 2x its steps.csv (both printed), and the wall time of the run
#       with and without recording, the median of 3 interleaved runs each (printed, not asserted).
# Exit 77 only when npm cannot reach its registry (node_setup.sh says so). What it starts is stopped by pid,
# and its directory removed, on exit, pass or fail.
set -euo pipefail

bin=$1 src=$2 domain=$3
shift 3
cases=("$@")
[ ${#cases[@]} -gt 0 ] || cases=(run compression kill resume cost)
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
tmp=$(mktemp -d)
pids=()

cleanup() {
  for pid in "${pids[@]}"; do
    kill -TERM "$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$pid" 2>/dev/null || true
  done
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  for f in "$tmp"/*.log "$tmp"/*/logs/*.log; do [ -f "$f" ] && { echo "--- $f (last 15 lines)" >&2; tail -15 "$f" >&2; }; done
  exit 1
}
check() { echo "check: $*"; }

status=0
bash "$here/node_setup.sh" || status=$?
[ "$status" -eq 77 ] && exit 77
[ "$status" -eq 0 ] || fail "the npm packages of tests/mcap could not be installed"

# launch OUT TRIALS [ARGS...]: a lockstep run of the five processes on this test's domain.
launch() {
  local out=$1 trials=$2
  shift 2
  "$bin/mrlc_launch" --deployment "$src/deploy/local.yaml" --config "$src/config/seiko_tt3000.yaml" \
    --trials "$trials" --domain "$domain" --out "$out" "$@"
}
# chunks of a trace per trial: the states j = 0..N in chunks of 128 steps
steps=$(awk '$1 == "steps:" { print $2; exit }' "$src/config/seiko_tt3000.yaml")
chunks=$(( (steps + 1 + 127) / 128 ))
t=mrlc/robot0

for case in "${cases[@]}"; do
  case $case in
    run)
      check "a 5-trial run recorded by the logger into run.mcap"
      launch "$tmp/run" 5 --set recording.mcap=true >"$tmp/launch.log" 2>&1 || fail "the run failed"
      [ -f "$tmp/run/run.mcap" ] || fail "no run.mcap in the run directory"
      [ "$(($(wc -l <"$tmp/run/steps.csv") - 1))" -eq $((5 * steps)) ] || fail "steps.csv has not 5 x $steps rows"

      check "Foxglove's readers: valid, every schema parses, every message decodes, plant_trace and force_trace equal steps.csv"
      node "$here/check_recording.cjs" "$tmp/run/run.mcap" --steps "$tmp/run/steps.csv" --trials 5 \
        --steps-topics plant_trace,force_trace --true-state-measured \
        --expect-topic $t/plant_trace=$((5 * chunks)) --expect-topic $t/force_trace=$((5 * chunks)) \
        --expect-topic $t/feedforward=5 --expect-topic $t/trial_summary=5 --expect-topic $t/trial_control=10 \
        --expect-topic $t/status/plant=+ --expect-topic $t/status/servo=+ --expect-topic $t/status/force_sensor=+ \
        --expect-topic $t/status/learner=+ \
        --contiguous $t/plant_trace --contiguous $t/force_trace --contiguous $t/feedforward \
        --contiguous $t/trial_summary --contiguous $t/trial_control \
        --metadata-counts mrlc_logger >"$tmp/check.log" 2>&1 ||
        fail "Foxglove's readers refuse run.mcap ($(grep FAIL "$tmp/check.log"))"
      grep -q "compression: zstd" "$tmp/check.log" || fail "the chunks are not zstd"
      tail -1 "$tmp/check.log"

      check "metadata.yaml: the mcap block counts what the logger received, the file as it is on disk"
      python3 - "$tmp/run/metadata.yaml" "$tmp/run/run.mcap" <<'EOF' || fail "metadata.yaml's mcap block disagrees"
import os, sys, yaml
meta = yaml.safe_load(open(sys.argv[1]))
mcap = meta["mcap"]
assert mcap["status"] == "closed" and mcap["file"] == "run.mcap", mcap
assert mcap["bytes"] == os.path.getsize(sys.argv[2]), (mcap["bytes"], os.path.getsize(sys.argv[2]))
for topic, counts in meta["samples"].items():
    assert mcap["messages"][topic] == counts["received"], (topic, mcap["messages"][topic], counts)
    assert counts["rejected"] == 0, (topic, counts)
assert all(mcap["messages"]["status/" + r] > 0 for r in ("plant", "servo", "force_sensor", "learner")), mcap
assert set(mcap["lost"]) == set(mcap["messages"]) and not any(mcap["lost"].values()), mcap["lost"]
print("  " + ", ".join(f"{k} {v}" for k, v in mcap["messages"].items()))
EOF
      ;;

    compression)
      for compression in lz4 none; do
        check "recording.mcap_compression=$compression: chunks so compressed, read by Foxglove's readers"
        launch "$tmp/$compression" 2 --set recording.mcap=true --set recording.mcap_compression=$compression \
          >"$tmp/launch.log" 2>&1 || fail "the run failed"
        node "$here/check_recording.cjs" "$tmp/$compression/run.mcap" --steps "$tmp/$compression/steps.csv" --trials 2 \
          --steps-topics plant_trace,force_trace --true-state-measured --metadata-counts mrlc_logger \
          >"$tmp/check.log" 2>&1 || fail "Foxglove's readers refuse run.mcap ($(grep FAIL "$tmp/check.log"))"
        grep -q "compression: $compression\$" "$tmp/check.log" || fail "the chunks are not $compression ($(grep compression: "$tmp/check.log"))"
        grep -q "compression: $compression\$" "$tmp/$compression/metadata.yaml" || fail "metadata.yaml does not say $compression"
        echo "  $(stat -c %s "$tmp/$compression/run.mcap") bytes for 2 trials"
      done
      ;;

    kill)
      check "the logger killed by SIGKILL mid-run: run.mcap without summary, readable up to the cut"
      (exec "$bin/mrlc_launch" --deployment "$src/deploy/local.yaml" --config "$src/config/seiko_tt3000.yaml" \
        --trials 50 --domain "$domain" --out "$tmp/kill" --set recording.mcap=true) >"$tmp/kill-launch.log" 2>&1 &
      launcher=$!  # mrlc_launch itself (exec): the roles are its children
      pids+=("$launcher")
      for _ in $(seq 600); do  # until 3 trials are in steps.csv (at most 60 s)
        [ -f "$tmp/kill/steps.csv" ] && [ "$(wc -l <"$tmp/kill/steps.csv")" -gt $((3 * steps)) ] && break
        sleep 0.1
      done
      [ "$(wc -l <"$tmp/kill/steps.csv")" -gt $((3 * steps)) ] || fail "the run did not write 3 trials"
      logger=$(pgrep -P "$launcher" -x mrlc_logger) || fail "no mrlc_logger child of the launcher"
      kill -KILL "$logger"
      status=0
      wait "$launcher" || status=$?
      [ "$status" -ne 0 ] || fail "the launcher says a run whose logger was killed succeeded"
      # steps.csv as it was left: whole trials (its trailing part of one cut short, if any, left out)
      written=$(( ($(wc -l <"$tmp/kill/steps.csv") - 1) / steps ))
      head -n $((written * steps + 1)) "$tmp/kill/steps.csv" >"$tmp/kill-steps.csv"
      node "$here/check_recording.cjs" "$tmp/kill/run.mcap" --no-summary --steps "$tmp/kill-steps.csv" \
        --trials "$written" --steps-topics plant_trace,force_trace >"$tmp/kill-check.log" 2>&1 ||
        fail "the cut run.mcap does not read ($(grep FAIL "$tmp/kill-check.log"))"
      echo "  killed after $written trials in steps.csv: $(grep -o '[0-9]* messages in the complete chunks' "$tmp/kill-check.log")," \
           "$(stat -c %s "$tmp/kill/run.mcap") bytes"
      check "mrlc_topic info reads the cut file from its start and counts what the stream reader read"
      "$bin/mrlc_topic" info "$tmp/kill/run.mcap" >"$tmp/kill-info.out" 2>"$tmp/kill-info.log" ||
        fail "mrlc_topic info refuses the cut run.mcap"
      grep -q "^cut short: .*read from the start" "$tmp/kill-info.out" || fail "mrlc_topic info does not say the file is cut short"
      read_by_node=$(grep -o '[0-9]* messages in the complete chunks' "$tmp/kill-check.log" | cut -d' ' -f1)
      [ "$(awk '$1 == "messages:" { print $2 }' "$tmp/kill-info.out")" = "$read_by_node" ] ||
        fail "mrlc_topic info counts $(awk '$1 == "messages:" { print $2 }' "$tmp/kill-info.out") messages, @mcap/core $read_by_node"
      ;;

    resume)
      check "the logger killed by SIGKILL mid-run, then mrlc_launch --resume: run.mcap holds the whole run"
      n=12  # trials: enough that the run is still going when the poll sees trial 3 written
      (exec "$bin/mrlc_launch" --deployment "$src/deploy/local.yaml" --config "$src/config/seiko_tt3000.yaml" \
        --trials "$n" --domain "$domain" --out "$tmp/resume" --set recording.mcap=true) >"$tmp/resume-launch.log" 2>&1 &
      launcher=$!
      pids+=("$launcher")
      for _ in $(seq 600); do
        [ -f "$tmp/resume/steps.csv" ] && [ "$(wc -l <"$tmp/resume/steps.csv")" -gt $((3 * steps)) ] && break
        sleep 0.1
      done
      logger=$(pgrep -P "$launcher" -x mrlc_logger) || fail "no mrlc_logger child of the launcher"
      kill -KILL "$logger"
      wait "$launcher" || true
      "$bin/mrlc_launch" --resume --deployment "$src/deploy/local.yaml" --config "$src/config/seiko_tt3000.yaml" \
        --trials "$n" --domain "$domain" --out "$tmp/resume" --set recording.mcap=true \
        >"$tmp/resume-again.log" 2>&1 || fail "mrlc_launch --resume failed"
      [ "$(($(wc -l <"$tmp/resume/steps.csv") - 1))" -eq $((n * steps)) ] || fail "steps.csv has not $n x $steps rows"
      earlier=$(cd "$tmp/resume" && ls run.until-trial-*.mcap) || fail "the earlier part's run.mcap was not kept"
      resumed_at=${earlier#run.until-trial-}
      resumed_at=${resumed_at%.mcap}
      echo "  resumed at trial $resumed_at; the earlier part $earlier kept"
      node "$here/check_recording.cjs" "$tmp/resume/run.mcap" --steps "$tmp/resume/steps.csv" --trials "$n" \
        --steps-topics plant_trace,force_trace --true-state-measured \
        --expect-topic $t/plant_trace=$((n * chunks)) --expect-topic $t/force_trace=$((n * chunks)) \
        --expect-topic $t/feedforward=$n --expect-topic $t/trial_summary=$n \
        --metadata-counts mrlc_logger >"$tmp/resume-check.log" 2>&1 ||
        fail "Foxglove's readers refuse the resumed run.mcap, or it is not the whole run ($(grep FAIL "$tmp/resume-check.log"))"
      python3 - "$tmp/resume/metadata.yaml" "$earlier" "$resumed_at" <<'EOF' || fail "metadata.yaml does not say what was carried over"
import sys, yaml
c = yaml.safe_load(open(sys.argv[1]))["mcap"]["carried_over"]
assert c["from"] == sys.argv[2] and c["before_trial"] == int(sys.argv[3]) and c["messages"] > 0, c
assert c.get("note", "").startswith("read up to the cut"), c  # the killed logger's file has no summary
print(f"  {c['messages']} messages of trials 0-{c['before_trial'] - 1} carried over from {c['from']}")
EOF
      ;;

    cost)
      check "a 20-trial run: run.mcap under 2x steps.csv; wall time with and without recording (3 interleaved runs each)"
      with=() without=()
      for i in 1 2 3; do
        for mode in true false; do
          rm -rf "$tmp/cost-$mode"
          start=$(date +%s.%N)
          launch "$tmp/cost-$mode" 20 --set recording.mcap=$mode >"$tmp/cost.log" 2>&1 || fail "a 20-trial run failed"
          wall=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }')
          [ "$mode" = true ] && with+=("$wall") || without+=("$wall")
          [ "$mode" = true ] || [ ! -e "$tmp/cost-$mode/run.mcap" ] || fail "run.mcap written with recording off"
        done
        if [ "$i" -eq 1 ]; then
          mcap=$(stat -c %s "$tmp/cost-true/run.mcap")
          csv=$(stat -c %s "$tmp/cost-true/steps.csv")
          echo "  20 trials: run.mcap $mcap bytes, steps.csv $csv bytes (run.mcap $(awk -v a="$mcap" -v b="$csv" 'BEGIN { printf "%.2f", a / b }') x steps.csv)"
          [ "$mcap" -lt $((2 * csv)) ] || fail "run.mcap ($mcap B) is not under 2x steps.csv ($csv B)"
          cmp -s "$tmp/cost-true/steps.csv" "$tmp/cost-false/steps.csv" || fail "recording changed steps.csv"
        fi
      done
      median() { printf '%s\n' "$@" | sort -g | sed -n 2p; }
      m_with=$(median "${with[@]}") m_without=$(median "${without[@]}")
      echo "  wall time of mrlc_launch, 20 trials: median $m_with s with recording (${with[*]}), $m_without s without" \
           "(${without[*]}): x$(awk -v a="$m_with" -v b="$m_without" 'BEGIN { printf "%.3f", a / b }')"
      echo "  load average: $(cut -d' ' -f1-3 /proc/loadavg)"
      ;;
    *) echo "unknown case $case" >&2; exit 2 ;;
  esac
done
echo "PASS"
