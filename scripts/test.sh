#!/usr/bin/env bash
# Runs every LaC test on a fresh machine: installs what the tests need (a Python
# virtual environment with the pinned ONNX Runtime wheel, Debian packages for the
# browser test), checks formatting and lints, then runs the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
# shellcheck source=scripts/env.sh
source scripts/env.sh

step() { printf '\n==> %s\n' "$*"; }

step "toolchain"
cargo --version
rustup component list --installed 2>/dev/null | grep -Eq '^(rustfmt|clippy)' || rustup component add rustfmt clippy

step "python environment ($LAC_VENV)"
scripts/setup-python.sh

step "system packages"
scripts/setup-system.sh

step "cargo fmt --check"
cargo fmt --all -- --check

step "cargo clippy --all-targets -- -D warnings"
cargo clippy --workspace --all-targets --locked -- -D warnings

step "cargo test"
cargo test --workspace --locked --no-fail-fast 2>&1 | tee "$ROOT/target/test-output.txt"
status=${PIPESTATUS[0]}
passed=$(grep -Eo 'test result: [A-Za-z]+\. [0-9]+ passed; [0-9]+ failed' "$ROOT/target/test-output.txt" | awk '{p+=$4; f+=$6} END {print p+0, f+0}')
read -r total_passed total_failed <<<"$passed"

if [ -x tests/compose/run.sh ]; then
  step "compose fault-injection tests"
  tests/compose/run.sh 2>&1 | tee "$ROOT/target/compose-output.txt"
  [ "${PIPESTATUS[0]}" = 0 ] || status=1
  # The compose line (`compose: N passed, M failed`) joins the totals; a skip adds none.
  if compose=$(grep -Eo '^compose: [0-9]+ passed, [0-9]+ failed' "$ROOT/target/compose-output.txt"); then
    read -r compose_passed compose_failed <<<"$(awk '{print $2, $4}' <<<"$compose")"
    total_passed=$((total_passed + compose_passed))
    total_failed=$((total_failed + compose_failed))
  fi
fi

echo
echo "all: ${total_passed} passed, ${total_failed} failed"
exit "$status"
