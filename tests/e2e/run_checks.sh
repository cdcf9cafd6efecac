# Checks of a run directory's files while and after a run, for the end-to-end tests (sourced).

# Waits until a file has at least n lines (or the launcher ended); 0 if it got there.
wait_lines() {
  local file=$1 n=$2 timeout_s=$3 waited=0
  while [ "$( { [ -f "$file" ] && wc -l <"$file"; } || echo 0)" -lt "$n" ]; do
    kill -0 "$launcher_pid" 2>/dev/null || return 1
    sleep 0.1
    waited=$((waited + 1))
    [ "$waited" -lt $((timeout_s * 10)) ] || return 1
  done
}

# Every row of a CSV file has as many fields as its header, and every field is a number.
check_csv_complete() {
  awk -F, 'NR == 1 { n = NF; next }
           NF != n { print FILENAME ": row " NR " has " NF " fields, header " n; bad = 1; exit }
           { for (i = 1; i <= NF; ++i) if ($i !~ /^-?[0-9.]+([eE][-+]?[0-9]+)?$|^-?inf$|^nan$/) {
               print FILENAME ": row " NR " field " i " is not a number: " $i; bad = 1; exit } }
           END { exit bad }' "$1"
}
