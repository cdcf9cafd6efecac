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
