#!/usr/bin/env bash
# Tests of the build step of the deploy/ commands (mrlc_build_tree of deploy/lib/setup.sh) with a fake cmake
# first on PATH: it prints one line, "[deploy] building DIR (...; log: DIR/build.log)", and nothing else;
# what cmake and the build say goes to DIR/build.log; when the configure or the build fails, the log's last
# lines and the failure are printed and the status is non-zero.
#
#   build_output_test.sh <source directory>
set -euo pipefail

src=$1
tmp=$(mktemp -d "${TMPDIR:-/tmp}/mrlc-build-output-test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
fail() {
  echo "FAIL: $*" >&2
  for f in out err tree/build.log; do [ -f "$tmp/$f" ] && { echo "--- $f" >&2; cat "$tmp/$f" >&2; }; done
  exit 1
}

# The fake cmake: configure (-S ... -B DIR) writes DIR/build.ninja; --build prints what ninja, the compiler
# and fastddsgen would, and exits $FAKE_BUILD_STATUS (default 0). Both print on stdout and stderr.
mkdir "$tmp/bin"
cat >"$tmp/bin/cmake" <<'FAKE'
#!/usr/bin/env bash
echo "$*" >>"$FAKE_DIR/cmake.calls"
if [ "$1" = --build ]; then
  echo "[1/3] Generating mrlc.hpp"
  echo "openjdk: fastddsgen chatter" >&2
  echo "[2/3] Building CXX object a.cc.o"
  echo "warning: something a compiler says" >&2
  echo "[3/3] Linking CXX executable bin/x"
  exit "${FAKE_BUILD_STATUS:-0}"
fi
while (($#)); do [ "$1" = -B ] && dir=$2; shift; done
echo "-- Configuring done"
echo "CMake Warning: a configure warning" >&2
[ -n "${FAKE_CONFIGURE_STATUS:-}" ] && exit "$FAKE_CONFIGURE_STATUS"
touch "$dir/build.ninja"
FAKE
chmod +x "$tmp/bin/cmake"
export FAKE_DIR=$tmp PATH="$tmp/bin:$PATH"

build() {  # runs mrlc_build_tree on $tmp/tree: status, out, err
  set +e
  bash -c 'source "$1/deploy/lib/setup.sh"; mrlc_build_tree "$2" "Release" -DCMAKE_BUILD_TYPE=Release -- "${@:3}"' \
    build "$src" "$tmp/tree" "$@" >"$tmp/out" 2>"$tmp/err"
  status=$?
  set -e
}
one_line() {  # the expected only line of stderr
  [ "$status" -eq 0 ] || fail "exit status $status"
  [ ! -s "$tmp/out" ] || fail "the build printed on stdout"
  [ "$(wc -l <"$tmp/err")" -eq 1 ] || fail "the build printed $(wc -l <"$tmp/err") lines, not one"
  [ "$(cat "$tmp/err")" = "$1" ] || fail "the line is '$(cat "$tmp/err")', not '$1'"
}
log="$tmp/tree/build.log"

# First time: configure, then build; one line.
build
one_line "[deploy] building $tmp/tree (Release; configuring it first; log: $log)"
grep -qF -- "-S $src -B $tmp/tree -G Ninja -DCMAKE_BUILD_TYPE=Release" "$tmp/cmake.calls" || fail "no configure"
for text in "-- Configuring done" "CMake Warning: a configure warning" "[2/3] Building CXX object a.cc.o" \
  "openjdk: fastddsgen chatter" "warning: something a compiler says"; do
  grep -qF -- "$text" "$log" || fail "build.log lacks '$text'"
done
echo "ok: configure and build print one line; their output is in build.log"

# Then incrementally, with targets: one line, the log replaced.
build mrlc_keys
one_line "[deploy] building $tmp/tree (incremental; log: $log)"
[ "$(tail -n 1 "$tmp/cmake.calls")" = "--build $tmp/tree --target mrlc_keys -- -j$(nproc)" ] ||
  fail "the build ran as '$(tail -n 1 "$tmp/cmake.calls")'"
! grep -qF -- "-- Configuring done" "$log" || fail "build.log was not replaced"
echo "ok: an incremental build prints one line"

# A failed build: the log's tail, the failure, a non-zero status.
FAKE_BUILD_STATUS=1 build
[ "$status" -ne 0 ] || fail "a failed build exited 0"
grep -qF "warning: something a compiler says" "$tmp/err" || fail "the tail of the log was not printed"
grep -qF "[deploy] error: build of $tmp/tree failed (log: $log)" "$tmp/err" || fail "the failure was not said"
echo "ok: a failed build prints the tail of its log"

# A failed configure, likewise.
rm -rf "$tmp/tree"
FAKE_CONFIGURE_STATUS=1 build
[ "$status" -ne 0 ] || fail "a failed configure exited 0"
grep -qF "CMake Warning: a configure warning" "$tmp/err" || fail "the tail of the configure log was not printed"
grep -qF "[deploy] error: cmake configure of $tmp/tree failed (log: $log)" "$tmp/err" || fail "the failure was not said"
echo "ok: a failed configure prints the tail of its log"
echo PASS
