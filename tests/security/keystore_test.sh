#!/usr/bin/env bash
# A keystore made by deploy/keys, tried with real Fast DDS 2.9.1 participants (mrlc_security_probe): file
# modes and no key in the output; two valid identities exchange samples; the permissions hold (a role cannot
# write what it does not own, the observer reads and cannot write); a foreign CA's participant and an
# unauthenticated one receive nothing; expired, tampered and self-signed permissions are refused (the last
# also when the forger brings a fake permissions CA of the real one's name: CVE-2023-24010's case).
#
#   keystore_test.sh MRLC_KEYS PROBE SOURCE_DIR DOMAIN        (uses DOMAIN .. DOMAIN+2)
#
# Every process it starts is stopped (by pid), and its temporary directory removed, on exit, pass or fail.
set -euo pipefail

keys_bin=$1 probe_bin=$2 src=$3 domain=$4
tmp=$(mktemp -d)
pids=()
export MRLC_KEYS="$keys_bin"   # deploy/keys uses this mrlc_keys and builds nothing

cleanup() {
  local pid
  for pid in "${pids[@]}"; do
    kill -TERM "$pid" 2>/dev/null || true
    for _ in $(seq 20); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$pid" 2>/dev/null || true
  done
  rm -rf "$tmp"
}
trap cleanup EXIT

logs=()   # the logs shown on failure
fail() {
  echo "FAIL: $*" >&2
  local f
  for f in "${logs[@]}"; do
    [ -f "$f" ] && { echo "--- ${f#"$tmp"/} (last 30 lines)" >&2; sed 's/\x1b\[[0-9;]*m//g' "$f" | tail -30 >&2; }
  done
  exit 1
}
check() { echo "check: $*"; }

ks="$tmp/keystore" foreign="$tmp/foreign"
# The six security options of enclave $2 of keystore $1, optionally with other permissions ($3).
secured() {
  local k=$1 e="$1/enclaves/$2"
  echo --identity-ca "$k/public/identity_ca.cert.pem" --permissions-ca "$k/public/permissions_ca.cert.pem" \
    --governance "$k/public/governance.p7s" --cert "$e/cert.pem" --key "$e/key.pem" --permissions "${3:-$e/permissions.p7s}"
}
# probe NAME ARGS...: runs in the background, output in $tmp/NAME.log; its pid is in pids[] and ${pid[NAME]}.
declare -A pid
probe() {
  local name=$1; shift
  logs+=("$tmp/$name.log")
  "$probe_bin" "$@" >"$tmp/$name.log" 2>&1 &
  pid[$name]=$!
  pids+=($!)
}
# finish NAME: waits (at most 30 s) for it; its exit status is in $status.
finish() {
  local p=${pid[$1]}
  for _ in $(seq 300); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
  kill -0 "$p" 2>/dev/null && fail "probe $1 still running after 30 s"
  status=0
  wait "$p" || status=$?
}
# probe_now NAME ARGS...: runs it to its end; exit status in $status.
probe_now() { probe "$@"; finish "$1"; }
received() { sed -n 's/^received \([0-9]*\)$/\1/p' "$tmp/$1.log"; }
# resign IN OUT: what only the holder of the real permissions CA key can do.
resign() {
  openssl smime -sign -text -in "$1" -out "$2" -signer "$ks/public/permissions_ca.cert.pem" \
    -inkey "$ks/private/permissions_ca.key.pem"
}

# ---------------------------------------------------------------------------------------------------------
check "a. deploy/keys init: layout, file modes, no private key in its output; refusals exit 2"
logs+=("$tmp/init.log")
"$src/deploy/keys" init "$ks" --robots 2 --days 30 >"$tmp/init.log" 2>&1 || fail "deploy/keys init exited $?"
if grep -q "PRIVATE KEY" "$tmp/init.log"; then fail "deploy/keys init printed private key material"; fi
for f in private/identity_ca.key.pem private/permissions_ca.key.pem public/identity_ca.cert.pem \
         public/permissions_ca.cert.pem public/governance.p7s; do
  [ -f "$ks/$f" ] || fail "no $f in the keystore"
done
for r in 0 1; do
  for role in plant servo force_sensor learner logger; do
    for f in key.pem cert.pem permissions.xml permissions.p7s; do
      [ -f "$ks/enclaves/robot$r/$role/$f" ] || fail "no enclaves/robot$r/$role/$f"
    done
  done
done
[ -f "$ks/enclaves/observer/permissions.p7s" ] || fail "no observer enclave"
[ "$(stat -c %a "$ks/private")" = 700 ] || fail "private/ is mode $(stat -c %a "$ks/private"), not 700"
bad_modes=$(find "$ks" \( -name key.pem -o -name '*.key.pem' \) ! -perm 0600)
[ -z "$bad_modes" ] || fail "keys not 0600: $bad_modes"
[ "$(find "$ks" -name key.pem | wc -l)" = 11 ] || fail "expected 11 enclave keys (2 robots x 5 roles + observer)"
cmp -s "$ks/public/identity_ca.cert.pem" "$ks/public/permissions_ca.cert.pem" && fail "one CA for both"
logs+=("$tmp/check.log")
"$src/deploy/keys" check "$ks" >"$tmp/check.log" 2>&1 || fail "deploy/keys check of a fresh keystore exited $?"

status=0; "$src/deploy/keys" init "$ks" >"$tmp/again.log" 2>&1 || status=$?
[ "$status" = 2 ] || fail "init of an existing keystore exited $status, not 2"
for args in "init" "init $tmp/x --robots 0" "init $tmp/x --days" "init $tmp/x --bogus" "frobnicate" ""; do
  status=0
  # shellcheck disable=SC2086
  "$src/deploy/keys" $args >"$tmp/bad.log" 2>&1 || status=$?
  [ "$status" = 2 ] || { logs+=("$tmp/bad.log"); fail "deploy/keys $args exited $status, not 2"; }
  [ ! -e "$tmp/x" ] || fail "deploy/keys $args left $tmp/x"
done
"$src/deploy/keys" --help | grep -q "init DIR" || fail "deploy/keys --help does not show init"
printf 'roles:\n  discovery_server: {command: mrlc_discovery_server}\n  servo:   {command: mrlc_servo}\n' >"$tmp/ds.yaml"
logs+=("$tmp/ds.log")
"$src/deploy/keys" init "$tmp/ds" --deployment "$tmp/ds.yaml" >"$tmp/ds.log" 2>&1 || fail "init with a discovery_server role exited $?"
grep -q "discovery_server.*no enclave" "$tmp/ds.log" || fail "no note that discovery_server is skipped"
[ -d "$tmp/ds/enclaves/robot0/servo" ] && [ ! -e "$tmp/ds/enclaves/robot0/discovery_server" ] ||
  fail "wrong enclaves for a servo + discovery_server deployment"
printf 'roles:\n  servo: {command: mrlc_servo}\n  gripper: {command: my_gripper}\n' >"$tmp/unknown.yaml"
status=0; "$src/deploy/keys" init "$tmp/unknown" --deployment "$tmp/unknown.yaml" >"$tmp/unknown.log" 2>&1 || status=$?
[ "$status" = 2 ] && grep -q "gripper" "$tmp/unknown.log" || { logs+=("$tmp/unknown.log"); fail "an unknown role: exit $status"; }
[ ! -e "$tmp/unknown" ] || fail "a refused init left its directory"
# The deployment file is read by mrlc_launch's loader (mrlc_keys --deployment), not by a pattern: a flow
# mapping is a deployment too, and a file the launcher refuses is refused with its message (file: key.path).
printf 'roles: {plant: {command: mrlc_plant}, servo: {command: mrlc_servo, args: []}}\n' >"$tmp/flow.yaml"
logs+=("$tmp/flow.log")
"$keys_bin" documents --out "$tmp/flow" --deployment "$tmp/flow.yaml" --not-before 2024-01-01T00:00:00 \
  --not-after 2034-01-01T00:00:00 >"$tmp/flow.log" 2>&1 || fail "mrlc_keys --deployment of a flow mapping exited $?"
[ "$(cd "$tmp/flow/enclaves" && find . -name permissions.xml | sort | tr '\n' ' ')" = \
  "./observer/permissions.xml ./robot0/plant/permissions.xml ./robot0/servo/permissions.xml " ] ||
  fail "mrlc_keys --deployment: not the enclaves of plant and servo"
printf 'roles:\n  servo: {comand: mrlc_servo}\n' >"$tmp/typo.yaml"
status=0; "$src/deploy/keys" init "$tmp/typo" --deployment "$tmp/typo.yaml" >"$tmp/typo.log" 2>&1 || status=$?
[ "$status" = 2 ] && grep -q "^mrlc_keys: $tmp/typo.yaml: roles\.servo\.comand: " "$tmp/typo.log" ||
  { logs+=("$tmp/typo.log"); fail "a misspelt key: exit $status, or not the launcher's message"; }
[ ! -e "$tmp/typo" ] || fail "a refused init left its directory"
status=0; "$src/deploy/keys" init "$tmp/none" --deployment "$tmp/missing.yaml" >"$tmp/none.log" 2>&1 || status=$?
[ "$status" = 2 ] && grep -q "missing.yaml: deployment file not found" "$tmp/none.log" ||
  { logs+=("$tmp/none.log"); fail "a missing deployment file: exit $status"; }
status=0; "$keys_bin" documents --out "$tmp/both" --deployment "$tmp/flow.yaml" --roles servo --not-before \
  2024-01-01T00:00:00 --not-after 2034-01-01T00:00:00 >"$tmp/both.log" 2>&1 || status=$?
[ "$status" = 2 ] || { logs+=("$tmp/both.log"); fail "--deployment with --roles: exit $status, not 2"; }
chmod 0644 "$tmp/ds/enclaves/robot0/servo/key.pem"
status=0; "$src/deploy/keys" check "$tmp/ds" >"$tmp/dscheck.log" 2>&1 || status=$?
[ "$status" = 1 ] && grep -q "key.pem is mode 644" "$tmp/dscheck.log" || { logs+=("$tmp/dscheck.log"); fail "check missed a 0644 key"; }

# A second, foreign keystore: same subjects, other CAs.
"$src/deploy/keys" init "$foreign" --days 30 >"$tmp/foreign-init.log" 2>&1 || fail "init of the foreign keystore exited $?"

# ---------------------------------------------------------------------------------------------------------
# One servo writer of robot0's servo_command; the readers at once: the plant (b), the observer (d), a plant
# of the foreign keystore (e) and a reader without security (e).
topic=mrlc/robot0/servo_command
probe plant $(secured "$ks" robot0/plant) --domain "$domain" --read $topic --duration 8
probe observer $(secured "$ks" observer) --domain "$domain" --read $topic --duration 8
probe foreign $(secured "$foreign" robot0/plant) --domain "$domain" --read $topic --duration 8
probe unsecured --domain "$domain" --read $topic --duration 8
sleep 0.5
probe servo $(secured "$ks" robot0/servo) --domain "$domain" --write $topic --duration 9
for name in plant observer foreign unsecured servo; do
  finish $name
  [ "$status" = 0 ] || fail "probe $name exited $status"
done

check "b. servo writes, plant reads robot0's servo_command: samples arrive"
grep -q "^writer created" "$tmp/servo.log" || fail "the servo's writer was not created"
n=$(received plant)
[ -n "$n" ] && [ "$n" -gt 0 ] || fail "the plant received ${n:-nothing}"
echo "  plant received $n"

check "d. the observer reads: samples arrive"
n=$(received observer)
# Fast DDS 2.9.1 now and then never completes a reader's key exchange among this many participants: its
# reader then logs "No key material yet" for every sample and receives none (2 of 5 CI runs of this stop
# saw it here or in e2e.secured.roles; never alone). Once more, servo and observer only, says so if needed.
if [ "${n:-0}" = 0 ] && grep -q "No key material yet" "$tmp/observer.log"; then
  echo "  the observer received 0 in 8 s, Fast DDS warning 'No key material yet' (its key exchange did not complete): once more"
  probe observer_again $(secured "$ks" observer) --domain "$domain" --read $topic --duration 6
  sleep 0.5
  probe servo_again $(secured "$ks" robot0/servo) --domain "$domain" --write $topic --duration 6
  finish observer_again
  finish servo_again
  n=$(received observer_again)
fi
[ -n "$n" ] && [ "$n" -gt 0 ] || fail "the observer received ${n:-nothing}"
echo "  observer received $n"

check "e. a participant of a foreign CA receives nothing, and says why; nor does one without security"
[ "$(received foreign)" = 0 ] || fail "the foreign plant received $(received foreign)"
grep -q "authentication refused" "$tmp/foreign.log" || fail "the foreign plant's log does not name the refusal"
grep -q "Invalidation error of certificate" "$tmp/foreign.log" || fail "Fast DDS did not give the certificate error"
grep -m1 "Invalidation error" "$tmp/foreign.log" | sed 's/\x1b\[[0-9;]*m//g; s/^/  foreign: /'
[ "$(received unsecured)" = 0 ] || fail "the reader without security received $(received unsecured)"
grep -q "authentication refused" "$tmp/servo.log" || fail "the servo's log does not name the unauthenticated reader"
# A foreign identity configured with this keystore's CAs does not even start.
probe_now foreign_mixed --identity-ca "$ks/public/identity_ca.cert.pem" \
  --permissions-ca "$ks/public/permissions_ca.cert.pem" --governance "$ks/public/governance.p7s" \
  --cert "$foreign/enclaves/robot0/plant/cert.pem" --key "$foreign/enclaves/robot0/plant/key.pem" \
  --permissions "$foreign/enclaves/robot0/plant/permissions.p7s" --domain "$domain" --read $topic --duration 1
[ "$status" = 4 ] || fail "a foreign certificate with this keystore's CAs: exit $status, not 4 (participant refused)"

# ---------------------------------------------------------------------------------------------------------
check "c. the logger's identity cannot write servo_command; the servo cannot write robot1's"
probe_now logger_writes $(secured "$ks" robot0/logger) --domain "$domain" --write $topic --duration 0.2
[ "$status" = 3 ] && grep -q "^writer refused" "$tmp/logger_writes.log" || fail "logger's writer: exit $status"
grep -q "topic not found in allow rule" "$tmp/logger_writes.log" || fail "Fast DDS did not give the reason"
probe_now servo_robot1 $(secured "$ks" robot0/servo) --domain "$domain" --write mrlc/robot1/servo_command --duration 0.2
[ "$status" = 3 ] || fail "robot0's servo writing robot1's servo_command: exit $status, not 3"
probe_now servo_reads $(secured "$ks" robot0/servo) --domain "$domain" --read mrlc/robot0/plant_trace --duration 0.2
[ "$status" = 3 ] && grep -q "^reader refused" "$tmp/servo_reads.log" || fail "servo reading plant_trace: exit $status"

check "d. the observer cannot write, neither an MRLC topic nor any other (the governance's catch-all rule)"
probe_now observer_writes $(secured "$ks" observer) --domain "$domain" --write $topic --duration 0.2
[ "$status" = 3 ] && grep -q "^writer refused" "$tmp/observer_writes.log" || fail "observer's writer: exit $status"
probe_now observer_chatter $(secured "$ks" observer) --domain "$domain" --write chatter --type servo_command --duration 0.2
[ "$status" = 3 ] || fail "observer's writer of a non-MRLC topic: exit $status, not 3"

# ---------------------------------------------------------------------------------------------------------
check "f. expired, tampered and self-signed permissions are refused (each beside a control that is accepted)"
servo="$ks/enclaves/robot0/servo" logger="$ks/enclaves/robot0/logger"
# Control: the servo's own document re-signed by the permissions CA, through the same steps.
resign "$servo/permissions.xml" "$tmp/control.p7s"
probe_now control $(secured "$ks" robot0/servo "$tmp/control.p7s") --domain "$domain" --write $topic --duration 0.2
[ "$status" = 0 ] || fail "a re-signed valid document was refused: exit $status (the checks below mean nothing)"

sed -e 's|<not_before>.*</not_before>|<not_before>2020-01-01T00:00:00Z</not_before>|' \
    -e 's|<not_after>.*</not_after>|<not_after>2021-01-01T00:00:00Z</not_after>|' "$servo/permissions.xml" >"$tmp/expired.xml"
resign "$tmp/expired.xml" "$tmp/expired.p7s"
probe_now expired $(secured "$ks" robot0/servo "$tmp/expired.p7s") --domain "$domain" --write $topic --duration 0.2
[ "$status" = 4 ] || fail "expired permissions (signed by the permissions CA): exit $status, not 4 (participant refused)"
grep -q "Cannot create participant due to initialization error" "$tmp/expired.log" || fail "no Fast DDS error"

# One byte of the signed XML: status/servo -> status/servO (the grant of a topic the servo does not own).
sed 's|mrlc/robot0/status/servo|mrlc/robot0/status/servO|' "$servo/permissions.p7s" >"$tmp/tampered.p7s"
[ "$(cmp -l "$servo/permissions.p7s" "$tmp/tampered.p7s" | wc -l)" = 1 ] || fail "the tampering changed not one byte"
probe_now tampered $(secured "$ks" robot0/servo "$tmp/tampered.p7s") --domain "$domain" --write $topic --duration 0.2
[ "$status" = 4 ] || fail "tampered permissions: exit $status, not 4 (participant refused)"

# The logger grants itself servo_command and signs that with its own identity key (CVE-2023-24010).
sed 's|<topic>mrlc/robot0/status/logger</topic>|&\n            <topic>mrlc/robot0/servo_command</topic>|' \
  "$logger/permissions.xml" >"$tmp/forged.xml"
grep -q "servo_command" "$tmp/forged.xml" || fail "the forged document grants nothing new"
openssl smime -sign -text -in "$tmp/forged.xml" -out "$tmp/self-signed.p7s" -signer "$logger/cert.pem" -inkey "$logger/key.pem"
probe_now self_signed $(secured "$ks" robot0/logger "$tmp/self-signed.p7s") --domain "$domain" --write $topic --duration 0.2
[ "$status" = 4 ] || fail "permissions signed by the logger's identity key: exit $status, not 4 (participant refused)"

# The forger's best: a self-signed "permissions CA" of the real one's name, made with its identity key,
# signing its governance and permissions, so that its own participant starts and writes; a correctly
# configured plant must receive nothing from it.
openssl req -new -x509 -sha256 -days 30 -key "$logger/key.pem" -subj "/O=MRLC/CN=MRLC Permissions CA" \
  -addext "keyUsage=critical,digitalSignature,keyCertSign" -out "$tmp/fake_ca.pem" 2>"$tmp/fake_ca.log"
openssl smime -sign -text -in "$ks/public/governance.xml" -out "$tmp/fake_governance.p7s" -signer "$tmp/fake_ca.pem" -inkey "$logger/key.pem"
openssl smime -sign -text -in "$tmp/forged.xml" -out "$tmp/fake_permissions.p7s" -signer "$tmp/fake_ca.pem" -inkey "$logger/key.pem"
probe victim $(secured "$ks" robot0/plant) --domain $((domain + 1)) --read $topic --duration 7
# At the same time, on another domain, the same forgery against a keystore of one CA (the identity CA also
# signs governance and permissions): shows what the second CA prevents. Reported, not required: a Fast DDS
# with the fix of CVE-2023-24010 refuses this too.
ica="$ks/public/identity_ca.cert.pem" ica_key="$ks/private/identity_ca.key.pem" plant="$ks/enclaves/robot0/plant"
openssl smime -sign -text -in "$ks/public/governance.xml" -out "$tmp/one_ca_governance.p7s" -signer "$ica" -inkey "$ica_key"
openssl smime -sign -text -in "$plant/permissions.xml" -out "$tmp/one_ca_plant.p7s" -signer "$ica" -inkey "$ica_key"
probe one_ca_victim --identity-ca "$ica" --permissions-ca "$ica" --governance "$tmp/one_ca_governance.p7s" \
  --cert "$plant/cert.pem" --key "$plant/key.pem" --permissions "$tmp/one_ca_plant.p7s" \
  --domain $((domain + 2)) --read $topic --duration 7
sleep 0.5
probe forger --identity-ca "$ica" --permissions-ca "$tmp/fake_ca.pem" \
  --governance "$tmp/fake_governance.p7s" --cert "$logger/cert.pem" --key "$logger/key.pem" \
  --permissions "$tmp/fake_permissions.p7s" --domain $((domain + 1)) --write $topic --duration 8
probe one_ca_forger --identity-ca "$ica" --permissions-ca "$ica" --governance "$tmp/one_ca_governance.p7s" \
  --cert "$logger/cert.pem" --key "$logger/key.pem" --permissions "$tmp/self-signed.p7s" \
  --domain $((domain + 2)) --write $topic --duration 8
finish forger; [ "$status" = 0 ] || fail "the forger's probe exited $status (its own checks should pass)"
grep -q "^writer created" "$tmp/forger.log" || fail "the forger's writer was not created: the case is not tried"
finish victim; [ "$status" = 0 ] || fail "the victim's probe exited $status"
[ "$(received victim)" = 0 ] || fail "the plant received $(received victim) samples from forged permissions"
grep -q "Failed verification of the permissions file" "$tmp/victim.log" ||
  fail "the plant's log does not say that the forger's permissions failed verification"
grep -m1 "Failed verification" "$tmp/victim.log" | sed 's/\x1b\[[0-9;]*m//g; s/^/  victim: /'
finish one_ca_forger
finish one_ca_victim
n=$(received one_ca_victim)
if [ "${n:-0}" -gt 0 ]; then
  echo "  control: with ONE CA for identities and permissions, the plant received $n samples from permissions the"
  echo "  logger signed with its own identity key (CVE-2023-24010 is not fixed in this Fast DDS): the second CA is needed"
else
  echo "  control: with one CA, the self-signed permissions were refused too (this Fast DDS has the CVE-2023-24010 fix)"
fi

echo "PASS: keystore_test"
