#!/usr/bin/env bash
# Tests of mrlc_launch as a program, with fake roles (fake/role.sh): output, supervision, signals,
# launch.yaml, refused deployments, the common arguments.
#
#   launch_test.sh <path of mrlc_launch> <path of fake/role.sh> <robot configuration file> <case>
#
# run and start pass --config <robot configuration file> first (mrlc_launch refuses to start without a
# configuration, and checks it); the fake roles ignore it.
# Every case runs in a fresh temporary directory, removed at the end with every fake role still alive.
# A fake fastdds comes first on PATH: it records its arguments (the launcher must never run it) and never
# touches real shared memory.
set -euo pipefail

absolute() { case "$1" in /*) echo "$1" ;; *) echo "$PWD/$1" ;; esac; }
launch=$(absolute "$1")
fake=$(absolute "$2")
robot=$(absolute "$3")
case_name=$4

tmp=$(mktemp -d "${TMPDIR:-/tmp}/mrlc-launch-test.XXXXXX")
launcher_pid=
others=()      # processes the test started itself, not through the launcher: ended by pid (SIGTERM, then SIGKILL)
shm_files=()   # files in /dev/shm that are this test's: made by it, or left by a role it killed
cleanup() {
  if [ -n "$launcher_pid" ] && kill -0 "$launcher_pid" 2>/dev/null; then kill -KILL "$launcher_pid" 2>/dev/null || true; fi
  local other n
  for other in "${others[@]}"; do
    kill -TERM "$other" 2>/dev/null || continue
    for ((n = 0; n < 60; n++)); do kill -0 "$other" 2>/dev/null || break; sleep 0.05; done
    kill -KILL "$other" 2>/dev/null || true
  done
  for f in "${shm_files[@]}"; do rm -f "/dev/shm/$f"; done
  local pid
  for f in "$tmp"/*.pid; do
    [ -f "$f" ] || continue
    pid=$(cat "$f")
    # Only a process that is still one of our fake roles.
    if grep -qs "role" "/proc/$pid/cmdline"; then kill -KILL "$pid" 2>/dev/null || true; fi
  done
  rm -rf "$tmp"
}
trap cleanup EXIT

export FAKE_DIR=$tmp
mkdir "$tmp/bin"
cat >"$tmp/bin/fastdds" <<'EOF'
#!/usr/bin/env bash
echo "$*" >>"$FAKE_DIR/fastdds.calls"
exit 0
EOF
chmod +x "$tmp/bin/fastdds"
export PATH="$tmp/bin:$PATH"
cd "$tmp"

fail() {
  echo "FAIL [$case_name]: $*" >&2
  for f in out err run/launch.yaml; do
    [ -f "$tmp/$f" ] && { echo "--- $f" >&2; cat "$tmp/$f" >&2; }
  done
  exit 1
}
now() { date +%s.%N; }
elapsed_since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.2f", b - a }'; }
less_than() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a < b) }'; }

# Runs the launcher in the foreground (15 s watchdog), with --config <robot> first: status, out, err.
run() {
  set +e
  timeout -k 2 15 "$launch" --config "$robot" "$@" >"$tmp/out" 2>"$tmp/err"
  status=$?
  set -e
}
# Starts the launcher in the background, with --config <robot> first: launcher_pid, out, err.
start() {
  "$launch" --config "$robot" "$@" >"$tmp/out" 2>"$tmp/err" &
  launcher_pid=$!
}
# Waits (at most 10 s) for the background launcher to exit: status.
wait_launcher() {
  local n
  for ((n = 0; n < 200; n++)); do
    kill -0 "$launcher_pid" 2>/dev/null || break
    sleep 0.05
  done
  kill -0 "$launcher_pid" 2>/dev/null && fail "the launcher is still running after 10 s"
  set +e
  wait "$launcher_pid"
  status=$?
  set -e
  launcher_pid=
}
# Waits (at most 5 s) for the pid files of the given roles.
wait_pids() {
  local role n
  for role in "$@"; do
    for ((n = 0; n < 100; n++)); do
      [ -s "$tmp/$role.pid" ] && break
      sleep 0.05
    done
    [ -s "$tmp/$role.pid" ] || fail "role $role did not start"
  done
}
alive() { kill -0 "$(cat "$tmp/$1.pid")" 2>/dev/null; }
expect_status() { [ "$status" -eq "$1" ] || fail "exit status $status, expected $1"; }
expect_in() { grep -qF -- "$2" "$tmp/$1" || fail "$1 lacks: $2"; }
expect_not_in() { ! grep -qF -- "$2" "$tmp/$1" || fail "$1 has: $2"; }
expect_line() { grep -qxF -- "$2" "$tmp/$1" || fail "$1 lacks the line: $2"; }
# The value of a top-level key of launch.yaml, or of a key of one role's section (outer quotes removed).
unquote() { sed 's/^"\(.*\)"$/\1/'; }
record() { awk -v key="$1" '$0 ~ "^" key ":" { sub("^" key ": *", ""); print; exit }' "$tmp/run/launch.yaml" | unquote; }
role_record() {
  awk -v role="$1" -v key="$2" '
    /^  [a-z_]+:$/ { in_role = ($0 == "  " role ":") }
    in_role && $0 ~ "^    " key ":" { sub("^    " key ": *", ""); print; exit }' "$tmp/run/launch.yaml" | unquote
}
expect_record() { local v; v=$(record "$1"); [[ "$v" == $2 ]] || fail "launch.yaml $1 is '$v', expected '$2'"; }
expect_role_record() {
  local v; v=$(role_record "$1" "$2"); [[ "$v" == $3 ]] || fail "launch.yaml roles.$1.$2 is '$v', expected '$3'"
}
# Writes run.yaml: one role a line, "name: {...}" with FAKE standing for the fake role's path.
deployment() {
  { echo "roles:"; sed "s|FAKE|$fake|g; s|^|  |"; } >"$tmp/${1:-run.yaml}"
}
sleeper='+trap-term, "+sleep:30"'

case "$case_name" in
  output)
    deployment <<EOF
logger: {command: FAKE, args: ["+out:hello", "+out:|table| trial 0 | 1.5e-3", "+err:a warning", "+err:|table| not a table", "+partial:no newline"], finishes_run: true}
servo: {command: FAKE, args: [$sleeper]}
EOF
    run --deployment run.yaml --out run
    expect_status 0
    expect_line out "[logger] hello"
    expect_line out "trial 0 | 1.5e-3"
    expect_line out "[logger] no newline"
    expect_not_in out "|table| trial"
    expect_not_in out "a warning"
    expect_line err "[logger] a warning"
    expect_line err "[logger] |table| not a table"
    expect_not_in err "[logger] hello"
    expect_not_in err "trial 0"
    ;;

  complete)
    deployment <<EOF
logger: {command: FAKE, args: ["+out:logging", "+sleep:0.3"], finishes_run: true}
learner: {command: FAKE, args: ["+sleep:0.6"], finishes_run: true}
servo: {command: FAKE, args: [$sleeper]}
plant: {command: FAKE, args: [$sleeper]}
EOF
    t0=$(now)
    run --deployment run.yaml --out run
    t=$(elapsed_since "$t0")
    expect_status 0
    less_than "$t" 3 || fail "took $t s"
    expect_record outcome complete
    expect_record exit_status 0
    expect_record reason "every finishes_run role exited 0: logger, learner"
    for role in logger learner; do expect_role_record $role stopped_by self; expect_role_record $role exit_status 0; done
    for role in servo plant; do
      expect_role_record $role stopped_by launcher
      expect_role_record $role exit_status 0
      [ -f "$tmp/$role.term" ] || fail "role $role got no SIGTERM"
      alive $role && fail "role $role still running"
    done
    [ -f "$tmp/logger.term" ] && fail "the logger got a SIGTERM after it had exited"
    [ -e fastdds.calls ] && fail "fastdds was run: $(cat fastdds.calls)"
    expect_in run/logs/launch.log "run complete"
    ;;

  terminal)
    # What the terminal shows: by default where the logs are (first), then the table, warnings, errors and
    # the lines that are no log line; every line of a role goes to run/logs/<role>.log, the launcher's own
    # log to run/logs/launch.log. --log-level info: every line here too; --log-level error: errors only.
    deployment <<EOF
logger: {command: FAKE, args: [+argv, "+out:[12:00:00.001] [info] trial 0: reset", "+out:|table| trial 0 | 1.5e-3", "+err:[12:00:00.002] [warning] a warning", "+out:[12:00:00.003] [error] an error", "+err:[12:00:00.004] [debug] a debug line", "+out:not a log line", "+out:[12:00:00] [info] a near miss", "+sleep:0.5"], finishes_run: true}
plant: {command: FAKE, args: ["+out:[12:00:00.005] [info] plant: every peer matched; ready", $sleeper]}
EOF
    level_of_roles() { awk 'prev == "--log-level" { print } { prev = $0 }' logger.argv; }
    run --deployment run.yaml --out run
    expect_status 0
    head -n 1 err | grep -qF "[launch] [info] run directory run; deployment run.yaml: 2 roles" ||
      fail "the first line does not name the run directory"
    sed -n 2p err | grep -qF "[launch] [info] logs: run/logs/<role>.log (logger, plant; launch.log: this launcher); printed here: the table, warnings and errors (--log-level info: every line)" ||
      fail "the second line does not say where the logs are"
    expect_not_in out "trial 0: reset"
    expect_not_in out "every peer matched"
    expect_not_in err "started role"
    expect_not_in err "run complete"
    expect_line out "trial 0 | 1.5e-3"
    expect_line err "[logger] [12:00:00.002] [warning] a warning"
    expect_line out "[logger] [12:00:00.003] [error] an error"
    expect_line out "[logger] not a log line"
    expect_line out "[logger] [12:00:00] [info] a near miss"
    [ "$(level_of_roles)" = info ] || fail "the roles log at '$(level_of_roles)', not info"
    for f in logger plant launch; do [ -f "run/logs/$f.log" ] || fail "no run/logs/$f.log"; done
    expect_line run/logs/logger.log "[12:00:00.001] [info] trial 0: reset"
    expect_line run/logs/logger.log "trial 0 | 1.5e-3"
    expect_line run/logs/logger.log "[12:00:00.002] [warning] a warning"
    expect_line run/logs/logger.log "[12:00:00.004] [debug] a debug line"
    expect_line run/logs/logger.log "not a log line"
    expect_line run/logs/plant.log "[12:00:00.005] [info] plant: every peer matched; ready"
    expect_not_in run/logs/plant.log "trial 0"
    expect_in run/logs/launch.log "[launch] [info] started role logger (pid"
    expect_in run/logs/launch.log "[launch] [info] run complete"
    expect_in run/logs/launch.log "[launch] [info] logs: run/logs/<role>.log"
    # --log-level info: today's output, every line on the terminal (and in the files).
    run --deployment run.yaml --out run2 --log-level info
    expect_status 0
    expect_line out "[logger] [12:00:00.001] [info] trial 0: reset"
    expect_line out "[plant] [12:00:00.005] [info] plant: every peer matched; ready"
    expect_in err "[launch] [info] started role logger (pid"
    expect_in err "[launch] [info] run complete"
    expect_in err "[launch] [info] logs: run2/logs/<role>.log (logger, plant; launch.log: this launcher)"
    expect_not_in err "printed here: the table"
    expect_line run2/logs/logger.log "[12:00:00.001] [info] trial 0: reset"
    [ "$(level_of_roles)" = info ] || fail "--log-level info: the roles log at '$(level_of_roles)'"
    # --log-level error: the table and errors only, no notices; the roles log at error.
    run --deployment run.yaml --out run3 --log-level error
    expect_status 0
    expect_line out "trial 0 | 1.5e-3"
    expect_line out "[logger] [12:00:00.003] [error] an error"
    expect_not_in err "a warning"
    expect_not_in err "run directory"
    [ "$(level_of_roles)" = error ] || fail "--log-level error: the roles log at '$(level_of_roles)'"
    # A log file that cannot be opened (a directory in its place): a warning, then every line of that role on
    # the terminal; the other roles' info stays in their files.
    mkdir -p run4/logs/logger.log
    run --deployment run.yaml --out run4
    expect_status 0
    expect_in err "cannot open run4/logs/logger.log: Is a directory: every line of role logger is printed here from now on"
    expect_line out "[logger] [12:00:00.001] [info] trial 0: reset"
    expect_not_in out "[plant] [12:00:00.005] [info]"
    ;;

  role_fails)
    deployment <<EOF
logger: {command: FAKE, args: [$sleeper], finishes_run: true}
servo: {command: FAKE, args: ["+sleep:0.5", "+exit:3"]}
plant: {command: FAKE, args: [$sleeper]}
EOF
    t0=$(now)
    run --deployment run.yaml --out run
    t=$(elapsed_since "$t0")
    expect_status 1
    less_than "$t" 3 || fail "took $t s"
    servo_pid=$(cat servo.pid)
    expect_in err "[launch] [error] role servo (pid $servo_pid, $fake) died: exit status 3 at 20"
    expect_in err "s after start; stopping the run"
    expect_record outcome failed
    expect_record reason 'role servo died: exit status 3 at 20*'
    expect_role_record servo exit_status 3
    expect_role_record servo status "exit status 3"
    expect_role_record servo stopped_by self
    expect_role_record servo pid "$servo_pid"
    expect_role_record servo ended '20*Z'
    for role in logger plant; do
      [ -f "$tmp/$role.term" ] || fail "role $role got no SIGTERM"
      expect_role_record $role stopped_by launcher
      alive $role && fail "role $role still running"
    done
    ;;

  killed)
    deployment <<EOF
logger: {command: FAKE, args: [$sleeper], finishes_run: true}
servo: {command: FAKE, args: ["+sleep:30"]}
EOF
    start --deployment run.yaml --out run
    wait_pids logger servo
    sleep 0.2
    kill -KILL "$(cat servo.pid)"
    wait_launcher
    expect_status 1
    expect_in err "role servo (pid $(cat servo.pid), $fake) died: killed by signal 9"
    expect_record outcome failed
    expect_record reason 'role servo died: killed by signal 9 (SIGKILL) at *'
    expect_role_record servo signal 9
    expect_role_record servo exit_status "~"
    expect_role_record servo stopped_by self
    expect_role_record logger stopped_by launcher
    ;;

  sigint)
    deployment <<EOF
logger: {command: FAKE, args: [$sleeper], finishes_run: true}
learner: {command: FAKE, args: [$sleeper], finishes_run: true}
servo: {command: FAKE, args: [$sleeper]}
plant: {command: FAKE, args: [$sleeper]}
EOF
    # Started in the background of a script, so with SIGINT ignored: the launcher must handle it anyway.
    start --deployment run.yaml --out run
    wait_pids logger learner servo plant
    sleep 0.2
    expect_record outcome running
    t0=$(now)
    kill -INT "$launcher_pid"
    wait_launcher
    t=$(elapsed_since "$t0")
    expect_status 0
    less_than "$t" 3 || fail "took $t s to stop after SIGINT"
    for role in logger learner servo plant; do
      alive $role && fail "role $role still running"
      [ -f "$tmp/$role.term" ] || fail "role $role got no SIGTERM"
      expect_role_record $role stopped_by launcher
    done
    expect_record outcome interrupted
    expect_record reason 'received SIGINT at *'
    expect_record exit_status 0
    expect_in err "received SIGINT"
    ;;

  ctrl_c)
    # A terminal's Ctrl-C: SIGINT to the whole process group, launcher and roles at once. The roles that die
    # of it end cleanly; the launcher must see its SIGINT before their deaths (no "failed" run).
    deployment <<EOF
logger: {command: FAKE, args: ["+sleep:30"], finishes_run: true}
servo: {command: FAKE, args: ["+sleep:30"]}
plant: {command: FAKE, args: [$sleeper]}
EOF
    # setsid: a process group of its own (in a script's background it is no group leader, so no fork).
    setsid "$launch" --config "$robot" --deployment run.yaml --out run >"$tmp/out" 2>"$tmp/err" &
    launcher_pid=$!
    wait_pids logger servo plant
    sleep 0.2
    [ "$(ps -o pgid= -p "$launcher_pid" | tr -d ' ')" = "$launcher_pid" ] || fail "the launcher is not a group leader"
    kill -INT -- "-$launcher_pid"
    wait_launcher
    expect_status 0
    for role in logger servo plant; do
      alive $role && fail "role $role still running"
      expect_role_record $role stopped_by launcher
    done
    for role in logger servo; do  # SIGINT, or our SIGTERM if it came first: either is a clean end
      sig=$(role_record $role signal)
      [ "$sig" = 2 ] || [ "$sig" = 15 ] || fail "role $role: signal '$sig', expected 2 or 15"
    done
    expect_record outcome interrupted
    expect_record exit_status 0
    ;;

  launcher_killed)
    # SIGKILL to the launcher: every role gets SIGTERM from the kernel (PR_SET_PDEATHSIG).
    deployment <<EOF
logger: {command: FAKE, args: [$sleeper], finishes_run: true}
servo: {command: FAKE, args: [$sleeper]}
EOF
    start --deployment run.yaml --out run
    wait_pids logger servo
    sleep 0.2
    kill -KILL "$launcher_pid"
    wait_launcher
    for role in logger servo; do
      for ((n = 0; n < 40; n++)); do alive $role || break; sleep 0.05; done
      alive $role && fail "role $role outlived the launcher"
      [ -f "$tmp/$role.term" ] || fail "role $role got no SIGTERM when the launcher died"
    done
    ;;

  sigint_twice)
    deployment <<EOF
logger: {command: FAKE, args: [+ignore-term, "+sleep:30"], finishes_run: true}
EOF
    start --deployment run.yaml --out run --stop-timeout-s 8
    wait_pids logger
    sleep 0.2
    kill -INT "$launcher_pid"
    sleep 0.5
    alive logger || fail "the logger stopped on SIGTERM although it ignores it"
    t0=$(now)
    kill -INT "$launcher_pid"
    wait_launcher
    t=$(elapsed_since "$t0")
    less_than "$t" 2 || fail "took $t s after the second SIGINT"
    expect_status 1
    alive logger && fail "the logger is still running"
    expect_record outcome interrupted
    expect_role_record logger signal 9
    expect_in err "killing every role now"
    ;;

  ignore_term)
    deployment <<EOF
logger: {command: FAKE, args: ["+sleep:0.3"], finishes_run: true}
stubborn: {command: FAKE, args: [+ignore-term, "+sleep:30"]}
EOF
    t0=$(now)
    run --deployment run.yaml --out run --stop-timeout-s 1
    t=$(elapsed_since "$t0")
    expect_status 1
    less_than 1.2 "$t" || fail "SIGKILL came after $t s, before the stop timeout"
    less_than "$t" 4 || fail "took $t s"
    expect_in err "role stubborn (pid $(cat stubborn.pid)) was still running 1 s after SIGTERM: sending SIGKILL"
    expect_record outcome complete
    expect_record exit_status 1
    expect_role_record stubborn signal 9
    expect_role_record stubborn stopped_by launcher
    alive stubborn && fail "the stubborn role is still running"
    grep -qF "role stubborn was still running 1 s after SIGTERM and was killed with SIGKILL" run/launch.yaml ||
      fail "launch.yaml does not list the SIGKILL among the problems"
    ;;

  bad_deployment)
    check_refused() {  # file, expected message, more options of the launcher
      local file=$1 message=$2
      shift 2
      rm -rf run
      run --deployment "$file" --out run "$@"
      expect_status 2
      expect_in err "$message"
      [ -e run ] && fail "$file $*: the run directory was created"
      [ -e logger.pid ] && fail "$file $*: a role was started"
      return 0
    }
    good="logger: {command: FAKE, args: [+argv], finishes_run: true}"
    # A deployment with nothing wrong, for the options checked on their own: it runs.
    printf '%s\n' "$good" | deployment good.yaml
    rm -rf run
    run --deployment good.yaml --out run
    expect_status 0
    rm -rf run logger.pid logger.argv
    printf '%s\n' "$good" "servo: {command: FAKE, colour: red}" | deployment unknown.yaml
    check_refused unknown.yaml "unknown.yaml: roles.servo.colour: unknown key"
    printf '%s\n' "$good" "servo: {args: [a]}" | deployment missing.yaml
    check_refused missing.yaml "missing.yaml: roles.servo.command: missing key"
    printf '%s\n' "$good" "servo: {command: FAKE, args: a}" | deployment type.yaml
    check_refused type.yaml "type.yaml: roles.servo.args: expected a sequence of strings"
    printf '%s\n' "$good" "servo: {command: FAKE, finishes_run: 1}" | deployment bool.yaml
    check_refused bool.yaml "bool.yaml: roles.servo.finishes_run: expected true or false"
    printf '%s\n' "$good" "servo: {command: FAKE, host: 'pc 2'}" | deployment host.yaml
    check_refused host.yaml "host.yaml: roles.servo.host: role servo: host 'pc 2': expected local, netns:NAME or an ssh destination"
    printf '%s\n' "$good" | deployment discovery.yaml
    echo "discovery: {mode: server}" >>discovery.yaml
    check_refused discovery.yaml "discovery.yaml: discovery.server: missing key"
    # --discovery-server takes an IPv4 address and a port, not a name: refused, with a deployment that runs.
    check_refused good.yaml "--discovery-server localhost:11811: " --discovery-server localhost:11811
    check_refused good.yaml "--discovery-server 127.0.0.1:0: " --discovery-server 127.0.0.1:0
    printf '%s\n' "$good" "servo: {command: mrlc_no_such_role}" | deployment notfound.yaml
    check_refused notfound.yaml "notfound.yaml: roles.servo.command: role servo: command 'mrlc_no_such_role' not found"
    printf '%s\n' "$good" "servo: {command: ./no_such_file}" | deployment notfound2.yaml
    check_refused notfound2.yaml "roles.servo.command: role servo: command './no_such_file' not found"
    printf 'roles:\n  servo: {command: a\n' >syntax.yaml
    check_refused syntax.yaml "syntax.yaml:"
    check_refused absent.yaml "absent.yaml: deployment file not found"
    # --trials 0: refused by the option itself, with a deployment that runs.
    check_refused good.yaml "--trials: Value 0 not in range" --trials 0
    run --no-such-option
    expect_status 2
    run --help
    expect_status 0
    expect_in out "|table| "
    expect_in out "--stop-timeout-s"
    ;;

  no_config)
    # Without --config every role would die at once ("--config is required"): refused before anything starts.
    deployment <<EOF
logger: {command: FAKE, args: [+argv], finishes_run: true}
servo: {command: FAKE, args: [$sleeper]}
EOF
    refused() {  # expected message, then the launcher's arguments (no --config of run's)
      local message=$1
      shift
      rm -rf run
      set +e
      timeout -k 2 15 "$launch" "$@" >"$tmp/out" 2>"$tmp/err"
      status=$?
      set -e
      expect_status 2
      expect_in err "$message"
      for role in logger servo; do [ -e $role.pid ] && fail "role $role was started ($*)"; done
      [ -e run ] && fail "the run directory was created ($*)"
      [ -e fastdds.calls ] && fail "fastdds was run ($*)"
      return 0
    }
    refused "--config is required" --deployment run.yaml --out run
    refused "--config is required" --deployment run.yaml --out run --set experiment.trials=3 --trials 2
    # A configuration the roles would refuse is refused here, with their message.
    echo "no_such_key: 1" >unknown.yaml
    refused "configuration refused: unknown.yaml: no_such_key: unknown key" --config "$robot" --config unknown.yaml \
      --deployment run.yaml --out run
    refused "configuration refused: --set: experiment.trials" --config "$robot" --set experiment.trials=-1 \
      --deployment run.yaml --out run
    echo "experiment: {trials: 5}" >partial.yaml
    refused "configuration refused: partial.yaml" --config partial.yaml --deployment run.yaml --out run
    # --help still needs nothing.
    set +e
    "$launch" --help >"$tmp/out" 2>"$tmp/err"
    status=$?
    set -e
    expect_status 0
    expect_in out "--config is required"
    ;;

  arguments)
    deployment <<EOF
logger: {command: FAKE, args: [+argv, "two words"], finishes_run: true}
EOF
    echo "experiment: {seed: 7}" >a.yaml
    echo "servo: {kp: [240.0, 30.0, 7.0]}" >b.yaml
    run --deployment run.yaml --config a.yaml --config b.yaml --set experiment.seed=3 \
      --set 'disturbance.fluctuation_bound=[0, 0, 0]' --trials 4 --domain 7 --robot-id 3 --log-level debug --out run
    expect_status 0
    printf '%s\n' +argv "two words" --config "$robot" --config a.yaml --config b.yaml --set experiment.seed=3 \
      --set "disturbance.fluctuation_bound=[0, 0, 0]" --set experiment.trials=4 --domain 7 --robot-id 3 --run-dir run \
      --log-level debug --role logger >expected.argv
    diff expected.argv logger.argv >&2 || fail "the role's arguments differ from the expected ones (above)"
    expect_role_record logger command "$fake"
    expect_record command_line "[$launch, --config, $robot, --deployment, run.yaml, --config, a.yaml, --config, b.yaml, --set, experiment.seed=3, --set, *"
    # The defaults, from another directory: runs/<UTC timestamp> relative to the cwd.
    mkdir elsewhere
    (cd elsewhere && timeout 15 "$launch" --config "$robot" --deployment ../run.yaml >/dev/null 2>&1) ||
      fail "the default run failed"
    dir=$(awk 'prev == "--run-dir" { print } { prev = $0 }' logger.argv)
    [[ "$dir" =~ ^runs/[0-9]{8}T[0-9]{6}Z$ ]] || fail "default run directory '$dir'"
    [ -f "elsewhere/$dir/launch.yaml" ] || fail "no elsewhere/$dir/launch.yaml"
    tail -n 10 logger.argv | tr '\n' ' ' >tail.argv
    [ "$(cat tail.argv)" = "--domain 0 --robot-id 0 --run-dir $dir --log-level info --role logger " ] ||
      fail "default arguments: $(cat tail.argv)"
    # Of --deployment given twice the last one counts (deploy/launch puts the default first).
    rm -f logger.argv
    run --deployment no-such-deployment.yaml --deployment run.yaml --out run3
    expect_status 0
    [ -s logger.argv ] || fail "the last --deployment did not run"
    # Bad values are refused before anything starts.
    run --deployment run.yaml --config missing.yaml --out run2
    expect_status 2
    expect_in err "--config missing.yaml: configuration file not found"
    run --deployment run.yaml --set novalue --out run2
    expect_status 2
    [ -e run2 ] && fail "run2 was created"
    ;;

  resolution)
    # Relative to the deployment file's directory, and a bare name on PATH.
    mkdir -p dep tools
    cp "$fake" tools/fake_role.sh
    cp "$fake" bin/mrlc_fake_role
    cat >dep/d.yaml <<EOF
roles:
  logger: {command: ../tools/fake_role.sh, args: [+argv], finishes_run: true}
  learner: {command: mrlc_fake_role, args: [+argv], finishes_run: true}
EOF
    run --deployment dep/d.yaml --out run
    expect_status 0
    expect_role_record logger command "$tmp/tools/fake_role.sh"
    expect_role_record learner command "$tmp/bin/mrlc_fake_role"
    [ "$(head -n 1 logger.argv)" = "+argv" ] || fail "the logger did not run"
    [ "$(head -n 1 learner.argv)" = "+argv" ] || fail "the learner did not run"
    ;;

  out_refused)
    deployment <<EOF
logger: {command: FAKE, args: [+argv], finishes_run: true}
EOF
    for file in summary.csv steps.csv; do
      rm -rf run
      mkdir run
      touch "run/$file"
      run --deployment run.yaml --out run
      expect_status 2
      expect_in err "already holds a run"
      [ -e logger.pid ] && fail "a role was started"
      [ -e run/launch.yaml ] && fail "launch.yaml was written into a refused directory"
    done
    # A directory without a run is accepted.
    rm -rf run
    mkdir run
    touch run/notes.txt
    run --deployment run.yaml --out run
    expect_status 0
    ;;

  busy)
    # A run directory another launch is writing: a second launch, fresh or --resume, exits 2 naming the holder
    # before it changes anything; once the first has been killed (kill -9), its lock is taken over.
    deployment <<EOF
logger: {command: FAKE, args: [$sleeper], finishes_run: true}
EOF
    start --deployment run.yaml --out run
    first=$launcher_pid
    wait_pids logger
    for ((n = 0; n < 100; n++)); do [ -s run/launch.yaml ] && break; sleep 0.05; done
    cp run/launch.yaml launch.before
    for resume in "" --resume; do
      rm -f logger.pid
      run --deployment run.yaml --out run $resume
      expect_status 2
      expect_in err "run directory run is in use by mrlc_launch (pid $first on host $(hostname)"
      [ -e logger.pid ] && fail "a second logger was started ${resume:-(fresh)}"
      cmp -s launch.before run/launch.yaml || fail "the second launch ${resume:-(fresh)} changed launch.yaml"
      ls run | grep -q until-trial && fail "the second launch ${resume:-(fresh)} kept files aside: $(ls run)"
    done
    kill -0 "$first" || fail "the first launch ended"
    kill -KILL "$first"
    wait_launcher
    start --deployment run.yaml --out run --resume
    wait_pids logger
    grep -qx "pid: $launcher_pid" run/run.lock || fail "the lock of a killed launch was not taken over: $(cat run/run.lock)"
    ;;

  shm_crash)
    # A real role (mrlc_servo, a Fast DDS participant with shared memory) killed with SIGKILL: the launcher
    # removes the segment it owned, and nothing else: not the segment of a live participant of another
    # process (a servo the test starts itself, on the same domain), not the domain's port segments, not a
    # stale-looking segment of another program (a dummy made here, that `fastdds shm clean` would remove).
    domain=204  # 200-209 are this test suite's
    servo_bin="$(dirname "$launch")/mrlc_servo"
    [ -x "$servo_bin" ] || fail "no $servo_bin (build mrlc_servo)"
    segments_of() {  # the Fast DDS segments a process owns: the fastrtps_<hex>_el it holds open
      local fd target
      for fd in /proc/"$1"/fd/*; do
        target=$(readlink "$fd" 2>/dev/null) || continue
        if [[ $target =~ ^/dev/shm/(fastrtps_[0-9a-f]+)_el$ ]]; then echo "${BASH_REMATCH[1]}"; fi
      done | sort -u
    }
    ports_of() {  # the port segments a process listens on
      local fd target
      for fd in /proc/"$1"/fd/*; do
        target=$(readlink "$fd" 2>/dev/null) || continue
        if [[ $target =~ ^/dev/shm/(fastrtps_port[0-9]+)_el$ ]]; then echo "${BASH_REMATCH[1]}"; fi
      done | sort -u
    }
    mkdir other
    MRLC_DDS_NETWORK=host "$servo_bin" --config "$robot" --domain $domain --robot-id 1 --run-dir other --role servo \
      --peer-timeout-s 25 >other/out 2>&1 &
    other_pid=$!
    others+=("$other_pid")
    for ((n = 0; n < 200; n++)); do
      other_segment=$(segments_of "$other_pid")
      [ -n "$other_segment" ] && [ -n "$(ports_of "$other_pid")" ] && break
      sleep 0.05
    done
    [ -n "$other_segment" ] || fail "the other servo holds no segment after 10 s: $(cat other/out)"
    other_ports=$(ports_of "$other_pid")
    dummy=fastrtps_$(od -An -N8 -tx1 /dev/urandom | tr -d ' \n')
    shm_files+=("$dummy" "${dummy}_el")
    : >"/dev/shm/$dummy"
    : >"/dev/shm/${dummy}_el"
    deployment <<EOF
logger: {command: FAKE, args: [$sleeper], finishes_run: true}
servo: {command: $servo_bin, args: [--peer-timeout-s, "25"]}
EOF
    crash() {  # launcher options...: starts the run, SIGKILLs its servo once the launcher has seen its segment
      rm -rf run
      start --deployment run.yaml --out run --domain $domain --log-level debug "$@"
      local line=
      for ((n = 0; n < 200; n++)); do
        line=$(grep -o 'role servo (pid [0-9]*) holds the Fast DDS shared memory fastrtps_[0-9a-f]*' err || true)
        [ -n "$line" ] && break
        sleep 0.05
      done
      [ -n "$line" ] || fail "the launcher did not see the servo's segment within 10 s"
      servo_pid=$(echo "$line" | sed 's/.*(pid \([0-9]*\)).*/\1/')
      segment=${line##* }
      # The launcher's scan of the servo's descriptors and ours are two moments: once, under load, ours found
      # none (a CI run here); look again for up to 2 s before calling it a failure.
      for ((n = 0; n < 40; n++)); do
        [ "$(segments_of "$servo_pid")" = "$segment" ] && break
        sleep 0.05
      done
      [ "$(segments_of "$servo_pid")" = "$segment" ] ||
        fail "the servo (pid $servo_pid, $(kill -0 "$servo_pid" 2>/dev/null && echo alive || echo gone)) holds '$(segments_of "$servo_pid")', not $segment"
      [ -e "/dev/shm/$segment" ] || fail "no /dev/shm/$segment"
      shm_files+=("$segment" "${segment}_el")  # removed at the end if the launcher leaves them
      kill -KILL "$servo_pid"
      wait_launcher
      expect_status 1
      expect_in err "role servo (pid $servo_pid, $servo_bin) died: killed by signal 9"
    }
    others_intact() {
      kill -0 "$other_pid" 2>/dev/null || fail "the other servo died: $(cat other/out)"
      [ "$(segments_of "$other_pid")" = "$other_segment" ] || fail "the other servo lost its segment"
      local f
      for f in "$other_segment" "${other_segment}_el" "$dummy" "${dummy}_el"; do
        [ -e "/dev/shm/$f" ] || fail "/dev/shm/$f was removed"
      done
      for f in $other_ports; do
        [ -e "/dev/shm/$f" ] && [ -e "/dev/shm/${f}_el" ] || fail "the port segment /dev/shm/$f was removed"
      done
    }
    crash
    expect_in err "role servo (pid $servo_pid) killed by SIGKILL: removed its Fast DDS shared memory $segment ${segment}_el"
    for f in "$segment" "${segment}_el"; do [ -e "/dev/shm/$f" ] && fail "/dev/shm/$f is still there"; done
    others_intact
    # --keep-shm: the crashed role's segment stays; the test removes it (no process holds its lock).
    crash --keep-shm
    expect_in err "role servo (pid $servo_pid) killed by SIGKILL: its Fast DDS shared memory stays (--keep-shm): $segment"
    expect_not_in err "removed its Fast DDS shared memory"
    [ -e "/dev/shm/$segment" ] && [ -e "/dev/shm/${segment}_el" ] || fail "--keep-shm: /dev/shm/$segment was removed"
    flock -n -x "/dev/shm/${segment}_el" true || fail "the lock of the killed servo's segment is still held"
    rm -f "/dev/shm/$segment" "/dev/shm/${segment}_el"
    others_intact
    [ -e fastdds.calls ] && fail "fastdds was run: $(cat fastdds.calls)"
    ;;

  hosts)
    # Fake ip and ssh: they record their arguments, then run the command as the real ones would on the host.
    cat >bin/ip <<'EOF'
#!/usr/bin/env bash
echo "$*" >>"$FAKE_DIR/ip.calls"
[ "$1 $2" = "netns exec" ] || exit 1
shift 3
exec "$@"
EOF
    cat >bin/ssh <<'EOF'
#!/usr/bin/env bash
echo "$*" >>"$FAKE_DIR/ssh.calls"
exec sh -c "${@: -1}"
EOF
    chmod +x bin/ip bin/ssh
    deployment <<EOF
logger: {command: FAKE, args: [+env, +argv], finishes_run: true}
learner: {command: FAKE, args: [+env, "+sleep:0.3"], host: "netns:mrlc-x", finishes_run: true}
servo: {command: FAKE, args: [+env, "two words", $sleeper], host: robot@pc2}
EOF
    # Roles on several hosts need a keystore, or an explicit security: none (with a warning).
    run --deployment run.yaml --out run0 --domain 7
    expect_status 2
    expect_in err "security: the roles span more than one host"
    echo "security: none" >>run.yaml
    run --deployment run.yaml --out run --domain 7
    expect_status 0
    expect_in err "security: none, and the roles span more than one host"
    expect_in ip.calls "netns exec mrlc-x $fake +env +sleep:0.3 --config $robot --domain 7 --robot-id 0 --run-dir run --log-level info --role learner"
    grep -qxE -- "-o BatchMode=yes -tt -- robot@pc2 cd $tmp && exec env MRLC_DDS_TRANSPORT=udp MRLC_RUN_TOKEN=[0-9a-f]{32} $fake \\+env 'two words' \\+trap-term \\+sleep:30 --config $robot --domain 7 --robot-id 0 --run-dir run --log-level info --role servo" ssh.calls ||
      fail "ssh.calls: $(cat ssh.calls)"
    for role in logger learner servo; do
      [ "$(cat $role.env)" = "MRLC_DDS_TRANSPORT=udp" ] || fail "the $role's environment: $(cat $role.env)"
    done
    expect_record transport udp
    expect_record discovery multicast
    expect_role_record learner host "netns:mrlc-x"
    expect_role_record learner environment "\\[MRLC_DDS_TRANSPORT=udp, MRLC_RUN_TOKEN=*\\]"
    expect_role_record servo stopped_by launcher
    [ -f servo.term ] || fail "the ssh role did not get SIGTERM"
    ;;

  discovery)
    # A fake discovery server: records its arguments, runs until SIGTERM.
    cat >bin/fake-discovery-server <<'EOF'
#!/usr/bin/env bash
echo "$*" >>"$FAKE_DIR/server.calls"
trap 'echo stopped >>"$FAKE_DIR/server.calls"; exit 0' TERM
echo "### Server is running ###"
while :; do sleep 0.05; done
EOF
    chmod +x bin/fake-discovery-server
    deployment <<EOF
logger: {command: FAKE, args: [+env, "+sleep:0.3"], finishes_run: true}
EOF
    echo "discovery: {mode: server, server: '127.0.0.1:14999', command: fake-discovery-server}" >>run.yaml
    run --deployment run.yaml --out run
    expect_status 0
    [ "$(head -1 server.calls)" = "-i 0 -l 127.0.0.1 -p 14999" ] || fail "the server's arguments: $(cat server.calls)"
    expect_line server.calls stopped
    [ "$(cat logger.env)" = "MRLC_DDS_DISCOVERY_SERVER=127.0.0.1:14999
MRLC_DDS_NETWORK=host" ] || fail "the logger's environment: $(cat logger.env)"
    expect_line out "[discovery_server] ### Server is running ###"
    expect_record discovery "server 127.0.0.1:14999 (started on local)"
    expect_record transport builtin
    expect_role_record discovery_server command "$tmp/bin/fake-discovery-server"
    expect_role_record discovery_server stopped_by launcher
    expect_role_record discovery_server status "exit status 0"
    # --discovery-server replaces the address; start_server: false starts none; the server dying fails the run.
    rm -f server.calls logger.env
    deployment <<EOF
logger: {command: FAKE, args: [+env, "+sleep:1"], finishes_run: true}
EOF
    cat >bin/fake-discovery-server <<'EOF'
#!/usr/bin/env bash
echo "$*" >>"$FAKE_DIR/server.calls"
exit 3
EOF
    echo "discovery: {mode: server, server: '127.0.0.1:1', start_server: false}" >>run.yaml
    run --deployment run.yaml --out run2 --discovery-server 10.0.0.9:11811
    expect_status 0
    [ -f server.calls ] && fail "a server was started with start_server: false"
    [ "$(cat logger.env)" = "MRLC_DDS_DISCOVERY_SERVER=10.0.0.9:11811
MRLC_DDS_NETWORK=host" ] || fail "the logger's environment: $(cat logger.env)"
    deployment <<EOF
logger: {command: FAKE, args: [+env, "+sleep:1"], finishes_run: true}
EOF
    echo "discovery: {mode: server, server: '127.0.0.1:1', command: fake-discovery-server}" >>run.yaml
    run --deployment run.yaml --out run3 --discovery-server 10.0.0.9:11811
    expect_status 1
    [ "$(head -1 server.calls)" = "-i 0 -l 10.0.0.9 -p 11811" ] || fail "the server's arguments: $(cat server.calls)"
    expect_in err "role discovery_server (pid"
    grep -q "outcome: failed" run3/launch.yaml || fail "launch.yaml does not say failed"
    ;;

  *)
    echo "launch_test.sh: unknown case '$case_name'" >&2
    exit 2 ;;
esac
echo "ok [$case_name]"
