#!/usr/bin/env bash
# Fault-injection tests of the docker-compose deployment: builds the images from the
# test build's binaries (no registry needed), then runs tests/compose/faults.py, which
# brings up one stack per test (nominal run, partition, cloud crash, edge restart, bad
# input) and tears it down. Skips with a clear line when no Docker engine is reachable.
#
#   tests/compose/run.sh [test names...]
#
# LAC_PROFILE=release uses release binaries (default debug: the ones `cargo test` built).
set -euo pipefail
cd "$(dirname "$0")/../.."
# shellcheck source=../../scripts/env.sh
source scripts/env.sh

if ! command -v docker >/dev/null 2>&1 || ! docker info >/dev/null 2>&1; then
  echo "compose: SKIPPED (no Docker engine reachable: docker info failed)"
  exit 0
fi
if ! command -v docker-compose >/dev/null 2>&1; then
  echo "compose: SKIPPED (docker-compose is not installed)"
  exit 0
fi

profile=${LAC_PROFILE:-debug}
started=$(date +%s)
if [ "$profile" = release ]; then
  cargo build --release --locked -p lac-edge -p lac-cloud -p lac-sim -p lac-tests \
    --bin lac-edge --bin lac-cloud --bin lac-sim --bin fixture-vlm --bin wire-abuse
else
  # The binaries `cargo test --workspace` builds, with its feature set: after the test
  # run this compiles nothing.
  cargo test --workspace --locked --no-run
fi
echo "compose: binaries ($profile) in $(( $(date +%s) - started ))s"

LAC_PROFILE=$profile LAC_SKIP_CARGO=1 LAC_REBUILD_BASE=1 deploy/build-images.sh
export LAC_WIRE_ABUSE="$PWD/target/$profile/wire-abuse"
exec python3 tests/compose/faults.py "$@"
