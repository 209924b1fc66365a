#!/usr/bin/env bash
# Builds the release web app and serves it on http://127.0.0.1:8080
# (installs Trunk, wasm-bindgen and binaryen first if they are missing).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
export PATH="$PWD/scripts/node/node_modules/.bin:$HOME/.cargo/bin:$PATH"
scripts/setup-tools.sh
trunk build --release
scripts/wasm-size.sh || true
echo "[run-web] serving CLPT Lab on http://127.0.0.1:8080 (Ctrl-C stops)"
exec trunk serve --release --no-autoreload --skip-version-check
