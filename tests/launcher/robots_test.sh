#!/usr/bin/env bash
# Tests of deploy/launch --robots N with a fake mrlc_launch (MRLC_BUILD is a scratch directory, MRLC_NO_BUILD
# set): the launchers get SIGINT by pid, once each, whether deploy/launch alone gets it or its whole process
# group does (a terminal's Ctrl-C); their last lines are printed; the exit status is the first non-zero one.
#
#   robots_test.sh <source directory> <case: sigint | ctrl_c | status | out_refused>
#
# Every process the test starts is ended by pid at the end, even on failure.
set -euo pipefail

src=$1
case_name=$2
tmp=$(mktemp -d "${TMPDIR:-/tmp}/mrlc-robots-test.XXXXXX")
deploy_pid=
cleanup() {
  local f pid
  [ -n "$deploy_pid" ] && kill -KILL "$deploy_pid" 2>/dev/null
  for f in "$tmp"/launch*.pid; do
    [ -f "$f" ] || continue
    pid=$(cat "$f")
    # Only a process that is still one of our fake launchers.
    if grep -qs "fake-mrlc-launch" "/proc/$pid/cmdline"; then kill -KILL "$pid" 2>/dev/null || true; fi
  done
  rm -rf "$tmp"
}
trap cleanup EXIT

fail() {
  echo "FAIL [$case_name]: $*" >&2
  for f in out err; do [ -f "$tmp/$f" ] && { echo "--- $f" >&2; cat "$tmp/$f" >&2; }; done
  exit 1
}

# The fake mrlc_launch (Python: it can handle a SIGINT that the shell started it with ignored, as the real
# one does): writes its pid, arguments and every signal it gets; on SIGINT or SIGTERM it prints a last line
# 0.3 s later (a second signal meanwhile is recorded too) and exits 0. FAKE_EXIT_<robot id>=N: exits N at once.
mkdir -p "$tmp/build/bin"
cat >"$tmp/build/bin/mrlc_launch" <<'EOF'
#!/usr/bin/env python3
# fake-mrlc-launch
import os, signal, sys, time
robot = sys.argv[sys.argv.index("--robot-id") + 1]
base = os.path.join(os.environ["FAKE_DIR"], "launch" + robot)
with open(base + ".args", "w") as f:
    f.write("\n".join(sys.argv[1:]) + "\n")
stop = []
def on_signal(number, frame):
    with open(base + ".signals", "a") as f:
        f.write(signal.Signals(number).name + "\n")
    stop.append(time.monotonic())
for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
    signal.signal(s, on_signal)
with open(base + ".pid", "w") as f:
    f.write(str(os.getpid()) + "\n")
print("robot %s running, session %d" % (robot, os.getsid(0)), flush=True)
code = os.environ.get("FAKE_EXIT_" + robot)
if code is not None:
    print("robot %s exits %s" % (robot, code), flush=True)
    sys.exit(int(code))
deadline = time.monotonic() + 20
while time.monotonic() < deadline and not (stop and time.monotonic() > stop[0] + 0.3):
    time.sleep(0.02)
print("robot %s stopped after %s" % (robot, ",".join(open(base + ".signals").read().split()) if stop else "nothing"),
      flush=True)
sys.exit(0 if stop else 4)
EOF
chmod +x "$tmp/build/bin/mrlc_launch"
export FAKE_DIR=$tmp MRLC_BUILD=$tmp/build MRLC_NO_BUILD=1
robots=3

wait_pids() {  # waits (at most 10 s) for every fake launcher's pid file
  local r n
  for ((r = 0; r < robots; r++)); do
    for ((n = 0; n < 200; n++)); do [ -s "$tmp/launch$r.pid" ] && break; sleep 0.05; done
    [ -s "$tmp/launch$r.pid" ] || fail "launcher $r did not start"
  done
}
wait_deploy() {  # waits (at most 10 s) for deploy/launch to end: status
  local n
  for ((n = 0; n < 200; n++)); do kill -0 "$deploy_pid" 2>/dev/null || break; sleep 0.05; done
  kill -0 "$deploy_pid" 2>/dev/null && fail "deploy/launch is still running after 10 s"
  set +e
  wait "$deploy_pid"
  status=$?
  set -e
  deploy_pid=
}
expect_in() { grep -qF -- "$2" "$tmp/$1" || fail "$1 lacks: $2"; }
# Every launcher got exactly one SIGINT, ran in a session of its own, printed its last line, and is gone.
check_stopped_once() {
  local r pid
  for ((r = 0; r < robots; r++)); do
    [ "$(cat "$tmp/launch$r.signals" 2>/dev/null)" = SIGINT ] ||
      fail "launcher $r got '$(tr '\n' ' ' <"$tmp/launch$r.signals" 2>/dev/null)', not one SIGINT"
    expect_in out "[robot$r] robot $r stopped after SIGINT"
    pid=$(cat "$tmp/launch$r.pid")
    expect_in out "[robot$r] robot $r running, session $pid"
    kill -0 "$pid" 2>/dev/null && fail "launcher $r is still running"
    grep -qxF -- "--robot-id" "$tmp/launch$r.args" && grep -qxF -- "$tmp/runs/robot$r" "$tmp/launch$r.args" ||
      fail "launcher $r arguments: $(tr '\n' ' ' <"$tmp/launch$r.args")"
    grep -qxF -- "--keep-shm" "$tmp/launch$r.args" && fail "launcher $r got --keep-shm"
  done
  return 0
}
# The value of the last OPTION among launcher r's arguments (mrlc_launch takes the last --deployment).
last_value() { awk -v o="$2" 'prev == o { v = $0 } { prev = $0 } END { print v }' "$tmp/launch$1.args"; }
expect_deployment() {  # the deployment every launcher runs
  local r
  for ((r = 0; r < robots; r++)); do
    [ "$(last_value $r --deployment)" = "$1" ] || fail "launcher $r runs deployment '$(last_value $r --deployment)', not $1"
  done
}

cd "$tmp"
# deploy/launch ends processes by pid only, and runs no shared-memory clean.
grep -nE 'pkill|killall|shm clean' "$src/deploy/launch" && fail "deploy/launch ends processes by name or cleans shared memory"

case "$case_name" in
  sigint)
    # SIGINT to deploy/launch alone (kill -INT PID). env --default-signal: a background job of this script
    # would start with SIGINT ignored, which a shell cannot trap.
    # The options deploy/launch does not use itself reach every launcher as they are: --deployment after the
    # default one, --log-level.
    env --default-signal=INT "$src/deploy/launch" --robots $robots --deployment "$tmp/mine.yaml" --out "$tmp/runs" \
      --trials 2 --log-level info >"$tmp/out" 2>"$tmp/err" &
    deploy_pid=$!
    wait_pids
    kill -INT "$deploy_pid"
    wait_deploy
    [ "$status" -eq 0 ] || fail "exit status $status, expected 0"
    check_stopped_once
    expect_in err "received SIGINT: passing it on to the launchers"
    expect_deployment "$tmp/mine.yaml"
    for ((r = 0; r < robots; r++)); do
      [ "$(last_value $r --log-level)" = info ] || fail "launcher $r: --log-level '$(last_value $r --log-level)'"
      [ "$(last_value $r --trials)" = 2 ] || fail "launcher $r: --trials '$(last_value $r --trials)'"
      [ "$(grep -cxF -- --out "$tmp/launch$r.args")" = 1 ] || fail "launcher $r got --out more than once"
    done
    ;;

  ctrl_c)
    # A terminal's Ctrl-C: SIGINT to deploy/launch's whole process group (setsid: a group of its own).
    setsid env --default-signal=INT "$src/deploy/launch" --robots $robots --out "$tmp/runs" >"$tmp/out" 2>"$tmp/err" &
    deploy_pid=$!
    wait_pids
    [ "$(ps -o pgid= -p "$deploy_pid" | tr -d ' ')" = "$deploy_pid" ] || fail "deploy/launch is not a group leader"
    kill -INT -- "-$deploy_pid"
    wait_deploy
    [ "$status" -eq 0 ] || fail "exit status $status, expected 0"
    check_stopped_once
    expect_deployment "$src/deploy/local.yaml"
    ;;

  status)
    # Robot 1 fails at once, the others run until SIGTERM: the exit status is robot 1's.
    FAKE_EXIT_1=3 env --default-signal=INT "$src/deploy/launch" --robots $robots --out "$tmp/runs" >"$tmp/out" 2>"$tmp/err" &
    deploy_pid=$!
    wait_pids
    for ((n = 0; n < 100; n++)); do grep -qF "robot 1 exits 3" "$tmp/out" && break; sleep 0.05; done
    kill -TERM "$deploy_pid"
    wait_deploy
    [ "$status" -eq 3 ] || fail "exit status $status, expected 3"
    expect_in err "robot 1: mrlc_launch exited 3"
    for r in 0 2; do
      [ "$(cat "$tmp/launch$r.signals")" = SIGTERM ] || fail "launcher $r got '$(cat "$tmp/launch$r.signals")', not SIGTERM"
      expect_in out "[robot$r] robot $r stopped after SIGTERM"
    done
    ;;

  out_refused)
    # An --out that holds anything is refused before any launcher starts (--out=DIR as well).
    mkdir -p "$tmp/runs/robot0"
    touch "$tmp/runs/robot0/summary.csv"
    for form in "--out $tmp/runs" "--out=$tmp/runs"; do
      set +e
      # shellcheck disable=SC2086
      "$src/deploy/launch" --robots $robots $form >"$tmp/out" 2>"$tmp/err"
      status=$?
      set -e
      [ "$status" -eq 2 ] || fail "$form: exit status $status, expected 2"
      expect_in err "deploy/launch: $tmp/runs exists and is not empty"
      for ((r = 0; r < robots; r++)); do [ -e "$tmp/launch$r.pid" ] && fail "$form: launcher $r was started"; done
    done
    ;;

  *)
    echo "robots_test.sh: unknown case '$case_name'" >&2
    exit 2 ;;
esac
echo "ok [$case_name]"
