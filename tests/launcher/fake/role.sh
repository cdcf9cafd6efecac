#!/usr/bin/env bash
# A fake role for the launcher tests. Its own arguments (from the deployment's args) are actions, run in
# order; every other argument (the launcher's common ones) is ignored:
#   +out:TEXT       print TEXT on stdout            +err:TEXT     print TEXT on stderr
#   +partial:TEXT   print TEXT on stdout, no newline
#   +sleep:S        wait S seconds (in short steps, so a TERM trap runs promptly)
#   +exit:N         exit with status N
#   +trap-term      on SIGTERM: write "term" to $FAKE_DIR/<role>.term and exit 0
#   +ignore-term    ignore SIGTERM
#   +argv           write every argument, one per line, to $FAKE_DIR/<role>.argv
#   +env            write the MRLC_DDS_* environment variables, sorted, to $FAKE_DIR/<role>.env
# On start it writes its pid to $FAKE_DIR/<role>.pid (role: the value after --role).
set -u
role=unknown
args=("$@")
for ((i = 0; i < ${#args[@]}; i++)); do
  [ "${args[i]}" = --role ] && role="${args[i + 1]:-unknown}"
done
dir="${FAKE_DIR:?FAKE_DIR must name a directory}"
echo $$ >"$dir/$role.pid"

wait_for() {  # seconds, in steps of 0.05 s
  local steps
  steps=$(awk -v s="$1" 'BEGIN { printf "%d", s * 20 }')
  for ((n = 0; n < steps; n++)); do sleep 0.05; done
}

for a in "$@"; do
  case "$a" in
    +out:*) echo "${a#+out:}" ;;
    +err:*) echo "${a#+err:}" >&2 ;;
    +partial:*) printf '%s' "${a#+partial:}" ;;
    +sleep:*) wait_for "${a#+sleep:}" ;;
    +exit:*) exit "${a#+exit:}" ;;
    +trap-term) trap 'echo term >"$dir/$role.term"; exit 0' TERM ;;
    +ignore-term) trap '' TERM ;;
    +argv) printf '%s\n' "$@" >"$dir/$role.argv" ;;
    +env) env | grep '^MRLC_DDS_' | sort >"$dir/$role.env" || true ;;
  esac
done
exit 0
