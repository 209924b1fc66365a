#!/usr/bin/env bash
# Installs what the web build and the browser test need, skipping what is present.
# Idempotent: safe to run on every `run-web` / `test-all`.
set -euo pipefail

TRUNK_VERSION=0.21.14
# The wasm-bindgen CLI must equal the wasm-bindgen crate in Cargo.lock.
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
WASM_BINDGEN_VERSION="$(awk '/^name = "wasm-bindgen"$/{getline; gsub(/version = |"/,""); print; exit}' "$root/Cargo.lock" 2>/dev/null || true)"
WASM_BINDGEN_VERSION="${WASM_BINDGEN_VERSION:-0.2.130}"

need_browser="${1:-}"
export PATH="$HOME/.cargo/bin:$PATH"

say() { echo "[setup] $*"; }

if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
  say "adding rust target wasm32-unknown-unknown"
  rustup target add wasm32-unknown-unknown
fi

if ! trunk --version 2>/dev/null | grep -q "$TRUNK_VERSION"; then
  say "installing trunk $TRUNK_VERSION (several minutes on 2 cores)"
  cargo install --locked trunk --version "$TRUNK_VERSION"
fi

if ! wasm-bindgen --version 2>/dev/null | grep -q "$WASM_BINDGEN_VERSION"; then
  say "installing wasm-bindgen-cli $WASM_BINDGEN_VERSION"
  # Not --locked: its lock file names a webpki-roots the registry lacks.
  cargo install --force wasm-bindgen-cli --version "$WASM_BINDGEN_VERSION"
fi

# wasm-opt comes from npm's binaryen (pinned in scripts/node/package.json):
# Debian's binaryen 108 turns wasm-bindgen's externref table into a funcref
# table, and the page then fails at start-up ("WebAssembly.Table.set():
# Argument 1 is invalid for table").
if [ ! -x "$root/scripts/node/node_modules/.bin/wasm-opt" ]; then
  say "installing binaryen (wasm-opt) from npm"
  (cd "$root/scripts/node" && npm ci --no-audit --no-fund --silent)
fi
export PATH="$root/scripts/node/node_modules/.bin:$PATH"

apt_pkgs=()
if [ "$need_browser" = "--browser" ]; then
  command -v chromium >/dev/null 2>&1 || apt_pkgs+=(chromium)
  # The UI snapshot tests render with wgpu's GL backend on Mesa's llvmpipe (EGL, no display).
  for pkg in libegl1 libegl-mesa0 libgl1-mesa-dri; do
    dpkg -s "$pkg" >/dev/null 2>&1 || apt_pkgs+=("$pkg")
  done
fi
if [ ${#apt_pkgs[@]} -gt 0 ]; then
  say "installing Debian packages: ${apt_pkgs[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${apt_pkgs[@]}"
fi

if [ "$need_browser" = "--browser" ] && [ ! -d "$root/tests/browser/node_modules/playwright-core" ]; then
  say "installing playwright-core for the browser test"
  (cd "$root/tests/browser" && npm ci --no-audit --no-fund --silent)
fi
say "tools ready: $(trunk --version), $(wasm-bindgen --version), wasm-opt $(wasm-opt --version | head -1)"
