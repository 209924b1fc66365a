#!/usr/bin/env bash
# Fuzzes every parser a user reaches (docs/fuzzing.md) for SECONDS per target
# (default 10: the bounded run of scripts/test-all.sh; use 600 or more for a
# long one). Findings are saved under target/fuzz-findings/<target>/ and the
# script exits non-zero when there are any.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
seconds="${1:-10}"
shift || true
# The dev profile (dependencies at opt-level 2) shares the test build's artifacts.
exec cargo run --quiet -p clpt_fuzz --bin clpt-fuzz -- --seconds "$seconds" "$@"
