#!/usr/bin/env bash
# Installs the npm packages of tests/mcap (Foxglove's MCAP reader and IDL decoder) into tests/mcap/node_modules
# (git-ignored) from package-lock.json: exact versions, checked against their integrity hashes. Once: an
# install that matches the lock file is kept. Node and npm are Debian packages (deploy/lib/setup.sh).
#
# Exit status: 0 ready; 77 npm cannot reach its registry (no network: the tests that need the packages skip,
# and say so); 1 anything else (node or npm missing, a failed install).
set -uo pipefail
dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
command -v node >/dev/null && command -v npm >/dev/null ||
  { echo "node_setup: node or npm missing (Debian: apt-get install nodejs npm; deploy/test installs them)" >&2; exit 1; }

# Every package of the lock file installed at its locked version.
ready() {
  (cd "$dir" && node -e '
    const lock = require("./package-lock.json");
    for (const [path, p] of Object.entries(lock.packages)) {
      if (path === "") continue;
      if (require("./" + path + "/package.json").version !== p.version) process.exit(1);
    }' 2>/dev/null)
}

# One installer at a time (ctest may run two tests that need the packages).
exec 9>"$dir/.node_setup.lock"
flock 9
ready && exit 0
log=$(mktemp)
trap 'rm -f "$log"' EXIT
if (cd "$dir" && npm ci --no-audit --no-fund --omit-lockfile-registry-resolved) >"$log" 2>&1; then
  ready && exit 0
  echo "node_setup: npm ci succeeded but the packages do not load" >&2
  cat "$log" >&2
  exit 1
fi
if grep -qE 'ENOTFOUND|EAI_AGAIN|ECONNREFUSED|ECONNRESET|ETIMEDOUT|ENETUNREACH|EHOSTUNREACH|network' "$log"; then
  echo "node_setup: SKIPPED: npm cannot reach its registry, so Foxglove's readers cannot be installed:" >&2
  grep -m3 -E 'ENOTFOUND|EAI_AGAIN|ECONNREFUSED|ECONNRESET|ETIMEDOUT|ENETUNREACH|EHOSTUNREACH|network' "$log" >&2
  exit 77
fi
echo "node_setup: npm ci failed:" >&2
tail -20 "$log" >&2
exit 1
