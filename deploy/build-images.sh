#!/usr/bin/env bash
# Builds the LaC container images with no registry: release binaries with cargo, the
# local base image when missing (deploy/build-base-image.sh), then one `docker build`
# per image with the repository root as context (.dockerignore keeps it to the files
# the images copy).
#
#   deploy/build-images.sh [edge cloud sim fixture-vlm]
#
# Environment: BASE_IMAGE (default lac-base:local; e.g. debian:bookworm-slim where a
# registry is reachable), LAC_IMAGE_TAG (default local), LAC_SKIP_CARGO=1 to use the
# binaries already built, LAC_REBUILD_BASE=1 to rebuild the base image, LAC_PROFILE
# (release, the default, or debug: the test build's binaries, no second compile).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
# shellcheck source=../scripts/env.sh
source scripts/env.sh
images=("$@")
[ ${#images[@]} -gt 0 ] || images=(edge cloud sim fixture-vlm)
base=${BASE_IMAGE:-lac-base:local}
tag=${LAC_IMAGE_TAG:-local}
# The classic builder needs no registry for a local base; BuildKit may try to resolve it.
export DOCKER_BUILDKIT=${DOCKER_BUILDKIT:-0}

elapsed() { echo "$(( $(date +%s) - $1 ))s"; }

profile=${LAC_PROFILE:-release}
case "$profile" in
  release) profile_flag=(--release) ;;
  debug) profile_flag=() ;;
  *) echo "LAC_PROFILE must be release or debug, not $profile" >&2; exit 1 ;;
esac
bin_dir=target/$profile
if [ "${LAC_SKIP_CARGO:-0}" != 1 ]; then
  started=$(date +%s)
  cargo build "${profile_flag[@]}" -p lac-edge -p lac-cloud -p lac-sim -p lac-tests \
    --bin lac-edge --bin lac-cloud --bin lac-sim --bin fixture-vlm
  echo "cargo build ($profile): $(elapsed "$started")"
fi
for bin in lac-edge lac-cloud lac-sim fixture-vlm; do
  [ -x "$bin_dir/$bin" ] || { echo "$bin_dir/$bin is missing" >&2; exit 1; }
done

# Files the Dockerfiles copy besides the binaries.
stage=target/docker-stage
rm -rf "$stage"
mkdir -p "$stage/bin" "$stage/onnxruntime"
busybox=$(command -v busybox || echo /bin/busybox)
if ! [ -x "$busybox" ] || ldd "$busybox" >/dev/null 2>&1; then
  echo "a static busybox is needed: install busybox-static (scripts/setup-system.sh)" >&2
  exit 1
fi
cp "$busybox" "$stage/bin/busybox"
if [ -n "${ORT_DYLIB_PATH:-}" ] && [ -f "$ORT_DYLIB_PATH" ]; then
  ort_dir=$(dirname "$ORT_DYLIB_PATH")
  cp -L "$ORT_DYLIB_PATH" "$stage/onnxruntime/libonnxruntime.so"
  for provider in "$ort_dir"/libonnxruntime_providers_*.so; do
    [ -f "$provider" ] && cp -L "$provider" "$stage/onnxruntime/"
  done
else
  echo "warning: ORT_DYLIB_PATH unset (run scripts/setup-python.sh): the edge image has no ONNX Runtime" >&2
fi

if [ "$base" = lac-base:local ]; then
  if [ "${LAC_REBUILD_BASE:-0}" = 1 ] || ! docker image inspect "$base" >/dev/null 2>&1; then
    started=$(date +%s)
    LAC_BIN_DIR=$bin_dir deploy/build-base-image.sh "$base"
    echo "base image: $(elapsed "$started")"
  fi
fi

for image in "${images[@]}"; do
  started=$(date +%s)
  docker build --build-arg "BASE_IMAGE=$base" --build-arg "BIN_DIR=$bin_dir" -f "deploy/Dockerfile.$image" \
    -t "lac-$image:$tag" . >/dev/null
  echo "lac-$image:$tag: $(elapsed "$started"), $(docker image inspect -f '{{.Size}}' "lac-$image:$tag" | awk '{printf "%.1f MB", $1/1e6}')"
done
