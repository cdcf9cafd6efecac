# The common frame of the report and study tests (sourced): the command line
#   bash <test>.sh <path-to-mrlc_inprocess> <project-source-dir>
# sets bin, src, here (this folder), py (the Debian interpreter, /usr/bin/python3, where deploy/test's
# packages put python3-matplotlib; nothing is installed here), fail and pass, checks that matplotlib and
# numpy import, and makes tmp, a temporary directory removed on exit, pass or fail.
#   report_test_frame NAME "$@"      NAME names the temporary directory
report_test_frame() {
  local name=$1
  shift
  if [[ $# -ne 2 ]]; then
    echo "usage: bash $0 <path-to-mrlc_inprocess> <project-source-dir>" >&2
    exit 2
  fi
  bin=$1
  src=$2
  py=/usr/bin/python3
  here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
  [[ -x $py ]] || fail "$py is missing: install the Debian packages python3 python3-matplotlib python3-numpy (deploy/test installs them when they are in MRLC_PACKAGES)"
  "$py" -c 'import matplotlib, numpy' 2>/dev/null ||
    fail "matplotlib is missing for $py: install the Debian packages python3-matplotlib python3-numpy (deploy/test installs them when they are in MRLC_PACKAGES of deploy/lib/setup.sh)"
  tmp=$(mktemp -d "${TMPDIR:-/tmp}/mrlc_${name}.XXXXXX") || fail "cannot create a temporary directory"
  trap 'rm -rf -- "$tmp"' EXIT
  trap 'exit 130' INT TERM  # the EXIT trap still cleans up
}

fail() { echo "FAIL: $*" >&2; exit 1; }
pass() { echo "ok: $*"; }
