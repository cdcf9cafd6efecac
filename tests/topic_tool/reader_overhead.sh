#!/usr/bin/env bash
# What mrlc_topic costs the lockstep run it watches (a measurement, not a ctest test): the distributed
# experiment without a tool, with `mrlc_topic echo --json` and with `mrlc_topic hz` on one topic: by
# default joint_state, the plant's writer on the closed loop (every step: one more delivery on the
# critical path); plant_trace is the same data off the loop, in chunks of 128 steps.
# Conditions interleave, so a change of the machine's load spreads over all of them.
#
#   tests/topic_tool/reader_overhead.sh BIN_DIR SOURCE_DIR [DOMAIN] [REPEATS] [TRIALS] [TOPIC]
#
# TOPIC: joint_state (default) or any leaf of mrlc/robot0/, e.g. plant_trace (off the closed loop).
# MRLC_TOOL_ARGS adds options to the tool (e.g. --reliability best_effort), MRLC_TOOL_PREFIX a command
# before it (e.g. nice -n 19). MRLC_CONDITIONS chooses the conditions (default "none echo hz"); "record" is
# `mrlc_topic record --topics mrlc/robot0/TOPIC` to an MCAP file, TOPIC then a glob: '*_trace' records both
# traces, e.g. MRLC_CONDITIONS="none record" tests/topic_tool/reader_overhead.sh build/bin . 191 5 60 '*_trace'.
# "serve" is `mrlc_topic serve` on 127.0.0.1:MRLC_SERVE_PORT (default 18767) with one Foxglove client
# (tests/foxglove/foxglove_client.cjs count, @foxglove/ws-protocol under Node, tests/mcap's npm packages)
# subscribed to both traces and trial_summary; TOPIC is then ignored: e.g.
# MRLC_CONDITIONS="none serve" tests/topic_tool/reader_overhead.sh build/bin . 191 5 60. For serve the tool's
# max RSS (VmHWM) is printed too.
#
# Per run: experiment_wall_s (learner_timing.yaml: START of trial 0 to the end of the last trial), the
# CPU time of the five roles (user + system, from the launcher's reaped children), the tool's own CPU
# time and the share of the run's joint states it received (the tool attaches while the run starts up: a
# run it joined late, under 95 %, does not count). Then per condition the medians of the counted runs, and
# their ratio to the run without a tool.
set -uo pipefail

bin=$1 src=$2 domain=${3:-191} repeats=${4:-5} trials=${5:-60} topic=${6:-joint_state}
conditions=${MRLC_CONDITIONS:-none echo hz}
case $topic in
  plant_trace|force_trace) per_trial=6 ;;  # chunks of 128 of the 721 states
  '*_trace') per_trial=12 ;;               # both traces (record only)
  *) per_trial=721 ;;
esac
case " $conditions " in *" serve "*) per_trial=13 ;; esac  # serve: both traces and trial_summary
serve_port=${MRLC_SERVE_PORT:-18767}
if [[ " $conditions " == *" serve "* ]]; then
  bash "$src/tests/mcap/node_setup.sh" || { echo "reader_overhead: the npm packages of tests/mcap are missing" >&2; exit 1; }
fi
tmp=$(mktemp -d)
tool_pid="" launcher_pid="" client_pid=""
cleanup() {
  [ -n "$client_pid" ] && kill -TERM "$client_pid" 2>/dev/null
  [ -n "$tool_pid" ] && kill -TERM "$tool_pid" 2>/dev/null
  [ -n "$launcher_pid" ] && kill -TERM "$launcher_pid" 2>/dev/null
  wait 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT

ticks=$(getconf CLK_TCK)
for rep in $(seq "$repeats"); do
  for cond in $conditions; do
    run="$tmp/$cond-$rep" tool_pid=""
    case $cond in
      echo) ${MRLC_TOOL_PREFIX:-} "$bin/mrlc_topic" echo "mrlc/robot0/$topic" --json ${MRLC_TOOL_ARGS:-} --domain "$domain" --discovery-s 30 >"$run.out" 2>&1 &
            tool_pid=$! ;;
      record) ${MRLC_TOOL_PREFIX:-} "$bin/mrlc_topic" --domain "$domain" --discovery-s 30 record --topics "mrlc/robot0/$topic" \
              --out "$run.mcap" --progress-s 0 ${MRLC_TOOL_ARGS:-} >"$run.out" 2>&1 &
            tool_pid=$! ;;
      serve) ${MRLC_TOOL_PREFIX:-} "$bin/mrlc_topic" --domain "$domain" serve --port "$serve_port" ${MRLC_TOOL_ARGS:-} >"$run.serve" 2>&1 &
            tool_pid=$!
            for _ in $(seq 100); do grep -q "serving domain" "$run.serve" 2>/dev/null && break; sleep 0.1; done
            NODE_PATH="$src/tests/mcap/node_modules" node "$src/tests/foxglove/foxglove_client.cjs" count \
              "ws://127.0.0.1:$serve_port" plant_trace force_trace trial_summary >"$run.out" 2>&1 &
            client_pid=$! ;;
      hz)   ${MRLC_TOOL_PREFIX:-} "$bin/mrlc_topic" hz "mrlc/robot0/$topic" --json ${MRLC_TOOL_ARGS:-} --domain "$domain" --discovery-s 30 >"$run.out" 2>&1 &
            tool_pid=$! ;;
    esac
    # The launcher under python, whose RUSAGE_CHILDREN then holds the roles' CPU time.
    python3 -c 'import resource, subprocess, sys
rc = subprocess.call(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
r = resource.getrusage(resource.RUSAGE_CHILDREN)
print("%.2f %d" % (r.ru_utime + r.ru_stime, rc))' \
      "$bin/mrlc_launch" --deployment "$src/deploy/local.yaml" --config "$src/config/seiko_tt3000.yaml" \
      --trials "$trials" --domain "$domain" --out "$run" >"$run.cpu" &
    launcher_pid=$!
    wait "$launcher_pid"
    launcher_pid=""
    tool_cpu=0 samples=0 rss=""
    if [ -n "$tool_pid" ]; then
      tool_cpu=$(awk -v t="$ticks" '{ printf "%.2f", ($14 + $15) / t }' "/proc/$tool_pid/stat")
      [ "$cond" = serve ] && rss=" tool_max_rss_kB=$(awk '$1 == "VmHWM:" { print $2 }' "/proc/$tool_pid/status")"
      if [ -n "$client_pid" ]; then
        sleep 0.5  # what is still in flight to the client
        kill -INT "$client_pid"
        wait "$client_pid"
        client_pid=""
      fi
      kill -INT "$tool_pid"
      wait "$tool_pid"
      tool_pid=""
      if [ "$cond" = echo ]; then samples=$(grep -c '^{' "$run.out")
      elif [ "$cond" = serve ]; then samples=$(awk '$1 == "received" { print $2 }' "$run.out")
      elif [ "$cond" = record ]; then samples=$(awk '$2 ~ /^[0-9]+$/ && $3 == "samples," { n += $2 } END { print n + 0 }' "$run.out")
      else samples=$(grep '^{' "$run.out" | tail -1 | python3 -c 'import json, sys; print(json.loads(sys.stdin.read() or "{}").get("samples", 0))')
      fi
    fi
    share=$(awk -v n="$samples" -v t="$trials" -v p="$per_trial" 'BEGIN { printf "%.2f", n / (t * p) }')
    read -r roles_cpu status <"$run.cpu"
    wall=$(awk '$1 == "experiment_wall_s:" { print $2 }' "$run/learner_timing.yaml" 2>/dev/null)
    outcome=$([ "$status" = 0 ] && echo complete || echo failed)
    echo "$cond $rep $outcome wall_s=${wall:-nan} roles_cpu_s=$roles_cpu tool_cpu_s=$tool_cpu received=$samples share=$share${rss} load=$(cut -d' ' -f1 /proc/loadavg)" |
      tee -a "$tmp/runs.txt"
  done
done

python3 - "$tmp/runs.txt" $conditions <<'EOF'
import statistics, sys
runs = {}
for line in open(sys.argv[1]):
    cond, _, outcome, *fields = line.split()
    f = dict(kv.split("=") for kv in fields)
    counted = outcome == "complete" and (cond == "none" or float(f["share"]) >= 0.95)
    runs.setdefault(cond, []).append((counted, float(f["wall_s"]), float(f["roles_cpu_s"]), float(f["tool_cpu_s"]),
                                      int(f.get("tool_max_rss_kB", 0))))
def medians(cond):
    done = [r for r in runs[cond] if r[0]]
    if not done:
        return len(done), float("nan"), float("nan")
    return len(done), statistics.median(r[1] for r in done), statistics.median(r[2] for r in done)
_, base_wall, base_cpu = medians("none")
for cond in sys.argv[2:]:
    n, wall, cpu = medians(cond)
    tool = [r for r in runs[cond] if r[0]]
    extra = ""
    if cond != "none" and tool:
        extra = ", the tool's CPU %.2f s" % statistics.median(r[3] for r in tool)
        if any(r[4] for r in tool):
            extra += ", its max RSS %.1f MiB" % (max(r[4] for r in tool) / 1024)
    print("%-5s %d/%d counted: median wall %.2f s (x%.2f), roles' CPU %.2f s (x%.2f)%s"
          % (cond, n, len(runs[cond]), wall, wall / base_wall, cpu, cpu / base_cpu, extra))
EOF
