#!/usr/bin/env bash
# run_pingpong.sh -- run dds_pingpong as two processes (pong in the background,
# ping in the foreground) and stop pong afterwards, whatever happens.
#
#   run_pingpong.sh <path/to/dds_pingpong> [--domain D] [ping options...]
#
# All options after the binary go to both processes (so --profile, --type,
# --transport, --data-sharing, --keystore apply to both sides: with --keystore
# ping authenticates as robot0/servo and pong as robot0/plant); ping-only
# options (--samples, --warmup, --json, --interval-us) are ignored by pong.
# The domain defaults to 170 + (PID mod 60), a private id.
set -euo pipefail

bin=${1:?usage: run_pingpong.sh <dds_pingpong> [options...]}
shift

args=("$@")
domain=""
for ((i = 0; i < ${#args[@]}; i++)); do
    if [[ ${args[i]} == --domain ]]; then
        domain=${args[i + 1]:-}
    fi
done
if [[ -z $domain ]]; then
    domain=$((170 + $$ % 60))
    args+=(--domain "$domain")
fi

# pong ignores ping-only options; drop them with their values.
pong_args=()
for ((i = 0; i < ${#args[@]}; i++)); do
    case ${args[i]} in
        --samples | --warmup | --json | --interval-us) ((i++)) || true ;;
        *) pong_args+=("${args[i]}") ;;
    esac
done

"$bin" --role pong --timeout 10 "${pong_args[@]}" >/dev/null &
pong_pid=$!
# pong exits by itself on ping's stop message, deleting its entities (and
# its shared-memory segments). Kill it only if it is still there after 5 s.
stop_pong() {
    for _ in $(seq 50); do
        kill -0 "$pong_pid" 2>/dev/null || break
        sleep 0.1
    done
    kill "$pong_pid" 2>/dev/null || true
    wait "$pong_pid" 2>/dev/null || true
}
trap stop_pong EXIT

"$bin" --role ping "${args[@]}"
