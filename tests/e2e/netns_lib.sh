# Shared by the end-to-end tests that need network namespaces (discovery_test.sh, hosts_test.sh). Sourced.
#
# They need root, ip (iproute2) and nft (nftables): netns_require fails the test with a clear message when
# any is missing, so such a test never passes without having run.

netns_require() {
  [ "$(id -u)" -eq 0 ] || { echo "FAIL: this test creates network namespaces and needs root (run ctest as root)" >&2; exit 1; }
  command -v ip >/dev/null || { echo "FAIL: ip not found (Debian package iproute2)" >&2; exit 1; }
  command -v nft >/dev/null || { echo "FAIL: nft not found (Debian package nftables)" >&2; exit 1; }
  local probe="mrlc-probe-$$"
  ip netns add "$probe" 2>/dev/null || { echo "FAIL: ip netns add does not work here (no CAP_SYS_ADMIN?)" >&2; exit 1; }
  ip netns del "$probe"
}

# The frame every such test shares: a scratch directory $tmp, removed with the namespaces on exit, pass or
# fail; fail() names the case ($case) and shows the end of every log in $tmp; check() announces a step.
netns_test_frame() {
  tmp=$(mktemp -d)
  trap 'netns_cleanup; rm -rf "$tmp"' EXIT
}
fail() {
  echo "FAIL [$case]: $*" >&2
  for f in "$tmp"/*.log; do [ -f "$f" ] && { echo "--- $f (last 40 lines)" >&2; tail -40 "$f" >&2; }; done
  exit 1
}
check() { echo "check [$case]: $*"; }

# The namespaces this test created, removed by netns_cleanup (call it from the EXIT trap).
netns_created=()
netns_add() {
  ip netns add "$1"
  netns_created+=("$1")
  ip -n "$1" link set lo up
}
netns_links=()  # links of the root namespace a test added (removed by netns_cleanup)
netns_cleanup() {
  local ns pid link
  for link in "${netns_links[@]}"; do ip link del "$link" 2>/dev/null || true; done
  netns_links=()
  for ns in "${netns_created[@]}"; do
    # Whatever still runs in it (the launcher's roles die with it; this is for a failed test).
    for pid in $(ip netns pids "$ns" 2>/dev/null); do kill -KILL "$pid" 2>/dev/null || true; done
    ip netns del "$ns" 2>/dev/null || true
  done
  netns_created=()
}

# The packets counted by a named nftables counter in table inet mrlc of a namespace.
nft_packets() {
  ip netns exec "$1" nft list counter inet mrlc "$2" | awk '$1 == "packets" { print $2 }'
}

# Seconds since the epoch, with nanoseconds, and the difference of two such times, 1 decimal.
now_s() { date +%s.%N; }
seconds_since() { awk -v a="$1" -v b="$(now_s)" 'BEGIN { printf "%.1f", b - a }'; }

# Compares a distributed run with the in-process reference as tests/e2e/distributed_test.sh equals does:
# steps.csv byte for byte, summary.csv on the in-process columns; prints a reason and returns 1 if not.
same_result() {
  local reference=$1 run=$2 cols
  cmp "$reference/steps.csv" "$run/steps.csv" || { echo "steps.csv differs from the in-process run"; return 1; }
  cols=$(head -1 "$reference/summary.csv" | awk -F, '{print NF}')
  cmp <(cut -d, -f1-"$cols" "$reference/summary.csv") <(cut -d, -f1-"$cols" "$run/summary.csv") ||
    { echo "summary.csv differs from the in-process run"; return 1; }
  grep -q "outcome: complete" "$run/launch.yaml" || { echo "launch.yaml does not say complete"; return 1; }
}
