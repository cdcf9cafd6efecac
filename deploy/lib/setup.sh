# Shared set-up of the deploy/ commands: install what is missing, configure and build incrementally.
# Sourced, not run. Defines MRLC_ROOT, MRLC_BUILD, MRLC_SANITIZE_BUILD and the functions below.

MRLC_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
MRLC_BUILD="${MRLC_BUILD:-$MRLC_ROOT/build}"
# The second tree, beside the first: the unit tests under AddressSanitizer and UBSan (mrlc_build_sanitize).
MRLC_SANITIZE_BUILD="${MRLC_SANITIZE_BUILD:-$MRLC_BUILD-sanitize}"

# Debian 12 packages the project needs to build, test and run.
MRLC_PACKAGES=(
  cmake ninja-build g++ pkgconf procps   # procps: pgrep -P (a launcher's children) and ps in the end-to-end tests
  clang-format   # the format check (ctest format.clang): every C++ file as .clang-format says
  libeigen3-dev libyaml-cpp-dev libspdlog-dev libgtest-dev libcli11-dev
  nlohmann-json3-dev   # every JSON the programs write (mrlc_topic --json, the benches' figures): escaping, exact doubles
  libwebsocketpp-dev libasio-dev   # mrlc_topic serve: the WebSocket of Foxglove's live view (websocketpp, header only, over standalone asio)
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  python3 python3-matplotlib python3-numpy python3-yaml   # deploy/report and its test (python3-yaml: config.yaml)
  iproute2 nftables   # ip netns, packet loss: tests/e2e/discovery_test.sh, hosts_test.sh
  cyclonedds-dev cyclonedds-tools   # Cyclone DDS and its idlc: tests/interop (another vendor reads the samples)
  tshark   # tests/interop: the RTPS traffic named by topic (installed noninteractively: no debconf question)
  openssl   # deploy/keys: the keys, certificates and signed documents of a secured deployment
  jq   # deploy/bench: builds and reads its JSON
  libmujoco-dev   # components/mujoco: the plant's second physics engine (plant.engine: mujoco)
  libzstd-dev liblz4-dev   # components/mcap: the chunk compressions of mrlc_topic record
  zlib1g-dev   # components/mcap: CRC-32 (zlib's, 13x a byte-wise table)
  nodejs $(command -v npm >/dev/null || echo npm)   # tests/mcap: Foxglove's readers (a nodejs that bundles npm conflicts with Debian's npm)
)

mrlc_log() { printf '[deploy] %s\n' "$*" >&2; }
mrlc_die() { printf '[deploy] error: %s\n' "$*" >&2; exit 1; }

# Installs the given Debian packages that are not installed yet (apt-get, as root or through sudo).
mrlc_install_packages() {
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  ((${#missing[@]})) || return 0
  local sudo=()
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || mrlc_die "missing packages (${missing[*]}) and not root: install them, or run as root"
    sudo=(sudo)
  fi
  mrlc_log "installing Debian packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  if ! "${sudo[@]}" apt-get install -y --no-install-recommends "${missing[@]}" >/tmp/mrlc-apt.log 2>&1; then
    mrlc_log "refreshing the package lists and retrying"
    "${sudo[@]}" apt-get update >>/tmp/mrlc-apt.log 2>&1 || true
    "${sudo[@]}" apt-get install -y --no-install-recommends "${missing[@]}" >>/tmp/mrlc-apt.log 2>&1 ||
      { tail -20 /tmp/mrlc-apt.log >&2; mrlc_die "apt-get install failed (log: /tmp/mrlc-apt.log)"; }
  fi
}

# Configures the build tree $1 once (cmake arguments up to --, described as $2) and builds it incrementally:
# the targets after --, or everything. Prints one line; what cmake, ninja, the compiler and fastddsgen say goes
# to $1/build.log (replaced each time), whose last lines are printed when a step fails.
mrlc_build_tree() {
  local dir=$1 what=$2 configure=() targets=()
  shift 2
  while (($#)) && [ "$1" != -- ]; do configure+=("$1"); shift; done
  (($#)) && shift
  (($#)) && targets=(--target "$@")
  mkdir -p "$dir"
  local log="$dir/build.log" step=build
  if [ ! -f "$dir/build.ninja" ]; then
    mrlc_log "building $dir ($what; configuring it first; log: $log)"
    step=configure
  else
    mrlc_log "building $dir (incremental; log: $log)"
  fi
  : >"$log"
  if [ "$step" = configure ] && ! cmake -S "$MRLC_ROOT" -B "$dir" -G Ninja "${configure[@]}" >>"$log" 2>&1; then
    tail -n 30 "$log" >&2
    mrlc_die "cmake configure of $dir failed (log: $log)"
  fi
  if ! cmake --build "$dir" "${targets[@]}" -- -j"$(nproc)" >>"$log" 2>&1; then
    tail -n 30 "$log" >&2
    mrlc_die "build of $dir failed (log: $log)"
  fi
}

# Configures (once) and builds (incrementally) the project in $MRLC_BUILD, Release by default: everything, or
# only the given targets (mrlc_build mrlc_keys). MRLC_NO_BUILD=1: neither, $MRLC_BUILD/bin is used as it is
# (the tests of the deploy scripts, with programs of their own there).
mrlc_build() {
  [ -z "${MRLC_NO_BUILD:-}" ] || return 0
  mrlc_install_packages "${MRLC_PACKAGES[@]}"
  mrlc_build_tree "$MRLC_BUILD" "${MRLC_BUILD_TYPE:-Release}" -DCMAKE_BUILD_TYPE="${MRLC_BUILD_TYPE:-Release}" -- "$@"
}

# The unit tests alone (target mrlc_unit_tests: no role, no participant, of the generated code the IDL structs
# only) with AddressSanitizer and UBSan (MRLC_SANITIZE) in $MRLC_SANITIZE_BUILD. -O1 -g1, assertions on: line
# tables are enough for file:line in a report and compile far faster than -g; at -O0 Eigen is not inlined
# and the core tests would crawl.
mrlc_build_sanitize() {
  [ -z "${MRLC_NO_BUILD:-}" ] || return 0
  mrlc_install_packages "${MRLC_PACKAGES[@]}"
  mrlc_build_tree "$MRLC_SANITIZE_BUILD" "unit tests, -fsanitize=address,undefined" \
    -DMRLC_SANITIZE=ON -DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1" -- mrlc_unit_tests
}
