#!/usr/bin/env bash
# Print the size of the Trunk-built wasm module, raw and gzip -9, and fail
# when the gzip size exceeds the budget (CLPT_WASM_BUDGET_GZIP_BYTES,
# default 1,400,000 bytes = 1.4 MB, the README's enforced budget for a first
# visit; the readers' issue asked 1.3 MB).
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
budget="${CLPT_WASM_BUDGET_GZIP_BYTES:-1400000}"
awk -v r="$raw" -v g="$gz" -v b="$budget" 'BEGIN {
  printf "wasm_size raw_bytes=%d gzip_bytes=%d budget_gzip_bytes=%d (raw %.2f MB, gzip %.2f MB of %.2f MB)\n", r, g, b, r / 1e6, g / 1e6, b / 1e6
}'
# The first font: a file beside the wasm that a first visit fetches with it (src/shell/fonts.rs).
font="$(dirname "$wasm")/first_font/Ubuntu-Light.ttf"
if [[ -f "$font" ]]; then
  fg=$(gzip -9 -c "$font" | wc -c | tr -d ' ')
  echo "first_font_size gzip_bytes=$fg (fetched beside the wasm on a first visit; wasm + font $((gz + fg)) bytes gzip)"
fi
# The file readers, a second module fetched only when a NetCDF or glider file is opened (docs/netcdf.md).
readers="$(dirname "$wasm")/clpt_readers_bg.wasm"
if [[ -f "$readers" ]]; then
  rr=$(wc -c < "$readers" | tr -d ' ')
  rg=$(gzip -9 -c "$readers" | wc -c | tr -d ' ')
  awk -v r="$rr" -v g="$rg" 'BEGIN {
    printf "readers_wasm_size raw_bytes=%d gzip_bytes=%d (raw %.2f MB, gzip %.2f MB; fetched when a NetCDF or glider file is first opened)\n", r, g, r / 1e6, g / 1e6
  }'
fi
if (( gz > budget )); then
  echo "wasm-size: the gzip size ${gz} bytes exceeds the budget of ${budget} bytes" >&2
  exit 1
fi
