#!/usr/bin/env bash
# DDS Security end to end: a keystore made by deploy/keys, the five real processes launched with it on a
# private domain, and what a stranger, another role's identity and the observer can do beside them.
#
#   secured_test.sh BIN_DIR SOURCE_DIR CASE DOMAIN
#
# CASE: equals     5 trials of `ideal` with --keystore: steps.csv equals the in-process run byte for byte;
#                  launch.yaml records the keystore; each role logged its enclave
#       strangers  during a secured 10-trial run, a Fast DDS stranger without certificates (tests/intruder)
#                  forging servo_command, trial_control and joint_state and reading every topic; then, during
#                  another, a Cyclone DDS one (tests/interop/cyclone_forger.c) forging servo_command and reading
#                  joint_state: neither receives anything, steps.csv still equals the in-process run, the roles
#                  log the refused authentication
#       roles      a participant holding the logger's valid identity cannot create a servo_command writer (it
#                  says so, with Fast DDS's reason), the observer identity's writer is refused too, while
#                  mrlc_topic --keystore (the observer) lists the topics and echoes servo_command; mrlc_topic
#                  without it sees no topic and says why; steps.csv equals the in-process run
#       capture    tshark on lo during a secured run over UDPv4 only: the capture holds none of steps.csv's
#                  doubles (as the 8 bytes on the wire), and no topic name outside the authentication
#                  handshake (DDS Security 1.1's PKI-DH handshake carries each participant's signed permissions
#                  document in clear, and that names the topics it grants); the same search on an unsecured
#                  run's capture finds both (so the search can see them). Exit 77 without tshark.
# The keystore lives in the scratch directory. Everything started is stopped by pid, and the scratch
# directory removed, on exit, pass or fail.
set -euo pipefail

bin=$1 src=$2 case=$3 domain=$4
source "$(dirname "${BASH_SOURCE[0]}")/frame.sh"

robot="$src/config/seiko_tt3000.yaml"
ideal="$src/config/scenarios/ideal.yaml"
keys="$tmp/keys"
trials=5
[ "$case" = strangers ] || [ "$case" = roles ] && trials=10

check "deploy/keys init: a keystore for deploy/local.yaml"
MRLC_KEYS="$bin/mrlc_keys" "$src/deploy/keys" init "$keys" --deployment "$src/deploy/local.yaml" >"$tmp/keys.log" 2>&1 ||
  fail "deploy/keys init failed"
"$bin/mrlc_inprocess" --robot "$robot" --config "$ideal" --trials "$trials" --out "$tmp/reference" \
  >"$tmp/inprocess.log" 2>&1 || fail "the in-process reference run failed"

# Starts a background process, its output in $tmp/NAME.out and .log; sets last_pid.
start() {
  local name=$1; shift
  "$@" >"$tmp/$name.out" 2>"$tmp/$name.log" &
  last_pid=$!
  pids+=("$last_pid")
}
# Runs the deployment (default deploy/local.yaml) to the end; extra arguments go to mrlc_launch.
launch() {
  local status=0
  timeout -k 5 200 "$bin/mrlc_launch" --deployment "${deployment:-$src/deploy/local.yaml}" --config "$robot" \
    --config "$ideal" --domain "$domain" --trials "$trials" "$@" >"$tmp/launch.log" 2>&1 || status=$?
  [ "$status" -eq 0 ] || fail "mrlc_launch exited $status"
}
same_as_inprocess() {
  check "steps.csv equals the in-process run's, byte for byte"
  cmp "$tmp/reference/steps.csv" "$1/steps.csv" || fail "steps.csv differs from the in-process run"
}
# Sends SIGINT to a started process and waits for it to print its counts.
finish() {
  kill -INT "$1" 2>/dev/null || true
  local i
  for i in $(seq 50); do kill -0 "$1" 2>/dev/null || break; sleep 0.1; done
  wait "$1" 2>/dev/null || true
}
# "the run is running, at trial N" or "the run has ended: <its last line>", for a failure message.
run_state() {
  local last
  last=$(grep -E '^ *[0-9]+ \|' "$tmp/$2" | tail -1 | awk '{ print $1 }')
  if kill -0 "$1" 2>/dev/null; then echo "the run is running, at trial ${last:-none yet}"
  else echo "the run has ended: $(tail -1 "$tmp/$2")"; fi
}
count_of() { awk -v k="$2" '$1 == k { print $NF }' "$tmp/$1.out"; }

case "$case" in
  equals)
    launch --keystore "$keys" --out "$tmp/run"
    same_as_inprocess "$tmp/run"
    grep -q "^security: .*keystore $keys" "$tmp/run/launch.yaml" || fail "launch.yaml does not record the keystore"
    for role in plant servo force_sensor learner logger; do
      grep -q "DDS Security on: identity and permissions of enclave robot0/$role" "$tmp/run/logs/$role.log" ||
        fail "the $role did not say it runs secured"
    done
    ;;

  strangers)
    # One stranger a run: two unauthenticated strangers would read each other's forgeries.
    start intruder "$bin/mrlc_intruder" --domain "$domain" --forge servo_command --forge trial_control \
      --forge joint_state --duration 120
    intruder=$last_pid
    sleep 1
    launch --keystore "$keys" --out "$tmp/run"
    finish "$intruder"
    same_as_inprocess "$tmp/run"
    check "the Fast DDS stranger received nothing of the run, though it wrote all along"
    [ "$(count_of intruder received)" = 0 ] || fail "the stranger received $(count_of intruder received) samples"
    n=$(awk '$1 == "forged" && $2 == "mrlc/robot0/servo_command" { print $3 }' "$tmp/intruder.out")
    [ -n "$n" ] && [ "$n" -ge 100 ] || fail "the stranger forged ${n:-no} servo commands"
    check "the roles logged the refused authentication"
    grep -q "^\[plant\] .*DDS Security: participant .* failed authentication and was refused" "$tmp/launch.log" ||
      fail "the plant did not log a refused participant"
    ! grep -q "intrusion:" "$tmp/launch.log" || fail "a stranger's sample reached a role: $(grep -m1 intrusion: "$tmp/launch.log")"

    start cyclone "$bin/mrlc_cyclone_forger" -d "$domain" -t 120
    cyclone=$last_pid
    sleep 1
    launch --keystore "$keys" --out "$tmp/run2"
    finish "$cyclone"
    same_as_inprocess "$tmp/run2"
    check "the Cyclone DDS stranger received nothing either, though it wrote all along"
    [ "$(count_of cyclone received)" = 0 ] || fail "the Cyclone stranger received $(count_of cyclone received) samples"
    n=$(awk '$1 == "forged" && $2 == "servo_command" { print $3 }' "$tmp/cyclone.out")
    [ -n "$n" ] && [ "$n" -ge 100 ] || fail "the Cyclone stranger forged ${n:-no} servo commands"
    ! grep -q "intrusion:" "$tmp/launch.log" || fail "a stranger's sample reached a role: $(grep -m1 intrusion: "$tmp/launch.log")"
    ;;

  roles)
    start logger_identity "$bin/mrlc_intruder" --domain "$domain" --keystore "$keys" --enclave robot0/logger \
      --forge servo_command --duration 120
    as_logger=$last_pid
    start observer_writes "$bin/mrlc_intruder" --domain "$domain" --keystore "$keys" --enclave observer \
      --forge servo_command --duration 120
    as_observer=$last_pid
    sleep 1
    timeout -k 5 200 "$bin/mrlc_launch" --deployment "$src/deploy/local.yaml" --config "$robot" --config "$ideal" \
      --domain "$domain" --trials 10000 --keystore "$keys" --out "$tmp/long" >"$tmp/long-launch.log" 2>&1 &
    long=$!
    pids+=("$long")
    check "the observer (mrlc_topic --keystore) lists the run's topics and echoes servo_command"
    # Fast DDS 2.9.1 now and then never announces the writer of a busy secured participant to a newly joined
    # one: the observer discovers mrlc_servo but not its servo_command writer (2 of 5 CI runs of this stop saw
    # this or its kin in security.keystore, and once a run here): list and echo once more, with new
    # participants, the first failure said in the output.
    observed="" why=""
    for attempt in 1 2; do
      status=0
      "$bin/mrlc_topic" --domain "$domain" --keystore "$keys" --discovery-s 4 list >"$tmp/list.out" \
        2>"$tmp/list.log" || status=$?
      if [ "$status" -eq 0 ] &&
        grep -q "^mrlc/robot0/servo_command  \[mrlc::msg::ServoCommand\]  1 writer" "$tmp/list.out"; then
        timeout 30 "$bin/mrlc_topic" --domain "$domain" --keystore "$keys" --discovery-s 10 echo \
          mrlc/robot0/servo_command --count 3 >"$tmp/echo.out" 2>"$tmp/echo.log" || status=$?
        [ "$status" -eq 0 ] && { observed=1; break; }
        why="the echo got no sample in 30 s: $(tr '\n' ' ' <"$tmp/echo.log")"
      else
        why="the list (exit $status) shows no servo_command writer: $(grep servo_command "$tmp/list.out" | tr '\n' ' ' || true)"
      fi
      echo "  attempt $attempt: $why ($(run_state "$long" long-launch.log))"
    done
    [ -n "$observed" ] || fail "the observer failed twice to list and echo servo_command; the last time $why"
    [ "$(grep -c '^command:' "$tmp/echo.out")" -ge 3 ] || fail "the observer echoed no servo commands"
    check "without the keystore, mrlc_topic sees no topic and says why"
    "$bin/mrlc_topic" --domain "$domain" list >"$tmp/nolist.out" 2>"$tmp/nolist.log" || true
    [ ! -s "$tmp/nolist.out" ] || fail "mrlc_topic without an identity listed: $(head -3 "$tmp/nolist.out")"
    grep -q "secured with DDS Security shows nothing to a participant without an identity" "$tmp/nolist.log" ||
      fail "mrlc_topic did not say why it sees nothing"
    finish "$long"
    finish "$as_logger"
    finish "$as_observer"
    check "the logger's identity and the observer's cannot create a servo_command writer"
    grep -qx "refused mrlc/robot0/servo_command" "$tmp/logger_identity.out" ||
      fail "a participant with the logger's identity created a servo_command writer"
    grep -q "not allowed by the permissions" "$tmp/logger_identity.log" || fail "the refusal does not say why"
    grep -q "topic not found in allow rule" "$tmp/logger_identity.out" "$tmp/logger_identity.log" ||
      fail "Fast DDS's reason is not in the refused participant's log"
    grep -qx "refused mrlc/robot0/servo_command" "$tmp/observer_writes.out" ||
      fail "the observer identity created a servo_command writer"
    launch --keystore "$keys" --out "$tmp/run"
    same_as_inprocess "$tmp/run"
    ;;

  capture)
    command -v tshark >/dev/null || skip "tshark is not installed (Debian package tshark)"
    first_port=$((7400 + 250 * domain)) last_port=$((7400 + 250 * domain + 249))
    { echo "transport: udp"; grep -v '^ *#' "$src/deploy/local.yaml"; } >"$tmp/udp.yaml"
    deployment="$tmp/udp.yaml"
    # Captures a 5-trial run over UDPv4 on lo into $1.pcapng; the rest of the arguments go to mrlc_launch.
    capture_run() {
      local name=$1 i; shift
      tshark -i lo -f "udp portrange $first_port-$last_port" -w "$tmp/$name.pcapng" >"$tmp/tshark-$name.log" 2>&1 &
      local tshark_pid=$!
      pids+=("$tshark_pid")
      for i in $(seq 200); do
        grep -q "Capture started" "$tmp/tshark-$name.log" && break
        kill -0 "$tshark_pid" 2>/dev/null || skip "tshark cannot capture on lo here"
        sleep 0.1
      done
      launch --out "$tmp/$name" "$@"
      sleep 0.5
      kill -INT "$tshark_pid"
      wait "$tshark_pid" || true
      [ -s "$tmp/$name.pcapng" ] || fail "no capture of the $name run"
    }
    check "capture a secured run and an unsecured one (UDPv4 on lo)"
    capture_run secured --keystore "$keys"
    capture_run plain
    same_as_inprocess "$tmp/secured"
    # The handshake messages (ParticipantStatelessMessage, class DDS:Auth:PKI-DH) apart: they carry the
    # identity certificate and the permissions document by design.
    tshark -r "$tmp/secured.pcapng" -Y '!(frame contains "DDS:Auth:PKI-DH")' -w "$tmp/secured-nohandshake.pcapng" \
      2>"$tmp/tshark-filter.log" || fail "tshark cannot filter its capture"
    handshakes=$(tshark -r "$tmp/secured.pcapng" -Y 'frame contains "DDS:Auth:PKI-DH"' 2>/dev/null | wc -l)
    echo "  $handshakes authentication handshake packets in the secured capture"
    # Counts, in a capture file, the doubles of steps.csv (columns theta..w of trial 2, as the 8 little-endian
    # bytes CDR puts on the wire) and the topic names found in its bytes.
    cat >"$tmp/search.py" <<'PY'
import csv, struct, sys
capture = open(sys.argv[1], "rb").read()
values = set()
with open(sys.argv[2]) as f:
    for row in csv.DictReader(f):
        if row["trial"] != "2":
            continue
        for key, text in row.items():
            if key.split("_")[0] in ("theta", "f", "u", "m", "w") and key not in ("trial", "step"):
                v = float(text)
                if v != 0.0 and abs(v) > 1e-12:
                    values.add(v)
found = sum(1 for v in values if struct.pack("<d", v) in capture)
names = [t for t in (b"servo_command", b"joint_state", b"plant_trace", b"mrlc/robot0") if t in capture]
print(len(values), found, b",".join(names).decode() or "-")
PY
    read -r total plain_found plain_names < <(python3 "$tmp/search.py" "$tmp/plain.pcapng" "$tmp/plain/steps.csv")
    read -r _ secured_found _ < <(python3 "$tmp/search.py" "$tmp/secured.pcapng" "$tmp/secured/steps.csv")
    read -r _ _ secured_names < <(python3 "$tmp/search.py" "$tmp/secured-nohandshake.pcapng" "$tmp/secured/steps.csv")
    echo "  $total distinct values of trial 2: found $plain_found in the unsecured capture, $secured_found in the secured one"
    echo "  topic names in the unsecured capture: $plain_names; in the secured one outside the handshake: $secured_names"
    check "the unsecured capture shows the values and the topic names (the search works)"
    [ "$plain_found" -gt $((total / 2)) ] || fail "only $plain_found of $total values found in the unsecured capture"
    [ "$plain_names" != - ] || fail "no topic name in the unsecured capture"
    check "the secured capture shows none of them"
    [ "$secured_found" -eq 0 ] || fail "$secured_found values of steps.csv in clear in the secured capture"
    [ "$secured_names" = - ] || fail "topic names in clear in the secured capture, outside the handshake: $secured_names"
    ;;

  *) echo "secured_test.sh: unknown case '$case'" >&2; exit 2 ;;
esac
echo "PASS [$case]"
