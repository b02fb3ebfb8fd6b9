#!/usr/bin/env bash
# Creates a throw-away certificate authority and one certificate per LaC role, for trying
# zenoh's mutual TLS and the access-control example (not for production: keep real CA
# keys offline and issue certificates with your own tooling).
#
#   deploy/zenoh/make-test-certs.sh OUT_DIR [NAME ...]
#
# OUT_DIR receives ca.pem (+ ca.key) and, for each NAME (default: lac-cloud lac-edge
# lac-driver lac-viewer), NAME.pem and NAME.key. Each certificate's common name is NAME
# (what `cert_common_names` in the ACL matches) and its subject alternative names are
# NAME, localhost, cloud, edge and 127.0.0.1, so it serves as a listen (server) and a
# connect (client) certificate. LAC_CERT_SANS adds names, e.g. "DNS:robot1.lan,IP:10.0.0.5".
set -euo pipefail
if [ $# -lt 1 ]; then
  echo "usage: $0 OUT_DIR [NAME ...]" >&2
  exit 2
fi
out=$1
shift
names=("$@")
[ ${#names[@]} -gt 0 ] || names=(lac-cloud lac-edge lac-driver lac-viewer)
days=${LAC_CERT_DAYS:-365}
command -v openssl >/dev/null || { echo "openssl is needed" >&2; exit 1; }
mkdir -p "$out"
umask 077

if [ ! -f "$out/ca.pem" ]; then
  openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$out/ca.key" 2>/dev/null
  openssl req -x509 -new -key "$out/ca.key" -sha256 -days "$days" -subj "/CN=LaC test CA" \
    -addext "basicConstraints=critical,CA:TRUE" \
    -addext "keyUsage=critical,keyCertSign,cRLSign" \
    -out "$out/ca.pem"
fi

for name in "${names[@]}"; do
  ext=$(mktemp)
  sans="DNS:$name,DNS:localhost,DNS:cloud,DNS:edge,IP:127.0.0.1${LAC_CERT_SANS:+,$LAC_CERT_SANS}"
  cat >"$ext" <<EXT
basicConstraints=critical,CA:FALSE
keyUsage=critical,digitalSignature,keyEncipherment
extendedKeyUsage=serverAuth,clientAuth
subjectAltName=$sans
EXT
  openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$out/$name.key" 2>/dev/null
  openssl req -new -key "$out/$name.key" -subj "/CN=$name" -out "$out/$name.csr"
  openssl x509 -req -in "$out/$name.csr" -CA "$out/ca.pem" -CAkey "$out/ca.key" \
    -CAcreateserial -sha256 -days "$days" -extfile "$ext" -out "$out/$name.pem" 2>/dev/null
  rm -f "$ext" "$out/$name.csr"
done
chmod 644 "$out"/*.pem
echo "certificates in $out: ca.pem ${names[*]/%/.pem}"
