#!/usr/bin/env bash
# Several robots on one DDS domain: four complete deployments (five processes each, robot ids 0..3, seeds
# 11..14 of the `paper` scenario, so every robot's noise differs) run at once. Each robot's steps.csv must
# equal the in-process run of its seed byte for byte, and its logger must have received exactly its own
# samples (trials x (N + 1) states, nothing rejected): no robot sees another's.
#
#   robots_test.sh BIN_DIR SOURCE_DIR DOMAIN
# Everything it starts is stopped and its temporary directory removed on exit, pass or fail.
set -euo pipefail

bin=$1 src=$2 domain=$3
robots=4 trials=3
tmp=$(mktemp -d)
pids=()

cleanup() {
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  sleep 0.5
  for pid in "${pids[@]}"; do kill -KILL "$pid" 2>/dev/null || true; done  # their roles die with them
  rm -rf "$tmp"
}
trap cleanup EXIT

fail() {
  echo "FAIL [robots]: $*" >&2
  for f in "$tmp"/*.log; do [ -f "$f" ] && { echo "--- $f (errors)" >&2; grep -E "error|died" "$f" | tail -10 >&2; }; done
  exit 1
}
config=(--config "$src/config/seiko_tt3000.yaml" --config "$src/config/scenarios/paper.yaml")

echo "check [robots]: $robots robots at once on domain $domain, $trials trials each"
for ((r = 0; r < robots; r++)); do
  "$bin/mrlc_launch" --keep-shm --deployment "$src/deploy/local.yaml" "${config[@]}" --trials "$trials" \
    --set "experiment.seed=$((11 + r))" --domain "$domain" --robot-id "$r" --out "$tmp/robot$r" \
    >"$tmp/robot$r.log" 2>&1 &
  pids+=($!)
done
for ((r = 0; r < robots; r++)); do
  wait "${pids[$r]}" || fail "robot $r: mrlc_launch exited $?"
done
pids=()

echo "check [robots]: each robot's steps.csv equals the in-process run of its seed"
for ((r = 0; r < robots; r++)); do
  "$bin/mrlc_inprocess" --robot "$src/config/seiko_tt3000.yaml" --config "$src/config/scenarios/paper.yaml" \
    --trials "$trials" --seed "$((11 + r))" --quiet --out "$tmp/inprocess$r" >"$tmp/inprocess$r.log" 2>&1 ||
    fail "in-process run of seed $((11 + r)) failed"
  cmp -s "$tmp/robot$r/steps.csv" "$tmp/inprocess$r/steps.csv" ||
    fail "robot $r: steps.csv differs from the in-process run of seed $((11 + r))"
done
cmp -s "$tmp/robot0/steps.csv" "$tmp/robot1/steps.csv" && fail "robots 0 and 1 have the same steps.csv: seeds not applied"

echo "check [robots]: each logger received exactly its robot's samples, none rejected"
chunks=$((trials * 6))  # 720 steps: states 0..720 in chunks of 128 (trace topics)
for ((r = 0; r < robots; r++)); do
  meta="$tmp/robot$r/metadata.yaml"
  grep -q "^robot_id: $r\$" "$meta" || fail "robot $r: metadata.yaml does not say robot_id $r"
  for topic in plant_trace force_trace; do
    grep -q "^  $topic: {received: $chunks, rejected: 0}\$" "$meta" ||
      fail "robot $r: $topic is not {received: $chunks, rejected: 0}: $(grep "  $topic:" "$meta")"
  done
done
echo "ok [robots]"
