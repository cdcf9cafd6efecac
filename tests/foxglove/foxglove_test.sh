#!/usr/bin/env bash
# End to end: mrlc_topic serve beside a lockstep run, read by Foxglove's own client library
# (@foxglove/ws-protocol's FoxgloveClient over `ws`, decoding with @foxglove/omgidl-serialization under
# Node: foxglove_client.cjs; the packages are tests/mcap's, installed by tests/mcap/node_setup.sh).
#
#   foxglove_test.sh BIN_DIR SOURCE_DIR DOMAIN PORT
#
# 1. serve on 127.0.0.1:PORT; a checking client subscribes to joint_state and trial_summary, a stalling
#    client to every channel and then stops reading its socket.
# 2. The hostile messages (bad JSON, unknown op, unknown channel, duplicate subscription id, client
#    advertise and publish, a 20 MB frame, no subprotocol) each get an error status or a closed connection,
#    and a new client is served after them.
# 3. A lockstep run of TRIALS trials, the server at nice -10 where it may be (as tests/mcap's recorder):
#    on two cores a reader that is not a role falls behind the lockstep loop at the normal priority, and
#    the lockstep writers replace samples it has not acknowledged (components/topic_tool/README.md); where
#    the priority cannot be raised, the run is paced instead (realtime, 2 kHz). Its logger
#    (recording_gate.sh of tests/mcap) holds trial 0 until the server's readers of joint_state and
#    trial_summary have matched, so the checking client can get all. Every joint_state it decoded equals
#    steps.csv, every trial_summary summary.csv, exactly, and none is missing.
# 4. Then a second lockstep run of TRIALS trials with the stalled client still subscribed: it got drops,
#    counted in its status messages and on the server's stderr, and the run's steps.csv is byte-equal to an
#    in-process run's.
# 5. SIGTERM ends the server with exit 0.
# Exit 77 only when npm cannot reach its registry. Everything it starts is stopped by pid, its directory
# removed, on exit, pass or fail.
set -euo pipefail

bin=$1 src=$(cd "$2" && pwd) domain=$3 port=$4
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
mcap_tests="$src/tests/mcap"
trials=20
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
  for f in "$tmp"/*.log "$tmp"/run/logs/*.log; do [ -f "$f" ] && { echo "--- $f (last 15 lines)" >&2; tail -15 "$f" >&2; }; done
  exit 1
}
check() { echo "check: $*"; }

status=0
bash "$mcap_tests/node_setup.sh" || status=$?
[ "$status" -eq 77 ] && exit 77
[ "$status" -eq 0 ] || fail "the npm packages of tests/mcap could not be installed"
client() { NODE_PATH="$mcap_tests/node_modules" node "$here/foxglove_client.cjs" "$@"; }
url="ws://127.0.0.1:$port"

check "mrlc_topic serve: bad options exit 2, a port in use exits 1"
for args in "--port 0" "--port 70000" "--address nowhere" "--client-queue-bytes 10"; do
  status=0
  # shellcheck disable=SC2086
  timeout 20 "$bin/mrlc_topic" --domain "$domain" serve $args >/dev/null 2>"$tmp/bad.log" || status=$?
  [ "$status" -eq 2 ] || fail "'serve $args' exited $status, not 2"
done

check "serve on $url"
prio=() pace=(--set timing.mode=realtime --set timing.realtime_rate_Hz=2000) paced="a realtime run at 2 kHz"
if nice -n -10 true 2>/dev/null; then prio=(nice -n -10) pace=() paced="a lockstep run"; fi
"${prio[@]}" "$bin/mrlc_topic" --domain "$domain" serve --port "$port" --client-queue-bytes 65536 --socket-buffer-bytes 65536 \
  --status-period-s 0.5 \
  >"$tmp/serve.log" 2>&1 &
server=$!
pids+=("$server")
for _ in $(seq 100); do
  grep -q "serving domain $domain" "$tmp/serve.log" && break
  kill -0 "$server" 2>/dev/null || fail "serve ended early"
  sleep 0.1
done
status=0
timeout 20 "$bin/mrlc_topic" --domain "$domain" serve --port "$port" >"$tmp/second.log" 2>&1 || status=$?
[ "$status" -eq 1 ] && grep -q "cannot listen on 127.0.0.1:$port" "$tmp/second.log" ||
  fail "a second server on the same port exited $status: $(cat "$tmp/second.log")"
ss -Hltn "sport = :$port" | grep -q "127.0.0.1:$port" || fail "not listening on 127.0.0.1:$port only: $(ss -Hltn "sport = :$port")"

check "two Foxglove clients: one checks joint_state and trial_summary, one stalls"
client check "$url" "$tmp/stop-check" "$tmp/check.json" joint_state trial_summary >"$tmp/check.log" 2>&1 &
pids+=("$!")
checker=$!
client stall "$url" "$tmp/stop" "$tmp/stall.json" joint_state plant_state force servo_command plant_trace \
  force_trace >"$tmp/stall.log" 2>&1 &
pids+=("$!")
staller=$!

check "hostile messages: error statuses, a closed connection, and the server serves on"
# The channels come with the run's writers: the hostile client needs joint_state and another one, so it
# waits for the run below.
gated="$tmp/gated.yaml"
sed "s|command: mrlc_logger,|command: $mcap_tests/recording_gate.sh,|" "$src/deploy/local.yaml" >"$gated"
grep -q "recording_gate.sh" "$gated" || fail "deploy/local.yaml has no mrlc_logger command to replace"
MRLC_GATE_LOG="$tmp/serve.log" MRLC_GATE_TOPICS="mrlc/robot0/joint_state mrlc/robot0/trial_summary" \
  MRLC_GATE_EXEC="$bin/mrlc_logger" MRLC_GATE_TIMEOUT_S=30 \
  "$bin/mrlc_launch" --deployment "$gated" --config "$src/config/seiko_tt3000.yaml" \
  --config "$src/config/scenarios/ideal.yaml" --trials "$trials" --domain "$domain" --out "$tmp/live" \
  "${pace[@]}" >"$tmp/launch.log" 2>&1 &
launcher=$!
pids+=("$launcher")
advertised() { grep -q "^mrlc_topic: channel [0-9]*: mrlc/robot0/joint_state " "$tmp/serve.log" &&
  [ "$(grep -c '^mrlc_topic: channel ' "$tmp/serve.log")" -ge 2 ]; }
for _ in $(seq 300); do
  advertised && break
  kill -0 "$launcher" 2>/dev/null || fail "the run ended before its topics were advertised"
  sleep 0.1
done
advertised || fail "joint_state and another channel not advertised after 30 s"
client hostile "$url" >"$tmp/hostile.log" 2>&1 || fail "hostile: $(grep FAIL "$tmp/hostile.log")"
cat "$tmp/hostile.log"
grep -q "gone: code 1009 " "$tmp/serve.log" || fail "the server did not close the 20 MB frame's connection with 1009"
kill -0 "$server" 2>/dev/null || fail "the server died of the hostile messages"

check "$paced of $trials trials beside it"
status=0
wait "$launcher" || status=$?
[ "$status" -eq 0 ] || fail "the run failed (mrlc_launch exited $status)"
grep -q "recording_gate:" "$tmp/live/logs/logger.log" && fail "the server's readers did not match in time"
[ -f "$tmp/stall.json.paused" ] || fail "the stalling client never paused"
sleep 1
touch "$tmp/stop-check"
wait "$checker" || fail "the checking client failed: $(cat "$tmp/check.log")"

check "every decoded joint_state equals steps.csv, every trial_summary summary.csv"
client compare "$tmp/check.json" "$tmp/live/steps.csv" "$tmp/live/summary.csv" || fail "the decoded messages differ"
python3 - "$tmp/check.json" "$trials" <<'EOF' || fail "the checking client's serverInfo or subscriptions are wrong"
import json, sys
out, trials = json.load(open(sys.argv[1])), int(sys.argv[2])
info = out["serverInfo"]
assert info["capabilities"] == [] and info["supportedEncodings"] == [], info
topics = {c["topic"] for c in out["channels"]}
assert {"mrlc/robot0/joint_state", "mrlc/robot0/trial_summary", "mrlc/robot0/plant_state"} <= topics, topics
assert all(c["encoding"] == "cdr" and c["schemaEncoding"] == "omgidl" for c in out["channels"])
assert sorted(out["subscribed"]) == ["mrlc/robot0/joint_state", "mrlc/robot0/trial_summary"], out["subscribed"]
# Nothing dropped for a client that reads: every step of every trial, x(N) included, every summary.
assert out["dropped"] == 0, out["dropped"]
assert len(out["decoded"]["joint_state"]) == trials * 721, len(out["decoded"]["joint_state"])
assert len(out["decoded"]["trial_summary"]) == trials, len(out["decoded"]["trial_summary"])
print("ok: %d channels, %d joint_state, %d trial_summary, 0 dropped" % (
    len(topics), len(out["decoded"]["joint_state"]), len(out["decoded"]["trial_summary"])))
EOF

check "deploy/foxglove-layout.json: every message path names an advertised topic and a field of its schema"
python3 - "$tmp/check.json" "$src/deploy/foxglove-layout.json" <<'EOF' || fail "the layout names what the server does not serve"
import json, re, sys
channels = {c["topic"]: c for c in json.load(open(sys.argv[1]))["channels"]}
layout = json.load(open(sys.argv[2]))
paths = []
for panel in layout["configById"].values():
    paths += [p["value"] for p in panel.get("paths", [])]
    if "xAxisPath" in panel: paths.append(panel["xAxisPath"]["value"])
    if "topicPath" in panel: paths.append(panel["topicPath"])
for path in paths:
    topic, _, field = path.partition(".")
    assert topic in channels, path + ": no such channel"
    if not field: continue
    name = re.match(r"[a-z_0-9]+", field).group(0)
    schema, leaf = channels[topic]["schema"], channels[topic]["schemaName"].split("::")[-1]
    body = re.search(r"struct " + leaf + r"\s*\{(.*?)\};", schema, re.S).group(1)
    assert re.search(r"\b" + name + r"\b\s*(\[\d+\])?\s*;", body), path + ": no field " + name + " in " + leaf
print("ok: %d message paths of the layout" % len(paths))
EOF

check "a second lockstep run of $trials trials, the stalled client still subscribed"
status=0
"$bin/mrlc_launch" --deployment "$src/deploy/local.yaml" --config "$src/config/seiko_tt3000.yaml" \
  --config "$src/config/scenarios/ideal.yaml" --trials "$trials" --domain "$domain" --out "$tmp/run" \
  >"$tmp/launch-lockstep.log" 2>&1 || status=$?
[ "$status" -eq 0 ] || fail "the lockstep run failed (mrlc_launch exited $status)"
sleep 1
touch "$tmp/stop"
wait "$staller" || fail "the stalling client failed: $(cat "$tmp/stall.log")"

check "the stalled client: drops counted in its status messages and on the server's stderr"
dropped=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["dropped"])' "$tmp/stall.json")
[ "$dropped" -gt 0 ] || fail "no drop reported to the stalled client: $(head -c 600 "$tmp/stall.json")"
grep -q "client 127.0.0.1:.*messages dropped for this client" "$tmp/serve.log" || fail "the server logged no drop"
echo "ok: $dropped messages dropped for the stalled client ($(python3 -c 'import json, sys; o = json.load(open(sys.argv[1]))
print("%d received while it stalled, %d in all" % (o["whileStalled"], sum(o["decoded"].values())))' "$tmp/stall.json"))"

check "steps.csv byte-equal to the in-process run's"
"$bin/mrlc_inprocess" --robot "$src/config/seiko_tt3000.yaml" --config "$src/config/scenarios/ideal.yaml" --quiet \
  --trials "$trials" --out "$tmp/reference" >"$tmp/inprocess.log" 2>&1 || fail "the in-process reference run failed"
cmp "$tmp/reference/steps.csv" "$tmp/run/steps.csv" || fail "steps.csv differs from the in-process run"

check "SIGTERM: the server ends, exit 0"
kill -TERM "$server"
status=0
wait "$server" || status=$?
[ "$status" -eq 0 ] || fail "serve exited $status on SIGTERM"
grep -q "^mrlc_topic: stopped" "$tmp/serve.log" || fail "serve did not stop cleanly"
echo "PASS"
