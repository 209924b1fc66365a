#!/usr/bin/env bash
# Print the size of the Trunk-built wasm module, raw and gzip -9, and fail
# when the gzip size exceeds the budget (CLPT_WASM_BUDGET_GZIP_BYTES,
# default 1,600,000 bytes = 1.6 MB, the README's budget for a first visit).
#   scripts/wasm-size.sh [path/to/clpt_lab_bg.wasm]
# Default: $CLPT_DIST/clpt_lab_bg.wasm, CLPT_DIST defaulting to <repo>/dist.
# Assumes Trunk.toml `filehash = false` (otherwise the name carries a hash).
# MB here means 10^6 bytes.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
wasm="${1:-${CLPT_DIST:-$repo/dist}/clpt_lab_bg.wasm}"

if [[ ! -f "$wasm" ]]; then
  echo "wasm-size: $wasm not found — run \`trunk build --release\` first (Trunk.toml must set filehash = false)" >&2
  exit 1
fi

raw=$(wc -c < "$wasm" | tr -d ' ')
gz=$(gzip -9 -c "$wasm" | wc -c | tr -d ' ')
budget="${CLPT_WASM_BUDGET_GZIP_BYTES:-1600000}"
awk -v r="$raw" -v g="$gz" -v b="$budget" 'BEGIN {
  printf "wasm_size raw_bytes=%d gzip_bytes=%d budget_gzip_bytes=%d (raw %.2f MB, gzip %.2f MB of %.2f MB)\n", r, g, b, r / 1e6, g / 1e6, b / 1e6
}'
# The NetCDF reader, a second module fetched only when such a file is opened (docs/netcdf.md).
readers="$(dirname "$wasm")/clpt_readers_bg.wasm"
if [[ -f "$readers" ]]; then
  rr=$(wc -c < "$readers" | tr -d ' ')
  rg=$(gzip -9 -c "$readers" | wc -c | tr -d ' ')
  awk -v r="$rr" -v g="$rg" 'BEGIN {
    printf "readers_wasm_size raw_bytes=%d gzip_bytes=%d (raw %.2f MB, gzip %.2f MB; fetched when a NetCDF file is first opened)\n", r, g, r / 1e6, g / 1e6
  }'
fi
if (( gz > budget )); then
  echo "wasm-size: the gzip size ${gz} bytes exceeds the budget of ${budget} bytes" >&2
  exit 1
fi
