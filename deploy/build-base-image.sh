#!/usr/bin/env bash
# Builds the LaC base image (default tag lac-base:local) with no registry and no network:
# a from-scratch root file system holding exactly the shared libraries `ldd` lists for
# the release binaries (and for ONNX Runtime, which the edge loads at run time), a static
# busybox (sh, wget for health checks), the host's CA certificates, /etc/passwd and
# /etc/group with a `lac` user (uid/gid 10001), /tmp and /var/lib/lac; then
# `tar | docker import`.
#
#   deploy/build-base-image.sh [TAG]
#
# Needs: the release binaries in target/release (deploy/build-images.sh builds them),
# busybox-static (scripts/setup-system.sh installs it), ldd and ldconfig, docker.
# ONNX Runtime's library is found through ORT_DYLIB_PATH (scripts/env.sh sets it from
# the project's .venv); without it the edge image cannot run the onnx segmenters.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
tag=${1:-${LAC_BASE_IMAGE:-lac-base:local}}
# shellcheck source=../scripts/env.sh
source "$root/scripts/env.sh"

busybox=$(command -v busybox || echo /bin/busybox)
if ! [ -x "$busybox" ] || ldd "$busybox" >/dev/null 2>&1; then
  echo "a static busybox is needed: install busybox-static (scripts/setup-system.sh)" >&2
  exit 1
fi

inputs=()
for bin in lac-edge lac-cloud lac-sim fixture-vlm; do
  if [ -x "$root/${LAC_BIN_DIR:-target/release}/$bin" ]; then
    inputs+=("$root/${LAC_BIN_DIR:-target/release}/$bin")
  else
    echo "note: ${LAC_BIN_DIR:-target/release}/$bin missing; its libraries are not looked up" >&2
  fi
done
if [ -n "${ORT_DYLIB_PATH:-}" ] && [ -f "$ORT_DYLIB_PATH" ]; then
  inputs+=("$ORT_DYLIB_PATH")
else
  echo "note: ORT_DYLIB_PATH unset: ONNX Runtime's libraries (libstdc++ ...) are not included" >&2
fi
[ ${#inputs[@]} -gt 0 ] || { echo "nothing to take libraries from: build the binaries first" >&2; exit 1; }

rootfs=$(mktemp -d)
trap 'rm -rf "$rootfs"' EXIT

# Shared libraries with their paths as on this host (ld.so finds them through ld.so.cache).
libs=$(for f in "${inputs[@]}"; do
  ldd "$f" | awk '$2 == "=>" && $3 ~ /^\// { print $3 } $1 ~ /^\// { print $1 }'
done | sort -u)
for lib in $libs; do
  cp -L --parents "$lib" "$rootfs/"
done

mkdir -p "$rootfs"/{bin,etc/ssl/certs,tmp,var/lib/lac,usr/local/bin,opt}
chmod 1777 "$rootfs/tmp"
cp "$busybox" "$rootfs/bin/busybox"
for applet in $("$busybox" --list); do
  [ -e "$rootfs/bin/$applet" ] || ln -s busybox "$rootfs/bin/$applet"
done
ln -s /bin "$rootfs/sbin"

cp -L /etc/ssl/certs/ca-certificates.crt "$rootfs/etc/ssl/certs/ca-certificates.crt"
cat >"$rootfs/etc/passwd" <<PASSWD
root:x:0:0:root:/root:/bin/sh
lac:x:10001:10001:LaC:/var/lib/lac:/bin/false
nobody:x:65534:65534:nobody:/nonexistent:/bin/false
PASSWD
cat >"$rootfs/etc/group" <<GROUP
root:x:0:
lac:x:10001:
nogroup:x:65534:
GROUP
printf 'hosts: files dns\n' >"$rootfs/etc/nsswitch.conf"
# Library folders for ld.so, then its cache inside the new root.
dirname $libs | sort -u >"$rootfs/etc/ld.so.conf"
ldconfig -r "$rootfs"
chown -R 10001:10001 "$rootfs/var/lib/lac"

echo "base image $tag: $(du -sh "$rootfs" | cut -f1) from ${#inputs[@]} inputs"
tar -C "$rootfs" --numeric-owner -cf - . | docker import \
  --change 'ENV PATH=/usr/local/bin:/usr/bin:/bin' \
  --change 'ENV SSL_CERT_FILE=/etc/ssl/certs/ca-certificates.crt' \
  --change 'CMD ["/bin/sh"]' \
  --message "LaC base: libraries of the LaC binaries, busybox, CA certificates" \
  - "$tag" >/dev/null
echo "built $tag"
