#!/usr/bin/env bash
# Discovery without multicast: the five processes find each other through a Fast DDS Discovery Server that
# mrlc_launch starts (deploy/examples/discovery-server.yaml), inside a network namespace whose firewall drops
# every multicast packet, so that multicast discovery cannot be what made it work.
#
#   discovery_test.sh BIN_DIR SOURCE_DIR CASE DOMAIN
#
# CASE: server    5 trials of `ideal` through the server: steps.csv and summary.csv equal the in-process run's,
#                 the server's UDP port received packets, the launcher stopped the server at the end
#       stock     the same through Fast DDS's own server (`fastdds discovery`, started by the test; the roles with
#                 start_server: false): the MRLC types do not crash it, it is still up after the run
#       control   the same namespace with multicast discovery: the roles never find each other (so the firewall
#                 does block discovery there), and the launcher fails
# Needs root (network namespaces, nftables); fails with a clear message without. The namespace and everything
# started in it are removed on exit, pass or fail.
set -euo pipefail

bin=$1 src=$2 case=$3 domain=$4
source "$(dirname "${BASH_SOURCE[0]}")/netns_lib.sh"
netns_require

netns_test_frame
ns="mrlc-ds-$$"

robot="$src/config/seiko_tt3000.yaml"
ideal="$src/config/scenarios/ideal.yaml"
port=$((21000 + domain))

# A namespace with only a loopback interface that can carry multicast (so it is the firewall that stops it),
# and a firewall counting what goes to the server's port and dropping every multicast packet.
netns_add "$ns"
ip -n "$ns" link set lo multicast on
ip -n "$ns" route add 224.0.0.0/4 dev lo
ip netns exec "$ns" nft -f - <<EOF
table inet mrlc {
  counter multicast_dropped {}
  counter to_server {}
  chain output {
    type filter hook output priority 0; policy accept;
    ip daddr 224.0.0.0/4 counter name multicast_dropped drop
    udp dport $port counter name to_server
  }
}
EOF

# Runs mrlc_launch in the namespace (240 s watchdog); returns its exit status.
launch_in_namespace() {
  local status=0
  timeout -k 5 240 ip netns exec "$ns" "$bin/mrlc_launch" --config "$robot" --config "$ideal" --domain "$domain" "$@" \
    >"$tmp/launch.log" 2>&1 || status=$?
  return "$status"
}

case "$case" in
  server)
    "$bin/mrlc_inprocess" --robot "$robot" --config "$ideal" --quiet --out "$tmp/reference" --trials 5 \
      >"$tmp/inprocess.log" 2>&1 || fail "the in-process reference run failed"
    check "5 trials of ideal, discovery through the server 127.0.0.1:$port, multicast dropped"
    t0=$(now_s)
    launch_in_namespace --deployment "$src/deploy/examples/discovery-server.yaml" --discovery-server "127.0.0.1:$port" \
      --out "$tmp/run" --trials 5 || fail "mrlc_launch exited $?"
    echo "wall time: $(seconds_since "$t0") s"
    check "steps.csv and summary.csv equal the in-process run's"
    why=$(same_result "$tmp/reference" "$tmp/run") || fail "$why"
    check "the discovery went through the server"
    to_server=$(nft_packets "$ns" to_server)
    multicast=$(nft_packets "$ns" multicast_dropped)
    echo "packets to the server's port: $to_server; multicast packets dropped: $multicast"
    [ "$to_server" -gt 0 ] || fail "no packet went to the server's port $port"
    # Info lines are in the run's log files (the terminal shows the table, warnings and errors).
    grep -q "started role discovery_server" "$tmp/run/logs/launch.log" || fail "the launcher did not start the server"
    grep -q "mrlc discovery server running" "$tmp/run/logs/discovery_server.log" || fail "the server did not say it runs"
    grep -q "^discovery: server 127.0.0.1:$port (started on local)" "$tmp/run/launch.yaml" ||
      fail "launch.yaml does not record the discovery server"
    grep -q "MRLC_DDS_DISCOVERY_SERVER=127.0.0.1:$port" "$tmp/run/launch.yaml" || fail "the roles did not get the server"
    check "the launcher stopped the server at the end"
    awk '/^  discovery_server:$/ { in_server = 1; next } /^  [a-z_]+:$/ { in_server = 0 }
         in_server && /^    stopped_by: launcher$/ { found = 1 } END { exit !found }' "$tmp/run/launch.yaml" ||
      fail "the server was not stopped by the launcher"
    [ -z "$(ip netns pids "$ns")" ] || fail "processes left in the namespace"
    ;;

  stock)
    command -v fastdds >/dev/null || fail "fastdds (Debian fastdds-tools) is not installed"
    "$bin/mrlc_inprocess" --robot "$robot" --config "$ideal" --quiet --out "$tmp/reference" --trials 3 \
      >"$tmp/inprocess.log" 2>&1 || fail "the in-process reference run failed"
    ip netns exec "$ns" fastdds discovery -i 0 -l 127.0.0.1 -p "$port" >"$tmp/fastdds-discovery.log" 2>&1 &
    server_pid=$!
    sleep 1
    kill -0 "$server_pid" 2>/dev/null || fail "fastdds discovery did not start"
    sed -e "s/^  server: .*/  server: 127.0.0.1:$port/" -e "s/^  start_server: .*/  start_server: false/" \
      "$src/deploy/examples/discovery-server.yaml" >"$tmp/stock.yaml"
    check "3 trials of ideal through fastdds discovery on 127.0.0.1:$port, multicast dropped"
    launch_in_namespace --deployment "$tmp/stock.yaml" --out "$tmp/run" --trials 3 || fail "mrlc_launch exited $?"
    check "steps.csv and summary.csv equal the in-process run's; the server is still up"
    why=$(same_result "$tmp/reference" "$tmp/run") || fail "$why"
    [ "$(nft_packets "$ns" to_server)" -gt 0 ] || fail "no packet went to the server's port $port"
    kill -0 "$server_pid" 2>/dev/null || fail "fastdds discovery died during the run"
    grep -q "^discovery: server 127.0.0.1:$port" "$tmp/run/launch.yaml" || fail "launch.yaml does not record the server"
    kill "$server_pid"
    wait "$server_pid" 2>/dev/null || true
    ;;

  control)
    check "multicast discovery in the same namespace: the roles must not find each other"
    { echo "roles:"
      for role in logger learner force_sensor servo plant; do
        echo "  $role: {command: mrlc_$role, args: [--peer-timeout-s, '4'], finishes_run: $([[ $role == l* ]] && echo true || echo false)}"
      done; } >"$tmp/multicast.yaml"
    status=0
    launch_in_namespace --deployment "$tmp/multicast.yaml" --out "$tmp/run" --trials 1 || status=$?
    [ "$status" -ne 0 ] || fail "the run completed without a discovery server: multicast is not blocked"
    grep -q "peers missing" "$tmp/launch.log" || fail "no role said its peers were missing"
    multicast=$(nft_packets "$ns" multicast_dropped)
    echo "multicast packets dropped: $multicast"
    [ "$multicast" -gt 0 ] || fail "no multicast packet was dropped: did the roles try multicast discovery at all?"
    ;;

  *) echo "unknown case $case" >&2; exit 2 ;;
esac
echo "ok [$case]"
