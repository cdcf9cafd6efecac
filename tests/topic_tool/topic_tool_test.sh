#!/usr/bin/env bash
# End to end: mrlc_topic against the five real processes, launched by mrlc_launch on a private domain in
# realtime mode at a known rate (joint_state at 200 Hz), so that what it prints can be checked against
# what was published: the logger's steps.csv, the launcher's process ids, the configured rate.
#
#   topic_tool_test.sh BIN_DIR SOURCE_DIR DOMAIN
#
# Everything it starts is stopped, and its temporary directory removed, on exit, pass or fail.
set -euo pipefail

bin=$1 src=$2 domain=$3
topic_tool="$bin/mrlc_topic"
tmp=$(mktemp -d)
launcher_pid=""
background_pids=()
rate_Hz=200

cleanup() {
  for pid in "${background_pids[@]}"; do
    kill -TERM "$pid" 2>/dev/null || true
    for _ in $(seq 20); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$pid" 2>/dev/null || true
  done
  if [ -n "$launcher_pid" ] && kill -0 "$launcher_pid" 2>/dev/null; then
    # Its roles die with it (PR_SET_PDEATHSIG); SIGTERM first so they end cleanly.
    roles=$(pgrep -P "$launcher_pid" || true)
    kill -TERM "$launcher_pid" 2>/dev/null || true
    for _ in $(seq 30); do kill -0 "$launcher_pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$launcher_pid" 2>/dev/null || true
    for pid in $roles; do kill -KILL "$pid" 2>/dev/null || true; done
  fi
  rm -rf "$tmp"
}
trap cleanup EXIT

fail() {
  echo "FAIL: $*" >&2
  for f in "$tmp"/*.log "$tmp"/*.out; do [ -f "$f" ] && { echo "--- $f (last 20 lines)" >&2; tail -20 "$f" >&2; }; done
  exit 1
}
check() { echo "check: $*"; }
# Waits (up to 20 s) until the logger has written trial $1 to summary.csv: steps.csv gets a trial whole.
wait_for_recorded() {
  for _ in $(seq 200); do
    [ -f "$tmp/run/summary.csv" ] && [ "$(($(wc -l <"$tmp/run/summary.csv") - 1))" -gt "$1" ] && return 0
    sleep 0.1
  done
}

# Runs mrlc_topic on the test domain with a time limit; its exit status is in $status.
topic() {
  status=0
  timeout 30 "$topic_tool" "$@" --domain "$domain" || status=$?
}

check "command line: --help exits 0, bad arguments exit 2"
"$topic_tool" --help >"$tmp/help.out" || fail "--help exited $?"
grep -q "echo" "$tmp/help.out" && grep -q "hz" "$tmp/help.out" || fail "--help does not name the subcommands"
for args in "" "bogus" "echo" "hz mrlc/x --count -1" "list --domain 999" "echo x --filter nofield" "list --transport tcp"; do
  status=0
  # shellcheck disable=SC2086
  timeout 30 "$topic_tool" $args --domain "$domain" >/dev/null 2>"$tmp/err.out" || status=$?
  [ "$status" -eq 2 ] || fail "'mrlc_topic $args' exited $status, not 2"
done

check "an empty domain: unknown topic after the discovery time, exit 1 and a message"
topic echo mrlc/robot0/joint_state --discovery-s 1 >"$tmp/none.out" 2>"$tmp/none.err"
[ "$status" -eq 1 ] || fail "echo of an unknown topic exited $status, not 1"
grep -q "no topic 'mrlc/robot0/joint_state' on domain $domain" "$tmp/none.err" || fail "no clear message: $(cat "$tmp/none.err")"

check "the five processes, realtime at $rate_Hz Hz"
"$bin/mrlc_launch" --deployment "$src/deploy/local.yaml" --config "$src/config/seiko_tt3000.yaml" \
  --config "$src/config/scenarios/ideal.yaml" --set timing.mode=realtime --set "timing.realtime_rate_Hz=$rate_Hz" \
  --trials 60 --domain "$domain" --out "$tmp/run" >"$tmp/launch.log" 2>&1 &
launcher_pid=$!
for _ in $(seq 300); do
  grep -q "^ *0 |" "$tmp/launch.log" 2>/dev/null && break  # trial 0 is complete: every role is running
  kill -0 "$launcher_pid" 2>/dev/null || fail "the launcher ended early"
  sleep 0.1
done
grep -q "^ *0 |" "$tmp/launch.log" || fail "trial 0 did not complete in 30 s"

check "list: every topic with its type, its writer and readers, their hosts and pids"
topic list --discovery-s 3 >"$tmp/list.out"
[ "$status" -eq 0 ] || fail "list exited $status"
for pair in joint_state:JointState plant_state:PlantState force:ForceMeasurement servo_command:ServoCommand \
            plant_trace:PlantTrace force_trace:ForceTrace feedforward:FeedforwardProfile \
            trial_control:TrialControl trial_summary:TrialSummary status/plant:ComponentStatus; do
  grep -q "^mrlc/robot0/${pair%%:*}  \[mrlc::msg::${pair##*:}\]" "$tmp/list.out" ||
    fail "list does not show mrlc/robot0/${pair%%:*} with type mrlc::msg::${pair##*:}"
done
topic list --discovery-s 3 --json >"$tmp/list.json"
plant_pid=$(pgrep -P "$launcher_pid" -f mrlc_plant)
python3 - "$tmp/list.json" "$plant_pid" "$(hostname)" <<'EOF' || fail "list --json is not what was launched"
import json, sys
topics = {t["topic"]: t for t in map(json.loads, open(sys.argv[1]))}
js = topics["mrlc/robot0/joint_state"]
assert js["type"] == "mrlc::msg::JointState", js
assert [w["participant"] for w in js["writers"]] == ["mrlc_plant"], js["writers"]
assert js["writers"][0]["pid"] == sys.argv[2], (js["writers"][0], sys.argv[2])
assert js["writers"][0]["host"] == sys.argv[3], (js["writers"][0], sys.argv[3])
readers = sorted(r["participant"] for r in js["readers"])
assert readers == ["mrlc_servo"], readers
trace = topics["mrlc/robot0/plant_trace"]
assert sorted(r["participant"] for r in trace["readers"]) == ["mrlc_force_sensor", "mrlc_learner", "mrlc_logger"], trace
EOF

check "echo --json: JSON lines, and the values the logger recorded"
topic echo mrlc/robot0/joint_state --json --count 5 --discovery-s 5 >"$tmp/echo.json"
[ "$status" -eq 0 ] || fail "echo --json --count 5 exited $status"
[ "$(wc -l <"$tmp/echo.json")" -eq 5 ] || fail "echo --count 5 printed $(wc -l <"$tmp/echo.json") lines"
echoed_trial=$(python3 -c 'import json,sys; print(max(json.loads(l)["trial"] for l in open(sys.argv[1])))' "$tmp/echo.json")
wait_for_recorded "$echoed_trial"
python3 - "$tmp/echo.json" "$tmp/run/steps.csv" <<'EOF' || fail "echoed joint_state differs from steps.csv"
import csv, json, sys
rows = {(int(r["trial"]), int(r["step"])): r for r in csv.DictReader(open(sys.argv[2]))}
for line in open(sys.argv[1]):
    s = json.loads(line)
    assert set(s) == {"robot_id", "trial", "step", "position", "velocity"}, s
    assert s["robot_id"] == 0
    row = rows[(s["trial"], s["step"])]
    measured = [float(row["theta_%d" % i]) for i in (1, 2, 3)]
    assert s["position"] == measured, (s, measured)  # exact: both texts read back to the same double
    rates = [float(row["theta_dot_%d" % i]) for i in (1, 2, 3)]
    assert s["velocity"] == rates, (s, rates)
EOF

check "echo (YAML documents) and --filter on a field"
topic echo mrlc/robot0/servo_command --count 2 --filter step=100 --discovery-s 5 >"$tmp/echo.yaml"
[ "$status" -eq 0 ] || fail "echo --filter step=100 --count 2 exited $status"
[ "$(grep -c '^---$' "$tmp/echo.yaml")" -eq 2 ] || fail "not two YAML documents"
[ "$(grep -c '^step: 100$' "$tmp/echo.yaml")" -eq 2 ] || fail "--filter step=100 let other steps through"
grep -q '^command: \[.*, .*, .*\]$' "$tmp/echo.yaml" || fail "no command array in the YAML"
if python3 -c 'import yaml' 2>/dev/null; then
  python3 - "$tmp/echo.yaml" <<'EOF' || fail "echo does not print valid YAML"
import sys, yaml
docs = [d for d in yaml.safe_load_all(open(sys.argv[1])) if d is not None]
assert len(docs) == 2 and all(d["step"] == 100 and len(d["command"]) == 3 for d in docs), docs
assert docs[0]["trial"] < docs[1]["trial"], docs
EOF
fi
check "echo a trace chunk: flat sequences of doubles, the values the logger recorded"
topic echo mrlc/robot0/plant_trace --json --count 1 --filter step=128 --discovery-s 5 >"$tmp/trace.json"
[ "$status" -eq 0 ] || fail "echo plant_trace exited $status"
trace_trial=$(python3 -c 'import json,sys; print(json.loads(open(sys.argv[1]).readline())["trial"])' "$tmp/trace.json")
wait_for_recorded "$trace_trial"
python3 - "$tmp/trace.json" "$tmp/run/steps.csv" <<'EOF' || fail "echoed plant_trace differs from steps.csv"
import csv, json, sys
chunk = json.loads(open(sys.argv[1]).readline())
rows = {(int(r["trial"]), int(r["step"])): r for r in csv.DictReader(open(sys.argv[2]))}
assert chunk["step"] == 128 and len(chunk["measured"]) == 6 * 128 and len(chunk["command"]) == 3 * 128, chunk.keys()
for i in range(128):
    row = rows[(chunk["trial"], 128 + i)]
    expected = [float(row["theta_%d" % n]) for n in (1, 2, 3)] + [float(row["theta_dot_%d" % n]) for n in (1, 2, 3)]
    assert chunk["measured"][6 * i:6 * i + 6] == expected, (i, chunk["measured"][6 * i:6 * i + 6], expected)
    assert chunk["command"][3 * i:3 * i + 3] == [float(row["u_%d" % n]) for n in (1, 2, 3)], i
EOF

status=0
timeout 4 "$topic_tool" echo mrlc/robot0/joint_state --json --filter robot_id=7 --domain "$domain" >"$tmp/none.json" ||
  status=$?
[ "$status" -eq 124 ] && [ ! -s "$tmp/none.json" ] || fail "--filter robot_id=7 printed samples of robot 0"

check "hz: the rate of joint_state is the configured $rate_Hz Hz"
topic hz mrlc/robot0/joint_state --count 400 --json --discovery-s 5 >"$tmp/hz.json"
[ "$status" -eq 0 ] || fail "hz --count 400 exited $status"
python3 - "$tmp/hz.json" "$rate_Hz" <<'EOF' || fail "hz figures are not sane"
import json, sys
last = json.loads(open(sys.argv[1]).read().splitlines()[-1])
rate = float(sys.argv[2])
assert last["samples"] >= 400, last
assert 0.75 * rate <= last["rate_Hz"] <= 1.25 * rate, last
assert last["period_min_s"] <= last["period_mean_s"] <= last["period_max_s"], last
assert 0 <= last["period_stddev_s"] < last["period_max_s"], last
EOF

check "a type with an enum (announced only by hash): echo prints the members before it, hz works"
topic echo mrlc/robot0/status/plant --count 1 --json --discovery-s 5 >"$tmp/status.json" 2>"$tmp/enum.err"
[ "$status" -eq 0 ] || fail "echo of ComponentStatus exited $status"
grep -q "'mrlc::msg::ComponentStatus': the type of state is announced only by its TypeObject hash" "$tmp/enum.err" ||
  fail "no note of the members left out: $(cat "$tmp/enum.err")"
python3 - "$tmp/status.json" <<'EOF' || fail "echo of ComponentStatus: not its leading members"
import json, sys
s = json.loads(open(sys.argv[1]).read())
assert list(s) == ["robot_id", "trial", "step", "role"] and s["role"] == "plant" and s["robot_id"] == 0, s
EOF
topic hz mrlc/robot0/status/plant --count 3 --json --discovery-s 5 >"$tmp/hz_status.json"
[ "$status" -eq 0 ] || fail "hz of a heartbeat topic exited $status"

check "info: the type as IDL and the QoS as the endpoints announce it"
topic info mrlc/robot0/joint_state --discovery-s 3 >"$tmp/info.out"
[ "$status" -eq 0 ] || fail "info exited $status"
for expected in "^@final$" "^module msg {$" "^struct JointState {$" "^    uint32 robot_id;$" "^    double position\[3\];$" \
                "^writers: 1$" "^readers: 1$" "mrlc_plant (pid $plant_pid on $(hostname))" \
                "reliability: RELIABLE, max_blocking_time 0.1 s" "durability: VOLATILE" "publish_mode: SYNCHRONOUS"; do
  grep -q -- "$expected" "$tmp/info.out" || fail "info joint_state lacks '$expected'"
done
topic info mrlc/robot0/feedforward --discovery-s 3 >"$tmp/info_ff.out"
grep -q "durability: TRANSIENT_LOCAL" "$tmp/info_ff.out" || fail "info feedforward: not TRANSIENT_LOCAL"
grep -q "^    sequence<double, 24576> m;$" "$tmp/info_ff.out" || fail "info feedforward does not show m as flat doubles"
topic echo mrlc/robot0/feedforward --json --count 1 --discovery-s 5 >"$tmp/ff.json"
[ "$status" -eq 0 ] || fail "echo feedforward exited $status"
ff_trial=$(python3 -c 'import json,sys; print(json.loads(open(sys.argv[1]).readline())["trial"])' "$tmp/ff.json")
wait_for_recorded "$ff_trial"
python3 - "$tmp/ff.json" "$tmp/run/steps.csv" <<'EOF' || fail "echoed feedforward differs from steps.csv"
import csv, json, sys
profile = json.loads(open(sys.argv[1]).readline())
m = {int(r["step"]): [float(r["m_%d" % n]) for n in (1, 2, 3)]
     for r in csv.DictReader(open(sys.argv[2])) if int(r["trial"]) == profile["trial"]}
assert len(profile["m"]) == 3 * len(m) == 3 * 720, (len(profile["m"]), len(m))
for j, row in m.items():
    assert profile["m"][3 * j:3 * j + 3] == row, (j, profile["m"][3 * j:3 * j + 3], row)
EOF

check "mrlc_topic joins as a reader only"
"$topic_tool" hz mrlc/robot0/plant_state --duration 8 --domain "$domain" >"$tmp/hz_bg.out" 2>&1 &
background_pids+=($!)
sleep 3
topic list --discovery-s 3 --json >"$tmp/list2.json"
python3 - "$tmp/list2.json" <<'EOF' || fail "mrlc_topic shows up as a writer, or not at all"
import json, sys
topics = list(map(json.loads, open(sys.argv[1])))
writers = [w for t in topics for w in t["writers"] if w["participant"] == "mrlc_topic"]
readers = [(t["topic"], r) for t in topics for r in t["readers"] if r["participant"] == "mrlc_topic"]
assert not writers, writers
assert [t for t, _ in readers] == ["mrlc/robot0/plant_state"], readers
EOF

check "the run was not disturbed: the launcher still runs, and stops cleanly"
kill -0 "$launcher_pid" 2>/dev/null || fail "the launcher ended during the test"
kill -INT "$launcher_pid"
status=0
wait "$launcher_pid" || status=$?
launcher_pid=""
[ "$status" -eq 0 ] || fail "the launcher exited $status after SIGINT"
echo "PASS"
