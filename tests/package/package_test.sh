#!/usr/bin/env bash
# ctest package.deb: the Debian package, from deploy/package, then its programs without the checkout.
#
#   package_test.sh SOURCE_DIR BUILD_DIR DOMAIN
#
# 1. deploy/package --out TMP --build BUILD_DIR: exit 0, so lintian --fail-on error passed (its log is checked
#    for no E: line too);
# 2. dpkg-deb -c lists every program, the IDL, every config/**.yaml and dds_profiles.xml, deploy/local.yaml
#    and every deploy/examples/ file, copyright and changelog.gz; Depends names Fast DDS (dpkg-shlibdeps ran);
# 3. dpkg-deb -x into TMP/root; then, in a mount namespace with a tmpfs over SOURCE_DIR and BUILD_DIR, from an
#    empty working directory and an environment that names no path of either: mrlc_launch --help,
#    mrlc_inprocess --trials 1 (its default --robot config/seiko_tt3000.yaml, the installed one), and
#    mrlc_launch --config config/seiko_tt3000.yaml --trials 1 (the installed deploy/local.yaml, the roles beside
#    the installed launcher, the installed QoS profiles): summary.csv holds trial 0.
# Exit 77 when the mount namespace cannot be made (not root, no unshare). Everything it started is ended by
# its pid, and TMP removed, on exit.
set -euo pipefail

src=$(cd "$1" && pwd) build=$(cd "$2" && pwd) domain=$3
tmp=$(mktemp -d)
inner_pid=""
cleanup() {
  if [ -n "$inner_pid" ] && kill -0 "$inner_pid" 2>/dev/null; then
    kill -TERM "$inner_pid" 2>/dev/null || true  # its trap ends the launcher it started, by pid
    sleep 2
    kill -KILL "$inner_pid" 2>/dev/null || true
  fi
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL [package]: $*" >&2; exit 1; }
check() { echo "check [package]: $*"; }
skip() { echo "SKIP [package]: $*" >&2; exit 77; }
cd "$tmp"

under() { case "$1/" in "$2"/*) return 0 ;; *) return 1 ;; esac; }
if under "$tmp" "$src" || under "$tmp" "$build"; then skip "the temporary directory $tmp is inside the tree it hides"; fi
[ "$(id -u)" -eq 0 ] || skip "hiding the checkout needs a mount namespace, as root (unshare --mount)"
unshare --mount --propagation private true 2>/dev/null || skip "unshare --mount is not available here"

# 1. The package, lintian.
"$src/deploy/package" --out "$tmp/out" --build "$build" >"$tmp/package.out" 2>"$tmp/package.err" ||
  { cat "$tmp/package.err" >&2; fail "deploy/package failed"; }
deb=$(tail -n 1 "$tmp/package.out")
version=$(sed -n 's/^project(mrlc VERSION \([0-9.]*\).*/\1/p' "$src/CMakeLists.txt")
[ "$deb" = "$tmp/out/mrlc_${version}_amd64.deb" ] && [ -f "$deb" ] || fail "no mrlc_${version}_amd64.deb: '$deb'"
[ -f "$build/lintian.log" ] || fail "lintian did not run (no $build/lintian.log)"
! grep '^E:' "$build/lintian.log" || fail "lintian reports errors"
check "deploy/package wrote $(basename "$deb"); lintian: no errors, $(grep -c '^W:' "$build/lintian.log" || true) warnings"

# 2. What it holds.
dpkg-deb -c "$deb" | awk '{print $NF}' | sed 's|^\./|/|' >"$tmp/contents"
expected=(/usr/share/mrlc/idl/mrlc.idl /usr/share/mrlc/deploy/local.yaml /usr/share/doc/mrlc/copyright
          /usr/share/doc/mrlc/changelog.gz)
for program in mrlc_launch mrlc_plant mrlc_servo mrlc_force_sensor mrlc_force_replay mrlc_learner mrlc_logger \
               mrlc_inprocess mrlc_discovery_server mrlc_topic mrlc_keys mrlc_bench_inprocess mrlc_bench_law \
               mrlc_bench_engines dds_pingpong; do
  expected+=("/usr/bin/$program")
done
while IFS= read -r file; do expected+=("/usr/share/mrlc/$file"); done < <(
  cd "$src" && git ls-files 'config/*.yaml' 'config/dds_profiles.xml' 'deploy/examples/*')
((${#expected[@]} > 25)) || fail "the expected list is short (${#expected[@]}): git ls-files found no config?"
for file in "${expected[@]}"; do grep -qxF "$file" "$tmp/contents" || fail "dpkg-deb -c lists no $file"; done
! grep -q "^/usr/\(lib\|include\)" "$tmp/contents" || fail "the package holds libraries or headers"
depends=$(dpkg-deb -f "$deb" Depends)
for library in libfastrtps libyaml-cpp libspdlog libmujoco; do
  [[ $depends == *"$library"* ]] || fail "Depends names no $library: $depends"
done
check "dpkg-deb -c: all ${#expected[@]} expected files; Depends: $depends"

# 3. The installed programs, with the checkout and the build tree hidden.
root="$tmp/root"
dpkg-deb -x "$deb" "$root"
mkdir -p "$tmp/work" "$tmp/home"
cat >"$tmp/inside.sh" <<'INSIDE'
set -euo pipefail
src=$1 build=$2 root=$3 work=$4 domain=$5
launcher_pid=""
trap '[ -z "$launcher_pid" ] || kill -TERM "$launcher_pid" 2>/dev/null || true' EXIT TERM
fail() { echo "FAIL [package]: $*" >&2; exit 1; }
check() { echo "check [package]: $*"; }
mount -t tmpfs -o size=1m,mode=0755 mrlc-hidden "$src"
case "$build/" in "$src"/*) ;; *) mount -t tmpfs -o size=1m,mode=0755 mrlc-hidden "$build" ;; esac
[ ! -e "$src/CMakeLists.txt" ] && [ ! -e "$build/CMakeCache.txt" ] || fail "the checkout is still visible"
cd "$work"
share="$root/usr/share/mrlc"

status=0
"$root/usr/bin/mrlc_launch" --help >help.txt || status=$?
((status == 0)) || fail "mrlc_launch --help: exit $status"
grep -q "Starts the MRLC roles" help.txt || fail "mrlc_launch --help printed no description"
check "mrlc_launch --help"

"$root/usr/bin/mrlc_inprocess" --trials 1 --quiet --out inprocess >inprocess.log 2>&1 || status=$?
((status == 0)) || { cat inprocess.log >&2; fail "mrlc_inprocess --trials 1: exit $status"; }
[ "$(wc -l <inprocess/summary.csv)" -eq 2 ] && grep -q '^0,' inprocess/summary.csv ||
  fail "mrlc_inprocess: summary.csv holds no row of trial 0"
check "mrlc_inprocess --trials 1 (the installed config/seiko_tt3000.yaml)"

"$root/usr/bin/mrlc_launch" --config config/seiko_tt3000.yaml --trials 1 --domain "$domain" --out distributed \
  >launch.log 2>&1 &
launcher_pid=$!
status=0
wait "$launcher_pid" || status=$?
launcher_pid=""
if ((status != 0)); then
  cat launch.log >&2
  for f in distributed/logs/*.log; do [ -f "$f" ] && { echo "--- $f" >&2; tail -20 "$f" >&2; }; done
  fail "mrlc_launch --trials 1: exit $status"
fi
[ "$(wc -l <distributed/summary.csv)" -eq 2 ] && grep -q '^0,' distributed/summary.csv ||
  fail "mrlc_launch: summary.csv holds no row of trial 0"
grep -qF "$share/config/seiko_tt3000.yaml" distributed/metadata.yaml ||
  fail "metadata.yaml names no installed configuration as its source"
grep -qF "$share/deploy/local.yaml" distributed/launch.yaml || fail "launch.yaml names no installed deployment"
for role in logger learner force_sensor servo plant; do
  grep -qF "$root/usr/bin/mrlc_$role" distributed/launch.yaml || fail "launch.yaml: $role is not the installed one"
done
check "mrlc_launch --trials 1 --domain $domain: trial 0 in summary.csv; installed deployment, configuration, roles"
INSIDE
env -i PATH="$root/usr/bin:/usr/sbin:/usr/bin:/sbin:/bin" HOME="$tmp/home" LANG=C.UTF-8 \
  unshare --mount --propagation private bash "$tmp/inside.sh" "$src" "$build" "$root" "$tmp/work" "$domain" &
inner_pid=$!
status=0
wait "$inner_pid" || status=$?
inner_pid=""
((status == 0)) || fail "the installed programs (above)"
echo "PASS [package]"
