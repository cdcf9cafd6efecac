#!/usr/bin/env bash
# Several hosts: the five processes on three "machines", network namespaces joined by veth pairs to a bridge
# (in a fourth namespace), started by mrlc_launch through `host: netns:NAME`; the result must equal the
# in-process runner's, as on one host.
#
#   hosts_test.sh BIN_DIR SOURCE_DIR CASE DOMAIN
#
#   host a 10.187.0.1: plant, force_sensor     host b 10.187.0.2: servo     host c 10.187.0.3: learner, logger
#
# CASE: multicast  5 trials of `ideal`, multicast discovery across the bridge
#       server     the same through a Discovery Server that the launcher starts on host c, multicast dropped
#                  on every host (so the server is the only way to discover)
#       loss       5 trials with multicast discovery, then again while every host drops 10% of the DDS UDP
#                  packets it receives (nftables numgen): the same result both times; prints both wall times
#                  and the packets dropped (measured, not asserted)
#       secured    5 trials with DDS Security (a keystore from deploy/keys, `security: {keystore: DIR}` in the
#                  deployment), multicast discovery: the same result as in-process
#       isolation  the default one-host deployment in this namespace, and a stranger in another one (host x,
#                  10.188.0.2, on a veth link to this one, 10.188.0.1) reading every topic: it receives nothing;
#                  with `network: lan` the same stranger receives the run (so the link does carry DDS)
# The roles use UDP only (transport auto: the roles are on several hosts; shared memory does not cross
# namespaces). Needs root; fails with a clear message without. The namespaces, links and every process in
# them are removed on exit, pass or fail.
set -euo pipefail

bin=$1 src=$2 case=$3 domain=$4
source "$(dirname "${BASH_SOURCE[0]}")/netns_lib.sh"
netns_require

netns_test_frame
prefix="mrlc-h$$"

robot="$src/config/seiko_tt3000.yaml"
ideal="$src/config/scenarios/ideal.yaml"
port=$((21000 + domain))
# The ports of DDS domain D (RTPS defaults: 7400 + 250 D, then multicast and unicast ports of up to 120
# participants).
dds_first=$((7400 + 250 * domain))
dds_last=$((dds_first + 249))

# The bridge namespace and three hosts, each with eth0 on the bridge.
netns_add "$prefix-br"
ip -n "$prefix-br" link add br0 type bridge
ip -n "$prefix-br" link set br0 type bridge mcast_snooping 0
ip -n "$prefix-br" link set br0 up
n=0
for h in a b c; do
  n=$((n + 1))
  netns_add "$prefix-$h"
  ip -n "$prefix-br" link add "veth-$h" type veth peer name eth0 netns "$prefix-$h"
  ip -n "$prefix-br" link set "veth-$h" master br0 up
  ip -n "$prefix-$h" addr add "10.187.0.$n/24" dev eth0
  ip -n "$prefix-$h" link set eth0 up
  ip -n "$prefix-$h" route add 224.0.0.0/4 dev eth0
done

# The deployment: roles on the three hosts; discovery given as a YAML line (empty: multicast); security as
# a YAML line (default: none, said explicitly, as a multi-host deployment must).
write_deployment() {
  { [ -z "${1:-}" ] || echo "$1"
    echo "${2:-security: none}"
    cat <<EOF
roles:
  logger:       {command: mrlc_logger,       host: "netns:$prefix-c", finishes_run: true}
  learner:      {command: mrlc_learner,      host: "netns:$prefix-c", finishes_run: true}
  force_sensor: {command: mrlc_force_sensor, host: "netns:$prefix-a"}
  servo:        {command: mrlc_servo,        host: "netns:$prefix-b"}
  plant:        {command: mrlc_plant,        host: "netns:$prefix-a"}
EOF
  } >"$tmp/hosts.yaml"
}

# Runs 5 trials with the launcher in the root namespace, its roles in the hosts' (300 s watchdog); prints the
# wall time; checks the result against the in-process run.
run_and_compare() {
  local out=$1 status=0 t0
  t0=$(now_s)
  timeout -k 5 300 "$bin/mrlc_launch" --deployment "$tmp/hosts.yaml" --config "$robot" --config "$ideal" \
    --domain "$domain" --out "$out" --trials 5 >"$tmp/launch.log" 2>&1 || status=$?
  wall=$(seconds_since "$t0")
  [ "$status" -eq 0 ] || fail "mrlc_launch exited $status"
  echo "wall time: $wall s ($(basename "$out"))"
  check "steps.csv and summary.csv equal the in-process run's"
  why=$(same_result "$tmp/reference" "$out") || fail "$why"
  grep -q "^transport: udp" "$out/launch.yaml" || fail "launch.yaml does not say transport udp"
  for h in a b c; do [ -z "$(ip netns pids "$prefix-$h")" ] || fail "processes left on host $h"; done
}

# Each host: a firewall table (inet mrlc) with rules given as lines.
firewall() {
  local h=$1; shift
  ip netns exec "$prefix-$h" nft -f - <<EOF
table inet mrlc {
  counter multicast_dropped {}
  counter to_server {}
  counter lost {}
  counter from_other_hosts {}
  chain input {
    type filter hook input priority 0; policy accept;
    $(printf '%s\n    ' "$@")
  }
}
EOF
}

"$bin/mrlc_inprocess" --robot "$robot" --config "$ideal" --quiet --out "$tmp/reference" --trials 5 \
  >"$tmp/inprocess.log" 2>&1 || fail "the in-process reference run failed"

case "$case" in
  multicast)
    check "plant+force_sensor, servo, learner+logger on three hosts, multicast discovery"
    firewall b "iifname eth0 udp dport $dds_first-$dds_last counter name from_other_hosts"
    write_deployment ""
    run_and_compare "$tmp/run"
    grep -q "^discovery: multicast" "$tmp/run/launch.yaml" || fail "launch.yaml does not say multicast"
    check "the servo's samples came over the link (UDP), not through shared memory"
    received=$(nft_packets "$prefix-b" from_other_hosts)
    echo "DDS packets host b (servo) received on eth0: $received"
    [ "$received" -ge 3600 ] || fail "host b received $received DDS packets on eth0, fewer than the 3600 joint states"
    ;;

  server)
    check "the same through a Discovery Server on host c (10.187.0.3:$port), every multicast packet dropped"
    for h in a b c; do
      firewall "$h" "ip daddr 224.0.0.0/4 counter name multicast_dropped drop" "udp dport $port counter name to_server"
    done
    write_deployment "discovery: {mode: server, server: \"10.187.0.3:$port\", host: \"netns:$prefix-c\"}"
    run_and_compare "$tmp/run"
    to_server=$(nft_packets "$prefix-c" to_server)
    echo "packets received on the server's port: $to_server"
    [ "$to_server" -gt 0 ] || fail "no packet reached the server"
    grep -q "^discovery: server 10.187.0.3:$port (started on netns:$prefix-c)" "$tmp/run/launch.yaml" ||
      fail "launch.yaml does not record the discovery server"
    ;;

  loss)
    write_deployment ""
    check "without loss"
    run_and_compare "$tmp/run"
    wall_clean=$wall
    check "every host drops 10% of the UDP packets it receives on the DDS ports $dds_first-$dds_last"
    for h in a b c; do
      firewall "$h" "udp dport $dds_first-$dds_last numgen random mod 10 0 counter name lost drop"
    done
    run_and_compare "$tmp/run-loss"
    lost=0
    for h in a b c; do lost=$((lost + $(nft_packets "$prefix-$h" lost))); done
    echo "packets dropped: $lost"
    [ "$lost" -gt 0 ] || fail "no packet was dropped"
    echo "wall time without loss: $wall_clean s, with 10% loss: $wall s"
    ;;

  secured)
    check "the three hosts with DDS Security: every role authenticated with its own identity, encrypted"
    MRLC_KEYS="$bin/mrlc_keys" "$src/deploy/keys" init "$tmp/keys" >"$tmp/keys.log" 2>&1 || fail "deploy/keys init failed"
    write_deployment "" "security: {keystore: $tmp/keys}"
    run_and_compare "$tmp/run"
    grep -q "^security: .*keystore $tmp/keys" "$tmp/run/launch.yaml" || fail "launch.yaml does not record the keystore"
    ;;

  isolation)
    netns_add "$prefix-x"
    ip link add "vx$$" type veth peer name eth0 netns "$prefix-x"
    netns_links+=("vx$$")
    ip addr add 10.188.0.1/24 dev "vx$$"
    ip link set "vx$$" up
    ip -n "$prefix-x" addr add 10.188.0.2/24 dev eth0
    ip -n "$prefix-x" link set eth0 up
    ip -n "$prefix-x" route add 224.0.0.0/4 dev eth0
    for network in host lan; do
      { echo "network: $network"; grep -v '^ *#' "$src/deploy/local.yaml"; } >"$tmp/local-$network.yaml"
      ip netns exec "$prefix-x" "$bin/mrlc_intruder" --domain "$domain" --udp --duration 120 \
        >"$tmp/stranger-$network.out" 2>"$tmp/stranger-$network.log" &
      stranger=$!
      sleep 1
      status=0
      timeout -k 5 200 "$bin/mrlc_launch" --deployment "$tmp/local-$network.yaml" --config "$robot" --config "$ideal" \
        --domain "$domain" --out "$tmp/run-$network" --trials 30 >"$tmp/launch.log" 2>&1 || status=$?
      kill -INT "$stranger" 2>/dev/null || true
      wait "$stranger" || true
      [ "$status" -eq 0 ] || fail "mrlc_launch exited $status (network $network)"
      received=$(awk '$1 == "received" { print $2 }' "$tmp/stranger-$network.out")
      echo "network $network: the stranger on the veth link received ${received:-nothing} samples"
      if [ "$network" = host ]; then
        check "network host (the default): a stranger on another interface receives nothing"
        [ "$received" = 0 ] || fail "the stranger received $received samples of a network-host run"
      else
        check "network lan: the same stranger receives the run (the link carries DDS)"
        [ -n "$received" ] && [ "$received" -gt 1000 ] || fail "the stranger received ${received:-no} samples of a lan run"
      fi
    done
    ;;

  *) echo "unknown case $case" >&2; exit 2 ;;
esac
echo "ok [$case]"
