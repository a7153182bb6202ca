#!/usr/bin/env bash
# Creates Vigil's development PKI for DDS Security (docs/security.md): one development CA (used
# as identity CA and permissions CA), a key and certificate per role (controller, watchdog,
# viewer; bench for ddsperf), and the governance and permissions documents signed by the CA (S/MIME).
#
#   make_dev_pki.sh DIR            create DIR if it is missing, incomplete or about to expire
#   make_dev_pki.sh --force DIR    always create it anew
#
# Nothing secret is ever printed: keys go to files (mode 0600), openssl's chatter to DIR/.log.
set -euo pipefail

force=0
if [[ "${1:-}" == "--force" ]]; then force=1; shift; fi
if [[ $# -ne 1 || -z "$1" ]]; then
  echo "usage: make_dev_pki.sh [--force] DIR" >&2
  exit 2
fi
DIR="$1"
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROLES=(controller watchdog viewer bench)  # bench: ddsperf in tests/bench/link_rtt.sh only
DAYS_CA=3650
DAYS_ID=730

command -v openssl >/dev/null || { echo "make_dev_pki.sh: openssl not found (apt-get install openssl)" >&2; exit 1; }

complete() {
  local f
  for f in ca.pem ca.key governance.p7s governance-sign.p7s governance-encrypt.p7s permissions.p7s; do
    [[ -s "$DIR/$f" ]] || return 1
  done
  for f in "${ROLES[@]}"; do
    [[ -s "$DIR/$f.pem" && -s "$DIR/$f.key" ]] || return 1
    # Renew a week before a certificate runs out.
    openssl x509 -in "$DIR/$f.pem" -noout -checkend 604800 >/dev/null 2>&1 || return 1
  done
  openssl x509 -in "$DIR/ca.pem" -noout -checkend 604800 >/dev/null 2>&1 || return 1
  [[ "$(cat "$DIR/.templates" 2>/dev/null)" == "$(template_hash)" ]] || return 1
}

template_hash() {
  cat "$HERE/governance.xml.in" "$HERE/permissions.xml.in" "${BASH_SOURCE[0]}" | sha256sum | cut -d' ' -f1
}

if ((force == 0)) && complete; then
  exit 0
fi

mkdir -p "$DIR"
TMP="$(mktemp -d "$DIR/.new.XXXXXX")"
trap 'rm -rf "$TMP"' EXIT
umask 077
LOG="$TMP/.log"
run() { "$@" >>"$LOG" 2>&1 || { echo "make_dev_pki.sh: failed: $* (see $DIR/.log)" >&2; cp "$LOG" "$DIR/.log"; exit 1; }; }

SUBJ_O="Vigil development PKI"
# The CA: EC P-256 (Cyclone's auth plugin accepts RSA-2048 and EC prime256v1). It signs the
# governance and permissions documents itself, so it needs digitalSignature (S/MIME purpose).
run openssl ecparam -name prime256v1 -genkey -noout -out "$TMP/ca.key"
run openssl req -x509 -new -key "$TMP/ca.key" -sha256 -days "$DAYS_CA" -subj "/O=$SUBJ_O/CN=Vigil development CA" \
  -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" -out "$TMP/ca.pem"

for r in "${ROLES[@]}"; do
  run openssl ecparam -name prime256v1 -genkey -noout -out "$TMP/$r.key"
  run openssl req -new -key "$TMP/$r.key" -sha256 -subj "/O=$SUBJ_O/CN=vigil-$r" -out "$TMP/$r.csr"
  printf 'basicConstraints=CA:FALSE\nkeyUsage=critical,digitalSignature,keyAgreement\n' >"$TMP/ext.cnf"
  run openssl x509 -req -in "$TMP/$r.csr" -CA "$TMP/ca.pem" -CAkey "$TMP/ca.key" -CAcreateserial -sha256 \
    -days "$DAYS_ID" -extfile "$TMP/ext.cnf" -out "$TMP/$r.pem"
  rm -f "$TMP/$r.csr"
done
rm -f "$TMP/ext.cnf" "$TMP/ca.srl"

# Governance: one document per protection kind (the bench measures both); governance.p7s is
# the default, ENCRYPT (docs/security.md gives the measured cost).
for kind in SIGN ENCRYPT; do
  lower="$(echo "$kind" | tr '[:upper:]' '[:lower:]')"
  sed "s/@PROTECTION@/$kind/g" "$HERE/governance.xml.in" >"$TMP/governance-$lower.xml"
  run openssl smime -sign -in "$TMP/governance-$lower.xml" -text -out "$TMP/governance-$lower.p7s" \
    -signer "$TMP/ca.pem" -inkey "$TMP/ca.key"
done
cp "$TMP/governance-encrypt.xml" "$TMP/governance.xml"
cp "$TMP/governance-encrypt.p7s" "$TMP/governance.p7s"

# Permissions: one grant per role, valid as long as the identities.
not_before="$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)"
not_after="$(date -u -d "+$DAYS_ID days" +%Y-%m-%dT%H:%M:%S)"
sed -e "s/@NOT_BEFORE@/$not_before/g" -e "s/@NOT_AFTER@/$not_after/g" -e "s/@SUBJECT_O@/$SUBJ_O/g" \
  "$HERE/permissions.xml.in" >"$TMP/permissions.xml"
run openssl smime -sign -in "$TMP/permissions.xml" -text -out "$TMP/permissions.p7s" -signer "$TMP/ca.pem" \
  -inkey "$TMP/ca.key"

template_hash >"$TMP/.templates"
chmod 0644 "$TMP"/*.pem "$TMP"/*.xml "$TMP"/*.p7s
chmod 0600 "$TMP"/*.key
# Replace the folder's files in one go (a half-written PKI is never left behind).
for f in "$TMP"/* "$TMP"/.templates "$TMP"/.log; do
  mv -f "$f" "$DIR/"
done
echo "make_dev_pki.sh: development PKI written to $DIR" >&2
