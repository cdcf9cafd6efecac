# The frame of the end-to-end tests that start processes of their own beside a run (intrusion_test.sh,
# integrity_test.sh, secured_test.sh). Sourced after `case` is set.
#
# A scratch directory $tmp, removed on exit, pass or fail, after every process in pids (add yours with
# pids+=("$!")) is stopped by its pid (SIGTERM, SIGKILL 3 s later); fail() names the case and shows the end
# of every log and output file in $tmp; check() announces a step; skip() exits 77 (ctest: skipped).
tmp=$(mktemp -d)
pids=()
stop_pid() {
  local pid=$1 i
  [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null || return 0
  kill -TERM "$pid" 2>/dev/null || true
  for i in $(seq 30); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.1; done
  kill -KILL "$pid" 2>/dev/null || true
}
frame_cleanup() {
  local pid
  for pid in "${pids[@]}"; do stop_pid "$pid"; done  # a launcher's roles end with it (PR_SET_PDEATHSIG)
  rm -rf "$tmp"
}
trap frame_cleanup EXIT
fail() {
  echo "FAIL [$case]: $*" >&2
  for f in "$tmp"/*.log "$tmp"/*.out; do [ -f "$f" ] && { echo "--- $f (last ${MRLC_TEST_LOG_LINES:-30} lines)" >&2; tail -"${MRLC_TEST_LOG_LINES:-30}" "$f" >&2; }; done
  exit 1
}
check() { echo "check [$case]: $*"; }
skip() { echo "SKIP [$case]: $*"; exit 77; }
# The run token of a launch as soon as its launch.yaml holds it (written when the roles start), at most 15 s
# or until the launcher (pid $2) ends; fails the test without it. A forger that starts then is on the domain
# for the whole run.
run_token_of() {  # run_token_of RUN_DIR LAUNCHER_PID
  local token="" _
  for _ in $(seq 300); do
    token=$(grep -so 'MRLC_RUN_TOKEN=[0-9a-f]*' "$1/launch.yaml" | head -1 | cut -d= -f2 || true)
    [ -n "$token" ] && break
    kill -0 "$2" 2>/dev/null || break
    sleep 0.05
  done
  [ -n "$token" ] || fail "no run token in $1/launch.yaml"
  echo "$token"
}
