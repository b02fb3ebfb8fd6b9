#!/usr/bin/env bash
# Runs every LaC test on a fresh machine: installs what the tests need (a Python
# virtual environment with the pinned ONNX Runtime wheel, Debian packages for the
# browser test and the images' healthchecks), checks formatting and lints, runs the
# whole test suite, then the compose fault-injection tests. Every step runs even when
# an earlier one failed; the last line is `all: N passed, M failed` and the exit status
# is non-zero when anything failed.
#
#   bash scripts/test.sh                 # everything
#   bash scripts/test.sh -p lac-shared   # arguments go to `cargo test` (CI passes none)
#
# LAC_SKIP_COMPOSE=1 leaves out the compose tests.
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
# shellcheck source=scripts/env.sh
source scripts/env.sh

step() { printf '\n==> %s\n' "$*"; }
failed_steps=()
# Runs a step; a failure is recorded and the script goes on.
run_step() {
  local name=$1
  shift
  step "$name"
  if ! "$@"; then
    failed_steps+=("$name")
    echo "!! step failed: $name"
  fi
}

# Each component is checked on its own: one installed is not both.
ensure_components() {
  cargo fmt --version >/dev/null 2>&1 || rustup component add rustfmt || return 1
  cargo clippy --version >/dev/null 2>&1 || rustup component add clippy || return 1
  cargo fmt --version && cargo clippy --version
}

# `cargo test` with its output kept for the summary; the exit status is cargo's.
cargo_tests() {
  mkdir -p "$ROOT/target"
  # No arguments: the whole workspace; otherwise what they select (e.g. `-p lac-shared`).
  local scope=(--workspace)
  [ $# -gt 0 ] && scope=()
  cargo test "${scope[@]}" --locked --no-fail-fast "$@" 2>&1 | tee "$ROOT/target/test-output.txt"
  return "${PIPESTATUS[0]}"
}

compose_tests() {
  tests/compose/run.sh 2>&1 | tee "$ROOT/target/compose-output.txt"
  return "${PIPESTATUS[0]}"
}

step "toolchain"
cargo --version
run_step "rustfmt and clippy" ensure_components
run_step "python environment ($LAC_VENV)" scripts/setup-python.sh
# setup-python.sh installed the wheel: find its library now.
source scripts/env.sh
run_step "system packages" scripts/setup-system.sh
run_step "cargo fmt --check" cargo fmt --all -- --check
run_step "module import cycles" python3 scripts/module-cycles.py
run_step "cargo clippy --all-targets -- -D warnings" \
  cargo clippy --workspace --all-targets --locked -- -D warnings
run_step "cargo test" cargo_tests "$@"

read -r total_passed total_failed < <(
  grep -Eo 'test result: [A-Za-z]+\. [0-9]+ passed; [0-9]+ failed' "$ROOT/target/test-output.txt" 2>/dev/null |
    awk '{p+=$4; f+=$6} END {print p+0, f+0}'
)

if [ "${LAC_SKIP_COMPOSE:-0}" != 1 ] && [ -x tests/compose/run.sh ]; then
  run_step "compose fault-injection tests" compose_tests
  # The compose line (`compose: N passed, M failed`) joins the totals; a skip adds none.
  if compose=$(grep -Eo '^compose: [0-9]+ passed, [0-9]+ failed' "$ROOT/target/compose-output.txt"); then
    read -r compose_passed compose_failed <<<"$(awk '{print $2, $4}' <<<"$compose")"
    total_passed=$((total_passed + compose_passed))
    total_failed=$((total_failed + compose_failed))
  fi
fi

echo
if [ ${#failed_steps[@]} -gt 0 ]; then
  echo "failed steps: ${failed_steps[*]}"
fi
echo "all: ${total_passed} passed, ${total_failed} failed"
[ ${#failed_steps[@]} -eq 0 ] && [ "$total_failed" -eq 0 ]
